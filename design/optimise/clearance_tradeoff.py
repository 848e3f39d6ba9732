"""The TDB clearance-ratio trade-off (issue 11, item 7): for given controllers, the peak TDB
normal load of the drop at rest and of the shock case against the clearance ratio
r = TDB radial clearance / AMB nominal air gap g0 (:data:`problem.CLEARANCE_RATIO`: the
Evaluator sets ``tdb.NAME.clearance = r g0`` on every TDB, misalignments kept).

A larger clearance lets the rotor fall further when the AMBs are cut (impact speed about
sqrt(2 g c) for a free fall through c: a harder drop) but leaves more room before a base
shock closes the gap (fewer and softer shock contacts); the sweep measures both. Each point
is one :meth:`Evaluator.evaluate` (no linear analysis: the clearance does not enter the
levitated, contact-free closed loop) on the sweep executor; the designs are also evaluated
at the model file's own clearances ("as committed", NaN ratio in the sweep).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .pareto import _evaluator, _tdb_names, load_problem_for, register, window_text
from .problem import CLEARANCE_RATIO, SECTION_PREFIX, Problem, is_clearance_ratio


def tradeoff_point(problem: Problem, designs, labels, design: int, clearance_ratio: float) -> dict:
    """Sweep point: design ``designs[design]`` ({variable: value}) at clearance ratio r
    (NaN: the model file's clearances) -> {label: peak load (N)}."""
    ev = _evaluator(problem, False)
    values = {k: v for k, v in designs[int(design)].items() if not is_clearance_ratio(k)}
    if math.isfinite(clearance_ratio):
        values[CLEARANCE_RATIO] = float(clearance_ratio)
    result = ev.evaluate(values)
    return {label: float(result["objectives"][label]) for label in labels}


def file_ratios(evaluator) -> dict:
    """{TDB name: clearance / air gap of the nearest AMB} of the model file."""
    return {t.name: t.values["clearance"] / evaluator.air_gap[t.name] for t in evaluator.tdbs}


def tradeoff_problem(problem: Problem, designs: dict, shock_case: str, drop_case: str) -> Problem:
    """The problem reduced to the two load cases, a peak-load objective per TDB in each, and
    the variables the designs set (so that e.g. a feedforward gain is switched on)."""
    named = {k for d in designs.values() for k in d if not is_clearance_ratio(k)}
    keep_section = any(n.startswith(SECTION_PREFIX) for n in named)
    return load_problem_for(problem, [shock_case, drop_case], variables=named,
                            keep_section=keep_section)


def clearance_tradeoff(problem: Problem, designs: dict, ratios, *, shock_case: str = "shock",
                       drop_case: str = "drop", scheduler=None, workers: int | None = 2,
                       out_dir=None, plot: bool = True, marks: dict | None = None) -> dict:
    """Sweep ``ratios`` for every design ({label: {variable: value}}; a design's own
    clearance ratios are ignored). ``marks``: {label: text} written next to the as-committed
    point of a design in the figure. Writes clearance_tradeoff.nc (+ .csv) and
    clearance_tradeoff.png to ``out_dir``. Returns {"dataset", "paths", "wall_time_s"}."""
    import time
    from onboard.design.sweep import run_sweep
    from .evaluate import Evaluator

    start = time.perf_counter()
    sub = tradeoff_problem(problem, designs, shock_case, drop_case)
    evaluator = Evaluator(sub, linear=False)
    register(evaluator)
    tdbs = _tdb_names(sub)
    labels = [f"peak_contact_load.{case}.{tdb}" for case in (drop_case, shock_case) for tdb in tdbs]
    grid = [float(r) for r in ratios] + [math.nan]
    order = list(designs)
    index = np.repeat(np.arange(len(order)), len(grid))
    column = np.tile(np.array(grid), len(order))
    data = run_sweep(tradeoff_point, samples={"design": index, "clearance_ratio": column},
                     fixed={"problem": sub, "designs": [designs[k] for k in order],
                            "labels": tuple(labels)},
                     scheduler=scheduler, workers=workers, progress=False,
                     description="clearance trade-off")
    dataset = _dataset(data, order, grid, tdbs, labels, drop_case, shock_case, evaluator)
    dataset.attrs["wall_time_s"] = time.perf_counter() - start
    paths = {}
    if out_dir is not None:
        folder = Path(out_dir)
        folder.mkdir(parents=True, exist_ok=True)
        paths["netcdf"] = folder / "clearance_tradeoff.nc"
        dataset.to_netcdf(paths["netcdf"])
        paths["csv"] = folder / "clearance_tradeoff.csv"
        _write_csv(dataset, paths["csv"])
        if plot:
            from .pareto_plot import plot_tradeoff
            paths["figure"] = plot_tradeoff(dataset, folder / "clearance_tradeoff.png", marks=marks)
    return {"dataset": dataset, "paths": paths, "wall_time_s": dataset.attrs["wall_time_s"]}


def _dataset(data, order, grid, tdbs, labels, drop_case, shock_case, evaluator):
    """The sweep's flat samples -> Dataset (design, clearance_ratio, tdb) with the
    as-committed loads (design, tdb) and the file's per-TDB ratios."""
    import xarray as xr
    n, m = len(order), len(grid)
    shape = (n, m, len(tdbs))

    def block(case):
        out = np.full(shape, np.nan)
        for k, tdb in enumerate(tdbs):
            label = f"peak_contact_load.{case}.{tdb}"
            if label in data:
                out[:, :, k] = np.asarray(data[label].values, dtype=float).reshape(n, m)
        return out

    drop, shock = block(drop_case), block(shock_case)
    ratios = file_ratios(evaluator)
    errors = np.asarray(data["error"].values, dtype=str).reshape(n, m)
    attrs_load = {"units": "N"}
    coords = {"design": list(order), "clearance_ratio": np.array(grid[:-1]), "tdb": tdbs}
    return xr.Dataset({
        "drop_peak_load": (("design", "clearance_ratio", "tdb"), drop[:, :-1],
                           dict(attrs_load, long_name=f"peak TDB normal load, load case {drop_case} (its window)")),
        "shock_peak_load": (("design", "clearance_ratio", "tdb"), shock[:, :-1],
                            dict(attrs_load, long_name=f"peak TDB normal load, load case {shock_case} (its window)")),
        "committed_drop_peak_load": (("design", "tdb"), drop[:, -1],
                                     dict(attrs_load, long_name=f"peak TDB normal load at the model file's clearances, {drop_case}")),
        "committed_shock_peak_load": (("design", "tdb"), shock[:, -1],
                                      dict(attrs_load, long_name=f"peak TDB normal load at the model file's clearances, {shock_case}")),
        "committed_clearance_ratio": (("tdb",), np.array([ratios[t] for t in tdbs]),
                                      {"units": "1", "long_name": "TDB clearance / AMB air gap of the model file"}),
        "error": (("design", "clearance_ratio"), errors[:, :-1], {"long_name": "failed point message"}),
    }, coords=coords, attrs={"title": "TDB clearance-ratio trade-off: drop at rest vs shocks",
                            "problem": str(evaluator.problem.file), "drop_case": drop_case,
                            "shock_case": shock_case, "load_objectives": ", ".join(labels),
                            "drop_window": window_text(evaluator.problem, drop_case),
                            "shock_window": window_text(evaluator.problem, shock_case)})


def _write_csv(dataset, path) -> None:
    """One row per (design, clearance ratio), the as-committed rows with ratio 'file'."""
    tdbs = list(dataset["tdb"].values)
    header = ["design", "clearance_ratio"] + [f"{kind}_peak_load_{t}_N" for kind in ("drop", "shock")
                                              for t in tdbs]
    lines = [",".join(header)]
    for d in dataset["design"].values:
        for r in dataset["clearance_ratio"].values:
            cells = [dataset[f"{kind}_peak_load"].sel(design=d, clearance_ratio=r, tdb=t).item()
                     for kind in ("drop", "shock") for t in tdbs]
            lines.append(",".join([str(d), f"{r:.6g}"] + [f"{c:.6g}" for c in cells]))
        cells = [dataset[f"committed_{kind}_peak_load"].sel(design=d, tdb=t).item()
                 for kind in ("drop", "shock") for t in tdbs]
        lines.append(",".join([str(d), "file"] + [f"{c:.6g}" for c in cells]))
    Path(path).write_text("\n".join(lines) + "\n")
