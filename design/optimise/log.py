"""Iteration log of a tuning run (CSV, one row per evaluated design) and the best design so
far. Rows are flushed as they come, so an interrupted run keeps everything evaluated."""

from __future__ import annotations

import csv
import math
from pathlib import Path


class IterationLog:
    def __init__(self, problem, path=None):
        self.problem = problem
        self.path = Path(path) if path else None
        self.rows: list[dict] = []
        self.best: dict | None = None
        self._file = None
        self._writer = None
        self._columns = None
        #: evaluations taken from a resumed run's log instead of recomputed
        self.reused = 0

    def _open(self, row):
        if self.path is None or self._writer is not None:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._columns = list(row)
        self._file = self.path.open("w", newline="")
        self._writer = csv.DictWriter(self._file, fieldnames=self._columns, extrasaction="ignore")
        self._writer.writeheader()

    def add(self, solver: str, iteration: int, values: dict, result: dict, merit: float,
            feasible: bool) -> dict:
        row = {"evaluation": len(self.rows), "solver": solver, "iteration": iteration}
        row.update({f"x.{k}": float(v) for k, v in values.items()})
        row.update({"merit": float(merit), "objective": float(result["objective"]),
                    "feasible": int(bool(feasible))})
        row.update({f"objective.{k}": float(v) for k, v in result["objectives"].items()})
        row.update({f"g.{k}": float(v) for k, v in result["constraints"].items()})
        self.rows.append(row)
        self._open(row)
        if self._writer is not None:
            self._writer.writerow(row)
            self._file.flush()
        if math.isfinite(merit) and (self.best is None or merit < self.best["merit"]):
            self.best = {"values": dict(values), "merit": float(merit), "result": result,
                         "solver": solver, "evaluation": row["evaluation"]}
        return row

    def close(self):
        if self._file is not None:
            self._file.close()
            self._file = None


def read_memo(path) -> dict:
    """{decision key: flat row (merit, objective, objective.*, g.*)} of the global-search
    rows of an iteration log written by :class:`IterationLog` (a resumed tuning run reuses
    them). The key is :func:`design.optimise.global_search.decision_key` of the x.* columns;
    the floats round-trip exactly (csv writes repr). A missing file gives {}."""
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
                flat = {k: float(v) for k, v in row.items()
                        if k in ("merit", "objective") or k.startswith(("objective.", "g."))}
            except (TypeError, ValueError):
                continue                     # a truncated last line of an interrupted run
            memo[tuple(values[name] for name in sorted(values))] = flat
    return memo
