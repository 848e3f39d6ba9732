"""Plots of a results Dataset (matplotlib, Agg backend).

``time_traces``      every (or the chosen) output variable against time, one panel each;
``orbit``            the displacement orbit (x, z) at a station, with the clearance circle;
``spectrogram``      short-time spectrum of one signal (Hann windows, dB);
``linearity_map``    seed Figure 2.10: the relative deviation of the linear AMB law (eq. 2.18)
                     from the nonlinear one (eq. 2.17) over displacement x control current,
                     the 10 % limit as a contour, and the simulated trajectory on it;
``tdb_orbits``       touchdown bearings: the rotor orbit at each TDB plane inside
                     its clearance circle, centred at the misalignment offsets;
``tdb_normal_loads``  contact normal force of each TDB against time;
``tdb_speeds``       TDB inner-race speed with the rotor speed (and the rolling-without-
                     slip limit Omega R_r / R_ir) against time;
``force_deflection`` normal force against penetration (the contact's hysteresis loops);
``save_all``         the standard set for a run, written as PNG files into a directory
                     (with the TDB set when the results hold TDB outputs and the
                     synchronous response of :mod:`simulate.runup` for a run-up).

Time traces and orbits start after the lift-off transient (:func:`lift_off_end`) unless
asked otherwise; every figure is written at :data:`DPI` (:func:`save_figure`).

Every function returns the ``matplotlib.figure.Figure`` and writes it when ``path`` is given.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

#: plotted as micrometres (m -> um), the scale rotordynamicists read
_LENGTH_SCALE = 1e6

#: resolution of every figure onboard writes (dots per inch): 150 dpi keeps the 6-8 pt
#: legend and tick labels legible when the figure is printed or pasted into a report
DPI = 150


def save_figure(fig, path, close: bool = False):
    """Lay ``fig`` out and write it to ``path`` (parent folders made) at :data:`DPI`, with
    the legends drawn outside the axes kept inside the picture; returns ``fig``."""
    fig.set_dpi(DPI)
    fig.tight_layout()
    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=DPI, bbox_inches="tight")
        if close:
            plt.close(fig)
    return fig


def _finish(fig, path):
    return save_figure(fig, path)


def _series(variable):
    """(labels, 2-D array time x series) of a DataArray with dims (time, ...)."""
    other = [d for d in variable.dims if d != "time"]
    if not other:
        return [variable.name], variable.values.reshape(-1, 1)
    stacked = variable.stack(series=other).transpose("time", "series")
    labels = [".".join(str(v) for v in (item if isinstance(item, tuple) else (item,)))
              for item in stacked["series"].values]
    return labels, stacked.values


def lift_off_end(dataset, floor: float = 1e-7) -> float:
    """End (s) of the lift-off transient of a run that starts off its levitated position.

    For each displacement series: its deviation from the median of the run's second half,
    ``late`` the second half's half peak-to-peak (m). A series lifts off when its largest
    deviation over the first 20 % of the run exceeds 3 late + ``floor``; its lift-off ends
    when the deviation stays below max(5 % of that peak, late) up to mid-run, if that
    happens within the first 30 % of the run. The result is the latest such end, 0 for a
    run that starts levitated (attribute ``initial_state``) or has no lift-off.
    """
    if "levitated" in str(dataset.attrs.get("initial_state", "")) or "displacement" not in \
            dataset or dataset.sizes.get("time", 0) < 16:
        return 0.0
    t = dataset["time"].values
    _, values = _series(dataset["displacement"])
    half, early = len(t) // 2, max(int(0.2 * len(t)), 1)
    deviation = np.abs(values - np.median(values[half:], axis=0))
    late = np.ptp(values[half:], axis=0) / 2
    end = 0.0
    for c in range(values.shape[1]):
        peak = float(np.max(deviation[:early, c]))
        if peak <= 3 * late[c] + floor:
            continue
        # largest deviation from each sample to mid-run: below the threshold from then on
        ahead = np.maximum.accumulate(deviation[:half, c][::-1])[::-1]
        settled = np.flatnonzero(ahead <= max(0.05 * peak, late[c]))
        if settled.size and t[settled[0]] - t[0] <= 0.3 * (t[-1] - t[0]):
            end = max(end, float(t[settled[0]]))
    return end


def time_traces(dataset, names=None, path=None, max_series: int = 12,
                start: float | None = None):
    """One panel per variable against time (s), each series labelled by its coordinates,
    lengths in um. ``start`` (s): first time shown; default :func:`lift_off_end` (the traces
    of a run that starts from rest would be dominated by the lift-off); 0 shows the whole
    run. Without ``names``, variables constant over the shown time are listed in the title
    instead of drawn."""
    t_all = dataset["time"].values
    start = lift_off_end(dataset) if start is None else float(start)
    shown_times = t_all >= start
    candidates = list(names) if names else [n for n in dataset.data_vars
                                            if dataset[n].dims[:1] == ("time",)
                                            and n != "state"]
    constant = [] if names else [n for n in candidates if shown_times.any() and np.all(
        np.ptp(_series(dataset[n])[1][shown_times], axis=0) == 0.0)]
    names = [n for n in candidates if n not in constant] or candidates
    fig, axes = plt.subplots(len(names), 1, figsize=(8, 2.2 * max(len(names), 1)),
                             sharex=True, squeeze=False)
    t = t_all[shown_times]
    for ax, name in zip(axes[:, 0], names):
        variable = dataset[name]
        labels, values = _series(variable)
        unit = variable.attrs.get("units", "")
        scale = _LENGTH_SCALE if unit == "m" else 1.0
        shown = "um" if unit == "m" else unit
        for label, column in list(zip(labels, values[shown_times].T))[:max_series]:
            ax.plot(t, column * scale, lw=0.8, label=label)
        ax.set_ylabel(f"{name} ({shown})", fontsize=8)
        if len(labels) > 1:
            ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time (s)")
    notes = []
    status = dataset.attrs.get("status", "")
    if status and status != "completed":
        notes.append(f"run {status}: {dataset.attrs.get('message', '')}")
    if len(t_all) and start > t_all[0]:
        notes.append(f"from t = {start:.3g} s, after the lift-off transient")
    if constant:
        notes.append("constant: " + ", ".join(constant))
    if notes:   # above the first panel: bbox_inches="tight" keeps it in the picture
        fig.suptitle("; ".join(notes), fontsize=8, y=1.0, va="bottom")
    return _finish(fig, path)


def orbit(dataset, station: str, clearance: float | None = None, path=None,
          variable: str = "displacement", centre=(0.0, 0.0), start: float | None = None,
          clearance_label: str = "clearance"):
    """Orbit z against x at ``station`` (um) from ``start`` (s; default
    :func:`lift_off_end`); ``clearance`` (m) draws the clearance circle of that radius about
    ``centre`` (x, z in m) on top of the orbit, with the axes holding it whole, when the
    orbit reaches at least 10 % of it (else the legend gives the fraction it reaches)."""
    start = lift_off_end(dataset) if start is None else float(start)
    keep = dataset["time"].values >= start
    data = dataset[variable].sel(station=station)
    x = data.sel(axis="x").values[keep] * _LENGTH_SCALE
    z = data.sel(axis="z").values[keep] * _LENGTH_SCALE
    fig, ax = plt.subplots(figsize=(5.5, 5))
    ax.plot(x, z, lw=0.7, color="C0", label="orbit")
    if len(x):
        ax.plot(x[0], z[0], "o", ms=4, color="C1", label=f"start (t = {start:.3g} s)")
        ax.plot(x[-1], z[-1], "s", ms=4, color="C2", label="end")
    if clearance is not None:
        r = clearance * _LENGTH_SCALE
        cx, cz = centre[0] * _LENGTH_SCALE, centre[1] * _LENGTH_SCALE
        reach = float(np.max(np.hypot(x - cx, z - cz))) / r if len(x) else 0.0
        if reach >= 0.1:
            angle = np.linspace(0, 2 * math.pi, 361)
            ax.plot(cx + r * np.cos(angle), cz + r * np.sin(angle), "k--", lw=1.2, zorder=5,
                    label=clearance_label)
        else:   # drawn, the circle would shrink the orbit to a dot
            ax.plot([], [], " ", label=f"{clearance_label} {r:.4g} um: the orbit reaches "
                                       f"{100 * reach:.2g} % of it")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x, horizontal (um)")
    ax.set_ylabel("z, vertical (um)")
    ax.set_title(f"orbit at {station}" + (f", {clearance_label} radius {clearance * 1e6:.4g} um"
                                          if clearance is not None else ""), fontsize=9)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2)
    ax.grid(alpha=0.3)
    return _finish(fig, path)


def spectrogram(dataset, variable: str, selection: dict | None = None, path=None,
                window_duration: float | None = None, max_frequency: float | None = None,
                dynamic_range: float = 100.0):
    """Spectrogram (dB) of ``dataset[variable].sel(**selection)`` against time and frequency.

    The computed spectrum is kept as ``fig.spectrum = (frequencies, times, level_dB)``."""
    from scipy import signal

    data = dataset[variable]
    if selection:
        data = data.sel(**selection)
    values = np.asarray(data.values, dtype=float).reshape(len(dataset["time"]), -1)[:, 0]
    t = dataset["time"].values
    fig, ax = plt.subplots(figsize=(8, 4))
    if len(t) < 16:
        ax.text(0.5, 0.5, "run too short for a spectrogram", ha="center", transform=ax.transAxes)
        return _finish(fig, path)
    dt = float(np.median(np.diff(t)))
    fs = 1.0 / dt
    duration = window_duration or max((t[-1] - t[0]) / 16, 32 * dt)
    nperseg = int(min(len(t), max(16, round(duration * fs))))
    f, tau, power = signal.spectrogram(values - np.mean(values), fs=fs, window="hann",
                                       nperseg=nperseg, noverlap=nperseg // 2)
    level = 10 * np.log10(np.maximum(power, 1e-30 * max(power.max(), 1e-300)))
    top = float(np.max(level))
    # 100 dB of range: below that is round-off of the integrator, not dynamics
    mesh = ax.pcolormesh(tau + t[0], f, level, shading="auto", cmap="viridis",
                         vmin=top - dynamic_range, vmax=top)
    fig.colorbar(mesh, ax=ax, label="PSD (dB)")
    fig.spectrum = (f, tau + t[0], level)  # frequencies (Hz), times (s), level (dB)
    if max_frequency:
        ax.set_ylim(0, max_frequency)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("frequency (Hz)")
    where = ", ".join(f"{k}={v}" for k, v in (selection or {}).items())
    ax.set_title(f"{variable} {where}".strip())
    return _finish(fig, path)


def linearity_map(electromagnet, bias_current: float, displacement=None, control_current=None,
                  current_range=None, displacement_range=None, weight_current: float = 0.0,
                  path=None, title: str = ""):
    """Seed Figure 2.10 with the simulated trajectory (``displacement`` along the action line,
    m; ``control_current``, A) drawn on it.

    The deviation is :func:`codegen.amb.linearity_deviation`; the grey zone is where
    |deviation| <= :data:`codegen.amb.LINEARITY_LIMIT` (10 %). The default ranges are the
    current range [-I0, I0] and +- 90 % of the air gap, widened to hold the trajectory.
    Returns the figure; the fraction of trajectory samples outside the linear zone is in
    ``fig.outside_fraction``.
    """
    from onboard.codegen import amb

    gap = electromagnet.air_gap
    x_lim = displacement_range or (-0.9 * gap, 0.9 * gap)
    i_lim = current_range or (-bias_current, bias_current)
    if displacement is not None and len(displacement):
        x_lim = (min(x_lim[0], float(np.min(displacement))), max(x_lim[1], float(np.max(displacement))))
        i_lim = (min(i_lim[0], float(np.min(control_current))),
                 max(i_lim[1], float(np.max(control_current))))
    xs = np.linspace(*x_lim, 241)
    cs = np.linspace(*i_lim, 241)
    deviation, linear = amb.linearity_map(electromagnet, bias_current, xs, cs, weight_current)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    clipped = np.clip(np.nan_to_num(deviation * 100, nan=0.0, posinf=100, neginf=-100), -100, 100)
    mesh = axes[0].pcolormesh(xs * _LENGTH_SCALE, cs, clipped, shading="auto", cmap="RdBu_r",
                              vmin=-50, vmax=50)
    fig.colorbar(mesh, ax=axes[0], label="relative deviation (f_l - f_nl)/f_nl (%)")
    limit = amb.LINEARITY_LIMIT * 100
    axes[0].contour(xs * _LENGTH_SCALE, cs, clipped, levels=[-limit, limit], colors="k",
                    linewidths=1)
    axes[0].set_title("(a) relative deviation")
    axes[1].contourf(xs * _LENGTH_SCALE, cs, linear.astype(float), levels=[-0.5, 0.5, 1.5],
                     colors=["white", "0.75"])
    axes[1].contour(xs * _LENGTH_SCALE, cs, linear.astype(float), levels=[0.5], colors="k",
                    linewidths=1)
    axes[1].set_title(f"(b) linear zone |deviation| <= {limit:g} % (grey)")
    fig.outside_fraction = float("nan")
    if displacement is not None and len(displacement):
        d = np.asarray(displacement, dtype=float)
        c = np.asarray(control_current, dtype=float)
        for ax in axes:
            ax.plot(d * _LENGTH_SCALE, c, "m-", lw=0.8, label="simulated")
            ax.plot(d[-1] * _LENGTH_SCALE, c[-1], "ms", ms=3)
        with np.errstate(divide="ignore", invalid="ignore"):
            dev = np.asarray(amb.linearity_deviation(electromagnet, bias_current, c, d,
                                                     weight_current), dtype=float)
        fig.outside_fraction = float(np.mean(np.abs(dev) > amb.LINEARITY_LIMIT))
        axes[1].legend(fontsize=7, title=f"{100 * fig.outside_fraction:.1f} % outside",
                       title_fontsize=7)
    for ax in axes:
        ax.set_xlabel("displacement along the action line (um)")
        ax.set_ylabel("control current (A)")
    if title:
        fig.suptitle(title)
    return _finish(fig, path)


def action_line_displacement(dataset, station: str, angle: float):
    """Displacement (m) along the action line at ``angle`` (rad from the vertical, unit vector
    e = (sin angle, cos angle) in (x, z), the convention of :mod:`codegen.amb`)."""
    data = dataset["displacement"].sel(station=station)
    return math.sin(angle) * data.sel(axis="x").values + math.cos(angle) * data.sel(axis="z").values


# ---- touchdown bearings -------------------------------------------------------------------

#: results variables of the TDB force element (codegen.tdb.element)
TDB_VARIABLES = ("contact_force_normal", "penetration", "tdb_speed")


def has_tdb_outputs(dataset) -> bool:
    """True when the results hold the TDB outputs (dimension ``tdb``) and samples."""
    return ("tdb" in dataset.dims and all(v in dataset for v in TDB_VARIABLES)
            and dataset.sizes.get("time", 0) > 0)


def _run_parameters(dataset) -> dict:
    """The p values of the run ({name: SI value}), from the results' ``parameters``
    attribute (JSON, written by simulate.run), or {}."""
    raw = dataset.attrs.get("parameters")
    if isinstance(raw, dict):
        return raw
    try:
        return json.loads(raw) if raw else {}
    except (TypeError, ValueError):
        return {}


def tdb_geometry(dataset, model=None) -> dict:
    """{TDB name: (clearance, centre_x, centre_z)} (m): the values the run used (the
    ``tdb.NAME.clearance`` / ``misalignment_x`` / ``misalignment_z`` entries of p in the
    results' attributes), else the model's ``[tdb.NAME]`` tables."""
    names = [str(n) for n in dataset["tdb"].values]
    values = _run_parameters(dataset)
    configs = {}
    if model is not None and getattr(model, "tdb_tables", None):
        from onboard.codegen.tdb.config import parse_tdbs
        configs = {c.name: c for c in parse_tdbs(model.tdb_tables, model.file)}
    out = {}
    for name in names:
        found = []
        for field in ("clearance", "misalignment_x", "misalignment_z"):
            key = f"tdb.{name}.{field}"
            if key in values:
                found.append(float(values[key]))
            elif name in configs:
                found.append(float(configs[name][field]))
        if len(found) == 3:
            out[name] = tuple(found)
    return out


def _tdb_station(dataset, name):
    stations = [str(s) for s in dataset["station"].values] if "station" in dataset.coords else []
    for candidate in (f"tdb.{name}", name):
        if candidate in stations:
            return candidate
    return None


def tdb_orbits(dataset, geometry: dict | None = None, path=None, model=None):
    """Rotor orbit (z against x, um) at each TDB plane inside its clearance circle of radius
    delta_0 centred at the misalignment offsets (x, z) (eq. 2.70 - 2.72). ``geometry``:
    {name: (clearance, centre_x, centre_z)} (m), default :func:`tdb_geometry`. One panel
    per TDB; the samples in contact (normal force > 0) are drawn in red."""
    geometry = geometry if geometry is not None else tdb_geometry(dataset, model)
    names = [str(n) for n in dataset["tdb"].values]
    fig, axes = plt.subplots(1, len(names), figsize=(4.6 * len(names), 4.6), squeeze=False)
    for ax, name in zip(axes[0], names):
        station = _tdb_station(dataset, name)
        if station is not None:
            data = dataset["displacement"].sel(station=station)
            x = data.sel(axis="x").values * _LENGTH_SCALE
            z = data.sel(axis="z").values * _LENGTH_SCALE
            ax.plot(x, z, lw=0.6, color="C0", label="orbit")
            contact = dataset["contact_force_normal"].sel(tdb=name).values > 0.0
            if np.any(contact):
                ax.plot(np.where(contact, x, np.nan), np.where(contact, z, np.nan), lw=0.9,
                        color="C3", label="in contact")
            ax.plot(x[0], z[0], "o", ms=4, color="k", label="start")
        if name in geometry:
            clearance, cx, cz = geometry[name]
            angle = np.linspace(0, 2 * math.pi, 361)
            ax.plot((cx + clearance * np.cos(angle)) * _LENGTH_SCALE,
                    (cz + clearance * np.sin(angle)) * _LENGTH_SCALE, "k--", lw=1,
                    zorder=5, label="clearance")
            ax.plot(cx * _LENGTH_SCALE, cz * _LENGTH_SCALE, "k+", ms=8, label="TDB centre")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x (um)")
        ax.set_ylabel("z (um)")
        ax.set_title(f"orbit at TDB {name}")
        ax.legend(fontsize=6, loc="upper right")
        ax.grid(alpha=0.3)
    return _finish(fig, path)


def tdb_normal_loads(dataset, path=None):
    """Contact normal force (N) of each TDB against time (s); the peak is in the legend."""
    t = dataset["time"].values
    fig, ax = plt.subplots(figsize=(8, 3.5))
    for name in dataset["tdb"].values:
        f = dataset["contact_force_normal"].sel(tdb=name).values
        ax.plot(t, f, lw=0.8, label=f"{name} (peak {np.max(f):.4g} N)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("normal load (N)")
    ax.set_title("TDB normal loads")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    return _finish(fig, path)


def tdb_speeds(dataset, path=None, geometry_radii: dict | None = None):
    """TDB inner-race speed (rpm) of each TDB and the rotor speed (rpm) against time (s).
    ``geometry_radii`` {name: (rotor_radius, inner_race_radius)} (m), default from the run's
    p entries, adds the rolling-without-slip limit Omega R_r / R_ir (eq. 2.74 with v_s = 0,
    no whirl) the race tends to under friction."""
    t = dataset["time"].values
    fig, ax = plt.subplots(figsize=(8, 3.5))
    rotor = None
    if "speed" in dataset:
        rotor = dataset["speed"].values
        unit = dataset["speed"].attrs.get("units", "rpm")
        if unit == "rad/s":
            rotor = rotor * 30.0 / math.pi
        ax.plot(t, rotor, "k-", lw=1.0, label="rotor")
    values = _run_parameters(dataset)
    for i, name in enumerate(dataset["tdb"].values):
        name = str(name)
        ax.plot(t, dataset["tdb_speed"].sel(tdb=name).values, lw=0.9, color=f"C{i}",
                label=f"TDB {name}")
        radii = (geometry_radii or {}).get(name)
        if radii is None and f"tdb.{name}.rotor_radius" in values \
                and f"tdb.{name}.inner_race_radius" in values:
            radii = (values[f"tdb.{name}.rotor_radius"], values[f"tdb.{name}.inner_race_radius"])
        if radii is not None and rotor is not None:
            ax.plot(t, rotor * radii[0] / radii[1], ls=":", lw=0.9, color=f"C{i}",
                    label=f"rolling limit {name}")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("speed (rpm)")
    ax.set_title("TDB speed and rotor speed")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    return _finish(fig, path)


def force_deflection(dataset, path=None):
    """Normal force (N) against penetration (um) of each TDB, the contact's force-deflection
    loops (their area is the energy the contact dissipates per cycle). Only the samples with
    penetration > 0 are drawn (outside, the force is 0 by construction)."""
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for name in dataset["tdb"].values:
        pen = dataset["penetration"].sel(tdb=name).values
        f = dataset["contact_force_normal"].sel(tdb=name).values
        inside = pen > 0.0
        ax.plot(np.where(inside, pen, np.nan) * _LENGTH_SCALE, np.where(inside, f, np.nan),
                lw=0.8, label=f"{name}")
    ax.set_xlabel("penetration (um)")
    ax.set_ylabel("normal force (N)")
    ax.set_title("TDB force-deflection")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    return _finish(fig, path)


def save_tdb(dataset, directory, model=None) -> list:
    """The TDB figures (orbits, normal loads, speeds, force-deflection) into ``directory``;
    [] when the results hold no TDB outputs."""
    if not has_tdb_outputs(dataset):
        return []
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for name, make in (("tdb_orbits.png", lambda p: tdb_orbits(dataset, path=p, model=model)),
                       ("tdb_normal_loads.png", lambda p: tdb_normal_loads(dataset, path=p)),
                       ("tdb_speeds.png", lambda p: tdb_speeds(dataset, path=p)),
                       ("tdb_force_deflection.png", lambda p: force_deflection(dataset, path=p))):
        fig = make(directory / name)
        plt.close(fig)
        written.append(directory / name)
    return written


def station_clearances(dataset, model=None) -> dict:
    """{station: (radius (m), centre (x, z) (m), label)} of the circles an orbit is drawn in:
    the TDB clearance about the misalignment offsets at each ``tdb.NAME`` station
    (:func:`tdb_geometry`) and the nominal air gap at each AMB station."""
    out = {}
    if "tdb" in dataset.dims:
        for name, (clearance, cx, cz) in tdb_geometry(dataset, model).items():
            station = _tdb_station(dataset, name)
            if station is not None:
                out[station] = (clearance, (cx, cz), "TDB clearance")
    for bearing in getattr(model, "ambs", ()) if model is not None else ():
        station = _amb_station(dataset, bearing)
        if station is not None and station not in out:
            out[station] = (float(bearing.electromagnet.air_gap), (0.0, 0.0), "AMB air gap")
    return out


def _save_orbits(dataset, directory, model, clearances) -> list:
    circles = station_clearances(dataset, model)
    for station, radius in (clearances or {}).items():
        circles[station] = (radius, (0.0, 0.0), "clearance")
    written = []
    for station in dataset["station"].values:
        path = directory / f"orbit_{station}.png"
        radius, centre, label = circles.get(str(station), (None, (0.0, 0.0), "clearance"))
        plt.close(orbit(dataset, str(station), radius, path=path, centre=centre,
                        clearance_label=label))
        written.append(path)
    return written


def _save_linearity(dataset, directory, model) -> list:
    written = []
    labels = [str(v) for v in dataset["action_line"].values]
    for bearing in getattr(model, "ambs", ()):
        station = _amb_station(dataset, bearing)
        for line in bearing.action_lines:
            label = _match_label(labels, bearing.name, line.name)
            if label is None or (station is None and "amb_displacement" not in dataset):
                continue
            if "amb_displacement" in dataset:  # the builder's own projection
                x = dataset["amb_displacement"].sel(action_line=label).values
            else:
                x = action_line_displacement(dataset, station, line.angle)
            i_c = dataset["control_current"].sel(action_line=label).values
            path = directory / f"linearity_{label}.png"
            plt.close(linearity_map(bearing.electromagnet, _bias(bearing), x, i_c, path=path,
                                    title=f"magnetic linearity, action line {label}"))
            written.append(path)
    return written


def save_all(dataset, directory, model=None, clearances: dict | None = None) -> list:
    """Write the standard figures of a run into ``directory``; returns the file paths.

    Time traces (from the end of the lift-off), one orbit per station in its clearance
    circle (:func:`station_clearances`; ``clearances`` {station: m} adds or replaces
    circles centred at 0), a spectrogram, for a run-up the synchronous response against
    speed (:func:`simulate.runup.run_up`), with ``model`` (a
    :class:`codegen.model.schema.Model`) the linearity maps (one per AMB action line whose
    control current is in the results), and for results with TDB outputs
    :func:`save_tdb`'s figures.
    """
    from .runup import is_run_up, run_up

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    written = [directory / "time_traces.png"]
    plt.close(time_traces(dataset, path=written[0]))
    if "displacement" in dataset and dataset.sizes.get("time", 0):
        written += _save_orbits(dataset, directory, model, clearances)
        first = str(dataset["station"].values[0])
        path = directory / f"spectrogram_{first}_z.png"
        plt.close(spectrogram(dataset, "displacement", {"station": first, "axis": "z"},
                              path=path))
        written.append(path)
        if is_run_up(dataset):
            written.append(directory / "run_up.png")
            plt.close(run_up(dataset, path=written[-1]))
    if model is not None and "control_current" in dataset and dataset.sizes.get("time", 0):
        written += _save_linearity(dataset, directory, model)
    written += save_tdb(dataset, directory, model)
    return written


def _bias(bearing) -> float:
    for name in ("bias_current", "current_bias"):
        if hasattr(bearing, name):
            return float(getattr(bearing, name))
    return float(bearing.electromagnet.bias_current)


def _amb_station(dataset, bearing):
    stations = [str(s) for s in dataset["station"].values]
    for candidate in (bearing.name, f"{bearing.name}.actuator", f"amb.{bearing.name}",
                      f"{bearing.name}.amb"):
        if candidate in stations:
            return candidate
    return None


def _match_label(labels, bearing_name, line_name):
    for candidate in (line_name, f"{bearing_name}.{line_name}", f"{bearing_name}_{line_name}"):
        if candidate in labels:
            return candidate
    return None
