"""Differential evolution on the sweep executor: the same problem gives the same answer
twice (fixed seed), on one process and on two forked worker processes; the baseline is in
the first population, so the best merit is never above the baseline's. Designs that
violate a linear constraint are screened out on the workers too: no transient values in
their rows."""

import math

from onboard.design.optimise.global_search import baseline_values, evaluator_for, global_search
from onboard.design.optimise.log import IterationLog
from onboard.design.optimise.evaluate import penalised
from onboard.design.optimise.problem import load_problem
from tune_problems import two_variable_shock_problem


# plain Latin-hypercube initial population (initial_screen = 0): some of its members
# violate |S| < 3, so the screen has work on the workers too
PROBLEM = two_variable_shock_problem(generations=1) + "initial_screen = 0\n"


def test_same_answer_twice(tmp_path):
    path = tmp_path / "problem.toml"
    path.write_text(PROBLEM)
    problem = load_problem(path)
    runs = []
    for scheduler in ("serial", None):          # None: two forked local processes
        log = IterationLog(problem, tmp_path / f"log_{scheduler}.csv")
        result = global_search(problem, log, scheduler=scheduler, workers=2)
        log.close()
        runs.append((result, [row["merit"] for row in log.rows]))
        rows = [r for r in log.rows if r["solver"] == "global"]
        screened = [r for r in rows if r["screened"]]
        assert screened and len(screened) < len(rows)
        for r in rows:
            linear = [r[f"g.{k}"] for k in ("stability", "min_damping_ratio", "sensitivity_peak")]
            assert r["screened"] == int(any(g > 0 for g in linear))
            assert (f"g.amb_load_capacity.shock" in r) == (not r["screened"])
            assert math.isnan(r["objective"]) == bool(r["screened"])
    (first, merits_1), (second, merits_2) = runs
    assert first["unit"] == second["unit"]
    assert first["merit"] == second["merit"]
    assert merits_1 == merits_2                  # every evaluation, in order
    assert len(merits_1) == 2 * 3 * 2            # 2 generations (initial + 1) x popsize x n
    # the baseline design (model file) is evaluated in the first population
    evaluator = evaluator_for(str(problem.file))
    base = baseline_values(problem)
    base["tdb_clearance_ratio"] = min(max(base["tdb_clearance_ratio"], 0.2), 0.5)
    base_merit = penalised(evaluator.evaluate(base), problem.global_search.penalty,
                           problem.constraints.enforced)
    assert first["merit"] <= base_merit + 1e-12
    assert (tmp_path / "log_serial.csv").read_text().count("\n") == len(merits_1) + 1
