"""Derivative-free local polish of a start's best design: Nelder-Mead on the unit cube with
an extreme barrier (scipy ``minimize(method="Nelder-Mead", bounds=...)``).

Differential evolution ends near the best feasible design but, with the optimum on a
constraint boundary (on the rig: the ISO 14839-3 |S| bound) and a narrow feasible region, its
last generations improve slowly. The polish starts a simplex of edge ``step`` (unit-cube
units) at the start's best and minimises

    m(z) = objective(z)              if z is feasible (screen and expensive constraints)
    m(z) = BARRIER + total violation otherwise (screened-out designs: the screen violation)

through :func:`design.optimise.feasible_search.assess`, so an infeasible vertex is never
preferred to a feasible one and a screened-out vertex costs only its linear screen (no
transient). Budget: ``evaluations`` assessed designs (scipy's ``maxfev``); every assessed
design goes to the ``observer`` like a generation of the search. The result is the best
feasible design met (never worse than the start). Nelder-Mead needs no gradient and no
smoothness beyond continuity almost everywhere, which suits peak loads that jump when a
contact appears or vanishes.
"""

from __future__ import annotations

import math

import numpy as np

from .feasible_search import assess, is_feasible

#: merit offset of an infeasible design (the objectives of feasible designs are O(1))
BARRIER = 1e6


def polish(functions, start, *, evaluations: int, step: float = 0.05, observer=None,
           start_index: int = 1, generation: int = 0):
    """(best feasible Assessment, number of designs assessed) from ``start`` (a feasible
    Assessment; returned unchanged when it is not feasible or ``evaluations`` < 1)."""
    from scipy.optimize import minimize

    if evaluations < 1 or not is_feasible(functions, start):
        return start, 0
    best = {"a": start}
    count = {"n": 0}

    def merit(z):
        z = np.clip(np.asarray(z, dtype=float), 0.0, 1.0)
        a = assess(functions, z)
        count["n"] += 1
        if observer:
            observer(start_index, generation + count["n"], [a])
        if is_feasible(functions, a):
            if a.objective < best["a"].objective:
                best["a"] = a
            return a.objective
        return BARRIER + _violation(functions, a)

    z0 = np.asarray(start.z, dtype=float)
    simplex = [z0] + [np.clip(z0 + step * e, 0.0, 1.0) if z0[k] + step <= 1.0
                      else np.clip(z0 - step * e, 0.0, 1.0)
                      for k, e in enumerate(np.eye(len(z0)))]
    minimize(merit, z0, method="Nelder-Mead", bounds=[(0.0, 1.0)] * len(z0),
             options={"maxfev": int(evaluations), "initial_simplex": np.array(simplex),
                      "xatol": 1e-4, "fatol": 1e-5})
    return best["a"], count["n"]


def _violation(functions, a) -> float:
    g = a.constraints()
    total = 0.0
    for name in (*functions.screen_names, *functions.expensive_names):
        value = g.get(name, -1.0)
        total += 1e3 if not math.isfinite(value) else max(0.0, value)
    return total
