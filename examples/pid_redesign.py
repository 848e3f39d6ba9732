"""Academic-rig redesign study (issue 11), one command: PID retune, its ten-shock acceptance,
the Pareto front of load vs |S|, the clearance-ratio trade-off, and the robust feedforward
with a real accelerometer.

    python3 examples/pid_redesign.py [--out DIR] [--workers N] [--quick]

1. ``onboard tune examples/pid_redesign.toml`` (three starts of the feasible-first search,
   PID / lead / derivative filter / low-pass, no feedforward) into DIR/tuning;
2. acceptance: the committed and the tuned controller over all ten 3.1 G shocks (80 ms
   windows, settled start) and the linear closed loop on 25 speeds 0 - 12 600 rpm
   (design.optimise.verify);
3. Pareto front of the larger peak TDB load vs the peak |S| (NSGA-II seeded with the tuning
   log; design.optimise.pareto) into DIR/pareto;
4. drop-at-rest and shock loads against the TDB clearance ratio for both controllers
   (design.optimise.clearance_tradeoff) into DIR/clearance;
5. feedforward K_ff through the accelerometer of examples/optimisation/feedforward_robust.toml
   (1 ms delay, +10 % gain, noise): K_ff scanned, then refined by Brent's method, on the
   worst case over delay, gain error and unbalance phase, next to the K_ff chosen with an
   ideal sensor, into DIR/feedforward.
Writes DIR/acceptance.md and DIR/acceptance.json (default DIR: out/pid_redesign; the
committed results in examples/optimisation/pid_redesign were written with --out there). ``--quick``: small budgets (a smoke run, not a result).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
PROBLEM = HERE / "pid_redesign.toml"
FEEDFORWARD = HERE / "optimisation" / "feedforward_robust.toml"
DROP = HERE / "academic_rig" / "scenarios" / "drop_at_rest.toml"
GAIN = "controllers.augmented_pid.base_acceleration_gain"
RATIOS = (0.15, 0.2, 0.25, 0.3, 0.4, 0.5)


def tuning(out: Path, workers: int, quick: bool, progress, problem=PROBLEM) -> dict:
    from onboard.design.optimise.tune import tune
    from onboard.design.optimise.problem import load_problem
    problem_file = Path(problem)
    if quick:      # same problem, small budget: written next to the outputs
        import re
        text = problem_file.read_text()
        for key, value in (("generations", 3), ("starts", 2), ("polish_evaluations", 4),
                           ("initial_screen", 3)):
            text = re.sub(rf"^{key} = \d+", f"{key} = {value}", text, flags=re.M)
        text = text.replace('"academic_rig/', f'"{problem_file.parent}/academic_rig/')
        problem_file = out / "pid_redesign_quick.toml"
        out.mkdir(parents=True, exist_ok=True)
        problem_file.write_text(text)
        load_problem(problem_file)
    return tune(problem_file, out / "tuning", workers=workers, gradient_on=False,
                progress=progress), problem_file


def acceptance(evaluator, designs: dict) -> dict:
    from onboard.design.optimise.verify import fine_linear_check, shock_train_check
    speeds = np.linspace(0.0, 12600.0, 25)
    return {label: {"shocks": shock_train_check(evaluator, "shock", values),
                    "linear": fine_linear_check(evaluator, values, speeds)}
            for label, values in designs.items()}


def pareto_study(evaluator, out: Path, designs: dict, workers: int, quick: bool) -> dict:
    from onboard.design.optimise import pareto
    rows = pareto.read_log(out / "tuning" / "iterations.csv")
    front = pareto.pareto_front(evaluator, rows, method="nsga2", population=8 if quick else 16,
                                generations=1 if quick else 6, committed=designs["committed"],
                                chosen=designs["tuned"], workers=workers, out_dir=out / "pareto")
    return {"front_size": len(front["front"]), "evaluations": front["evaluations"],
            "transient_runs": front["transient_runs"], "wall_time_s": front["wall_time_s"],
            "front": [{k: r[k] for k in ("load", "sensitivity_peak", "source")} for r in front["front"]],
            "figure": str(front["paths"].get("figure", ""))}


def clearance_study(problem, out: Path, designs: dict, workers: int, quick: bool) -> dict:
    from onboard.design.optimise.clearance_tradeoff import clearance_tradeoff
    shock = problem.load_case("shock")
    drop = dataclasses.replace(shock, name="drop", scenario=DROP, end=1.2,
                               windows=((0.99, 1.2),), settle=0.3, gradient_window=None,
                               windows_from="train")
    with_drop = dataclasses.replace(problem, load_cases=(shock, drop))
    ratios = RATIOS[::2] if quick else RATIOS
    result = clearance_tradeoff(with_drop, designs, ratios, workers=workers,
                                out_dir=out / "clearance")
    data = result["dataset"]
    values = {name: np.asarray(data[name].values).tolist() for name in
              ("drop_peak_load", "shock_peak_load", "committed_drop_peak_load",
               "committed_shock_peak_load", "committed_clearance_ratio")}
    return {"ratios": [float(r) for r in data["clearance_ratio"].values],
            "designs": [str(d) for d in data["design"].values],
            "tdbs": [str(t) for t in data["tdb"].values], **values,
            "wall_time_s": result["wall_time_s"],
            "figure": str(result["paths"].get("figure", ""))}


def feedforward_study(out: Path, workers: int, quick: bool) -> dict:
    """K_ff chosen on the worst case with the real sensor, and with the ideal sensor (no
    accelerometer table: the exact housing acceleration), each evaluated both ways."""
    from onboard.design.optimise.evaluate import Evaluator
    from onboard.design.optimise.problem import load_problem
    real_problem = load_problem(FEEDFORWARD)
    # the members of the robust set on the local process pool (the same numbers as serial:
    # tests/test_tune_robust.py)
    parallel = dataclasses.replace(real_problem.robust, executor="processes", workers=workers)
    real_problem = dataclasses.replace(real_problem, robust=parallel)
    ideal_problem = dataclasses.replace(real_problem, accelerometers={},
                                        robust=_phases_only(real_problem.robust))
    evaluators = {"real": Evaluator(real_problem), "ideal": Evaluator(ideal_problem)}
    grid = np.linspace(-0.045, 0.0, 3 if quick else 7)
    chosen, scans = {}, {}
    for sensor, ev in evaluators.items():
        scans[sensor] = [(float(k), _worst(ev, k)) for k in grid]
        chosen[sensor] = _refine(ev, scans[sensor], 1 if quick else 8)
    table = {}
    for design, gain in chosen.items():
        for sensor, ev in evaluators.items():
            result = ev.evaluate({GAIN: gain})
            table[f"{design}-sensor design, {sensor} sensor"] = {
                "gain": gain, "nominal": result["nominal"]["objectives"],
                "worst": result["objectives"], "constraints": result["constraints"]}
    (out / "feedforward").mkdir(parents=True, exist_ok=True)
    return {"chosen": chosen, "scans": scans, "table": table}


def _phases_only(robust):
    """The robust set without the sensor perturbations (the ideal sensor has no delay or
    gain error to perturb): the worst case over the unbalance phase only."""
    keep = tuple(p for p in robust.perturbations if "accelerometer" not in p.name)
    return dataclasses.replace(robust, perturbations=keep)


def _worst(evaluator, gain: float) -> float:
    result = evaluator.evaluate({GAIN: gain})
    ok = all(g <= 0 for g in result["constraints"].values())
    return result["objective"] if ok else math.inf


def _refine(evaluator, scan, iterations: int) -> float:
    """Brent's bounded minimisation of the worst-case objective in the bracket around the
    best scanned gain (scipy minimize_scalar, xatol 2e-4 A s^2/m)."""
    from scipy.optimize import minimize_scalar
    gains = [k for k, _ in scan]
    best = int(np.argmin([v for _, v in scan]))
    low, high = gains[max(best - 1, 0)], gains[min(best + 1, len(gains) - 1)]
    result = minimize_scalar(lambda k: _worst(evaluator, k), bounds=(low, high), method="bounded",
                             options={"maxiter": iterations, "xatol": 2e-4})
    return float(result.x) if result.fun <= min(v for _, v in scan) else gains[best]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/pid_redesign",
                        help="output directory (default out/pid_redesign; the committed results "
                             "are examples/optimisation/pid_redesign)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--quick", action="store_true", help="small budgets: a smoke run")
    parser.add_argument("--problem", default=str(PROBLEM),
                        help="the PID problem file (default examples/pid_redesign.toml)")
    args = parser.parse_args(argv)
    sys.path.insert(0, str(HERE / "optimisation"))
    from pid_redesign_report import write_acceptance
    from onboard.design.optimise.global_search import evaluator_for

    out = Path(args.out)
    times, begin = {}, time.perf_counter()
    say = lambda text: print(f"pid_redesign: {text}", file=sys.stderr, flush=True)  # noqa: E731
    summary, problem_file = tuning(out, args.workers, args.quick, say, args.problem)
    times["tuning_s"] = time.perf_counter() - begin
    if summary.get("interrupted"):
        say(f"interrupted during the tuning: its partial outputs are in {out / 'tuning'}")
        return 130
    evaluator = evaluator_for(str(Path(problem_file).resolve()))
    designs = {"committed": summary["baseline"]["values"], "tuned": summary["tuned"]["values"]}
    steps = (("acceptance", lambda: acceptance(evaluator, designs)),
             ("pareto", lambda: pareto_study(evaluator, out, designs, args.workers, args.quick)),
             ("clearance", lambda: clearance_study(evaluator.problem, out, designs, args.workers,
                                                   args.quick)),
             ("feedforward", lambda: feedforward_study(out, args.workers, args.quick)))
    results = {"summary": summary}
    for name, step in steps:
        t0 = time.perf_counter()
        say(f"{name} ...")
        results[name] = step()
        times[f"{name}_s"] = time.perf_counter() - t0
    times["total_s"] = time.perf_counter() - begin
    results["times"] = times
    (out / "acceptance.json").write_text(json.dumps(results, indent=1, default=str))
    text = write_acceptance(out / "acceptance.md", results, quick=args.quick)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
