"""Multi-start feasible-first search: independent starts of
:func:`design.optimise.feasible_search.search` (one seed each, the same search functions,
so on the rig the same evaluator and compiled libraries), then the convergence summary of
:mod:`design.optimise.convergence` and the best design over all starts.

Best over the starts, by the feasibility rules: a feasible design with the lowest objective;
else an evaluated design with the least total violation; else a screened-out one with the
least total violation.
"""

from __future__ import annotations

import math

from .convergence import summarise
from .feasible_search import Assessment, is_feasible, search


_STOP_WORDS = {"stall": "stalled", "tolerance": "converged (scipy tol)",
               "generations": "reached the generation limit"}


def total_violation(functions, a: Assessment) -> float:
    """Sum of max(0, g) over the listed constraints (inf for a non-finite g)."""
    g = a.constraints()
    total = 0.0
    for name in (*functions.screen_names, *functions.expensive_names):
        value = g.get(name, -1.0)
        total += math.inf if not math.isfinite(value) else max(0.0, value)
    return total


def rank(functions, a: Assessment) -> tuple:
    """Sort key of the feasibility rules (module docstring)."""
    if is_feasible(functions, a):
        return (0, a.objective)
    return (2 if a.screened else 1, total_violation(functions, a))


def run_starts(functions, seeds, settings, *, x0=None, observer=None, progress=None):
    """One search per seed (``x0``, e.g. the baseline design, in the first start's initial
    population only: the other starts are independent of it). Returns (outcomes, convergence
    summary, best Assessment); ``settings``: the problem's GlobalSearch (population,
    generations, tolerance, stall_generations, stall_tolerance, agreement,
    active_tolerance)."""
    outcomes = []
    for k, seed in enumerate(seeds, start=1):
        outcome = search(functions, seed=int(seed), settings=settings,
                         x0=x0 if k == 1 else None, observer=observer, start=k)
        outcomes.append(outcome)
        if progress:
            progress(f"global search start {k}/{len(seeds)} (seed {seed}): "
                     f"{_STOP_WORDS[outcome.stop]} after {outcome.generations} generations, "
                     "best objective "
                     f"{outcome.best.objective:.6g}"
                     + ("" if outcome.feasible else " (infeasible)"))
    summary = summarise([o.record() for o in outcomes], settings.agreement,
                        settings.active_tolerance, getattr(functions, "constraint_scales", {}),
                        getattr(functions, "variable_names", None))
    best = min((o.best for o in outcomes), key=lambda a: rank(functions, a))
    return outcomes, summary, best
