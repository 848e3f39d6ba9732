"""Tuning report: Markdown with a before/after table of every objective and constraint, and
figures (controller Bode plots, ISO 14839-3 sensitivity, Campbell diagrams, transient
comparisons per load case, the iteration history)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

RPM = 2 * math.pi / 60


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(plt, fig, path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def bode_plot(models: dict, path) -> Path:
    """|C(j 2 pi f)| and phase of every controller of each model ({label: Model})."""
    from onboard.codegen import controller as controller_module
    plt = _plt()
    f = np.geomspace(1.0, 5000.0, 800)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    for label, model in models.items():
        for name, c in model.controllers.items():
            tf = controller_module.transfer_function(c)
            response = np.asarray(tf(2j * np.pi * f)).ravel()
            ax1.loglog(f, np.abs(response), label=f"{label}: {name}")
            ax2.semilogx(f, np.degrees(np.angle(response)), label=f"{label}: {name}")
    ax1.set_ylabel("|C| (A/m)")
    ax2.set_ylabel("phase (deg)")
    ax2.set_xlabel("frequency (Hz)")
    for ax in (ax1, ax2):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    return _save(plt, fig, path)


def transient_plot(case, series_by_label: dict, path) -> Path:
    """Contact normal force per TDB and radial displacement at the TDB stations over the
    load case's window, before and after."""
    plt = _plt()
    fig, axes = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    for label, s in series_by_label.items():
        if s is None:
            continue
        t = s["time"]
        if "contact_force_normal" in s:
            for j, name in enumerate(s["coords"]["contact_force_normal"]["tdb"]):
                axes[0].plot(t, s["contact_force_normal"][:, j], lw=1,
                             label=f"{label}: {name} (peak {np.max(s['contact_force_normal'][:, j]):.0f} N)")
        stations = list(s["coords"]["displacement"]["station"])
        for k, name in enumerate(stations):
            if name.startswith("tdb."):
                r = np.hypot(s["displacement"][:, k, 0], s["displacement"][:, k, 1])
                axes[1].plot(t, r * 1e6, lw=1, label=f"{label}: {name}")
    axes[0].set_ylabel("TDB normal load (N)")
    axes[1].set_ylabel("radial displacement (um)")
    axes[1].set_xlabel("time (s)")
    axes[0].set_title(f"load case {case.name}")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    return _save(plt, fig, path)


def history_plot(rows, path) -> Path:
    """Merit of every simulated design per solver (screened-out designs, which have no
    objective, are counted in the legend), and the best feasible merit so far."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 3.5))
    for solver in sorted({r["solver"] for r in rows}):
        mine = [r for r in rows if r["solver"] == solver]
        screened = sum(1 for r in mine if r.get("screened"))
        pts = [(r["evaluation"], r["merit"]) for r in mine
               if not r.get("screened") and r["merit"] < 1e11]
        if pts:
            e, m = zip(*pts)
            ax.semilogy(e, m, ".", label=solver + (f" ({screened} screened out)" if screened else ""))
    best, trace = math.inf, []
    for r in rows:
        if r["feasible"]:
            best = min(best, r["merit"])
        trace.append(best)
    ax.semilogy(range(len(trace)), trace, "k-", lw=1, label="best feasible so far")
    ax.set_xlabel("evaluation")
    ax.set_ylabel("merit (objective + penalty)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    return _save(plt, fig, path)


def tradeoff_plot(points, path, label="peak DE contact load (N)") -> Path:
    """points: [(clearance ratio, {series label: value})]."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 3.8))
    labels = sorted({k for _, d in points for k in d})
    for name in labels:
        xs = [r for r, d in points if name in d]
        ys = [d[name] for _, d in points if name in d]
        ax.plot(xs, ys, "o-", label=name)
    ax.set_xlabel("TDB clearance / AMB air gap")
    ax.set_ylabel(label)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    return _save(plt, fig, path)


def _fmt(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, str):
        return value
    if not math.isfinite(value):
        return str(value)
    return f"{value:.4g}"


def comparison_table(columns: dict) -> list[str]:
    """Markdown rows: every objective, the total, every constraint g, and the linear details,
    for each column {label: evaluation result}."""
    labels = list(columns)
    first = next(iter(columns.values()))
    lines = ["| quantity | " + " | ".join(labels) + " |", "|---|" + "---|" * len(labels)]
    for name in first["objectives"]:
        lines.append(f"| objective {name} | " + " | ".join(_fmt(columns[l]["objectives"].get(name)) for l in labels) + " |")
    lines.append("| weighted objective | " + " | ".join(_fmt(columns[l]["objective"]) for l in labels) + " |")
    for name in first["constraints"]:
        lines.append(f"| constraint g {name} (<= 0) | " + " | ".join(_fmt(columns[l]["constraints"].get(name)) for l in labels) + " |")
    for key, text in (("sensitivity_peak", "peak sensitivity |S| (zone A < 3)"),
                      ("sensitivity_frequency_hz", "at frequency (Hz)"),
                      ("sensitivity_speed_rpm", "at speed (rpm)"),
                      ("min_damping_ratio", "least damping ratio over the speed grid"),
                      ("spectral_abscissa", "spectral abscissa (1/s)")):
        if key in first.get("details", {}):
            lines.append(f"| {text} | " + " | ".join(_fmt(columns[l]["details"].get(key)) for l in labels) + " |")
    return lines


def convergence_section(summary: dict) -> list[str]:
    """Markdown lines of the global search's convergence evidence
    (:func:`design.optimise.convergence.summarise`): the verdict and what is missing, one
    row per start, the spread and the share of feasible transient evaluations."""
    lines = ["", "## Global search: convergence", "",
             f"**{summary['verdict']}**" + (": " + "; ".join(summary["missing"])
                                            if summary["missing"] else
                                            f": {len(summary['starts'])} feasible starts agree "
                                            f"within {summary['agreement']:.3g}") + ".", ""]
    lines += ["| start | seed | best objective | feasible | active constraints "
              f"(abs g < {summary['active_tolerance']:.3g}) | variables at a bound | generations | "
              "stop | designs | screened out | transient evaluations | of feasible designs | "
              "wall s per transient evaluation |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for k, s in enumerate(summary["starts"], start=1):
        share = s["evaluated_feasible"] / s["evaluated"] if s["evaluated"] else math.nan
        lines.append(f"| {k} | {s['seed']} | {_fmt(s['objective'])} | "
                     f"{'yes' if s['feasible'] else 'no'} | {', '.join(s['active']) or 'none'} | "
                     f"{', '.join(s['at_bounds']) or 'none'} | "
                     f"{s['generations']} | {s['stop']} | {s['trials']} | {s['screened']} | "
                     f"{s['evaluated']} | {s['evaluated_feasible']} ({_fmt(100 * share)} %) | "
                     f"{_fmt(s['seconds_per_evaluation'])} |")
    lines += ["", f"Spread of the best objectives (max - min) / min: {_fmt(summary['spread'])} "
              f"(agreement required: {_fmt(summary['agreement'])}). Transient evaluations of "
              f"feasible designs: {summary['evaluated_feasible']} of {summary['evaluated']} "
              f"({_fmt(100 * summary['feasible_share'])} %); designs screened out by the "
              f"linear constraints, never simulated: {summary['screened']} of "
              f"{summary['trials']} (and {summary.get('initial_screened', 0)} candidates "
              "screened for the initial populations)."]
    lines += [f"- {note}" for note in summary["notes"]]
    return lines


def write_report(out_dir, problem, evaluator, columns: dict, designs: dict, models: dict,
                 log=None, notes: list | None = None, figures: bool = True,
                 partial: bool = False, convergence: dict | None = None) -> Path:
    """report.md in ``out_dir``. ``columns`` {label: evaluate() result}; ``designs`` {label:
    {variable: value}}; ``models`` {label: model file path} (for Bode, sensitivity, Campbell);
    ``convergence``: the global search's summary (:func:`convergence_section`)."""
    from onboard.codegen.model.load import load_model
    from onboard.design import campbell as campbell_module
    from onboard.design import sensitivity as sensitivity_module
    from onboard.design import study

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    lines = [f"# Tuning report: {Path(problem.file).name}", ""]
    if partial:
        lines += ["**PARTIAL: the run was interrupted; the tuned design is the best of the "
                  "evaluations finished so far (iterations.csv).**", ""]
    lines += [f"Model: `{problem.model}`", ""]
    lines += ["## Design variables", "",
              "| variable | lower | upper | scale | " + " | ".join(designs) + " |",
              "|---|---|---|---|" + "---|" * len(designs)]
    for v in problem.variables:
        lines.append(f"| {v.name} | {v.lower:.4g} | {v.upper:.4g} | {v.scale} | " +
                     " | ".join(_fmt(d.get(v.name)) for d in designs.values()) + " |")
    lines += ["", "## Objectives and constraints", ""]
    lines += comparison_table(columns)
    lines += ["", "Constraints reported but not enforced: " +
              (", ".join(problem.constraints.reported) or "none") + ".",
              "Speed grid of the linear constraints (rpm): " +
              ", ".join(f"{s / RPM:.0f}" for s in problem.constraints.speeds) + "."]
    if convergence:
        lines += convergence_section(convergence)
    if notes:
        lines += ["", "## Notes", ""] + [f"- {n}" for n in notes]
    if figures:
        lines += ["", "## Figures", ""]
        loaded = {label: load_model(path) for label, path in models.items()}
        bode_plot(loaded, out / "controller_bode.png")
        lines.append("![controller Bode plots](controller_bode.png)")
        top = max(problem.constraints.speeds) / RPM
        for label, path in models.items():
            stiffness, sens, summary = study.sensitivity(path, top)
            name = f"sensitivity_{label}.png"
            sensitivity_module.plot(stiffness.isel(line=0), sens, out / name)
            lines.append(f"![sensitivity {label} at {top:.0f} rpm]({name})")
            speeds = np.linspace(0.0, max(top, 1.0), 25)
            data = study.campbell(path, speeds, max_frequency=1500.0)
            name = f"campbell_{label}.png"
            campbell_module.plot(data, out / name, title=f"Campbell diagram ({label})")
            lines.append(f"![Campbell {label}]({name})")
        for case in problem.load_cases:
            series = {}
            for label, values in designs.items():
                result = evaluator.simulate(case.name, values)
                series[label] = evaluator.window_series(case, result) if result.status == "completed" else None
            name = f"transient_{case.name}.png"
            transient_plot(case, series, out / name)
            lines.append(f"![transient {case.name}]({name})")
        if log is not None and log.rows:
            history_plot(log.rows, out / "iterations.png")
            lines.append("![iterations](iterations.png)")
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path
