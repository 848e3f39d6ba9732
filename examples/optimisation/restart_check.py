"""Shock windows from the settled state against the whole train (design.optimise.restart):
per-window peak TDB loads of examples/pid_redesign.toml's load case for the committed
controller and a tuned one, both ways.

    python3 examples/optimisation/restart_check.py [SUMMARY.json]

SUMMARY.json: a tuning summary whose ``tuned.values`` is the second design (default: the
committed study's, examples/optimisation/pid_redesign/tuning/summary.json).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def main(argv=None) -> int:
    from onboard.design.optimise.global_search import evaluator_for
    from onboard.design.optimise.objectives import window_samples
    from onboard.design.optimise.restart import run_windows

    argv = sys.argv[1:] if argv is None else argv
    summary = Path(argv[0]) if argv else HERE / "pid_redesign" / "tuning" / "summary.json"
    ev = evaluator_for(str(HERE.parent / "pid_redesign.toml"))
    case = ev.problem.load_cases[0]
    designs = {"committed": ev.baseline,
               "tuned": json.loads(summary.read_text())["tuned"]["values"]}
    print("| design | window | train DE / NDE (N) | restarts DE / NDE (N) | difference (%) |")
    print("|---|---|---|---|---|")
    for label, values in designs.items():
        t0 = time.process_time()
        full = ev.simulate(case.name, values)
        t1 = time.process_time()
        runs = run_windows(ev, case, values)
        t2 = time.process_time()
        loads = np.asarray(full.dataset["contact_force_normal"].values)
        for window, run in runs:
            train = loads[window_samples(full.t, [window])[0]].max(axis=0)
            rest = np.asarray(run.dataset["contact_force_normal"].values)[
                window_samples(run.t, [window])[0]].max(axis=0)
            diff = 100 * (rest - train) / np.maximum(train, 1e-9)
            print(f"| {label} | {window[0]:g} - {window[1]:g} s | {train[0]:.2f} / {train[1]:.2f} "
                  f"| {rest[0]:.2f} / {rest[1]:.2f} | {diff[0]:+.3f} / {diff[1]:+.3f} |")
        print(f"<!-- {label}: train {t1 - t0:.2f} s CPU, restarts {t2 - t1:.2f} s CPU -->")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
