"""Figures of the multi-objective answers (:mod:`design.optimise.pareto`,
:mod:`design.optimise.clearance_tradeoff`): matplotlib (Agg), 150 dpi, axis labels with
units, legends outside the axes."""

from __future__ import annotations

from pathlib import Path

import numpy as np

DPI = 150
SENSITIVITY = "sensitivity_peak"


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(plt, fig, path) -> Path:
    fig.savefig(path, dpi=DPI, bbox_inches="tight")
    plt.close(fig)
    return Path(path)


def _xy(rows):
    return (np.array([r[SENSITIVITY] for r in rows], dtype=float),
            np.array([r["load"] for r in rows], dtype=float))


def _mark(ax, row, tag, legend, style, offset):
    """A marker for the committed or the chosen design: a short tag next to it, the figures
    in the legend."""
    if row is None or not np.isfinite(row["load"]):
        return
    ax.plot(row[SENSITIVITY], row["load"], linestyle="none", zorder=5, label=legend, **style)
    ax.annotate(tag, (row[SENSITIVITY], row["load"]), textcoords="offset points",
                xytext=offset, fontsize=8, zorder=6)


def _limits(rows, cap):
    """(x limits, y top): |S| from the least plotted value to a little past the cap, the
    load up to the largest load of a feasible design (or the committed one) inside that
    |S| range."""
    s = np.array([r[SENSITIVITY] for r in rows])
    load = np.array([r["load"] for r in rows])
    left = max(0.0, min(float(np.min(s)), 1.0 + 0.5 * (cap - 1.0)) - 0.1)
    right = cap + 0.15 * (cap - left)
    kept = np.array([bool(r.get("feasible")) or r.get("source") == "committed" for r in rows])
    inside = (s >= left) & (s <= right) & kept
    top = float(np.max(load[inside])) if np.any(inside) else 1.0
    return (left, right), 1.1 * max(top, 1.0)


def plot_front(out: dict, path, title: str | None = None) -> Path:
    """Peak load (N) against the sensitivity peak (-): infeasible designs grey, feasible
    dominated designs light, the front as a step line, the ISO 14839-3 zone A boundary, the
    problem's bound and the cap; the committed and the chosen designs marked. The axes end a
    little past the cap; the designs outside are counted in the legend."""
    plt = _plt()
    rows = [r for r in out["rows"] if r["source"] != "committed"]
    committed, chosen = out["committed"], out["chosen"]
    fig, ax = plt.subplots(figsize=(7.6, 4.6))
    plotted = [r for r in rows if np.isfinite(r["load"]) and np.isfinite(r[SENSITIVITY])]
    cap, bound = out["sensitivity_cap"], out["sensitivity_bound"]
    (left, right), top = _limits(plotted + [committed], cap)
    outside = sum(1 for r in plotted if not (left <= r[SENSITIVITY] <= right and r["load"] <= top))
    bad = [r for r in plotted if not r["feasible"]]
    good = [r for r in plotted if r["feasible"] and not r["on_front"]]
    screened = sum(1 for r in rows if not r.get("transient", 1))
    if bad:
        ax.plot(*_xy(bad), "x", color="0.65", ms=4, label=f"infeasible ({len(bad)})")
    if good:
        ax.plot(*_xy(good), "o", color="tab:blue", alpha=0.35, ms=4,
                label=f"feasible, dominated ({len(good)})")
    front = out["front"]
    if front:
        s, load = _xy(front)
        ax.step(s, load, where="post", color="tab:orange", lw=1.2)
        ax.plot(s, load, "o", color="tab:orange", ms=5, label=f"Pareto front ({len(front)})")
    ax.axvline(3.0, color="tab:green", ls="--", lw=1, label="ISO 14839-3 zone A / B (3.0)")
    if abs(bound - 3.0) > 1e-9:
        ax.axvline(bound, color="tab:green", ls=":", lw=1, label=f"problem's |S| bound ({bound:g})")
    ax.axvline(cap, color="tab:red", ls="--", lw=1, label=f"cap of the front ({cap:g})")
    _mark(ax, committed, "committed", f"committed (model file): {committed['load']:.1f} N, "
          f"|S| {committed[SENSITIVITY]:.3f}", dict(marker="*", color="black", ms=13), (8, 6))
    if chosen is not None:
        _mark(ax, chosen, "chosen", f"chosen: {chosen['load']:.1f} N, |S| {chosen[SENSITIVITY]:.3f}",
              dict(marker="D", color="tab:red", ms=9, mfc="none", mew=1.8), (9, -3))
    ax.set_xlim(left, right)
    ax.set_ylim(-0.04 * top, top)
    ax.set_xlabel("peak sensitivity |S| over lines, frequencies and speeds (-)")
    ax.set_ylabel("peak TDB normal load (N)")
    ax.grid(True, alpha=0.3)
    if title:
        ax.set_title(title, fontsize=9)
    handles, labels = ax.get_legend_handles_labels()
    for count, text in ((outside, "outside the axes"),
                        (screened, "screened out before any transient (no load)")):
        if count:
            handles.append(plt.Line2D([], [], linestyle="none"))
            labels.append(f"{text}: {count}")
    ax.legend(handles, labels, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0),
              frameon=False)
    return _save(plt, fig, path)


def _coincide(dataset, kind) -> bool:
    """Whether every design's curves of ``kind`` agree within 1 % (e.g. the drop at rest,
    where the controller is off once the AMBs are cut)."""
    values = dataset[f"{kind}_peak_load"].values
    spread = np.nanmax(values, axis=0) - np.nanmin(values, axis=0)
    return len(dataset["design"]) > 1 and bool(np.all(spread <= 0.01 * np.nanmax(np.abs(values), axis=0) + 1e-9))


def plot_tradeoff(dataset, path, marks: dict | None = None) -> Path:
    """Peak load per TDB (N) against the clearance ratio, drop at rest (left) and shocks
    (right), one colour per design (the first drawn widest, so that coinciding curves stay
    visible), one line style per TDB; the loads at the model file's clearances marked at
    each TDB's file ratio."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(9.5, 4.0), sharex=True)
    ratios = dataset["clearance_ratio"].values
    styles = ["-", "--", "-.", ":"]
    colours = ["0.25", "tab:red", "tab:blue", "tab:green"]
    file_ratio = dataset["committed_clearance_ratio"]
    panels = (("drop", "drop at rest (AMBs cut)", dataset.attrs.get("drop_case"),
               dataset.attrs.get("drop_window")),
              ("shock", "shock train", dataset.attrs.get("shock_case"),
               dataset.attrs.get("shock_window")))
    n = len(dataset["design"])
    for ax, (kind, text, case, window) in zip(axes, panels):
        for i, design in enumerate(dataset["design"].values):
            colour, width = colours[i % len(colours)], 1.2 + 2.0 * (n - 1 - i) / max(n - 1, 1)
            for k, tdb in enumerate(dataset["tdb"].values):
                y = dataset[f"{kind}_peak_load"].sel(design=design, tdb=tdb).values
                ax.plot(ratios, y, styles[k % len(styles)], color=colour, marker="o",
                        ms=2 + width, lw=width, label=f"{design}, {tdb}")
                ax.plot(float(file_ratio.sel(tdb=tdb)),
                        float(dataset[f"committed_{kind}_peak_load"].sel(design=design, tdb=tdb)),
                        marker="*" if k == 0 else "P", color=colour, ms=9 + 2 * width,
                        mfc="white", mew=1.4, linestyle="none",
                        label=f"{design}, {tdb} at the file's clearances")
        where = f" ({window})" if window else ""
        ax.set_title(f"{text}: load case '{case}'{where}", fontsize=9)
        if _coincide(dataset, kind):
            ax.text(0.03, 0.97, "the designs' curves coincide (within 1 %)",
                    transform=ax.transAxes, va="top", fontsize=7, color="0.3")
        ax.set_xlabel("TDB clearance / AMB air gap (-)")
        ax.set_ylabel("peak TDB normal load (N)")
        ax.set_ylim(bottom=0.0)
        ax.grid(True, alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    ncol = min(4, max(1, len(labels) // 2))
    fig.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=ncol,
               fontsize=7, frameon=False)
    if marks:
        note = "; ".join(f"{k}: {v}" for k, v in marks.items())
        fig.text(0.5, 1.0, note, ha="center", va="bottom", fontsize=7, wrap=True)
    fig.tight_layout()
    return _save(plt, fig, path)
