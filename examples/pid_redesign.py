"""Academic-rig PID redesign study (issue 7): tune the augmented PID and the TDB clearance
ratio of examples/academic_rig/model.toml against the peak DE contact load of the 3.1 G shock
train at 9500 rpm (examples/pid_redesign.toml), then check the acceptance on the full ten-shock
case and show the trade-off against the clearance ratio 0.25 - 0.5.

    python3 examples/pid_redesign.py [--out DIR] [--scheduler ADDR]

Writes to DIR (default examples/optimisation/pid_redesign): the tuning run of ``onboard
tune`` (iterations.csv, the tuned model, report.md with figures, summary.json), then
acceptance.md, tradeoff.png and acceptance.json. Prints the measured figures and the run time.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

RATIOS = (0.25, 0.30, 0.35, 0.40, 0.45, 0.50)
RPM = 2 * math.pi / 60


def full_shock_peaks(evaluator, values):
    """Peak DE / NDE contact loads (N) over the whole ten-shock case (0 - 11 s) and the
    largest |i_c| (A)."""
    case = evaluator.cases["shock"]
    result = case.simulation.run(evaluator.case_parameters("shock", values),
                                 x0=case.system.state_initial.copy(), progress=False)
    loads = np.asarray(result.dataset["contact_force_normal"].values)
    tdbs = list(result.dataset["tdb"].values)
    current = float(np.max(np.abs(result.dataset["control_current"].values)))
    return {"status": result.status, "DE": float(np.max(loads[:, tdbs.index("DE")])),
            "NDE": float(np.max(loads[:, tdbs.index("NDE")])), "max_control_current": current}


def fine_linear_check(evaluator, values, speeds_rpm):
    """Spectral abscissa, least damping ratio and zone-A peak over a fine speed grid."""
    from onboard.design.optimise import constraints as cons
    lin = evaluator.linear["linearizer"]
    names = set(evaluator.linear["system"].parameter_names)
    overrides = {k: v for k, v in evaluator.overrides(values).items() if k in names}
    f = np.geomspace(1.0, 5000.0, 1200)
    abscissa, zeta, peak, x0 = -math.inf, math.inf, 0.0, None
    for rpm in speeds_rpm:
        l = lin.linearise(overrides, speed=rpm * RPM, x0=x0)
        x0 = l.equilibrium
        s = cons.spectral_summary(l.state_matrix)
        abscissa = max(abscissa, s["spectral_abscissa"])
        zeta = min(zeta, s["min_damping_ratio"])
        modal = cons.ModalSensitivity(l.state_matrix, l.disturbance_inputs, l.measured_rows)
        peak = max(peak, max(p for p, _ in modal.peaks(f)))
    return {"spectral_abscissa": abscissa, "min_damping_ratio": zeta, "sensitivity_peak": peak}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(HERE / "optimisation" / "pid_redesign"))
    parser.add_argument("--scheduler", default=None)
    args = parser.parse_args(argv)
    start = time.perf_counter()
    from onboard.design.optimise.global_search import baseline_values, evaluator_for
    from onboard.design.optimise.report import tradeoff_plot
    from onboard.design.optimise.tune import tune

    out = Path(args.out)
    summary = tune(HERE / "pid_redesign.toml", out, scheduler=args.scheduler)
    tune_time = time.perf_counter() - start
    problem_file = str((HERE / "pid_redesign.toml").resolve())
    evaluator = evaluator_for(problem_file)
    problem = evaluator.problem
    baseline = baseline_values(problem)
    tuned = summary["tuned"]["values"]

    t0 = time.perf_counter()
    checks = {"baseline": full_shock_peaks(evaluator, baseline),
              "tuned": full_shock_peaks(evaluator, tuned)}
    controller_only = dict(tuned)
    controller_only["tdb_clearance_ratio"] = baseline["tdb_clearance_ratio"]
    checks["tuned controller, model clearances"] = full_shock_peaks(evaluator, controller_only)
    speeds = np.linspace(0.0, 9500.0, 20)
    linear = {"baseline": fine_linear_check(evaluator, baseline, speeds),
              "tuned": fine_linear_check(evaluator, tuned, speeds)}
    tradeoff = []
    for ratio in RATIOS:
        row = {}
        for label, design in (("baseline controller", baseline), ("tuned controller", tuned)):
            values = dict(design)
            values["tdb_clearance_ratio"] = ratio
            row[label] = full_shock_peaks(evaluator, values)["DE"]
        tradeoff.append((ratio, row))
    tradeoff_plot(tradeoff, out / "tradeoff.png", "peak DE contact load, ten 3.1 G shocks (N)")
    check_time = time.perf_counter() - t0
    total = time.perf_counter() - start

    reduction = 1.0 - checks["tuned"]["DE"] / checks["baseline"]["DE"]
    reduction_controller = 1.0 - checks["tuned controller, model clearances"]["DE"] / checks["baseline"]["DE"]
    accepted = (reduction >= 0.30 and linear["tuned"]["sensitivity_peak"] < 3.0
                and linear["tuned"]["spectral_abscissa"] < 0)
    lines = ["# Academic-rig PID redesign: acceptance", "",
             "Full ten-shock case (3.1 G, 9500 rpm, 0 - 11 s), compiled dopri5 (rtol 1e-7):", "",
             "| design | peak DE load (N) | peak NDE load (N) | max abs i_c (A) |", "|---|---|---|---|"]
    for label, c in checks.items():
        lines.append(f"| {label} | {c['DE']:.1f} | {c['NDE']:.1f} | {c['max_control_current']:.2f} |")
    lines += ["", f"DE reduction, tuned design: {100 * reduction:.1f} % "
                  f"(controller only, model clearances: {100 * reduction_controller:.1f} %). "
                  f"Acceptance (>= 30 %, zone A, stable 0 - 9500 rpm): {'met' if accepted else 'NOT met'}.", "",
              "Linear closed loop over 20 speeds 0 - 9500 rpm:", "",
              "| design | spectral abscissa (1/s) | least damping ratio | peak sensitivity |", "|---|---|---|---|"]
    for label, l in linear.items():
        lines.append(f"| {label} | {l['spectral_abscissa']:.3f} | {l['min_damping_ratio']:.5f} | {l['sensitivity_peak']:.3f} |")
    lines += ["", "Trade-off against the clearance ratio (peak DE load over the ten shocks, N):", "",
              "| clearance ratio | baseline controller | tuned controller |", "|---|---|---|"]
    for ratio, row in tradeoff:
        lines.append(f"| {ratio:.2f} | {row['baseline controller']:.1f} | {row['tuned controller']:.1f} |")
    lines += ["", "![trade-off](tradeoff.png)", "",
              f"Run time: tuning {tune_time:.0f} s, checks {check_time:.0f} s, total {total:.0f} s "
              f"(2 cores shared with other jobs).", "", "Tuning report: [report.md](report.md)"]
    (out / "acceptance.md").write_text("\n".join(lines) + "\n")
    (out / "acceptance.json").write_text(json.dumps(
        {"checks": checks, "linear": linear, "tradeoff": tradeoff, "reduction": reduction,
         "reduction_controller_only": reduction_controller, "accepted": accepted,
         "time_s": {"tune": tune_time, "checks": check_time, "total": total}}, indent=1))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
