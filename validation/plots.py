"""The report's PNG figures: series against level with the seed's, drop loads, TDB speeds,
coil currents, orbits in the clearance circles and the AMB linearity map.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .criteria import series
from .seed import SEED
from .study import StudyResults


def make_figures(results: StudyResults, fig_dir: Path, dpi: int = 80) -> list:
    """PNG figures (title, path): series against level, drop loads, TDB speeds, currents,
    orbits, the linearity map. Only what the runs provide is drawn."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = []

    def save(fig, name, title):
        path = fig_dir / name
        fig.tight_layout()
        fig.savefig(path, dpi=dpi)
        plt.close(fig)
        out.append((title, path))

    _series_figures(results, plt, save)
    _drop_figure(results.datasets, plt, save)
    _tdb_speed_figure(results.datasets, plt, save)
    _current_figure(results, plt, save)
    _orbit_figure(results, plt, save)
    if results.static:
        out.append(_linearity_figure(results, fig_dir, dpi, plt))
    return out


def _series_figures(results: StudyResults, plt, save) -> None:
    """Max vertical displacement (um) and max TDB normal load (N) against the base
    acceleration level (G) of the harmonic and shock series, with the seed's."""
    for group, prefix, title in (("harmonic_0rpm", "harmonic", "Harmonic 20 Hz, standstill"),
                                 ("shock_9500rpm", "shock", "Shocks at 9 500 rpm")):
        if not results.group(group):
            continue
        levels_seed = SEED[f"{prefix}_levels"]
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.4))
        for tdb, colour in (("DE", "C0"), ("NDE", "C1")):
            lv, z = series(results, group, f"max_z_sensor.{tdb}", 1e6)
            _, f = series(results, group, f"peak_load_{tdb}")
            a1.plot(lv, z, "o-", color=colour, label=f"onboard {tdb}")
            a1.plot(levels_seed, SEED[f"{prefix}_displacement_{tdb}"], "s--", color=colour,
                    mfc="none", label=f"seed {tdb}")
            a2.plot(lv, f, "o-", color=colour, label=f"onboard {tdb}")
            a2.plot(levels_seed, SEED[f"{prefix}_load_{tdb}"], "s--", color=colour,
                    mfc="none", label=f"seed {tdb}")
        a1.set(xlabel="base acceleration (G)", ylabel="max vertical displacement (um)")
        a2.set(xlabel="base acceleration (G)", ylabel="max TDB normal load (N)")
        a1.legend(fontsize=7)
        a1.grid(alpha=0.3)
        a2.grid(alpha=0.3)
        fig.suptitle(title, fontsize=10)
        save(fig, f"{prefix}_series.png", f"{title}: maximal displacement and load against level")


def _drop_figure(ds: dict, plt, save) -> None:
    """Drop at rest, 0.99 - 1.1 s: TDB normal loads (N) and z at the TDBs (um)."""
    if "drop_at_rest" not in ds:
        return
    d = ds["drop_at_rest"]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.2))
    t = d["time"].values
    w = (t > 0.99) & (t < 1.1)
    for tdb in d["tdb"].values:
        a1.plot(t[w], d["contact_force_normal"].sel(tdb=tdb).values[w], lw=0.7, label=tdb)
        a2.plot(t[w], 1e6 * d["displacement"].sel(station=f"tdb.{tdb}", axis="z").values[w],
                lw=0.7, label=tdb)
    a1.axhline(SEED["drop_peak_DE"], color="k", ls="--", lw=0.8, label="seed peak DE")
    a1.set(xlabel="time (s)", ylabel="normal load (N)")
    a2.set(xlabel="time (s)", ylabel="z at the TDB (um)")
    a1.legend(fontsize=7)
    save(fig, "drop_at_rest.png", "Drop at rest: TDB normal loads and vertical displacement")


def _tdb_speed_figure(ds: dict, plt, save) -> None:
    """TDB inner-race speeds (rpm) of the kept runs at 9 500 rpm."""
    fast_named = [n for n in ds if n.startswith("shock_9500rpm")] + \
        [n for n in ds if n.startswith("harmonic_9500rpm")]
    if not fast_named:
        return
    fig, ax = plt.subplots(figsize=(6, 3))
    for name in fast_named:
        d = ds[name]
        for tdb in d["tdb"].values:
            ax.plot(d["time"].values, d["tdb_speed"].sel(tdb=tdb).values, lw=0.8,
                    label=f"{name} {tdb}")
    ax.set(xlabel="time (s)", ylabel="TDB inner-race speed (rpm)")
    ax.legend(fontsize=7)
    save(fig, "tdb_speeds.png", "TDB speeds (spin-up by friction during contacts)")


def _current_figure(results: StudyResults, plt, save) -> None:
    """Coil currents (A) of the first two action lines: harmonic runs over the last 0.5 s,
    shock runs around the first shock."""
    ds = results.datasets
    current_runs = [n for n in ds if n.startswith(("harmonic_0rpm", "shock_9500rpm"))]
    if not current_runs:
        return
    fig, axes = plt.subplots(1, len(current_runs), figsize=(4.5 * len(current_runs), 3),
                             squeeze=False)
    for ax, name in zip(axes[0], current_runs):
        d = ds[name]
        t = d["time"].values
        if name.startswith("shock"):   # around the first shock
            start = next(r.start_time for r in results.runs if r.name == name)
            w = (t >= start - 0.02) & (t <= start + 0.3)
        else:
            w = t >= t[-1] - 0.5
        for line in d["action_line"].values[:2]:
            for coil in d["coil"].values:
                ax.plot(t[w], d["coil_current"].sel(action_line=line, coil=coil).values[w],
                        lw=0.7, label=f"{line} {coil}")
        ax.axhline(0, color="k", lw=0.5)
        ax.axhline(3, color="k", lw=0.5)
        ax.set(xlabel="time (s)", ylabel="coil current (A)", title=name)
        ax.legend(fontsize=6)
    save(fig, "currents.png", "Coil currents of the DE lines: harmonic, last 0.5 s; shocks, "
         "the first shock (limits 0 and 3 A)")


def _orbit_figure(results: StudyResults, plt, save) -> None:
    """Orbits x, z (um) at the TDB planes of the kept runs but the drop, in the misaligned
    clearance circles of the model file."""
    ds = results.datasets
    orbit_runs = [n for n in ds if n != "drop_at_rest"]
    if not orbit_runs or results.static is None:
        return
    from onboard.codegen.model import load_model
    from onboard.codegen.tdb.config import parse_tdb
    model = load_model(results.rig_dir / "model.toml")
    tdbs = {n: parse_tdb(n, t) for n, t in model.tdb_tables.items()}
    fig, axes = plt.subplots(1, len(orbit_runs), figsize=(3.3 * len(orbit_runs), 3.3),
                             squeeze=False)
    phi = np.linspace(0, 2 * np.pi, 200)
    for ax, name in zip(axes[0], orbit_runs):
        d = ds[name]
        for k, (tdb, c) in enumerate(tdbs.items()):
            x = 1e6 * d["displacement"].sel(station=f"tdb.{tdb}", axis="x").values
            z = 1e6 * d["displacement"].sel(station=f"tdb.{tdb}", axis="z").values
            ax.plot(x, z, lw=0.4, color=f"C{k}", label=tdb)
            r = 1e6 * c["clearance"]
            ax.plot(1e6 * c["misalignment_x"] + r * np.cos(phi),
                    1e6 * c["misalignment_z"] + r * np.sin(phi), "--", color=f"C{k}", lw=0.8)
        ax.set_aspect("equal")
        ax.set(xlabel="x (um)", ylabel="z (um)", title=name)
        ax.legend(fontsize=6)
    save(fig, "orbits.png", "Orbits at the TDB planes with the misaligned clearance circles")


def _linearity_figure(results: StudyResults, fig_dir: Path, dpi: int, plt) -> tuple:
    """(title, path) of the first AMB's linearity map (eq. 2.18 against eq. 2.17) over
    +-0.9 air gap and +-bias current."""
    from onboard.codegen.model import load_model
    from onboard.design import linearity
    model = load_model(results.rig_dir / "model.toml")
    amb = model.ambs[0]
    gap = amb.electromagnet.air_gap
    data = linearity.amb_linearity_map(amb.electromagnet, amb.bias_current,
                                       np.linspace(-0.9 * gap, 0.9 * gap, 61),
                                       np.linspace(-amb.bias_current, amb.bias_current, 41))
    fig = linearity.plot(data)
    fig.savefig(fig_dir / "linearity.png", dpi=dpi)
    plt.close(fig)
    return ("AMB linearity map (seed Figure 2.10): eq. 2.18 against eq. 2.17",
            fig_dir / "linearity.png")
