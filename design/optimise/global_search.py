"""Feasible-first global search of a tuning problem: the multi-start differential evolution
of :mod:`design.optimise.multistart` / :mod:`design.optimise.feasible_search` on the
search functions of :mod:`design.optimise.screen` (linear constraints screened first, the
transient load cases run only for designs that pass), each generation's population
screened and simulated in parallel on the sweep executor (:func:`design.sweep.run_sweep`:
local processes forked from the process that built the evaluator (so the compiled load
cases are not rebuilt per generation) by default, a Dask scheduler address or Client, or
"serial").

The baseline design is a member of the first start's initial population (scipy's ``x0``),
so that start's best is never behind the baseline under the feasibility rules. Every
assessed design is logged (:class:`design.optimise.log.IterationLog`): start, seed,
generation, screened and feasible flags. Deterministic: same seeds, same populations, same
order of results whatever the executor.
"""

from __future__ import annotations

import math

import numpy as np

from .evaluate import Evaluator, penalised
from .problem import load_problem

_EVALUATORS: dict = {}


def evaluator_for(problem_file: str) -> Evaluator:
    """One Evaluator per process and problem file (built on first use, then reused)."""
    if problem_file not in _EVALUATORS:
        _EVALUATORS[problem_file] = Evaluator(load_problem(problem_file))
    return _EVALUATORS[problem_file]


def evaluate_point(problem_file: str, screen: bool = False, **unit) -> dict:
    """Sweep point function: unit coordinates z0, z1, ... -> flat dict of numbers. With
    ``screen``: the screened assessment of :func:`design.optimise.screen.assess_design` (no
    transient for a design that violates a linear constraint); without: the full
    evaluation (merit, objective, objective.*, g.*)."""
    ev = evaluator_for(problem_file)
    problem = ev.problem
    z = [unit[f"z{k}"] for k in range(len(problem.variables))]
    values = problem.physical(z)
    if screen:
        from .screen import assess_design
        return assess_design(ev, values)
    result = ev.evaluate(values)
    merit = penalised(result, problem.global_search.penalty, problem.constraints.enforced)
    out = {"merit": merit, "objective": result["objective"]}
    out.update({f"objective.{k}": v for k, v in result["objectives"].items()})
    out.update({f"g.{k}": v for k, v in result["constraints"].items()})
    return out


def screen_point(problem_file: str, **unit) -> dict:
    """Sweep point function of the screen alone: {g.NAME: value} of the linear constraints
    (:func:`design.optimise.screen.screen_design`; NaN for a name not computed)."""
    from .screen import linear_names, screen_design
    ev = evaluator_for(problem_file)
    problem = ev.problem
    g, _ = screen_design(ev, problem.physical([unit[f"z{k}"] for k in range(len(problem.variables))]))
    return {f"g.{name}": float(g.get(name, math.nan)) for name in linear_names(problem)}


def feasible(result: dict, enforced) -> bool:
    return all(g <= 0 for name, g in result["constraints"].items() if enforced(name)) and \
        math.isfinite(result["objective"])


def decision_key(values: dict) -> tuple:
    """Memo key of a design: its physical decision values, exactly (floats round-trip
    through the CSV log via repr)."""
    return tuple(float(values[name]) for name in sorted(values))


def default_seeds(problem) -> list[int]:
    """seed, seed + 1, ... (``starts`` of them) of the problem's [global_search]."""
    settings = problem.global_search
    return [settings.seed + k for k in range(settings.starts)]


def global_search(problem, log, *, scheduler=None, workers: int | None = None,
                  progress=None, memo: dict | None = None, seeds=None) -> dict:
    """Run the multi-start search; every assessed design goes to ``log`` (IterationLog).
    ``scheduler``: None (local process pool of ``workers`` processes, default 2), "serial",
    a scheduler address or a Client. ``memo``: {decision_key: flat row} of designs already
    assessed (a resumed run's log); those are logged again but not recomputed
    (``log.reused`` counts them). ``seeds``: one start per seed (default
    :func:`default_seeds`). Returns the best design over the starts, the starts' records and
    the convergence summary (:func:`design.optimise.convergence.summarise`)."""
    from .multistart import run_starts
    from .screen import RigSearchFunctions

    settings = problem.global_search
    seeds = list(seeds) if seeds else default_seeds(problem)
    client, own = scheduler, False
    if scheduler is None or scheduler == "processes":
        # local process pool; the evaluator is built here first, so that the forked workers
        # inherit it (no rebuild per generation)
        client = "processes"
    elif isinstance(scheduler, str) and scheduler.startswith(("tcp://", "tls://", "inproc://")):
        from dask.distributed import Client
        client, own = Client(scheduler), True
    evaluator = evaluator_for(str(problem.file))
    functions = RigSearchFunctions(problem, evaluator, point=evaluate_point, client=client,
                                   workers=workers or settings.workers or 2, memo=memo)
    observer = _LogObserver(problem, log, seeds, progress)
    start = np.clip(problem.unit(baseline_values(problem)), 0.0, 1.0)
    try:
        outcomes, summary, best = run_starts(functions, seeds, settings, x0=start,
                                             observer=observer, progress=progress)
    finally:
        if own:
            cluster = getattr(client, "cluster", None)
            client.close()
            if cluster is not None:
                cluster.close()
    result = observer.result(best)
    return {"unit": [float(v) for v in best.z], "values": problem.physical(best.z),
            "merit": observer.merit(best), "objective": best.objective,
            "feasible": result["feasible"], "seeds": seeds,
            "generations": [o.generations for o in outcomes],
            "evaluations": len(log.rows), "starts": summary["starts"], "convergence": summary}


class _LogObserver:
    """Logs every generation's assessments (``observer`` of feasible_search.search) and
    reports progress once per generation."""

    def __init__(self, problem, log, seeds, progress):
        self.problem, self.log, self.seeds, self.progress = problem, log, seeds, progress
        self.enforced = problem.constraints.enforced
        self.penalty = problem.global_search.penalty

    def result(self, a) -> dict:
        out = {"objective": a.objective, "objectives": dict(a.terms),
               "constraints": a.constraints()}
        out["feasible"] = feasible(out, self.enforced)
        return out

    def merit(self, a) -> float:
        """Penalised merit of an evaluated design; the linear violations' penalty alone
        for a screened-out one."""
        if a.screened:
            return penalised({"objective": 0.0, "constraints": a.screen}, self.penalty,
                             self.enforced)
        return penalised(self.result(a), self.penalty, self.enforced)

    def __call__(self, start: int, generation: int, assessments) -> None:
        seed = self.seeds[start - 1]
        for a in assessments:
            result = self.result(a)
            self.log.add("global", generation, self.problem.physical(a.z), result,
                         self.merit(a), result["feasible"], screened=a.screened,
                         start=start, seed=seed, reused=a.reused)
        if self.progress:
            rows = [r for r in self.log.rows if r["solver"] == "global" and r["start"] == start]
            feasible_rows = [r for r in rows if r["feasible"]]
            best = min((r["objective"] for r in feasible_rows), default=math.nan)
            self.progress(f"global search start {start}/{len(self.seeds)} (seed {seed}): "
                          f"generation {generation}, {len(rows)} designs "
                          f"({sum(r['screened'] for r in rows)} screened, "
                          f"{len(feasible_rows)} feasible), best feasible objective {best:.4g}")


def baseline_values(problem) -> dict:
    """The design of the model file (its per-TDB clearance ratios, their mean for
    ``tdb_clearance_ratio``), or the problem's [initial] values: the evaluator's
    (:meth:`design.optimise.evaluate.Evaluator._baseline`, which also checks the bounds)."""
    return dict(evaluator_for(str(problem.file)).baseline)
