"""Measurements behind docs/optimisation_gradient.md: the cost of the linear constraints with
exact gradients against the finite-difference version, and a short feasible refinement from
the baseline, on examples/pid_redesign.toml restricted to its five PID / lead variables
(K_P, K_I, K_D, lead zero and pole corners; no feedforward, no coupled-mode section, the
model's clearances), its three load cases and its constraints (5 speeds 0 - 9500 rpm).

    python3 examples/optimisation/refine_pid.py [ITERATIONS] [--linear-only]

Prints the figures and writes out/refine_pid/refine.json (iterates and verdict).
"""

from __future__ import annotations

import json
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
PROBLEM = ROOT / "examples/pid_redesign.toml"
OUT = ROOT / "out/refine_pid"
PID = ("proportional_gain", "integral_gain", "derivative_gain", "filters.0.zero_frequency",
       "filters.0.pole_frequency")


def pid_problem(path: Path) -> Path:
    """The problem file without the non-PID variables and the section (absolute paths)."""
    from onboard.design.optimise.model_writer import dumps
    data = tomllib.loads(PROBLEM.read_text())
    data["model"] = str((PROBLEM.parent / data["model"]).resolve())
    data["variables"] = [v for v in data["variables"]
                         if v["name"] in {f"controllers.augmented_pid.{p}" for p in PID}]
    data.pop("tdb_mode_damping", None)
    for case in data["load_cases"]:
        case["scenario"] = str((PROBLEM.parent / case["scenario"]).resolve())
    path.write_text(dumps(data))
    return path


def _timed(function, repeats: int = 3):
    times, out = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        out = function()
        times.append(time.perf_counter() - start)
    return out, times


def linear_cost(evaluator, z) -> dict:
    """Both paths with one BLAS thread (LinearGradient sets it itself; the Evaluator's
    analysis under the same limit, for a like-for-like figure)."""
    from threadpoolctl import threadpool_limits
    from onboard.design.optimise.linear_gradient import LinearGradient, finite_difference_gradient
    linear = LinearGradient(evaluator)
    exact, exact_times = _timed(lambda: linear(z), 5)
    with threadpool_limits(limits=1, user_api="blas"):
        (g_fd, fd), fd_times = _timed(lambda: finite_difference_gradient(evaluator, z), 5)
        value_only, value_times = _timed(lambda: evaluator.linear_constraints(
            evaluator.problem.physical(z), smooth=50.0), 5)
    print(f"linear constraints, 5 speeds, 5 variables: exact value + gradient "
          f"{min(exact_times):.2f} s (runs {', '.join(f'{t:.2f}' for t in exact_times)}); "
          f"forward differences (6 analyses) {min(fd_times):.2f} s "
          f"({', '.join(f'{t:.2f}' for t in fd_times)}); one smooth analysis "
          f"{min(value_times):.2f} s")
    for name in exact["g"]:
        print(f"  {name}: g exact-path {exact['g'][name]:+.5g}, FD-path {g_fd[name]:+.5g}; "
              f"gradient exact {np.array2string(exact['dg'][name], precision=4)}, "
              f"FD {np.array2string(fd[name], precision=4)}")
    return {"exact_s": exact_times, "finite_difference_s": fd_times, "value_only_s": value_times,
            "g": exact["g"], "details": {k: v for k, v in exact["details"].items()
                                         if not isinstance(v, np.ndarray)}}


def refinement(evaluator, iterations: int) -> dict:
    from onboard.design.optimise.global_search import baseline_values
    from onboard.design.optimise.log import IterationLog
    from onboard.design.optimise.transient_gradient import gradient_solve
    problem = evaluator.problem
    values = baseline_values(problem)
    log = IterationLog(problem, OUT / "iterations.csv")
    start = time.perf_counter()
    out = gradient_solve(evaluator, values, log, iterations=iterations, progress=print)
    wall = time.perf_counter() - start
    log.close()
    print(f"refinement: {out['status']}; build {out['build_time']:.1f} s, solve "
          f"{out['solve_time']:.1f} s, wall {wall:.1f} s")
    for row in out["iterates"]:
        print(f"  it {row['iteration']}: objective {row['objective']:.4f} (surrogate "
              f"{row['objective_surrogate']:.4f}), step {row['step_norm']:.3g}, inf_pr "
              f"{row['primal_infeasibility']:.3g}, inf_du {row['dual_infeasibility']:.3g}, "
              f"{'feasible' if row['feasible'] else 'INFEASIBLE ' + str(row['violated'])}; "
              + ", ".join(f"{k} {v:+.4g}" for k, v in row["constraints"].items()))
    return {k: v for k, v in out.items() if k != "result"} | {"wall_s": wall}


def main(argv) -> int:
    from onboard.design.optimise.evaluate import Evaluator
    from onboard.design.optimise.global_search import baseline_values
    from onboard.design.optimise.problem import load_problem
    OUT.mkdir(parents=True, exist_ok=True)
    problem = load_problem(pid_problem(OUT / "pid_only.toml"))
    evaluator = Evaluator(problem)
    z = np.array(problem.unit(baseline_values(problem)))
    report = {"linear": linear_cost(evaluator, z)}
    if "--linear-only" not in argv:
        iterations = int(next((a for a in argv if a.isdigit()), 3))
        report["refinement"] = refinement(evaluator, iterations)
    (OUT / "refine.json").write_text(json.dumps(report, indent=1, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
