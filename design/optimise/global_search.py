"""Derivative-free global search: scipy's differential evolution (fixed seed) on the unit
cube of the decision variables, each generation's population evaluated in parallel on the
sweep executor (:func:`design.sweep.run_sweep`: local processes forked from the process that
built the evaluator (so the compiled load cases are not rebuilt per generation) by default,
a Dask scheduler address or Client, or "serial").

Merit = weighted objective + penalty * sum max(0, g)^2 over the enforced constraints
(:func:`design.optimise.evaluate.penalised`). The baseline design is a member of the first
population (scipy's ``x0``), so the result is never worse than the baseline in merit.
Deterministic: same seed, same population, same order of results whatever the executor.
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


def evaluate_point(problem_file: str, **unit) -> dict:
    """Sweep point function: unit coordinates z0, z1, ... -> flat dict of numbers."""
    ev = evaluator_for(problem_file)
    problem = ev.problem
    z = [unit[f"z{k}"] for k in range(len(problem.variables))]
    values = problem.physical(z)
    result = ev.evaluate(values)
    merit = penalised(result, problem.global_search.penalty, problem.constraints.enforced)
    out = {"merit": merit, "objective": result["objective"]}
    out.update({f"objective.{k}": v for k, v in result["objectives"].items()})
    out.update({f"g.{k}": v for k, v in result["constraints"].items()})
    return out


def _unflatten(row: dict) -> dict:
    return {"objective": row["objective"],
            "objectives": {k[len("objective."):]: v for k, v in row.items() if k.startswith("objective.")},
            "constraints": {k[2:]: v for k, v in row.items() if k.startswith("g.")}}


def feasible(result: dict, enforced) -> bool:
    return all(g <= 0 for name, g in result["constraints"].items() if enforced(name)) and \
        math.isfinite(result["objective"])


def decision_key(values: dict) -> tuple:
    """Memo key of a design: its physical decision values, exactly (floats round-trip
    through the CSV log via repr)."""
    return tuple(float(values[name]) for name in sorted(values))


def global_search(problem, log, *, scheduler=None, workers: int | None = None,
                  progress=None, memo: dict | None = None) -> dict:
    """Run differential evolution; every evaluation goes to ``log`` (IterationLog).
    ``scheduler``: None (local process pool of ``workers`` processes, default 2), "serial",
    a scheduler address or a Client. ``memo``: {decision_key: flat row} of designs already
    evaluated (a resumed run's log); those are logged again but not recomputed
    (``log.reused`` counts them). Returns the best row's design."""
    from scipy.optimize import differential_evolution

    settings = problem.global_search
    n = len(problem.variables)
    client, own = scheduler, False
    if scheduler is None or scheduler == "processes":
        # local process pool; the evaluator is built here first, so that the forked workers
        # inherit it (no rebuild per generation)
        evaluator_for(str(problem.file))
        client = "processes"
    elif isinstance(scheduler, str) and scheduler.startswith(("tcp://", "tls://", "inproc://")):
        from dask.distributed import Client
        client, own = Client(scheduler), True
    merit = _PopulationMerit(problem, log, memo if memo is not None else {}, client,
                             workers or settings.workers or 2, progress)
    start = np.clip(problem.unit(baseline_values(problem)), 0.0, 1.0)
    try:
        result = differential_evolution(
            merit, bounds=[(0.0, 1.0)] * n, seed=settings.seed,
            popsize=settings.population, maxiter=settings.generations, tol=settings.tolerance,
            polish=False, updating="deferred", vectorized=True, x0=start, init="latinhypercube")
    finally:
        if own:
            cluster = getattr(client, "cluster", None)
            client.close()
            if cluster is not None:
                cluster.close()
    return {"unit": list(result.x), "values": problem.physical(result.x), "merit": float(result.fun),
            "generations": int(result.nit), "evaluations": len(log.rows)}


class _PopulationMerit:
    """The vectorised objective of differential evolution: the merits of one generation's
    population (unit-cube columns), the designs not in ``memo`` evaluated on the sweep
    executor; every design is logged, a failed one with merit 1e12."""

    def __init__(self, problem, log, memo, client, workers, progress):
        self.problem, self.log, self.memo = problem, log, memo
        self.client, self.workers, self.progress = client, workers, progress
        self.generation = 0

    def __call__(self, x) -> np.ndarray:
        problem, log = self.problem, self.log
        n = len(problem.variables)
        x = np.atleast_2d(np.asarray(x, dtype=float))
        if x.shape[0] != n:
            x = x.T
        points = [problem.physical(x[:, s]) for s in range(x.shape[1])]
        missing = [s for s in range(x.shape[1]) if decision_key(points[s]) not in self.memo]
        computed = self._evaluate(x, missing) if missing else {}
        merits = []
        for s in range(x.shape[1]):
            if s in computed:
                row = computed[s]
            else:
                row = dict(self.memo[decision_key(points[s])])
                log.reused = getattr(log, "reused", 0) + 1
            if not row or not math.isfinite(row.get("merit", math.nan)):
                row = {"merit": 1e12, "objective": math.inf}
            result = _unflatten(row)
            log.add("global", self.generation, points[s], result, row["merit"],
                    feasible(result, problem.constraints.enforced))
            merits.append(row["merit"])
        if self.progress:
            best = log.best
            self.progress(f"global search: generation {self.generation}, {len(log.rows)} "
                          f"evaluations, best merit {best['merit']:.4g}" if best
                          else "global search")
        self.generation += 1
        return np.asarray(merits)

    def _evaluate(self, x, missing) -> dict:
        """{column: flat row} of the population columns ``missing``, one sweep."""
        from onboard.design.sweep import run_sweep

        n = len(self.problem.variables)
        samples = {f"z{k}": np.clip(x[k, missing], 0.0, 1.0) for k in range(n)}
        data = run_sweep(evaluate_point, samples=samples,
                         fixed={"problem_file": str(self.problem.file)}, scheduler=self.client,
                         workers=self.workers, progress=False, description="global search")
        return {s: {name: float(data[name].values[j]) for name in data.data_vars
                    if name not in ("error", "done")} for j, s in enumerate(missing)}


def baseline_values(problem) -> dict:
    """The design of the model file (its per-TDB clearance ratios, their mean for
    ``tdb_clearance_ratio``), or the problem's [initial] values: the evaluator's
    (:meth:`design.optimise.evaluate.Evaluator._baseline`, which also checks the bounds)."""
    return dict(evaluator_for(str(problem.file)).baseline)
