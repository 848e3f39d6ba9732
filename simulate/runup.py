"""Synchronous (1X) response of a run-up or run-down, and its Bode and polar figure.

The displacement of a station along one axis over a window of whole revolutions of the spin
angle phi is fitted, in the least-squares sense, by

    x(t) = A cos(phi(t) - theta) + c = a cos(phi) + b sin(phi) + c,   A = hypot(a, b),
    theta = atan2(b, a),

the unbalance response of a rotor spinning at the window's mean speed: amplitude A (m) and
phase lag theta (deg) of the displacement behind the rotor's angular reference (phi = 0),
c the static offset (gravity sag, levitation position). Plotted against the speed (rpm):
amplitude and phase (Bode plot) and a + j b (polar plot). A critical speed shows as an
amplitude peak with a phase change of about 90 deg.
"""

from __future__ import annotations

import math

import numpy as np

from .plots import _LENGTH_SCALE, lift_off_end, plt, save_figure


def is_run_up(dataset, fraction: float = 0.2) -> bool:
    """True when the spin speed of the results changes by more than ``fraction`` of its
    largest magnitude (a run-up or a run-down) and the results hold displacements."""
    if "speed" not in dataset or "displacement" not in dataset \
            or dataset.sizes.get("time", 0) < 16:
        return False
    speed = np.abs(dataset["speed"].values)
    return bool(np.max(speed) > 0 and np.ptp(speed) > fraction * np.max(speed))


def _spin_angle(dataset) -> np.ndarray:
    """Spin angle phi (rad) at the output times: the ``spin_angle`` output, else the
    trapezoidal integral of ``speed`` (rpm or rad/s)."""
    if "spin_angle" in dataset:
        return np.asarray(dataset["spin_angle"].values, dtype=float)
    speed = np.asarray(dataset["speed"].values, dtype=float)
    if dataset["speed"].attrs.get("units", "rpm") == "rpm":
        speed = speed * math.pi / 30.0
    t = dataset["time"].values
    return np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t))])


def synchronous_response(dataset, station: str, axis: str, start: float | None = None,
                         max_points: int = 200, min_revolutions: float = 2.0,
                         samples_per_revolution: int = 8) -> dict:
    """1X response (module docstring) of ``displacement`` at ``station`` along ``axis``.

    Windows of whole revolutions (at least ``min_revolutions``, more when the run has over
    ``max_points`` such windows) from ``start`` (s; default the end of the lift-off);
    windows with fewer than ``samples_per_revolution`` samples per revolution are skipped.

    Returns dict of arrays: ``speed`` (rpm, window mean), ``amplitude`` (m), ``phase``
    (deg, unwrapped lag theta), ``cosine`` a and ``sine`` b (m).
    """
    start = lift_off_end(dataset) if start is None else float(start)
    keep = dataset["time"].values >= start
    phi = _spin_angle(dataset)[keep]
    speed = np.abs(dataset["speed"].values[keep])
    if dataset["speed"].attrs.get("units", "rpm") == "rad/s":
        speed = speed * 30.0 / math.pi
    x = dataset["displacement"].sel(station=station, axis=axis).values[keep]
    empty = {k: np.zeros(0) for k in ("speed", "amplitude", "phase", "cosine", "sine")}
    if phi.size < 16:
        return empty
    turns = np.abs(phi - phi[0]) / (2 * math.pi)
    per_window = max(min_revolutions, float(turns[-1]) / max_points)
    window = np.floor(turns / per_window).astype(int)
    rows = []
    for w in range(int(window[-1])):   # the last window is incomplete
        k = np.flatnonzero(window == w)
        if k.size < samples_per_revolution * per_window:
            continue
        design = np.column_stack([np.cos(phi[k]), np.sin(phi[k]), np.ones(k.size)])
        (a, b, _), *_ = np.linalg.lstsq(design, x[k], rcond=None)
        rows.append((float(np.mean(speed[k])), a, b))
    if not rows:
        return empty
    s, a, b = (np.array(c) for c in zip(*rows))
    return {"speed": s, "amplitude": np.hypot(a, b),
            "phase": np.degrees(np.unwrap(np.arctan2(b, a))), "cosine": a, "sine": b}


def _sensor_stations(dataset) -> list:
    stations = [str(s) for s in dataset["station"].values]
    sensors = [s for s in stations if s.startswith("sensor")]
    return sensors or stations


def run_up(dataset, stations=None, path=None, start: float | None = None):
    """Bode plot (1X amplitude in um and phase lag in deg against speed in rpm) and polar
    plot (a + j b in um) of the synchronous response at each sensor station (default the
    ``sensor.*`` stations, else all), x and z; the peak amplitude of each curve and its
    speed are in the legend. Returns the Figure (``fig.responses`` {(station, axis): dict
    of :func:`synchronous_response`})."""
    stations = list(stations) if stations else _sensor_stations(dataset)
    fig = plt.figure(figsize=(11, 6))
    grid = fig.add_gridspec(2, 2, width_ratios=(1.6, 1.0))
    ax_amp = fig.add_subplot(grid[0, 0])
    ax_phase = fig.add_subplot(grid[1, 0], sharex=ax_amp)
    ax_polar = fig.add_subplot(grid[:, 1])
    fig.responses = {}
    styles = {"x": "-", "z": "--"}
    for n, station in enumerate(stations):
        for axis in ("x", "z"):
            r = synchronous_response(dataset, station, axis, start=start)
            fig.responses[(station, axis)] = r
            if not r["speed"].size:
                continue
            k = int(np.argmax(r["amplitude"]))
            colour, style = f"C{n % 10}", styles[axis]
            label = (f"{station} {axis}: peak {r['amplitude'][k] * _LENGTH_SCALE:.3g} um at "
                     f"{r['speed'][k]:.0f} rpm")
            ax_amp.plot(r["speed"], r["amplitude"] * _LENGTH_SCALE, style, color=colour,
                        lw=1.1, label=label)
            ax_phase.plot(r["speed"], r["phase"], style, color=colour, lw=1.1)
            ax_polar.plot(r["cosine"] * _LENGTH_SCALE, r["sine"] * _LENGTH_SCALE, style,
                          color=colour, lw=1.0)
            ax_polar.plot(r["cosine"][-1] * _LENGTH_SCALE, r["sine"][-1] * _LENGTH_SCALE,
                          "o", color=colour, ms=3)
    ax_amp.set_ylabel("1X amplitude (um)")
    ax_amp.set_title("synchronous (1X) response against speed", fontsize=9)
    ax_amp.legend(fontsize=7, loc="upper left")
    ax_phase.set_ylabel("1X phase lag (deg)")
    ax_phase.set_xlabel("spin speed (rpm)")
    ax_polar.axhline(0, color="k", lw=0.5)
    ax_polar.axvline(0, color="k", lw=0.5)
    ax_polar.set_aspect("equal", adjustable="datalim")
    ax_polar.set_xlabel("1X in phase with phi = 0, A cos(theta) (um)")
    ax_polar.set_ylabel("1X in quadrature, A sin(theta) (um)")
    ax_polar.set_title("polar plot (dot: end of the run)", fontsize=9)
    for ax in (ax_amp, ax_phase, ax_polar):
        ax.grid(alpha=0.3)
    return save_figure(fig, path)
