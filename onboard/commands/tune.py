"""``onboard tune PROBLEM.toml [--out DIR] [--scheduler ADDR] [--workers N]``.

Tunes the design variables of a design problem file (docs/optimisation.md): evaluates the
baseline, runs the global search (differential evolution on the sweep executor) and the
gradient solver (IPOPT through the differentiable transient), and writes to DIR the iteration
log (iterations.csv), the tuned model file, report.md with figures, and summary.json.
Ctrl-C or SIGTERM keeps the log and writes the best design found so far, summary.json and
report.md marked partial (exit 130). ``--resume LOG`` reuses the global-search evaluations of
an earlier run's iterations.csv (exact decision vectors; the search seed is fixed, so the
same points recur); ``--resume`` alone resumes from DIR/iterations.csv.

Progress: one plain line on stderr for the baseline, each global-search generation and the
gradient solver (``--no-progress``: none); the result line goes to stdout.
"""

from __future__ import annotations

import argparse

NAME = "tune"
HELP = "tune controller and TDB clearance against contact-load objectives (design problem file)"


def add_arguments(parser):
    parser.add_argument("problem", help="design problem TOML file")
    parser.add_argument("--out", default="tune_out", metavar="DIR",
                        help="output directory (default ./tune_out)")
    parser.add_argument("--scheduler", default=None, metavar="ADDR",
                        help="Dask scheduler address tcp://host:port, or 'serial' "
                             "(default: local processes)")
    parser.add_argument("--workers", type=int, default=None, metavar="N",
                        help="local worker processes (default: the problem's, else 2)")
    parser.add_argument("--no-global", action="store_true", help="skip the global search")
    parser.add_argument("--no-gradient", action="store_true", help="skip the gradient solver")
    parser.add_argument("--no-figures", action="store_true", help="report without figures")
    parser.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                        help="one line per generation and solver on stderr (default); "
                             "--no-progress: silent")
    parser.add_argument("--resume", nargs="?", const="", default=None, metavar="LOG",
                        help="reuse the evaluations of an earlier run's iteration log "
                             "(default DIR/iterations.csv)")


def run(args) -> int:
    from pathlib import Path

    from onboard.design.optimise.tune import tune
    from onboard.simulate import progress

    resume = None
    if args.resume is not None:
        resume = Path(args.resume) if args.resume else Path(args.out) / "iterations.csv"
        if not resume.exists():
            from onboard.errors import InputError
            raise InputError(str(resume), "--resume", str(resume), "an existing iteration log")

    if args.progress is False:
        def report(text):
            pass
    else:
        def report(text):
            progress.line(NAME, text)
    summary = tune(args.problem, args.out, scheduler=args.scheduler, workers=args.workers,
                   global_search_on=not args.no_global, gradient_on=not args.no_gradient,
                   figures=not args.no_figures, resume=resume, progress=report)
    tuned = summary["tuned"]
    objectives = ", ".join(f"{k} {v:.4g}" for k, v in tuned["objectives"].items())
    print(f"onboard tune: {'partial, ' if summary['interrupted'] else ''}best design "
          f"({tuned['solver']}, {summary['evaluations']} evaluations): {objectives} -> "
          f"{summary['model']}, {summary['report']}")
    return 130 if summary["interrupted"] else 0
