"""Campbell diagram: modes of A(Omega) tracked across spin speed, nX lines, critical speeds.

Mode tracking follows eigenvector continuity (modal assurance criterion between consecutive
speeds) plus eigenvalue continuity (distance to a linear extrapolation of the previous two
speeds), solved as an assignment problem (Hungarian algorithm), never by sorting on frequency:
a forward and a backward mode that cross keep their identity.

Speeds are in rad/s inside; ``speed_rpm`` is carried as a coordinate for plots and JSON.
"""

from __future__ import annotations

from collections import Counter
from typing import Sequence

import numpy as np
import xarray as xr
from scipy.optimize import linear_sum_assignment

from onboard.errors import InputError

from .modal import (BACKWARD, FORWARD, NONE, PLANAR, STABILITY_TOLERANCE, Modes,
                    modal_analysis)

RPM = 2 * np.pi / 60.0  # rad/s per rpm


def _matrices(state_matrix, speeds):
    if callable(state_matrix):
        for speed in speeds:
            yield np.asarray(state_matrix(float(speed)), dtype=float)
    else:
        matrices = list(state_matrix)
        if len(matrices) != len(speeds):
            raise InputError(None, "state_matrix", f"{len(matrices)} matrices",
                             f"one state matrix per speed ({len(speeds)})")
        for a in matrices:
            yield np.asarray(a, dtype=float)


def _rows(rows, speed):
    return rows(float(speed)) if callable(rows) else rows


def track_modes(mode_sets: Sequence[Modes], eigenvalue_weight: float = 1.0) -> np.ndarray:
    """Assign the oscillatory modes of consecutive speeds to tracks.

    Parameters
    ----------
    mode_sets : sequence of Modes
        One per speed, in speed order.
    eigenvalue_weight : float
        Weight of the relative eigenvalue distance against (1 - MAC) in the assignment cost.

    Returns
    -------
    int ndarray (n_speeds, n_tracks)
        Index into ``mode_sets[i]`` of the mode on each track, -1 where a track has no mode
        at that speed (a mode that appears later opens a new track).
    """
    tracks: list[list[int]] = []
    previous_vectors = None
    history: list[list[complex]] = []
    for i, modes in enumerate(mode_sets):
        indices = np.flatnonzero(modes.oscillatory)
        if previous_vectors is None:
            for k in indices:
                tracks.append([-1] * i + [int(k)])
                history.append([modes.eigenvalues[k]])
        else:
            alive = [t for t in range(len(tracks)) if tracks[t][i - 1] >= 0]
            if alive and len(indices):
                vec_prev = np.stack([previous_vectors[:, tracks[t][i - 1]] for t in alive], 1)
                vec_new = modes.vectors[:, indices]
                cross = np.abs(vec_prev.conj().T @ vec_new) ** 2  # unit-norm vectors
                predicted = []
                for t in alive:
                    h = history[t]
                    predicted.append(2 * h[-1] - h[-2] if len(h) >= 2 else h[-1])
                predicted = np.asarray(predicted)[:, None]
                new = modes.eigenvalues[indices][None, :]
                distance = np.abs(predicted - new) / np.maximum(np.abs(predicted), 1e-12)
                cost = (1.0 - cross) + eigenvalue_weight * distance
                rows, cols = linear_sum_assignment(cost)
            else:
                rows = cols = np.zeros(0, int)
            assigned = set()
            for t in tracks:
                t.append(-1)
            for r, c in zip(rows, cols):
                t = alive[r]
                tracks[t][i] = int(indices[c])
                history[t].append(modes.eigenvalues[indices[c]])
                assigned.add(int(c))
            for c, k in enumerate(indices):
                if c not in assigned:
                    tracks.append([-1] * i + [int(k)])
                    history.append([modes.eigenvalues[k]])
        previous_vectors = modes.vectors
    if not tracks:
        return np.zeros((len(mode_sets), 0), int)
    return np.array(tracks, dtype=int).T


def _majority_whirl(labels) -> str:
    """The whirl of a track: the more frequent of forward and backward over the speeds, else
    planar if any, else none."""
    counted = Counter(l for l in labels if l in (FORWARD, BACKWARD))
    if not counted:
        return PLANAR if any(l == PLANAR for l in labels) else NONE
    return counted.most_common(1)[0][0]


def critical_speeds(speeds, frequencies, harmonics=(1,)) -> list[dict]:
    """Crossings of tracked mode frequencies with the nX lines n Omega / (2 pi).

    Parameters
    ----------
    speeds : (n_speeds,) rad/s, increasing.
    frequencies : (n_speeds, n_tracks) Hz, NaN where a track is absent.
    harmonics : iterable of n.

    Returns
    -------
    list of dict(mode, harmonic, speed [rad/s], speed_rpm, frequency_hz), linear interpolation
    between the two bracketing speeds, sorted by speed.
    """
    speeds = np.asarray(speeds, dtype=float)
    found = []
    for n in harmonics:
        line = n * speeds / (2 * np.pi)
        for m in range(frequencies.shape[1]):
            g = frequencies[:, m] - line
            for i in range(len(speeds) - 1):
                g0, g1 = g[i], g[i + 1]
                if not (np.isfinite(g0) and np.isfinite(g1)):
                    continue
                if g0 == 0.0 or g0 * g1 < 0.0:
                    s = 0.0 if g0 == 0.0 else g0 / (g0 - g1)
                    speed = speeds[i] + s * (speeds[i + 1] - speeds[i])
                    if speed <= 0.0:
                        continue
                    found.append({"mode": int(m), "harmonic": float(n), "speed": float(speed),
                                  "speed_rpm": float(speed / RPM),
                                  "frequency_hz": float(n * speed / (2 * np.pi))})
    return sorted(found, key=lambda c: (c["speed"], c["mode"]))


def campbell(state_matrix, speeds, x_rows=None, z_rows=None, *, harmonics=(1,),
             max_frequency: float | None = None, n_modes: int | None = None,
             planar_tolerance: float = 0.05, eigenvalue_weight: float = 1.0) -> xr.Dataset:
    """Campbell diagram of A(Omega).

    Parameters
    ----------
    state_matrix : callable(speed [rad/s]) -> (n, n) array, or a sequence of matrices
        The (closed-loop) state matrix at each spin speed.
    speeds : (n_speeds,) array
        Spin speeds in rad/s, increasing (negative speeds swap forward and backward).
    x_rows, z_rows : (n_stations, n) arrays or callables of speed, optional
        Output rows of the lateral displacements at the stations, for the whirl direction.
    harmonics : iterable of float
        n of the nX excitation lines (1 = synchronous unbalance).
    max_frequency : float, optional
        Keep tracks whose lowest frequency over the speeds is below this (Hz).
    n_modes : int, optional
        Keep at most this many tracks, the lowest in frequency at the first speed.

    Returns
    -------
    xarray.Dataset with dims (speed, mode) and variables frequency [Hz], damping_ratio,
    log_decrement, real_part [1/s], whirl_ratio, whirl (str), unstable (bool), mode_whirl,
    spectral_abscissa (speed) [1/s] (all eigenvalues, oscillatory or not), harmonic_line
    (harmonic, speed) [Hz], and the critical speeds on dim ``critical``.
    """
    speeds = _checked_speeds(speeds)
    mode_sets = [modal_analysis(a, _rows(x_rows, speed), _rows(z_rows, speed),
                                spin_direction=1.0 if speed >= 0 else -1.0,
                                planar_tolerance=planar_tolerance)
                 for speed, a in zip(speeds, _matrices(state_matrix, speeds))]
    abscissa = [float(np.max(modes.eigenvalues.real)) for modes in mode_sets]
    tracks = track_modes(mode_sets, eigenvalue_weight)
    fields, whirl = _track_fields(mode_sets, tracks)
    order = _kept_tracks(fields["frequency"], tracks, max_frequency, n_modes)
    for name in fields:
        fields[name] = fields[name][:, order]
    whirl = whirl[:, order]
    harmonics = [float(n) for n in harmonics]
    mode_whirl = [_majority_whirl(whirl[:, m]) for m in range(len(order))]
    critical = critical_speeds(speeds, fields["frequency"], harmonics)
    for c in critical:
        i = int(np.searchsorted(speeds, c["speed"]))
        i = min(max(i, 0), len(speeds) - 1)
        c["whirl"] = whirl[i, c["mode"]] if whirl[i, c["mode"]] != NONE else mode_whirl[c["mode"]]
    return _dataset(speeds, fields, whirl, mode_whirl, abscissa, harmonics, critical)


def _checked_speeds(speeds) -> np.ndarray:
    """Spin speeds (rad/s) as a 1-D array: non-empty, finite, strictly increasing."""
    speeds = np.asarray(speeds, dtype=float).ravel()
    if speeds.size == 0 or not np.all(np.isfinite(speeds)):
        raise InputError(None, "speeds", speeds, "a non-empty list of finite speeds in rad/s")
    if speeds.size > 1 and not np.all(np.diff(speeds) > 0):
        raise InputError(None, "speeds", speeds, "strictly increasing speeds")
    return speeds


def _track_fields(mode_sets, tracks):
    """Per (speed, track): frequency (Hz), damping ratio, log decrement, real part (1/s) and
    whirl ratio (NaN where the track has no mode), and the whirl labels (NONE there)."""
    n_speeds, n_tracks = tracks.shape
    fields = {name: np.full((n_speeds, n_tracks), np.nan) for name in
              ("frequency", "damping_ratio", "log_decrement", "real_part", "whirl_ratio")}
    whirl = np.full((n_speeds, n_tracks), NONE, dtype=object)
    for i, modes in enumerate(mode_sets):
        for t in range(n_tracks):
            k = tracks[i, t]
            if k < 0:
                continue
            fields["frequency"][i, t] = modes.frequencies[k]
            fields["damping_ratio"][i, t] = modes.damping_ratios[k]
            fields["log_decrement"][i, t] = modes.log_decrements[k]
            fields["real_part"][i, t] = modes.eigenvalues[k].real
            fields["whirl_ratio"][i, t] = modes.whirl_ratios[k]
            whirl[i, t] = modes.whirl[k]
    return fields, whirl


def _kept_tracks(frequency, tracks, max_frequency, n_modes) -> list:
    """Indices of the tracks kept, ordered by frequency (Hz) at their first appearance: those
    whose lowest frequency is at most ``max_frequency``, at most ``n_modes`` of them."""
    n_tracks = tracks.shape[1]
    first = np.array([frequency[np.flatnonzero(tracks[:, t] >= 0)[0], t]
                      for t in range(n_tracks)]) if n_tracks else np.zeros(0)
    order = np.argsort(first, kind="stable")
    if max_frequency is not None:
        lowest = np.nanmin(frequency, axis=0) if n_tracks else np.zeros(0)
        order = [t for t in order if lowest[t] <= max_frequency]
    return list(order)[: n_modes if n_modes is not None else None]


#: (long_name, units) of every variable and coordinate of the Campbell Dataset
DESCRIPTIONS = {
    "frequency": ("damped natural frequency Im(lambda) / (2 pi) of the tracked mode", "Hz"),
    "damping_ratio": ("damping ratio -Re(lambda) / |lambda|", "1"),
    "log_decrement": ("logarithmic decrement -2 pi Re(lambda) / Im(lambda)", "1"),
    "real_part": ("real part of the eigenvalue Re(lambda)", "1/s"),
    "whirl_ratio": ("whirl ratio (+1 circular forward, -1 circular backward)", "1"),
    "whirl": ("whirl direction of the mode at the speed", "1"),
    "unstable": ("mode unstable at the speed", "1"),
    "mode_whirl": ("whirl direction of the track (majority over the speeds)", "1"),
    "spectral_abscissa": ("largest real part of all eigenvalues", "1/s"),
    "harmonic_line": ("nX excitation line n Omega / (2 pi)", "Hz"),
    "critical_speed": ("critical speed: crossing of a mode with an nX line", "rad/s"),
    "critical_speed_rpm": ("critical speed", "rpm"),
    "critical_mode": ("track of the critical speed", "1"),
    "critical_harmonic": ("order n of the nX line of the critical speed", "1"),
    "critical_whirl": ("whirl direction at the critical speed", "1"),
    "speed": ("spin speed Omega", "rad/s"),
    "speed_rpm": ("spin speed Omega", "rpm"),
    "mode": ("tracked mode (ordered by frequency at its first speed)", "1"),
    "harmonic": ("order n of the nX excitation line", "1"),
    "critical": ("critical speed index", "1"),
}


def _dataset(speeds, fields, whirl, mode_whirl, abscissa, harmonics, critical) -> xr.Dataset:
    """The Campbell Dataset (:func:`campbell`); a mode is unstable where its real part
    exceeds STABILITY_TOLERANCE times its eigenvalue modulus |lambda| = 2 pi |f + i re/2pi|."""
    n_speeds = len(speeds)
    lines = np.array([n * speeds / (2 * np.pi) for n in harmonics]).reshape(len(harmonics),
                                                                             n_speeds)
    modulus = 2 * np.pi * np.hypot(fields["frequency"], fields["real_part"] / (2 * np.pi))
    unstable = np.where(np.isfinite(fields["real_part"]),
                        fields["real_part"] > STABILITY_TOLERANCE * modulus, False)
    modal = {name: (("speed", "mode"), fields[name], {"units": unit}) for name, unit in (
        ("frequency", "Hz"), ("damping_ratio", "1"), ("log_decrement", "1"),
        ("real_part", "1/s"), ("whirl_ratio", "1"))}
    data = xr.Dataset(
        {
            **modal,
            "whirl": (("speed", "mode"), whirl.astype(str)),
            "unstable": (("speed", "mode"), unstable),
            "mode_whirl": (("mode",), np.array(mode_whirl, dtype=str)),
            "spectral_abscissa": (("speed",), np.array(abscissa), {"units": "1/s"}),
            "harmonic_line": (("harmonic", "speed"), lines, {"units": "Hz"}),
            "critical_speed": (("critical",), np.array([c["speed"] for c in critical]),
                               {"units": "rad/s"}),
            "critical_speed_rpm": (("critical",),
                                   np.array([c["speed_rpm"] for c in critical]), {"units": "rpm"}),
            "critical_mode": (("critical",), np.array([c["mode"] for c in critical], dtype=int)),
            "critical_harmonic": (("critical",),
                                  np.array([c["harmonic"] for c in critical], dtype=float)),
            "critical_whirl": (("critical",), np.array([c["whirl"] for c in critical], dtype=str)),
        },
        coords={"speed": ("speed", speeds, {"units": "rad/s"}),
                "speed_rpm": ("speed", speeds / RPM, {"units": "rpm"}),
                "mode": np.arange(len(mode_whirl)), "harmonic": harmonics,
                "critical": np.arange(len(critical))},
        attrs={"title": "Campbell diagram", "whirl_convention":
               "forward = orbit turning with the spin about +y (z dx/dt - x dz/dt > 0)"},
    )
    return describe(data)


def describe(data: xr.Dataset) -> xr.Dataset:
    """Give every variable and coordinate of a Campbell Dataset its ``long_name`` and
    ``units`` (:data:`DESCRIPTIONS`; e.g. again after a selection renumbered the modes), in
    place; returns ``data``."""
    for name in list(data.data_vars) + list(data.coords):
        long_name, unit = DESCRIPTIONS.get(name, (name.replace("_", " "), "1"))
        data.variables[name].attrs.setdefault("long_name", long_name)
        data.variables[name].attrs.setdefault("units", unit)
    return data


def to_json(data: xr.Dataset) -> dict:
    """Per speed: frequencies in Hz, damping ratios, whirl directions; plus critical speeds."""
    out = {"speeds_rpm": [float(s) for s in data["speed_rpm"].values], "speeds": []}
    for i in range(data.sizes["speed"]):
        f = data["frequency"].values[i]
        present = np.isfinite(f)
        out["speeds"].append({
            "speed_rpm": float(data["speed_rpm"].values[i]),
            "speed_rad_s": float(data["speed"].values[i]),
            "modes": [int(m) for m in np.flatnonzero(present)],
            "frequencies_hz": [float(v) for v in f[present]],
            "damping_ratios": [float(v) for v in data["damping_ratio"].values[i][present]],
            "whirl": [str(v) for v in data["whirl"].values[i][present]],
            "unstable": [bool(v) for v in data["unstable"].values[i][present]],
            "spectral_abscissa": float(data["spectral_abscissa"].values[i]),
        })
    out["critical_speeds"] = [
        {"mode": int(data["critical_mode"].values[c]),
         "harmonic": float(data["critical_harmonic"].values[c]),
         "speed_rpm": float(data["critical_speed_rpm"].values[c]),
         "whirl": str(data["critical_whirl"].values[c])}
        for c in range(data.sizes["critical"])]
    return out


#: line style of a mode by its whirl; colours come from a 20-colour cycle
_WHIRL_STYLES = {FORWARD: "-", BACKWARD: "--", PLANAR: "-.", NONE: ":"}


def band_limit(data: xr.Dataset, margin: float = 1.3) -> float:
    """Top of the frequency band (Hz) a Campbell plot shows by default: ``margin`` times
    the highest of the critical-speed frequencies n Omega_c / (2 pi) and the nX lines at
    the top speed, so the critical speeds and the excitation they come from fill the plot."""
    tops = [float(np.nanmax(data["harmonic_line"].values))] if data.sizes["harmonic"] else []
    if data.sizes["critical"]:
        tops.append(float(np.max(data["critical_harmonic"].values
                                 * data["critical_speed"].values / (2 * np.pi))))
    finite = data["frequency"].values[np.isfinite(data["frequency"].values)]
    top = max(tops) if tops else (float(np.max(finite)) if finite.size else 1.0)
    return margin * max(top, 1e-9)


def _hz(value: float) -> str:
    """A frequency (Hz) to three significant digits, without an exponent: 0.0305, 19.5, 1063."""
    digits = 2 - int(np.floor(np.log10(abs(value)))) if value else 0
    return f"{value:.{max(digits, 0)}f}"


def _label_critical_speeds(ax, rpm, freqs, span):
    """One 'NNNN rpm' label per group of critical speeds closer than 3 % of the speed span
    (e.g. a forward/backward pair), the group's speed range when it holds several."""
    order = np.argsort(rpm)
    groups, current = [], [order[0]]
    for k in order[1:]:
        if rpm[k] - rpm[current[-1]] <= 0.03 * span:
            current.append(k)
        else:
            groups.append(current)
            current = [k]
    groups.append(current)
    right, top = ax.get_xlim()[1], ax.get_ylim()[1]
    for n, group in enumerate(groups):
        lo, hi = float(np.min(rpm[group])), float(np.max(rpm[group]))
        text = f"{lo:.0f} rpm" if hi - lo < 0.5 else f"{lo:.0f}-{hi:.0f} rpm"
        near_end = hi > right - 0.15 * span   # left of the point there, else right
        low = float(np.min(freqs[group])) < 0.1 * top   # above the point there, else below
        ax.annotate(text, (hi if not near_end else lo, float(np.min(freqs[group]))),
                    textcoords="offset points",
                    xytext=(-6 if near_end else 6, (6 + 8 * (n % 2)) if low else
                            (-10 - 8 * (n % 2))),
                    ha="right" if near_end else "left", fontsize=7,
                    bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none",
                          "alpha": 0.8})


def plot(data: xr.Dataset, path=None, *, title: str = "Campbell diagram",
         all_modes: bool = False):
    """Campbell plot: damped frequency (Hz) of each tracked mode against spin speed (rpm),
    forward solid, backward dashed, planar dash-dot, none dotted, unstable points as
    red crosses, nX lines n Omega / (2 pi) black dotted, critical speeds as circles with
    their speed in rpm. By default the frequency axis stops at :func:`band_limit` (the band
    that holds the critical speeds) and only the modes in it are drawn; ``all_modes`` draws
    every mode up to the highest. The legend sits outside the axes. Saved to ``path`` at
    simulate.plots.DPI if given (Agg backend)."""
    from onboard.simulate.plots import plt, save_figure

    rpm = data["speed_rpm"].values
    freq = data["frequency"].values
    finite = freq[np.isfinite(freq)]
    top = 1.05 * float(np.max(finite)) if all_modes and finite.size else band_limit(data)
    fig, ax = plt.subplots(figsize=(8.5, 5))
    tab20 = plt.get_cmap("tab20").colors
    colours = tab20[0::2] + tab20[1::2]   # the ten strong colours, then their light tones
    for m in range(data.sizes["mode"]):
        column = freq[:, m]
        if not np.any(column[np.isfinite(column)] <= top):
            continue
        whirl = str(data["mode_whirl"].values[m])
        ax.plot(rpm, column, _WHIRL_STYLES.get(whirl, ":"), color=colours[m % len(colours)],
                lw=1.4, label=f"mode {m} {whirl} ({_hz(np.nanmin(column))}-"
                              f"{_hz(np.nanmax(column))} Hz)")
    bad = data["unstable"].values & np.isfinite(freq)
    if np.any(bad):
        ax.plot(np.broadcast_to(rpm[:, None], freq.shape)[bad], freq[bad], "rx", ms=6,
                label="unstable")
    for h in range(data.sizes["harmonic"]):
        line = data["harmonic_line"].values[h]
        ax.plot(rpm, line, "k:", lw=1.0)
        inside = np.flatnonzero(line <= top)   # label where the line leaves the plot
        if inside.size:
            k = int(inside[-1])
            ax.annotate(f"{data['harmonic'].values[h]:g}X", (rpm[k], line[k]),
                        textcoords="offset points", xytext=(-14, 4), fontsize=8)
    ax.set_xlim(rpm[0], rpm[-1] if rpm[-1] > rpm[0] else rpm[0] + 1.0)
    if data.sizes["critical"]:
        speeds = data["critical_speed_rpm"].values
        freqs = data["critical_harmonic"].values * data["critical_speed"].values / (2 * np.pi)
        ax.plot(speeds, freqs, "ko", mfc="none", label="critical speeds")
        _label_critical_speeds(ax, speeds, freqs, float(rpm[-1] - rpm[0]) or 1.0)
    ax.set_ylim(0, top)
    ax.set_xlabel("spin speed (rpm)")
    ax.set_ylabel("damped natural frequency (Hz)")
    ax.set_title(title + ("" if all_modes else " (band of the critical speeds)"), fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    return save_figure(fig, path, close=True)
