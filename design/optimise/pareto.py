"""Multi-objective answers of a design problem (issue 11, item 7): the Pareto front of the
peak TDB contact load against the ISO 14839-3 sensitivity peak, and the clearance-ratio
trade-off between the drop at rest and the shocks.

**Front.** Both objectives are minimised: the load L = max over the chosen
``peak_contact_load`` objectives (N, e.g. the DE and NDE peaks of the shock case over its
window) and the sensitivity peak S = max over action lines, frequencies and speeds of
|S_j(j w)| (-, :meth:`Evaluator.linear_constraints`, details ``sensitivity_peak``). The
other constraints of the problem stay constraints (those ``Constraints.enforced`` keeps);
the problem's own zone bound on |S| is replaced by a cap S <= ``sensitivity_cap`` (default
4: the ISO 14839-3 zone B/C boundary), so that the front shows what the zone-A bound costs.
A design is *feasible* when every such g <= 0, S <= cap and L is finite; the front is the
non-dominated set (:func:`nondominated`) of the feasible designs evaluated.

Method: NSGA-II (pymoo, Deb et al. 2002) with Deb's constrained domination (a feasible
design beats an infeasible one; two infeasible ones compare by total violation): one
population per generation, evaluated as one :func:`design.sweep.run_sweep`, so the
population runs in parallel on the sweep's executor; the committed design is a member of
the first population. Chosen over an epsilon-constraint scan (one constrained single-
objective search per level s_k, each needing its own feasible-first search of tens of
evaluations) because one run gives the whole front, every evaluation counts for every part
of it, and the linear screen below is cheap. The front of an existing evaluation log
(``iterations.csv`` of ``onboard tune``) is the cheap first answer (:func:`log_table`).

Screening: the linear constraints (0.02 s on the rig) are computed first; a design whose
damping constraint or sensitivity cap is violated is not simulated (its loads are NaN, it
is infeasible by its linear violation).

**Clearance trade-off** (:func:`clearance_tradeoff`): for given controllers, the peak
normal load per TDB of the drop at rest and of the shock case against the TDB clearance
ratio r (clearance = r g0 on every TDB, :data:`problem.CLEARANCE_RATIO`), one sweep.

Everything goes through :meth:`Evaluator.evaluate`, :meth:`Evaluator.linear_constraints`
and :func:`design.sweep.run_sweep`; the Evaluator's load-case start and windows are used as
they are.
"""

from __future__ import annotations

import csv
import dataclasses
import math
import time
from pathlib import Path

import numpy as np

from .problem import CLEARANCE_RATIO, SECTION_PREFIX, Objective, Problem, is_clearance_ratio

#: ISO 14839-3 zone boundaries of the sensitivity peak (A/B, B/C, C/D)
ZONE_LIMITS = (3.0, 4.0, 5.0)
SENSITIVITY = "sensitivity_peak"
DAMPING = "min_damping_ratio"
LOAD = "peak_load"


# ---------------------------------------------------------------------------------- dominance
def nondominated(points) -> np.ndarray:
    """Boolean mask of the non-dominated rows of ``points`` (n x m, every column minimised).

    Row q dominates row p when q <= p in every column and q < p in one. Rows with a
    non-finite entry are never on the front (and dominate nothing). Equal rows do not
    dominate each other: both are kept. Method: rows in lexicographic order (a dominating
    row precedes the rows it dominates), each compared with the front kept so far
    (dominance is transitive, so a row dominated by a dropped row is dominated by a kept
    one): O(n f) for a front of f rows."""
    values = np.asarray(points, dtype=float)
    if values.ndim != 2:
        raise ValueError("nondominated: points must be a 2-D array (designs x objectives)")
    mask = np.zeros(len(values), dtype=bool)
    finite = np.flatnonzero(np.all(np.isfinite(values), axis=1))
    order = finite[np.lexsort(values[finite].T[::-1])]
    front: list[int] = []
    for i in order:
        p = values[i]
        if front:
            kept = values[front]
            if np.any(np.all(kept <= p, axis=1) & np.any(kept < p, axis=1)):
                continue
        front.append(int(i))
    mask[front] = True
    return mask


# ---------------------------------------------------------------------------------- problems
def _tdb_names(problem: Problem) -> list[str]:
    from onboard.codegen.model.load import load_model
    from onboard.codegen.tdb.config import parse_tdbs
    model = load_model(problem.model)
    return [t.name for t in parse_tdbs(model.tdb_tables, model.file)] if model.tdb_tables else []


def _load_objective(problem: Problem, case: str, tdb: str) -> Objective:
    """A peak-contact-load objective on TDB ``tdb`` of load case ``case`` (weight 1, 100 N):
    a copy of one of the problem's own when it has one (keeps any field added later)."""
    for obj in problem.objectives:
        if obj.kind == "peak_contact_load":
            return dataclasses.replace(obj, load_case=case, target=tdb, weight=1.0, reference=100.0)
    return Objective(kind="peak_contact_load", load_case=case, target=tdb, weight=1.0,
                     reference=100.0)


def load_problem_for(problem: Problem, load_cases, *, variables=None,
                     keep_section: bool = False) -> Problem:
    """The problem reduced to ``load_cases`` (names) with a peak-load objective per TDB in
    each, and to ``variables`` (names; default all). ``keep_section`` False drops the
    coupled-mode section (``tdb_mode_damping``) unless a variable names it."""
    cases = tuple(c for c in problem.load_cases if c.name in load_cases)
    missing = set(load_cases) - {c.name for c in cases}
    if missing:
        from onboard.errors import InputError
        raise InputError(problem.file, "load_cases", sorted(missing),
                         f"load cases of the problem ({', '.join(c.name for c in problem.load_cases)})")
    chosen = tuple(v for v in problem.variables if variables is None or v.name in variables)
    objectives = tuple(_load_objective(problem, c.name, tdb) for c in cases
                       for tdb in _tdb_names(problem))
    section = problem.tdb_mode_damping
    if not keep_section and not any(v.name.startswith(SECTION_PREFIX) for v in chosen):
        section = None
    initial = {k: v for k, v in problem.initial.items() if k in {x.name for x in chosen}}
    return dataclasses.replace(problem, load_cases=cases, variables=chosen,
                               objectives=objectives, tdb_mode_damping=section, initial=initial)


def load_labels(problem: Problem, load_case: str | None = None) -> list[str]:
    """Labels of the problem's peak-contact-load objectives (on ``load_case`` if given)."""
    return [o.label for o in problem.objectives if o.kind == "peak_contact_load"
            and (load_case is None or o.load_case == load_case)]


def committed_values(evaluator) -> dict:
    """The committed design (the model file's) in the problem's variables: model-file
    parameters, the system's defaults, the TDB clearance ratios (the mean for the one
    ratio of all TDBs, the TDB's own for ``tdb_clearance_ratio.NAME``), the neutral section
    (gain 1, phase 0, its fixed centre and width). The problem's [initial] values are not
    used: they are a start, not the committed design."""
    model = evaluator.model
    parameters = model.parameters()
    system = next(iter(evaluator.cases.values())).system
    values = {}
    ratios = {t.name: t.values["clearance"] / evaluator.air_gap[t.name] for t in evaluator.tdbs}
    for v in evaluator.problem.variables:
        if v.name == CLEARANCE_RATIO:
            values[v.name] = float(np.mean(list(ratios.values())))
        elif is_clearance_ratio(v.name):                  # tdb_clearance_ratio.NAME
            values[v.name] = float(ratios[v.name.removeprefix(CLEARANCE_RATIO + ".")])
        elif v.name.startswith(SECTION_PREFIX):
            field_name = v.name.removeprefix(SECTION_PREFIX)
            neutral = {"gain": 1.0, "phase": 0.0}
            values[v.name] = neutral.get(field_name, evaluator.section["fixed"].get(field_name))
        elif v.name in parameters:
            values[v.name] = float(parameters[v.name])
        else:
            values[v.name] = float(system.parameter_defaults[system.parameter_names.index(v.name)])
    return values


# ---------------------------------------------------------------------------------- evaluation
_EVALUATORS: dict = {}


def register(evaluator) -> None:
    """Make ``evaluator`` the one :func:`evaluate_design` uses for its problem in this
    process (and in the local workers forked from it)."""
    _EVALUATORS[(repr(evaluator.problem), evaluator.linear is not None)] = evaluator


def _evaluator(problem: Problem, linear: bool):
    key = (repr(problem), linear)
    if key not in _EVALUATORS:                 # a Dask worker, or a spawned process
        from .evaluate import Evaluator
        _EVALUATORS[key] = Evaluator(problem, linear=linear)
    return _EVALUATORS[key]


def front_feasible(constraints: dict, enforced, sensitivity: float, cap: float) -> float:
    """Total violation (>= 0; 0 = feasible) of a design for the front: the enforced
    constraints except the problem's sensitivity bound, plus max(0, S / cap - 1); a
    non-finite g or S counts as inf. Unknown (NaN) transient constraints of a screened
    design are left out (the linear violation already makes it infeasible)."""
    total = 0.0
    for name, g in constraints.items():
        if name == SENSITIVITY or not enforced(name) or (isinstance(g, float) and math.isnan(g)):
            continue
        total += math.inf if not math.isfinite(g) else max(0.0, g)
    total += math.inf if not math.isfinite(sensitivity) else max(0.0, sensitivity / cap - 1.0)
    return total


def _flatten(objectives, constraints, details, labels, names, cap, enforced,
             screened_out: bool) -> dict:
    """The flat row of :func:`evaluate_design` from an evaluation's parts."""
    sensitivity = float(details.get(SENSITIVITY, math.inf))
    row = {f"load.{k}": float(objectives.get(k, math.nan)) for k in labels}
    loads = [row[f"load.{k}"] for k in labels]
    row["load"] = max(loads) if loads and not screened_out else math.nan
    row[SENSITIVITY] = sensitivity
    row[DAMPING] = float(details.get(DAMPING, math.nan))
    row.update({f"g.{k}": float(constraints.get(k, math.nan)) for k in names})
    row["violation"] = front_feasible({k: row[f"g.{k}"] for k in names}, enforced,
                                      sensitivity, cap)
    if not screened_out and not math.isfinite(row["load"]):
        row["violation"] = math.inf                  # a diverged or failed load case
    row["transient"] = 0.0 if screened_out else 1.0
    return row


def evaluate_design(problem: Problem, labels, constraint_names, cap: float,
                    screen: bool = True, **values) -> dict:
    """Sweep point function: one design ``values`` (physical) -> flat dict of numbers:
    ``load.<label>`` (N), ``load`` (max of them), ``sensitivity_peak``, ``min_damping_ratio``,
    ``g.<name>`` for ``constraint_names``, ``violation`` (:func:`front_feasible`),
    ``transient`` (1 if the load cases ran), ``wall_time`` (s)."""
    start = time.perf_counter()
    ev = _evaluator(problem, True)
    enforced = problem.constraints.enforced
    g_linear, details = ev.linear_constraints(values)
    sensitivity = float(details.get(SENSITIVITY, math.inf))
    screened_out = screen and (front_feasible(
        {k: v for k, v in g_linear.items() if k != SENSITIVITY}, enforced, sensitivity, cap) > 0)
    if screened_out:
        objectives, constraints = {}, dict(g_linear)
    else:
        result = ev.evaluate(values)
        objectives, constraints, details = result["objectives"], result["constraints"], result["details"]
    row = _flatten(objectives, constraints, details, labels, constraint_names, cap, enforced,
                   screened_out)
    row["wall_time"] = time.perf_counter() - start
    return row


def _sweep_rows(problem, points: list[dict], fixed: dict, scheduler, workers, description):
    """Evaluate ``points`` ({variable: value}) with :func:`evaluate_design` in one sweep;
    a failed point becomes a row of NaN with infinite violation."""
    from onboard.design.sweep import run_sweep
    names = [v.name for v in problem.variables]
    samples = {f"x{k}": np.array([p[n] for p in points]) for k, n in enumerate(names)}
    data = run_sweep(_evaluate_unit, samples=samples, fixed=dict(fixed, names=tuple(names)),
                     scheduler=scheduler, workers=workers, progress=False,
                     description=description)
    outputs = [k for k in data.data_vars if k not in ("error", "done")]
    rows = []
    for j, point in enumerate(points):
        row = {f"x.{n}": float(point[n]) for n in names}
        row.update({k: float(data[k].values[j]) for k in outputs})
        if str(data["error"].values[j]):
            row["violation"] = math.inf
            row["error"] = str(data["error"].values[j])
        rows.append(row)
    return rows


def _evaluate_unit(names, **kwargs) -> dict:
    """Sweep adapter: columns x0, x1, ... -> :func:`evaluate_design` keyword values."""
    values = {n: kwargs.pop(f"x{k}") for k, n in enumerate(names)}
    return evaluate_design(**kwargs, **values)


# ---------------------------------------------------------------------------------- NSGA-II
def nsga2(evaluate_population, n_variables: int, n_constraints: int, *, population: int,
          generations: int, seed: int, initial=None):
    """NSGA-II (pymoo) on the unit cube, ask/tell: ``evaluate_population(X)`` gets a
    population (rows in [0, 1]^n) and returns (F, G) of shapes (rows, 2) and (rows,
    n_constraints), G <= 0 feasible. ``initial``: rows of the first population (the rest
    Latin-hypercube, seeded). Returns every evaluated (X, F, G) in evaluation order and
    the generation of each row."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.evaluator import Evaluator as PymooEvaluator
    from pymoo.core.problem import Problem as PymooProblem
    from pymoo.problems.static import StaticProblem
    from scipy.stats import qmc

    first = qmc.LatinHypercube(d=n_variables, seed=seed).random(population)
    if initial is not None:
        rows = np.clip(np.atleast_2d(np.asarray(initial, dtype=float)), 0.0, 1.0)
        first[:len(rows)] = rows[:population]
    space = PymooProblem(n_var=n_variables, n_obj=2, n_ieq_constr=n_constraints, xl=0.0, xu=1.0)
    algorithm = NSGA2(pop_size=population, sampling=first, eliminate_duplicates=True)
    algorithm.setup(space, termination=("n_gen", generations), seed=seed, verbose=False)
    X_all, F_all, G_all, generation = [], [], [], []
    k = 0
    while algorithm.has_next():
        pop = algorithm.ask()
        X = pop.get("X")
        F, G = evaluate_population(X)
        F = np.where(np.isfinite(F), F, 1e12)
        G = np.where(np.isfinite(G), G, 1e12)
        PymooEvaluator().eval(StaticProblem(space, F=F, G=G), pop)
        algorithm.tell(infills=pop)
        X_all.append(X)
        F_all.append(F)
        G_all.append(G)
        generation += [k] * len(X)
        k += 1
    return np.vstack(X_all), np.vstack(F_all), np.vstack(G_all), np.asarray(generation)


def _nsga2_rows(evaluator, labels, names, cap, *, population, generations, seed, committed,
                scheduler, workers) -> list[dict]:
    """Run :func:`nsga2` on the evaluator's problem, every population one sweep."""
    problem = evaluator.problem
    rows: list[dict] = []
    fixed = {"problem": problem, "labels": tuple(labels), "constraint_names": tuple(names),
             "cap": cap}

    def evaluate_population(X):
        points = [problem.physical(x) for x in X]
        batch = _sweep_rows(problem, points, fixed, scheduler, workers, "pareto NSGA-II")
        rows.extend(batch)
        F = np.array([[r["load"], r[SENSITIVITY]] for r in batch])
        G = np.array([[r["violation"] if math.isfinite(r["violation"]) else 1e12] for r in batch])
        F[~np.isfinite(F)] = 1e12
        return F, G

    _, _, _, generation = nsga2(evaluate_population, len(problem.variables), 1,
                                population=population, generations=generations, seed=seed,
                                initial=[problem.unit(committed)])
    for row, k in zip(rows, generation):
        row.update(source="nsga2", generation=int(k))
    return rows


# ---------------------------------------------------------------------------------- log rows
def log_table(log_rows, problem: Problem, labels, cap: float) -> list[dict]:
    """Rows of an evaluation log (:class:`IterationLog` rows or the dicts of csv.DictReader
    on ``iterations.csv``) in the front's terms. The sensitivity peak is recovered from
    ``g.sensitivity_peak`` = S / S_max - 1 (:func:`constraints.sensitivity_constraint`), so
    S = S_max (1 + g); a row without it or without the load columns is left out."""
    s_max = problem.constraints.max_sensitivity
    out = []
    for raw in log_rows:
        try:
            row = {k: float(v) for k, v in raw.items() if k.startswith(("x.", "objective.", "g."))}
        except (TypeError, ValueError):
            continue                                   # a truncated line
        if f"g.{SENSITIVITY}" not in row or s_max is None or \
                not all(f"objective.{k}" in row for k in labels):
            continue
        sensitivity = s_max * (1.0 + row[f"g.{SENSITIVITY}"])
        constraints = {k[2:]: v for k, v in row.items() if k.startswith("g.")}
        entry = {k: v for k, v in row.items() if k.startswith("x.")}
        entry.update({f"load.{k}": row[f"objective.{k}"] for k in labels})
        entry["load"] = max(row[f"objective.{k}"] for k in labels)
        entry[SENSITIVITY] = sensitivity
        entry.update({f"g.{k}": v for k, v in constraints.items()})
        entry["violation"] = front_feasible(constraints, problem.constraints.enforced,
                                            sensitivity, cap)
        entry.update(source=f"log:{raw.get('solver', '')}", generation=-1, transient=1.0)
        out.append(entry)
    return out


def read_log(path) -> list[dict]:
    """The rows of an ``iterations.csv`` (csv.DictReader dicts)."""
    with Path(path).open(newline="") as handle:
        return list(csv.DictReader(handle))


# ---------------------------------------------------------------------------------- the front
def mark_front(rows: list[dict]) -> np.ndarray:
    """Set ``feasible`` and ``on_front`` of every row (front of the feasible rows on
    (load, sensitivity_peak)); returns the mask of the front."""
    feasible = np.array([r["violation"] == 0.0 and math.isfinite(r["load"]) for r in rows],
                        dtype=bool)
    points = np.array([[r["load"], r[SENSITIVITY]] for r in rows], dtype=float).reshape(-1, 2)
    points[~feasible] = np.nan
    front = nondominated(points) if len(rows) else np.zeros(0, dtype=bool)
    for r, f, ok in zip(rows, front, feasible):
        r["feasible"], r["on_front"] = int(ok), int(f)
    return front


def choose(rows: list[dict], max_sensitivity: float) -> dict | None:
    """The front member of least load with S <= ``max_sensitivity`` (None if none)."""
    fits = [r for r in rows if r.get("on_front") and r[SENSITIVITY] <= max_sensitivity]
    return min(fits, key=lambda r: r["load"]) if fits else None


def _row_of(evaluator, values, labels, cap, source, names=None) -> dict:
    """A design evaluated in full in this process (no screening), as a front row (its
    constraints ``names``, default all of the evaluation's)."""
    start = time.perf_counter()
    result = evaluator.evaluate(values)
    names = sorted(result["constraints"]) if names is None else names
    row = {f"x.{k}": float(v) for k, v in values.items()}
    row.update(_flatten(result["objectives"], result["constraints"], result["details"], labels,
                        names, cap, evaluator.problem.constraints.enforced, False))
    row.update(wall_time=time.perf_counter() - start, source=source, generation=-1)
    return row


def pareto_front(evaluator, log_rows=None, *, load_case: str | None = None, labels=None,
                 sensitivity_cap: float = ZONE_LIMITS[1], method: str = "nsga2",
                 population: int = 16, generations: int = 8, seed: int = 1,
                 committed: dict | None = None, chosen: dict | None = None,
                 scheduler=None, workers: int | None = 2, out_dir=None,
                 plot: bool = True, title: str | None = None) -> dict:
    """The front of peak load vs peak |S| (module docstring).

    evaluator : :class:`Evaluator` with the linear analysis (its problem's variables span
        the design space; :func:`load_problem_for` makes a cheaper one)
    log_rows : rows of an evaluation log (:func:`read_log`), added as source ``log:*``
    load_case / labels : the peak-contact-load objectives whose max is the load (default:
        all of ``load_case``'s, or of the problem)
    method : "nsga2" (run the search) or "log" (the log rows only)
    committed : the committed design (default :func:`committed_values`); chosen : a design
        to mark (default :func:`choose` with the problem's |S| bound, or zone A)
    out_dir : writes pareto_front.csv, pareto_front.nc and pareto_load_sensitivity.png
        (``title`` on the figure; default: the load objectives, windows and speeds)
    Returns {"rows", "front", "committed", "chosen", "evaluations", "transient_runs",
    "wall_time_s", "paths"}."""
    start = time.perf_counter()
    problem = evaluator.problem
    labels = list(labels or load_labels(problem, load_case))
    if not labels or evaluator.linear is None:
        from onboard.errors import InputError
        raise InputError(problem.file, "objectives", labels,
                         "peak_contact_load objectives and an Evaluator with linear=True")
    if problem.constraints.max_sensitivity is None:
        from onboard.errors import InputError
        raise InputError(problem.file, "constraints.max_sensitivity", False,
                         "a sensitivity bound (the front needs the |S| peak computed)")
    register(evaluator)
    committed = dict(committed or committed_values(evaluator))
    base = _row_of(evaluator, committed, labels, sensitivity_cap, "committed")
    names = sorted(k[2:] for k in base if k.startswith("g."))
    rows = [base]
    if log_rows:
        rows += log_table(log_rows, problem, labels, sensitivity_cap)
    if method == "nsga2":
        rows += _nsga2_rows(evaluator, labels, names, sensitivity_cap, population=population,
                            generations=generations, seed=seed, committed=committed,
                            scheduler=scheduler, workers=workers)
    elif method != "log":
        raise ValueError(f"pareto_front: method {method!r}, expected 'nsga2' or 'log'")
    mark_front(rows)
    bound = problem.constraints.max_sensitivity or ZONE_LIMITS[0]
    chosen_row = choose(rows, bound) if chosen is None else \
        _row_of(evaluator, chosen, labels, sensitivity_cap, "chosen", names)
    if chosen is not None:
        chosen_row["feasible"] = int(chosen_row["violation"] == 0.0)
        chosen_row["on_front"] = 0           # not a member of the searched set
    out = {"rows": rows, "front": sorted((r for r in rows if r["on_front"]),
                                         key=lambda r: r[SENSITIVITY]),
           "committed": base, "chosen": chosen_row, "labels": labels,
           "sensitivity_cap": sensitivity_cap, "sensitivity_bound": bound,
           "evaluations": sum(1 for r in rows if r["source"] in ("nsga2", "committed")),
           "transient_runs": int(sum(r.get("transient", 0) for r in rows
                                     if r["source"] in ("nsga2", "committed"))),
           "wall_time_s": time.perf_counter() - start, "paths": {}}
    if out_dir is not None:
        out["paths"] = write_front(out, evaluator, out_dir, plot=plot,
                                   title=title or describe(problem, labels))
    return out


def window_text(problem: Problem, case: str) -> str:
    """'window t0 - t1 s' of a load case, or 'N windows in t0 - t1 s'."""
    load_case = problem.load_case(case)
    t0, t1 = load_case.window
    count = len(load_case.windows)
    return f"window {t0:g} - {t1:g} s" if count == 1 else f"{count} windows in {t0:g} - {t1:g} s"


def describe(problem: Problem, labels) -> str:
    """One line of the front's assumptions: load objectives and their windows, speed grid."""
    cases = dict.fromkeys(label.split(".")[1] for label in labels)
    windows = ", ".join(f"'{c}' ({window_text(problem, c)})" for c in cases)
    tdbs = "/".join(label.split(".", 2)[2] for label in labels)
    speeds = [s * 60 / (2 * math.pi) for s in problem.constraints.speeds]
    return (f"load: max of the {tdbs} peaks of {windows}; |S|: {len(speeds)} speeds "
            f"{min(speeds):.0f} - {max(speeds):.0f} rpm; {len(problem.variables)} variables")


# ---------------------------------------------------------------------------------- writing
def _column_attrs(name: str, units: dict) -> dict:
    """(units, long_name) of a column of the front's table."""
    if name.startswith("x."):
        return {"units": "1" if name[2:] == CLEARANCE_RATIO else units.get(name[2:], "1"),
                "long_name": f"design variable {name[2:]}"}
    if name.startswith("load."):
        return {"units": "N", "long_name": f"peak TDB normal load, objective {name[5:]} (its window)"}
    if name.startswith("g."):
        return {"units": "1", "long_name": f"constraint {name[2:]} (g <= 0 satisfied)"}
    known = {
        "load": ("N", "peak TDB normal load: max of the load objectives"),
        SENSITIVITY: ("1", "ISO 14839-3 sensitivity peak: max |S| over lines, frequencies, speeds"),
        DAMPING: ("1", "least closed-loop damping ratio over the speed grid"),
        "violation": ("1", "total constraint violation for the front (0 = feasible)"),
        "transient": ("1", "1 if the load cases were simulated, 0 if screened out by the linear constraints"),
        "wall_time": ("s", "wall time of the evaluation"),
        "generation": ("1", "NSGA-II generation (-1: not from the search)"),
        "feasible": ("1", "1 if feasible for the front"),
        "on_front": ("1", "1 if on the Pareto front (non-dominated among the feasible)"),
    }
    unit, text = known.get(name, ("1", name))
    return {"units": unit, "long_name": text}


def write_front(out: dict, evaluator, out_dir, plot: bool = True, title: str | None = None) -> dict:
    """pareto_front.csv (one row per design, the committed design first), pareto_front.nc
    (the same, dim ``design``, with units and long names) and the figure."""
    import xarray as xr
    folder = Path(out_dir)
    folder.mkdir(parents=True, exist_ok=True)
    rows = out["rows"] + ([out["chosen"]] if out["chosen"] is not None
                          and out["chosen"].get("source") == "chosen" else [])
    columns = list(dict.fromkeys(k for r in rows for k in r if k != "error"))
    with (folder / "pareto_front.csv").open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=columns, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    system = next(iter(evaluator.cases.values())).system
    units = dict(zip(system.parameter_names, system.parameter_units))
    variables = {}
    for name in columns:
        values = [r.get(name, math.nan) for r in rows]
        if name == "source":
            variables[name] = ("design", np.array(values, dtype=str),
                               {"long_name": "where the design comes from"})
        else:
            variables[name] = ("design", np.array(values, dtype=float), _column_attrs(name, units))
    data = xr.Dataset(variables, coords={"design": np.arange(len(rows))},
                      attrs={"title": "Pareto front: peak TDB load vs ISO 14839-3 sensitivity peak",
                             "problem": str(evaluator.problem.file),
                             "load_objectives": ", ".join(out["labels"]),
                             "sensitivity_cap": out["sensitivity_cap"],
                             "sensitivity_bound": out["sensitivity_bound"],
                             "evaluations": out["evaluations"],
                             "transient_runs": out["transient_runs"]})
    data.to_netcdf(folder / "pareto_front.nc")
    paths = {"csv": folder / "pareto_front.csv", "netcdf": folder / "pareto_front.nc"}
    if plot:
        from .pareto_plot import plot_front
        paths["figure"] = plot_front(out, folder / "pareto_load_sensitivity.png", title=title)
    return paths


def read_front(path, sensitivity_cap: float = ZONE_LIMITS[1],
               sensitivity_bound: float = 2.9) -> dict:
    """A front written by :func:`write_front` (pareto_front.csv) back as the ``out`` dict
    :func:`pareto_plot.plot_front` draws (e.g. to redraw without re-running)."""
    rows = []
    for raw in read_log(path):
        row = {k: (v if k == "source" else float(v) if v != "" else math.nan) for k, v in raw.items()}
        row["feasible"], row["on_front"] = int(row.get("feasible", 0)), int(row.get("on_front", 0))
        rows.append(row)
    chosen = [r for r in rows if r["source"] == "chosen"]
    rows = [r for r in rows if r["source"] != "chosen"]
    front = sorted((r for r in rows if r["on_front"]), key=lambda r: r[SENSITIVITY])
    return {"rows": rows, "front": front, "sensitivity_cap": sensitivity_cap,
            "sensitivity_bound": sensitivity_bound,
            "committed": next(r for r in rows if r["source"] == "committed"),
            "chosen": chosen[0] if chosen else choose(rows, sensitivity_bound)}
