"""The report's PNG figures: the drop at rest of the four TDB models (vertical displacement at
the TDB planes over the clearance, normal loads over the normalising load, as Figures
3.15 - 3.18), Tables 3.3 / 3.4 seed against onboard, and the drop at 6 500 rpm of model 1
(TDB speed over the rolling speed, as Figure 3.21(a); horizontal displacement, as Figure 3.20;
orbits in the clearance circle, as Figure 3.19)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .criteria import SIDES, table_values
from .seed import TABLE_3_3, TABLE_3_4
from .study_file import VARIANTS

WINDOW = (0.19, 0.40)   # s: the drop's first rebounds


def make_figures(results, fig_dir: Path, dpi: int = 80) -> list:
    """[(title, path)] of the figures (module docstring)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = []

    def save(fig, name, title):
        path = Path(fig_dir) / name
        fig.tight_layout()
        fig.savefig(path, dpi=dpi)
        plt.close(fig)
        out.append((title, path))

    _drop_figure(results, plt, save)
    _table_figure(results, plt, save)
    _speed_figure(results, plt, save)
    _reading_figure(results, plt, save)
    return out


def _signals(results, run, side):
    ds, cfg = results.datasets[run], results.tdbs[run][side]
    t = ds["time"].values
    z = ds["displacement"].sel(axis="z", station=f"tdb.{side}").values / cfg["clearance"]
    x = ds["displacement"].sel(axis="x", station=f"tdb.{side}").values / cfg["clearance"]
    f = ds["contact_force_normal"].sel(tdb=side).values / results.study.normalising_load
    return t, x, z, f


def _drop_figure(results, plt, save):
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    for j, side in enumerate(SIDES):
        for v in VARIANTS:
            t, _, z, f = _signals(results, f"drop_at_rest_{v}", side)
            label = results.study.variants[v].label.split(":")[0]
            axes[0, j].plot(t, z, lw=0.9, label=label)
            axes[1, j].plot(t, f, lw=0.7, label=label)
        axes[0, j].axhline(-1.0, color="k", lw=0.6, ls=":")
        axes[0, j].set_title(f"drop at rest, {side} TDB plane")
        axes[0, j].set_ylabel("z / clearance")
        axes[1, j].set_ylabel(f"normal load / {results.study.normalising_load / 1e3:g} kN")
        axes[1, j].set_xlabel("time (s)")
        axes[1, j].set_xlim(*WINDOW)
        axes[0, j].legend(fontsize=7, loc="upper right")
    save(fig, "drop_at_rest.png", "Drop at rest: z / clearance and normalised load, four TDB models "
         "(Figures 3.15 - 3.18)")


def _table_figure(results, plt, save):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    names = [v.replace("model_", "M").replace("_modified", " mod") for v in VARIANTS]
    for ax, (table, key, title) in zip(axes, ((TABLE_3_3, "normalised_load", "Table 3.3: normalised peak load"),
                                              (TABLE_3_4, "rebound", "Table 3.4: first rebound / clearance (above the contact)"))):
        pos = np.arange(len(VARIANTS))
        for k, side in enumerate(SIDES):
            ours = table_values(results, side, key)
            ax.bar(pos + (k - 0.5) * 0.4 - 0.1, [table[side][v] for v in VARIANTS], 0.18,
                   label=f"seed {side}", color=("C0", "C1")[k], alpha=0.5)
            ax.bar(pos + (k - 0.5) * 0.4 + 0.1, [ours[v] for v in VARIANTS], 0.18,
                   label=f"onboard {side}", color=("C0", "C1")[k])
            ax.axhline(table[side]["measured"], color=("C0", "C1")[k], ls=":", lw=1,
                       label=f"measured {side}")
        ax.set_xticks(pos, names)
        ax.set_title(title)
        ax.legend(fontsize=7, ncol=3)
    save(fig, "tables_3_3_3_4.png", "Tables 3.3 and 3.4: the seed's models (light), onboard's "
         "(dark) and the measurements (dotted)")


def _speed_figure(results, plt, save):
    run = "drop_6500rpm_model_1"
    ds = results.datasets[run]
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    for side in SIDES:
        cfg = results.tdbs[run][side]
        t = ds["time"].values
        rolling = np.abs(ds["speed"].values) * cfg["rotor_radius"] / cfg["inner_race_radius"]
        speed = np.abs(ds["tdb_speed"].sel(tdb=side).values)
        axes[0].plot(t, speed / np.where(rolling > 0, rolling, 1.0), label=side)
        _, x, z, _ = _signals(results, run, side)
        axes[1].plot(t, x, lw=0.8, label=side)
        axes[2].plot(x[t >= 0.2], z[t >= 0.2], lw=0.5, label=side)
    axes[0].set(xlabel="time (s)", ylabel="TDB speed / rolling speed", xlim=(0.15, 0.6),
                title="6 500 rpm, model 1: TDB spin-up")
    axes[1].set(xlabel="time (s)", ylabel="x / clearance", xlim=(0.15, 0.6),
                title="horizontal displacement at the TDBs")
    circle = np.linspace(0, 2 * np.pi, 200)
    axes[2].plot(np.cos(circle), np.sin(circle), "k:", lw=0.6)
    axes[2].set(xlabel="x / clearance", ylabel="z / clearance", aspect="equal",
                title="orbits after the shut-down")
    for ax in axes:
        ax.legend(fontsize=7)
    save(fig, "drop_6500rpm.png", "Drop at 6 500 rpm, model 1: TDB speed over the rolling speed "
         "(Figure 3.21(a)), horizontal displacement (Figure 3.20), orbits (Figure 3.19)")


def _reading_figure(results, plt, save):
    """Model 1 at rest: z / c at each TDB plane with the three reference levels of the first
    rebound's height (metrics.first_rebound) and its peak."""
    run = "drop_at_rest_model_1"
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for ax, side in zip(axes, SIDES):
        t, _, z, f = _signals(results, run, side)
        m = results.metrics[run][side]
        if m["rebound_time"] is None:
            continue
        peak = float(np.interp(m["rebound_time"], t, z))
        ax.plot(t, z, "k", lw=0.9, label="model 1, z / c")
        for key, label, color in (("rebound", "first contact (acceptance)", "C0"),
                                  ("rebound_above_rest", "final rest", "C2"),
                                  ("rebound_from_bottom", "bottom of the impact", "C3")):
            level = peak - m[key]
            ax.axhline(level, color=color, lw=0.8, ls="--",
                       label=f"{label}: height {m[key]:.2f}")
        ax.plot([m["rebound_time"]], [peak], "o", color="k", ms=4)
        ax.set(xlim=(0.2, 0.26), xlabel="time (s)", ylabel="z / clearance",
               title=f"{side} TDB plane: the three readings of the first rebound")
        ax.legend(fontsize=7, loc="upper right")
    save(fig, "rebound_readings.png", "Drop at rest, model 1: the first rebound's height above "
         "the first contact, above the final rest and from the impact's bottom (/ clearance)")
