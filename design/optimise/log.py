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
