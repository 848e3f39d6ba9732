"""Robust objectives: a design evaluated over a declared set of perturbations.

A problem file's ``[robust]`` table declares the perturbations and the statistic::

    [robust]
    statistic = "worst"            # or "quantile" (with quantile = 0.9)
    sampling = "grid"              # every combination of the perturbations' values, or
                                   # "sample": `samples` seeded draws (seed = 1)
    include_nominal = true         # the nominal design is a member of the statistic
    executor = "serial"            # or "processes" (design.sweep.run_sweep, `workers`)

    [[robust.perturbations]]       # a p entry: values replace the design's
    name = "controllers.augmented_pid.accelerometer.delay"
    lower = "0 ms"
    upper = "2 ms"
    points = 3                     # grid: 0, 1, 2 ms (default 2: the corners)

    [[robust.perturbations]]
    name = "tdb_clearance_tolerance"   # relative, on top of the design's clearance of every
    values = [-0.1, 0.1]               # TDB (tdb_clearance_tolerance.DE: the DE TDB only)

    [[robust.perturbations]]
    name = "tdb.DE.friction_dry"
    values = [0.2, 0.3]

    [[robust.perturbations]]       # the unbalance phase (rad; units accepted)
    name = "unbalances.disc.phase"
    values = ["0 deg", "120 deg", "240 deg"]

Each perturbation is a p entry of the built systems (``System.parameter_names``: e.g.
``tdb.DE.friction_dry``, ``unbalances.disc.phase``, ``controllers.C.accelerometer.delay``
with the accelerometer model) or ``tdb_clearance_tolerance[.NAME]``; its values are SI (or
quantities with units), ``values = [...]`` or ``lower``/``upper`` with ``points``. A member is
one dict {name: value}, passed to :meth:`Evaluator.evaluate(values, perturbation=member)
<design.optimise.evaluate.Evaluator.evaluate>`, which applies it after the design's own
overrides. Grid: the Cartesian product of the perturbations' values (first perturbation
slowest). Sample: for each member and perturbation, a uniform draw in [lower, upper] or a
uniform choice among ``values`` (numpy ``default_rng(seed)``, so reproducible).

Statistic, per objective term, per constraint and on the weighted total, over the members
(and the nominal with ``include_nominal``): ``worst`` = the maximum (every term is a cost,
every constraint g <= 0); ``quantile`` = numpy's quantile with method "higher" (a member's
value, the smallest with at least a fraction q of the members at or below it: no
interpolation, so a diverged member's inf is never mixed into a finite value).
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass

import numpy as np

from onboard.errors import InputError
from onboard.codegen.fields import OPTIONAL, Spec, bound, choice, declare, integer, specs_of

STATISTICS = ("worst", "quantile")
SAMPLINGS = ("grid", "sample")
EXECUTORS = ("serial", "processes")
_VALUE = Spec("base_si")


@dataclass(frozen=True)
class Perturbation:
    """One perturbed quantity: a p name (or ``tdb_clearance_tolerance[.NAME]``), its grid
    values (SI) and, for sampling, its range (lower, upper) or None (choose among values)."""

    name: str = declare(Spec("string", bound=bound(bool, "a p name or tdb_clearance_tolerance")))
    values: tuple = ()
    lower: float | None = declare(_VALUE.replace(default=OPTIONAL), python_default=None)
    upper: float | None = declare(_VALUE.replace(default=OPTIONAL), python_default=None)
    points: int = integer(default=2, minimum=2)


@dataclass(frozen=True)
class Robust:
    perturbations: tuple
    statistic: str = choice(STATISTICS, default="worst")
    quantile: float = declare(Spec("number", 0.9, bound(lambda q: 0 < q <= 1, "a fraction in (0, 1]")))
    sampling: str = choice(SAMPLINGS, default="grid")
    samples: int = integer(default=8, minimum=1)
    seed: int = integer(default=1, minimum=0)
    include_nominal: bool = declare(Spec("boolean", True))
    executor: str = choice(EXECUTORS, default="serial")
    workers: int = integer(default=2, minimum=1)

    @property
    def label(self) -> str:
        return "worst" if self.statistic == "worst" else f"quantile {self.quantile:g}"


def read_robust(reader, table) -> Robust:
    """``[robust]`` and its ``[[robust.perturbations]]`` (module docstring)."""
    if not isinstance(table, dict):
        raise reader.error("robust", table, "a [robust] table")
    v = reader.read(table, Robust, "robust", skip=("perturbations",))
    items = table.get("perturbations")
    if not isinstance(items, list) or not items or not all(isinstance(t, dict) for t in items):
        raise reader.error("robust.perturbations", items if items is not None else "<missing>",
                           "one or more [[robust.perturbations]] tables")
    out = []
    for k, t in enumerate(items):
        path = f"robust.perturbations.{k}"
        p = reader.read(t, Perturbation, path, skip=("values",))
        if p["name"] in {q.name for q in out}:
            raise reader.error(f"{path}.name", p["name"], "a perturbation not already listed")
        if "values" in t:
            raw = t["values"]
            if not isinstance(raw, list) or not raw or "lower" in t or "upper" in t:
                raise reader.error(f"{path}.values", raw,
                                   "a non-empty list of values (or lower and upper, not both)")
            p["values"] = tuple(float(reader.value(x, _VALUE, f"{path}.values")) for x in raw)
        elif "lower" in p and "upper" in p:
            if not p["upper"] >= p["lower"]:
                raise reader.error(f"{path}.upper", t["upper"], f"a value >= lower ({p['lower']})")
            p["values"] = tuple(float(x) for x in np.linspace(p["lower"], p["upper"], p["points"]))
        else:
            raise reader.error(f"{path}.values", "<missing>", "values = [...] or lower and upper")
        out.append(Perturbation(**p))
    return Robust(tuple(out), **v)


def members(robust: Robust) -> list[dict]:
    """The perturbation set: [{name: SI value}] (grid or seeded sample, module docstring)."""
    names = [p.name for p in robust.perturbations]
    if robust.sampling == "grid":
        return [dict(zip(names, combo))
                for combo in itertools.product(*(p.values for p in robust.perturbations))]
    rng = np.random.default_rng(robust.seed)
    out = []
    for _ in range(robust.samples):
        member = {}
        for p in robust.perturbations:
            if p.lower is not None and p.upper is not None:
                member[p.name] = float(rng.uniform(p.lower, p.upper))
            else:
                member[p.name] = float(p.values[int(rng.integers(len(p.values)))])
        out.append(member)
    return out


def _known(evaluator) -> set:
    names = set(evaluator.known)
    if evaluator.linear:
        names |= set(evaluator.linear["system"].parameter_names)
    return names


def _why_unknown(evaluator, name: str, known: set) -> str | None:
    from .evaluate import CLEARANCE_TOLERANCE
    if name == CLEARANCE_TOLERANCE and evaluator.tdbs:
        return None
    if name.startswith(CLEARANCE_TOLERANCE + "."):
        tdbs = [t.name for t in evaluator.tdbs]
        return None if name.split(".", 1)[1] in tdbs else \
            f"{CLEARANCE_TOLERANCE}.NAME with NAME a TDB ({', '.join(tdbs) or 'none'})"
    return None if name in known else \
        f"a parameter of the built systems (System.parameter_names) or {CLEARANCE_TOLERANCE}"


def check_perturbations(evaluator, robust: Robust) -> None:
    """Every declared perturbation names something the built systems read (one line)."""
    known = _known(evaluator)
    for k, p in enumerate(robust.perturbations):
        why = _why_unknown(evaluator, p.name, known)
        if why:
            raise InputError(evaluator.problem.file, f"robust.perturbations.{k}.name", p.name, why)


def check_perturbation(evaluator, perturbation: dict) -> None:
    """A perturbation given in Python: known names and finite numbers (one line)."""
    known = _known(evaluator)
    for name, value in perturbation.items():
        why = _why_unknown(evaluator, name, known)
        if why is None and not (isinstance(value, (int, float)) and math.isfinite(value)):
            why = "a finite number (SI)"
        if why:
            raise InputError(evaluator.problem.file, f"perturbation.{name}", value, why)


def statistic(values, robust: Robust) -> float:
    """worst (max) or the quantile (method "higher") of member values."""
    array = np.asarray(list(values), dtype=float)
    if robust.statistic == "worst":
        return float(np.max(array))
    return float(np.quantile(array, robust.quantile, method="higher"))


def _summary(result: dict) -> dict:
    return {key: result[key] for key in ("objective", "objectives", "constraints")}


def evaluate_robust(evaluator, values: dict) -> dict:
    """The nominal design and every member of the problem's robust set: the top level holds
    the robust statistic (what a search optimises), ``nominal`` and ``robust`` both figures
    side by side, ``robust["members"]`` each member's perturbation and result."""
    robust = evaluator.problem.robust
    start = time.perf_counter()
    nominal = evaluator.evaluate(values, robust=False)
    perturbations = members(robust)
    results = _run_members(evaluator, values, perturbations, robust)
    pool = results + ([nominal] if robust.include_nominal else [])
    robust_part = {"statistic": robust.label,
                   "objective": statistic((r["objective"] for r in pool), robust),
                   "objectives": {k: statistic((r["objectives"][k] for r in pool), robust)
                                  for k in nominal["objectives"]},
                   "constraints": {k: statistic((r["constraints"].get(k, math.inf) for r in pool), robust)
                                   for k in nominal["constraints"]},
                   "members": [dict(perturbation=p, **_summary(r), status=r.get("status"))
                               for p, r in zip(perturbations, results)]}
    return {"objective": robust_part["objective"], "objectives": dict(robust_part["objectives"]),
            "constraints": dict(robust_part["constraints"]), "details": nominal["details"],
            "status": nominal["status"], "nominal": _summary(nominal), "robust": robust_part,
            "wall_time": time.perf_counter() - start}


def _run_members(evaluator, values, perturbations, robust) -> list[dict]:
    if robust.executor == "serial" or len(perturbations) < 2:
        return [evaluator.evaluate(values, perturbation=p, robust=False) for p in perturbations]
    from onboard.design.sweep import run_sweep
    from .global_search import _EVALUATORS
    # this evaluator, inherited by the forked workers under its problem file's key (two
    # problems of one file, e.g. a sensor removed with dataclasses.replace, must not share
    # the first one built); the main process's entry is put back afterwards
    key = str(evaluator.problem.file)
    before = _EVALUATORS.get(key)
    _EVALUATORS[key] = evaluator
    try:
        data = run_sweep(member_point, samples={"member": np.arange(len(perturbations))},
                         fixed={"problem_file": key, "values": dict(values)},
                         scheduler="processes", workers=robust.workers, progress=False,
                         description="robust set", chunk_size=1)
    finally:
        if before is None:
            _EVALUATORS.pop(key, None)
        else:
            _EVALUATORS[key] = before
    out = []
    for j in range(len(perturbations)):
        row = {name: float(data[name].values[j]) for name in data.data_vars
               if name not in ("error", "done")}
        row = {k: math.inf if math.isnan(v) else v for k, v in row.items()}   # failed: inf
        out.append({"objective": row.get("objective", math.inf),
                    "objectives": {k[10:]: v for k, v in row.items() if k.startswith("objective.")},
                    "constraints": {k[2:]: v for k, v in row.items() if k.startswith("g.")}})
    return out


def member_point(problem_file: str, values: dict, member) -> dict:
    """Sweep point function: one member of the robust set of ``problem_file`` -> flat row."""
    from .global_search import evaluator_for
    ev = evaluator_for(problem_file)
    result = ev.evaluate(values, perturbation=members(ev.problem.robust)[int(member)], robust=False)
    out = {"objective": result["objective"]}
    out.update({f"objective.{k}": v for k, v in result["objectives"].items()})
    out.update({f"g.{k}": v for k, v in result["constraints"].items()})
    return out
