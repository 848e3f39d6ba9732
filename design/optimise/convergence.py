"""Convergence evidence of a multi-start global search: the stall criterion that ends a
start, and the summary that says whether the starts establish an optimum.

Stall (:func:`stalled`): with ``history[k]`` the best feasible objective after generation k
(k = 0: the initial population; ``inf`` while no feasible design is known), a start stops
after generation k when k >= N and

    history[k - N] - history[k] <= tol * |history[k - N]|

(no relative improvement above ``tol`` over the last N generations; N =
``stall_generations``, tol = ``stall_tolerance`` of the problem's [global_search] table,
N = 0 switches it off). A start that has no feasible design never stalls: it runs to its
generation limit.

Verdict (:func:`summarise`): **"optimum established"** only when there are at least two
starts, every start's best design is feasible and the spread of their best objectives

    spread = (max - min) / |min|        (0 when max = min, inf when min = 0 < max)

is at most ``agreement`` (default 0.1 = 10 %); otherwise **"best found"**, with the reasons
listed in ``missing``. A constraint is reported active at a start's best design when
|g / scale| < ``active_tolerance`` (g is a ratio to its bound minus 1, scale 1, so 0.01 is
1 % of the bound; a g in other units brings its scale, e.g. the damping constraint
zeta_min - zeta with scale zeta_min: ``constraint_scales`` of the search functions). A
variable is reported at a bound when its unit-cube coordinate is within
``active_tolerance`` of 0 or 1 (the box bounds are constraints too).
"""

from __future__ import annotations

import math

ESTABLISHED = "optimum established"
BEST_FOUND = "best found"


def stalled(history, generations: int, tolerance: float) -> bool:
    """Whether the best feasible objective ``history`` (one value per generation, the
    initial population first) has stalled (module docstring)."""
    if generations <= 0 or len(history) <= generations:
        return False
    old, new = history[-1 - generations], history[-1]
    if not (math.isfinite(old) and math.isfinite(new)):
        return False
    return old - new <= tolerance * abs(old)


def stalled_when_feasible(history, feasible_shares, generations: int, tolerance: float,
                          share: float = 0.5) -> bool:
    """:func:`stalled` with the clock started at the first generation whose population is at
    least ``share`` feasible (``feasible_shares[k]``: feasible fraction of the population
    after generation k, aligned with ``history``): while the search is still moving the
    population into a narrow feasible region (cheap, screened generations), an unchanged best
    feasible objective is not a stall."""
    for k, value in enumerate(feasible_shares):
        if value >= share:
            return stalled(history[k:], generations, tolerance)
    return False


def spread(values) -> float:
    """(max - min) / |min| of the best objectives (module docstring)."""
    values = [float(v) for v in values]
    if not values or not all(math.isfinite(v) for v in values):
        return math.inf
    low, high = min(values), max(values)
    if high == low:
        return 0.0
    return (high - low) / abs(low) if low != 0 else math.inf


def active_constraints(constraints: dict, tolerance: float, scales=None) -> list[str]:
    """Names of the constraints with |g / scale| < tolerance (``scales`` {name: scale},
    default 1: for a g that is not already a ratio to its bound, e.g. the damping
    constraint zeta_min - zeta, scale zeta_min)."""
    scales = scales or {}
    return sorted(name for name, g in constraints.items()
                  if math.isfinite(g) and abs(g / scales.get(name, 1.0)) < tolerance)


def at_bounds(z, names, tolerance: float) -> list[str]:
    """Names of the variables within ``tolerance`` of a bound of the unit cube."""
    return [name for name, value in zip(names, z) if value < tolerance or value > 1 - tolerance]


def summarise(starts: list[dict], agreement: float, active_tolerance: float,
              scales=None, variable_names=None) -> dict:
    """The convergence summary of the starts (each a dict with ``seed``, ``objective``,
    ``feasible``, ``constraints`` of its best design, ``generations``, ``stop`` and the
    evaluation counts): the best objective per start, their spread, the active constraints
    at each best, and the verdict (module docstring)."""
    missing = []
    if len(starts) < 2:
        missing.append(f"{len(starts)} start: no second start to agree with "
                       "(--starts 3 or --seeds 1,2,3)")
    infeasible = [s["seed"] for s in starts if not s["feasible"]]
    if infeasible:
        missing.append("no feasible best design in the start(s) of seed "
                       + ", ".join(str(seed) for seed in infeasible))
    feasible_objectives = [s["objective"] for s in starts if s["feasible"]]
    value = spread(feasible_objectives) if len(feasible_objectives) == len(starts) else math.inf
    if len(starts) >= 2 and not infeasible and not value <= agreement:
        missing.append(f"the starts' best objectives spread by {value:.3g} "
                       f"(more than the agreement {agreement:.3g})")
    limited = [s["seed"] for s in starts if s["stop"] == "generations"]
    notes = []
    if limited:
        notes.append("the start(s) of seed " + ", ".join(str(seed) for seed in limited)
                     + " ended at the generation limit, not stalled")
    per_start = [dict(s, active=active_constraints(s["constraints"], active_tolerance, scales))
                 for s in starts]
    for s in per_start:
        names = variable_names or [f"z{k}" for k in range(len(s.get("z", ())))]
        s["at_bounds"] = at_bounds(s.get("z", ()), names, active_tolerance)
    evaluated = sum(s["evaluated"] for s in starts)
    feasible_evaluated = sum(s["evaluated_feasible"] for s in starts)
    return {"verdict": BEST_FOUND if missing else ESTABLISHED, "missing": missing,
            "notes": notes, "spread": value, "agreement": agreement,
            "active_tolerance": active_tolerance, "starts": per_start,
            "best_objectives": [s["objective"] for s in starts],
            "trials": sum(s["trials"] for s in starts),
            "screened": sum(s["screened"] for s in starts),
            "initial_screened": sum(s.get("initial_screened", 0) for s in starts),
            "evaluated": evaluated, "evaluated_feasible": feasible_evaluated,
            "feasible_share": feasible_evaluated / evaluated if evaluated else math.nan}
