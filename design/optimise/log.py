"""Iteration log of a tuning run (CSV, one row per assessed design) and the best design so
far. Rows are flushed as they come, so an interrupted run keeps everything evaluated.

Columns: ``evaluation``, ``solver`` (baseline, global, gradient), ``iteration`` (the
generation of the global search), ``start`` and ``seed`` (the global search's start and its
seed; 0 and empty otherwise), ``x.VARIABLE``, ``merit``, ``objective``, ``feasible`` (every
enforced constraint satisfied, finite objective), ``screened`` (1: a linear constraint was
violated, so no transient was run: objective and transient columns empty, merit = the
penalty of the linear violations only), ``objective.LABEL``, ``g.NAME``. The columns are
declared from the problem before the first row (:func:`design.optimise.screen.constraint_names`)
plus the first row's own; a later row's other keys stay in ``rows``, not in the file.

Best (:attr:`IterationLog.best`), by the feasibility rules: the feasible row with the least
merit; else the simulated row with the least merit; else the screened row with the least
merit.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path


def _rank(row: dict) -> int:
    return 0 if row["feasible"] else (2 if row.get("screened") else 1)


class IterationLog:
    def __init__(self, problem, path=None):
        self.problem = problem
        self.path = Path(path) if path else None
        self.rows: list[dict] = []
        self.best: dict | None = None
        self._file = None
        self._writer = None
        self._columns = None
        #: rows taken from a cache (a resumed run's log, or the same design earlier in the
        #: run) instead of computed
        self.reused = 0

    def columns(self, row: dict) -> list[str]:
        """Declared columns (module docstring), then the first row's other keys."""
        from .screen import constraint_names
        problem = self.problem
        declared = ["evaluation", "solver", "iteration", "start", "seed"]
        declared += [f"x.{v.name}" for v in problem.variables]
        declared += ["merit", "objective", "feasible", "screened"]
        declared += [f"objective.{o.label}" for o in problem.objectives]
        declared += [f"g.{name}" for name in constraint_names(problem)]
        return declared + [k for k in row if k not in declared]

    def _open(self, row):
        if self.path is None or self._writer is not None:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._columns = self.columns(row)
        self._file = self.path.open("w", newline="")
        self._writer = csv.DictWriter(self._file, fieldnames=self._columns, extrasaction="ignore")
        self._writer.writeheader()

    def add(self, solver: str, iteration: int, values: dict, result: dict, merit: float,
            feasible: bool, *, screened: bool = False, start: int = 0, seed=None,
            reused: bool = False) -> dict:
        row = {"evaluation": len(self.rows), "solver": solver, "iteration": iteration,
               "start": int(start), "seed": "" if seed is None else int(seed)}
        row.update({f"x.{k}": float(v) for k, v in values.items()})
        row.update({"merit": float(merit), "objective": float(result["objective"]),
                    "feasible": int(bool(feasible)), "screened": int(bool(screened))})
        row.update({f"objective.{k}": float(v) for k, v in result["objectives"].items()})
        row.update({f"g.{k}": float(v) for k, v in result["constraints"].items()})
        self.rows.append(row)
        self.reused += int(bool(reused))
        self._open(row)
        if self._writer is not None:
            self._writer.writerow(row)
            self._file.flush()
        if math.isfinite(merit) and (self.best is None or
                                     (_rank(row), merit) < (self.best["rank"], self.best["merit"])):
            self.best = {"values": dict(values), "merit": float(merit), "result": result,
                         "solver": solver, "evaluation": row["evaluation"],
                         "rank": _rank(row), "feasible": bool(feasible)}
        return row

    def close(self):
        if self._file is not None:
            self._file.close()
            self._file = None


def _number(text):
    """A CSV cell -> float; empty -> NaN (a column not computed for that row)."""
    return math.nan if text in ("", None) else float(text)


def read_memo(path) -> dict:
    """{decision key: flat row (merit, objective, screened, objective.*, g.*)} of the
    global-search rows of an iteration log written by :class:`IterationLog` (a resumed
    tuning run reuses them; a screened row keeps its linear constraint values). The key is
    :func:`design.optimise.global_search.decision_key` of the x.* columns; the floats
    round-trip exactly (csv writes repr). A missing file gives {}."""
    path = Path(path)
    if not path.exists():
        return {}
    memo = {}
    with path.open(newline="") as handle:
        for row in csv.DictReader(handle):
            if row.get("solver") != "global":
                continue
            try:
                values = {k[2:]: float(v) for k, v in row.items() if k.startswith("x.")}
                flat = {k: _number(v) for k, v in row.items()
                        if k in ("merit", "objective", "screened")
                        or k.startswith(("objective.", "g."))}
            except (TypeError, ValueError):
                continue                     # a truncated last line of an interrupted run
            memo[tuple(values[name] for name in sorted(values))] = flat
    return memo
