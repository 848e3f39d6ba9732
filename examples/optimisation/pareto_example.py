"""Multi-objective answers on the academic rig (issue 11, item 7), without the CLI:

1. the Pareto front of the peak TDB load of the 3.1 G shock case (max of DE and NDE over
   shocks 1 - 3, window 0.99 - 3.1 s of examples/optimisation/pid_feedforward_section.toml) against the ISO 14839-3
   sensitivity peak (0 - 9500 rpm, 5 speeds), by NSGA-II over the five PID / lead variables
   of examples/optimisation/pid_feedforward_section.toml (no feedforward, no coupled-mode section, the model file's
   clearances), with the problem's other constraints (damping, capacities; saturation in
   the shock case reported, as in the problem);
2. the front of the shipped tuning log (examples/optimisation/pid_feedforward_section/iterations.csv),
   the cheap first answer (nine variables with feedforward: another design space);
3. the clearance-ratio trade-off of the committed and the chosen controller.

    python3 examples/optimisation/pareto_example.py [--out DIR] [--population N]
        [--generations N] [--seed N] [--workers N]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
PROBLEM = HERE / "pid_feedforward_section.toml"
PID = ("controllers.augmented_pid.proportional_gain", "controllers.augmented_pid.integral_gain",
       "controllers.augmented_pid.derivative_gain",
       "controllers.augmented_pid.filters.0.zero_frequency",
       "controllers.augmented_pid.filters.0.pole_frequency")


def _summary(front: dict) -> dict:
    rows = front["front"]
    return {"evaluations": front["evaluations"], "transient_runs": front["transient_runs"],
            "feasible": sum(r["feasible"] for r in front["rows"] if r["source"] != "committed"),
            "front_size": len(rows), "wall_time_s": round(front["wall_time_s"], 1),
            "load_range_N": [min(r["load"] for r in rows), max(r["load"] for r in rows)] if rows else None,
            "sensitivity_range": [rows[0]["sensitivity_peak"], rows[-1]["sensitivity_peak"]] if rows else None,
            "committed": {k: front["committed"][k] for k in ("load", "sensitivity_peak", "violation")},
            "chosen": None if front["chosen"] is None else
            {k: v for k, v in front["chosen"].items() if k.startswith(("x.", "load", "sens", "g."))},
            "paths": {k: str(v) for k, v in front["paths"].items()}}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/pareto")
    parser.add_argument("--population", type=int, default=16)
    parser.add_argument("--generations", type=int, default=8)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--skip-log", action="store_true")
    args = parser.parse_args(argv)
    from onboard.design.optimise import pareto
    from onboard.design.optimise.clearance_tradeoff import clearance_tradeoff
    from onboard.design.optimise.evaluate import Evaluator
    from onboard.design.optimise.problem import load_problem

    out = Path(args.out)
    problem = load_problem(PROBLEM)
    report = {}
    start = time.perf_counter()
    evaluator = Evaluator(pareto.load_problem_for(problem, ["shock"], variables=PID))
    front = pareto.pareto_front(evaluator, population=args.population,
                                generations=args.generations, seed=args.seed,
                                workers=args.workers, out_dir=out / "nsga2")
    report["nsga2"] = _summary(front)
    print(json.dumps(report["nsga2"], indent=1))
    if not args.skip_log:
        full = Evaluator(problem)
        rows = pareto.read_log(HERE / "pid_feedforward_section" / "iterations.csv")
        logged = pareto.pareto_front(full, rows, load_case="shock", method="log",
                                     out_dir=out / "log")
        report["log"] = _summary(logged)
        print(json.dumps(report["log"], indent=1))
    committed = front["committed"]
    designs = {"committed": {n: committed[f"x.{n}"] for n in PID}}
    if front["chosen"] is not None:
        designs["chosen"] = {n: front["chosen"][f"x.{n}"] for n in PID}
    trade = clearance_tradeoff(problem, designs, [0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5],
                               workers=args.workers, out_dir=out)
    report["tradeoff"] = {"wall_time_s": round(trade["wall_time_s"], 1),
                          "paths": {k: str(v) for k, v in trade["paths"].items()}}
    report["total_wall_time_s"] = round(time.perf_counter() - start, 1)
    (out / "pareto_example.json").write_text(json.dumps(report, indent=1, default=str))
    print(trade["dataset"].to_dataframe().to_string())
    print(f"total {report['total_wall_time_s']} s; wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
