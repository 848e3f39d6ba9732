"""The tuning problem as search functions (:mod:`design.optimise.feasible_search`): the
linear constraints screen a design before any transient is run.

Screen (cheap, ~10 ms per speed on the academic rig): :meth:`Evaluator.linear_constraints`
over the problem's speed grid, i.e. the least damping ratio (``min_damping_ratio``) and the
ISO 14839-3 peak |S| (``sensitivity_peak``), plus closed-loop **stability**

    g_stability = max Re(lambda) / (1 1/s)      (spectral abscissa over the speed grid)

added here, because the damping constraint sees only oscillatory eigenvalues (a real
unstable pole of a too-soft bearing escapes it) and the |S| peak of an unstable loop is
finite and meaningless. No levitated equilibrium (Newton fails) gives g = inf.

Expensive: :meth:`Evaluator.transient` (every load case), the weighted objective
(:meth:`Evaluator.total`) and the transient constraints (current saturation, AMB load
capacity, TDB static capacity per load case), which enter the search as constraints
evaluated after the transient. Only enforced constraints count
(``Constraints.enforced``); the reported ones are carried to the log.

A design whose enforced screen constraints are violated is never simulated:
:func:`assess_design` returns its screen values and ``screened = 1``.
"""

from __future__ import annotations

import math

import numpy as np

from .feasible_search import Assessment, violated

STABILITY = "stability"
#: rate reference of the stability constraint (1/s)
RATE_REFERENCE = 1.0


def stability_constraint(details: dict) -> float:
    """g = spectral abscissa (1/s) / RATE_REFERENCE; inf without an equilibrium."""
    abscissa = details.get("spectral_abscissa")
    if abscissa is None or "error" in details:
        return math.inf
    return float(abscissa) / RATE_REFERENCE


def with_stability(result: dict) -> dict:
    """An :meth:`Evaluator.evaluate` result with the stability constraint added (from its
    linear details), unless the evaluator already reports one."""
    if STABILITY not in result["constraints"] and "details" in result:
        result = dict(result, constraints=dict(result["constraints"]))
        result["constraints"][STABILITY] = stability_constraint(result["details"])
    return result


def screen_design(evaluator, values: dict) -> tuple[dict, dict]:
    """(linear constraints g with stability, details) of a design (physical values)."""
    g, details = evaluator.linear_constraints(values)
    g = dict(g)
    g.setdefault(STABILITY, stability_constraint(details))
    return g, details


def linear_names(problem) -> tuple[str, ...]:
    """Names of the screen constraints of a problem (enforced or reported)."""
    c = problem.constraints
    names = [STABILITY]
    if c.min_damping_ratio is not None:
        names.append("min_damping_ratio")
    if c.max_sensitivity is not None:
        names.append("sensitivity_peak")
    return tuple(names)


def transient_names(problem) -> tuple[str, ...]:
    """Names of the transient constraints of a problem (enforced or reported)."""
    c = problem.constraints
    kinds = [k for k, on in (("current_saturation", c.current_saturation),
                             ("amb_load_capacity", c.amb_load_capacity),
                             ("tdb_static_capacity", c.tdb_static_capacity)) if on]
    return tuple(f"{kind}.{case.name}" for case in problem.load_cases for kind in kinds)


def constraint_names(problem) -> tuple[str, ...]:
    return linear_names(problem) + transient_names(problem)


def assess_design(evaluator, values: dict) -> dict:
    """Flat row of a design: ``screened`` (1: an enforced screen constraint is violated, no
    transient run), ``objective``, ``objective.LABEL``, ``g.NAME`` for every name of
    :func:`constraint_names` (NaN: not computed). Fixed keys (a sweep's outputs)."""
    problem = evaluator.problem
    enforced = problem.constraints.enforced
    row = {"screened": 0.0, "objective": math.nan}
    row.update({f"objective.{o.label}": math.nan for o in problem.objectives})
    row.update({f"g.{name}": math.nan for name in constraint_names(problem)})
    g, _ = screen_design(evaluator, values)
    row.update({f"g.{k}": float(v) for k, v in g.items() if f"g.{k}" in row})
    if any(violated(v) for k, v in g.items() if enforced(k)):
        row["screened"] = 1.0
        return row
    objectives, g_transient, _ = evaluator.transient(values)
    row["objective"] = float(evaluator.total(objectives))
    row.update({f"objective.{k}": float(v) for k, v in objectives.items()})
    row.update({f"g.{k}": float(v) for k, v in g_transient.items() if f"g.{k}" in row})
    return row


def assessment_of(z, row: dict, linear: tuple, *, reused: bool = False) -> Assessment:
    """An Assessment from a flat row (NaN entries: not computed, left out); ``linear``: the
    names of the screen constraints. A row without ``screened`` (a log written before the
    flag existed) is screened when its objective is NaN; an empty row (a point that failed
    in the sweep) is an evaluated design with objective inf."""
    def present(key):
        value = row.get(key, math.nan)
        return value is not None and not (isinstance(value, float) and math.isnan(value))
    if not row or not (present("screened") or "objective" in row):
        return Assessment(np.asarray(z, float), {}, False, math.inf, reused=reused)
    g = {k[2:]: float(v) for k, v in row.items() if k.startswith("g.") and present(k)}
    terms = {k[len("objective."):]: float(v) for k, v in row.items()
             if k.startswith("objective.") and present(k)}
    screened = bool(row["screened"]) if present("screened") else not present("objective")
    objective = float(row["objective"]) if present("objective") else math.inf
    return Assessment(np.asarray(z, float), {k: v for k, v in g.items() if k in linear},
                      screened, math.nan if screened else objective,
                      {k: v for k, v in g.items() if k not in linear}, terms, reused)


class RigSearchFunctions:
    """:mod:`design.optimise.feasible_search` protocol for a tuning problem. ``screen`` and
    ``evaluate`` run in this process (tests); ``assess_many`` screens and simulates a batch
    on the sweep executor (``point(problem_file, screen=True, **unit)``, the module-level
    point function of design.optimise.global_search, run on forked local processes, Dask or
    serially), reusing ``memo`` {decision key: flat row} of a resumed run's log."""

    def __init__(self, problem, evaluator, *, point=None, client="serial", workers=2,
                 memo=None):
        from .global_search import decision_key, evaluate_point
        self.problem, self.evaluator = problem, evaluator
        self.point = point if point is not None else evaluate_point
        self.client, self.workers = client, workers
        self.memo = memo if memo is not None else {}
        self.key = decision_key
        enforced = problem.constraints.enforced
        self.dimension = len(problem.variables)
        self.variable_names = [v.name for v in problem.variables]
        self.linear = linear_names(problem)
        self.screen_names = tuple(n for n in self.linear if enforced(n))
        self.expensive_names = tuple(n for n in transient_names(problem) if enforced(n))
        # g of the damping constraint is zeta_min - zeta (not a ratio): its activity scale
        zeta = problem.constraints.min_damping_ratio
        self.constraint_scales = {"min_damping_ratio": zeta} if zeta else {}

    def screen(self, z) -> dict:
        return screen_design(self.evaluator, self.problem.physical(z))[0]

    def evaluate(self, z):
        objectives, g, _ = self.evaluator.transient(self.problem.physical(z))
        return self.evaluator.total(objectives), g, objectives

    def screen_many(self, points) -> list[dict]:
        """Screens of a batch on the sweep executor (the initial population's candidates)."""
        from onboard.design.sweep import run_sweep
        from .global_search import screen_point
        samples = {f"z{k}": np.clip(np.asarray(points)[:, k], 0.0, 1.0)
                   for k in range(self.dimension)}
        data = run_sweep(screen_point, samples=samples,
                         fixed={"problem_file": str(self.problem.file)}, scheduler=self.client,
                         workers=self.workers, progress=False, description="screen")
        out = []
        for j in range(len(points)):
            g = {name: float(data[f"g.{name}"].values[j]) for name in self.linear
                 if f"g.{name}" in data}
            # a failed point (no values) counts as violating every screen constraint
            out.append({name: (math.inf if math.isnan(v) else v) for name, v in g.items()}
                       or {name: math.inf for name in self.screen_names})
        return out

    def assess_many(self, points) -> list[Assessment]:
        from onboard.design.sweep import run_sweep
        out: list = [None] * len(points)
        missing = []
        for s, z in enumerate(points):
            row = self.memo.get(self.key(self.problem.physical(z)))
            if row is not None:
                out[s] = assessment_of(z, row, self.linear, reused=True)
            else:
                missing.append(s)
        if missing:
            samples = {f"z{k}": np.clip(np.asarray([points[s][k] for s in missing]), 0.0, 1.0)
                       for k in range(self.dimension)}
            # one design per task: a generation mixes screens (~40 ms) with transients
            # (~0.45 s), and chunks of several designs left one worker idle at its end
            data = run_sweep(self.point, samples=samples,
                             fixed={"problem_file": str(self.problem.file), "screen": True},
                             scheduler=self.client, workers=self.workers, progress=False,
                             description="global search", chunk_size=1)
            for j, s in enumerate(missing):
                row = {name: float(data[name].values[j]) for name in data.data_vars
                       if name not in ("error", "done")}
                out[s] = assessment_of(points[s], row, self.linear)
        return out
