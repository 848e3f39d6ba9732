"""Feasible-first global search on the unit cube: scipy's differential evolution with the
constraints as a ``NonlinearConstraint`` (Lampinen's feasibility rules), the cheap
constraints screened before the expensive evaluation.

Protocol (``SearchFunctions``; z is a numpy vector in [0, 1]^dimension)::

    dimension: int
    screen_names: tuple[str, ...]      # cheap constraints g <= 0, checked first
    expensive_names: tuple[str, ...]   # constraints g <= 0 known after evaluate()
    screen(z) -> {name: g}
    evaluate(z) -> (objective, {name: g})  or  (objective, {name: g}, {term: value})
    assess_many(Z) -> [Assessment]     # optional: rows of Z at once (e.g. on a process
                                       # pool), with the same rule as assess()
    screen_many(Z) -> [{name: g}]      # optional: screens of the rows of Z at once

Only the listed names count; other entries of the dicts (constraints computed but not
enforced) are carried to the ``observer``. A listed name absent from a result counts as
satisfied. :func:`assess` is the rule: screen z; if any screen constraint is violated
(g > 0 or not finite) the point is *screened out* and ``evaluate`` is never called (its
merit comes from the screen violation only); otherwise evaluate it.
:class:`design.optimise.screen.RigSearchFunctions` is the implementation on a tuning
problem (linear constraints as the screen, the transient load cases as ``evaluate``);
tests/test_tune_multistart.py has an analytic one.

How scipy runs it (scipy 1.17.1, ``scipy/optimize/_differentialevolution.py``,
``DifferentialEvolutionSolver``, ``updating="deferred"``, ``vectorized=True``):

* ``_calculate_population_feasibilities`` calls the constraint function once per
  generation with every trial as the columns of an (N, S) array (batched: here that batch
  is screened and the passing points evaluated, by ``assess_many`` when the functions have
  it, i.e. on the sweep executor for the rig);
* ``_calculate_population_energies(trial_pop[feasible])`` then calls the objective only on
  the trials feasible for *every* constraint: it reads their cached objective;
* ``_accept_trial`` keeps a trial when (Lampinen 2002, section III) both are feasible and it
  is no worse, or it is feasible and the target is not, or both are infeasible and it
  violates no constraint more (componentwise);
* ``_ConstraintWrapper.__init__`` calls the function once on ``population[0]`` only to size
  the constraint vector: answered with zeros, nothing evaluated; ``_result`` calls it on
  the best point (cached).

Initial population (``settings.initial_screen`` = k > 0): k x members Latin-hypercube
points are screened only (:func:`screened_population`), and the members are the
screen-feasible ones (then the least violating): the search starts feasible-first, and the
generations are not spent leaving the infeasible part of the cube. k = 0: scipy's own
Latin hypercube.

The constraint vector is screen names, expensive names, then ``finite_objective`` (a design
whose evaluation failed or diverged is infeasible). A screened-out point gets ``+inf`` in
the expensive entries (not evaluated: ranked behind every evaluated design by the
componentwise rule). The expensive constraints are therefore *constraints evaluated after
the transient*, not penalties: objectives are compared only between designs feasible for
all constraints. scipy's own ``tol`` (std of the energies <= tol |mean|,
``DifferentialEvolutionSolver.converged``) never fires while an infeasible member (energy
inf) remains; the stall criterion of :mod:`design.optimise.convergence` ends a start
through scipy's ``callback``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .convergence import stalled_when_feasible

FINITE_OBJECTIVE = "finite_objective"


@dataclass
class Assessment:
    """One design: its screen values, whether it was screened out, and (when evaluated) its
    objective, expensive constraint values and objective terms. ``reused``: taken from a
    cache (a resumed run's log, or the same point earlier in the run), not computed."""

    z: np.ndarray
    screen: dict
    screened: bool
    objective: float = math.nan
    expensive: dict = field(default_factory=dict)
    terms: dict = field(default_factory=dict)
    reused: bool = False

    def constraints(self) -> dict:
        return {**self.screen, **self.expensive}


def violated(value) -> bool:
    return not (math.isfinite(value) and value <= 0)


def assess(functions, z) -> Assessment:
    """Screen z; evaluate it only if no screen constraint is violated (module docstring)."""
    z = np.asarray(z, dtype=float)
    screen = dict(functions.screen(z))
    if any(violated(screen.get(name, -1.0)) for name in functions.screen_names):
        return Assessment(z, screen, True)
    out = functions.evaluate(z)
    objective, expensive = out[0], dict(out[1])
    terms = dict(out[2]) if len(out) > 2 else {}
    return Assessment(z, screen, False, float(objective), expensive, terms)


def is_feasible(functions, a: Assessment) -> bool:
    """Evaluated, finite objective, every listed constraint satisfied."""
    if a.screened or not math.isfinite(a.objective):
        return False
    g = a.constraints()
    return not any(violated(g.get(name, -1.0))
                   for name in (*functions.screen_names, *functions.expensive_names))


@dataclass
class StartOutcome:
    """What one start of the search ends with (:func:`search`)."""

    seed: int
    best: Assessment
    feasible: bool
    generations: int
    stop: str                 # "stall", "tolerance" (scipy's tol) or "generations"
    history: list             # best feasible objective after each generation
    trials: int = 0           # designs assessed (screened or evaluated, reused included)
    screened: int = 0
    evaluated: int = 0        # expensive evaluations (reused included)
    evaluated_feasible: int = 0
    computed: int = 0         # expensive evaluations computed in this run
    wall_time: float = 0.0    # s
    initial_screened: int = 0  # candidates screened (only) for the initial population
    polished: int = 0         # designs assessed by the Nelder-Mead polish (design.optimise.polish)

    def record(self) -> dict:
        return {"seed": self.seed, "objective": self.best.objective, "feasible": self.feasible,
                "constraints": self.best.constraints(), "generations": self.generations,
                "stop": self.stop, "trials": self.trials, "screened": self.screened,
                "evaluated": self.evaluated, "evaluated_feasible": self.evaluated_feasible,
                "computed": self.computed, "wall_time_s": self.wall_time,
                "initial_screened": self.initial_screened, "polished": self.polished,
                "seconds_per_evaluation": self.wall_time / self.computed if self.computed
                else math.nan, "history": list(self.history), "z": list(self.best.z)}


class _Run:
    """The constraint and objective functions handed to scipy for one start."""

    def __init__(self, functions, observer, start: int):
        self.functions, self.observer, self.start = functions, observer, start
        self.names = (*functions.screen_names, *functions.expensive_names)
        self.cache: dict = {}
        self.generation = -1
        self.history: list = []
        self.best = math.inf
        self.counts = dict(trials=0, screened=0, evaluated=0, evaluated_feasible=0, computed=0)

    def vector(self, a: Assessment) -> np.ndarray:
        screen = [a.screen.get(n, -1.0) for n in self.functions.screen_names]
        if a.screened:
            rest = [math.inf] * (len(self.functions.expensive_names) + 1)
        else:
            rest = [a.expensive.get(n, -1.0) for n in self.functions.expensive_names]
            rest.append(-1.0 if math.isfinite(a.objective) else math.inf)
        return np.array([math.inf if math.isnan(v) else v for v in screen + rest])

    def constraint(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if x.ndim == 1:
            if self.generation < 0:          # scipy sizes the constraint (docstring)
                return np.zeros(len(self.names) + 1)
            return self.vector(self.assessments([x], log=False)[0])
        self.generation += 1
        found = self.assessments([x[:, s] for s in range(x.shape[1])], log=True)
        self.history.append(self.best)
        return np.column_stack([self.vector(a) for a in found])

    def objective(self, x) -> np.ndarray:
        x = np.atleast_2d(np.asarray(x, dtype=float))
        found = self.assessments([x[:, s] for s in range(x.shape[1])], log=False)
        return np.array([a.objective if math.isfinite(a.objective) else math.inf
                         for a in found])

    def assessments(self, columns, *, log: bool) -> list[Assessment]:
        keys = [tuple(float(v) for v in z) for z in columns]
        new = [k for k in dict.fromkeys(keys) if k not in self.cache]
        if new:
            points = np.array(new, dtype=float)
            batch = getattr(self.functions, "assess_many", None)
            found = batch(points) if batch else [assess(self.functions, z) for z in points]
            for key, a in zip(new, found):
                self.cache[key] = a
                self.counts["computed"] += int(not a.screened and not a.reused)
        out = []
        for key in keys:
            a = self.cache[key]
            if log and key not in new:
                a = Assessment(**{**a.__dict__, "reused": True})
            out.append(a)
        if log:
            self._count(out)
            if self.observer:
                self.observer(self.start, self.generation, out)
        return out

    def _count(self, found):
        for a in found:
            feasible = is_feasible(self.functions, a)
            self.counts["trials"] += 1
            self.counts["screened"] += int(a.screened)
            self.counts["evaluated"] += int(not a.screened)
            self.counts["evaluated_feasible"] += int(feasible)
            if feasible:
                self.best = min(self.best, a.objective)


def search(functions, *, seed: int, settings, x0=None, observer=None,
           start: int = 1) -> StartOutcome:
    """One start: differential evolution from ``seed`` (``settings``: population per
    variable, generations, tolerance, stall_generations, stall_tolerance, e.g. the
    problem's GlobalSearch). ``x0``: a unit-cube point put in the initial population.
    ``observer(start, generation, [Assessment])`` sees every generation's trials."""
    from scipy.optimize import NonlinearConstraint, differential_evolution

    run = _Run(functions, observer, start)
    stop = {"reason": "generations"}

    shares = []

    def callback(intermediate_result):
        energies = np.asarray(getattr(intermediate_result, "population_energies", [0.0]))
        shares.append(float(np.mean(np.isfinite(energies))))   # infeasible members: inf
        offset = len(run.history) - len(shares)   # history also holds the initial population
        if stalled_when_feasible(run.history[offset:], shares, settings.stall_generations,
                                 settings.stall_tolerance):
            stop["reason"] = "stall"
            return True
        return False

    begin = time.perf_counter()
    init, candidates = "latinhypercube", 0
    per_member = getattr(settings, "initial_screen", 0)
    if per_member > 0:
        members = max(5, settings.population * functions.dimension)
        init = screened_population(functions, members, per_member, seed)
        candidates = members * per_member
    constraint = NonlinearConstraint(run.constraint, -np.inf, 0.0)
    result = differential_evolution(
        run.objective, bounds=[(0.0, 1.0)] * functions.dimension, seed=seed,
        popsize=settings.population, maxiter=settings.generations, tol=settings.tolerance,
        polish=False, updating="deferred", vectorized=True, init=init,
        x0=None if x0 is None else np.clip(np.asarray(x0, dtype=float), 0.0, 1.0),
        constraints=(constraint,), callback=callback)
    if stop["reason"] != "stall" and result.nit < settings.generations:
        stop["reason"] = "tolerance"
    best = run.cache[tuple(float(v) for v in result.x)]
    polished = 0
    if getattr(settings, "polish_evaluations", 0) > 0:
        from .polish import polish
        best, polished = polish(functions, best, evaluations=settings.polish_evaluations,
                                observer=_polish_observer(run), start_index=start,
                                generation=int(result.nit))
    return StartOutcome(seed, best, is_feasible(functions, best), int(result.nit),
                        stop["reason"], run.history, wall_time=time.perf_counter() - begin,
                        initial_screened=candidates, polished=polished, **run.counts)


def _polish_observer(run):
    """The polish's assessments counted and passed on like a generation's."""
    def observe(start, generation, assessments):
        run._count(assessments)
        if run.observer:
            run.observer(start, generation, assessments)
    return observe


def screened_population(functions, members: int, per_member: int, seed: int) -> np.ndarray:
    """A feasible-first initial population: ``members * per_member`` Latin-hypercube points
    (scipy.stats.qmc, seeded), screened only (no expensive evaluation); the members are the
    screen-feasible points in sampling order, then the least violating ones (sum of
    max(0, g) over the screen constraints)."""
    from scipy.stats import qmc

    candidates = qmc.LatinHypercube(d=functions.dimension, rng=seed).random(members * per_member)
    batch = getattr(functions, "screen_many", None)
    screens = batch(candidates) if batch else [functions.screen(z) for z in candidates]
    violation = []
    for g in screens:
        values = [g.get(name, -1.0) for name in functions.screen_names]
        violation.append(sum(math.inf if not math.isfinite(v) else max(0.0, v)
                             for v in values))
    order = np.argsort(np.asarray(violation), kind="stable")
    return candidates[order[:members]]
