"""``onboard report RIG_DIR [--full] [--out DIR] [--progress/--no-progress]``

Runs the academic rig's validation study (:mod:`onboard.validation`): the drop at rest, the
harmonic 20 Hz standstill series, the shock series at 9 500 rpm and the AMBs-off test (a fast
subset by default; the seed's full durations plus the harmonic runs at speed with
``--full``), then writes ``DIR/academic_rig.md`` (``academic_rig_full.md`` with ``--full``;
default DIR: docs/validation) and its PNG figures in ``DIR/<same stem>_figures``: the
seed's values and onboard's side by side and the acceptance table with PASS/MISS per line and the reason of each miss.

RIG_DIR holds ``model.toml`` and ``scenarios/`` (examples/academic_rig). Exit code 0 when the
report is written (misses are reported, not errors); 2 on bad input. Ctrl-C or SIGTERM
writes the runs finished so far to the same file, marked partial at the top; exit 130.
"""

from __future__ import annotations

import argparse
from pathlib import Path

NAME = "report"
HELP = "run the academic rig validation study and write the report against the seed"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("rig", help="rig directory with model.toml and scenarios/ "
                                    "(examples/academic_rig)")
    parser.add_argument("--full", action="store_true",
                        help="the seed's full durations and the harmonic runs at speed")
    parser.add_argument("--out", default="docs/validation",
                        help="output directory of academic_rig.md and its figures "
                             "(default: docs/validation)")
    parser.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                        help="progress bar (default: only on a terminal)")


def run(args) -> int:
    from onboard.errors import InputError
    from onboard.validation import acceptance, run_study, write_report

    rig = Path(args.rig)
    for needed in (rig / "model.toml", rig / "scenarios"):
        if not needed.exists():
            raise InputError(None, "rig", str(rig), f"a rig directory with {needed.name}")
    results = run_study(rig, full=args.full, progress=args.progress)
    path = write_report(results, args.out)
    if results.partial:
        print(f"onboard report: interrupted, {len(results.runs)} finished runs written "
              f"(marked partial) -> {path}")
        return 130
    rows = acceptance(results)
    passed = sum(r["verdict"] == "PASS" for r in rows)
    for r in rows:
        print(f"{r['verdict']:4s}  {r['criterion']}: {r['onboard']} (seed {r['seed']})")
    print(f"onboard report: {passed}/{len(rows)} acceptance lines pass, "
          f"{len(results.runs)} runs in {results.total_wall_time:.0f} s -> {path}")
    return 0
