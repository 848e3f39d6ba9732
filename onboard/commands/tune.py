"""``onboard tune PROBLEM.toml [--out DIR] [--scheduler ADDR] [--workers N]``.

Tunes the design variables of a design problem file (docs/optimisation.md): evaluates the
baseline, runs the global search (differential evolution on the sweep executor) and the
gradient solver (IPOPT through the differentiable transient), and writes to DIR the iteration
log (iterations.csv), the tuned model file, report.md with figures, and summary.json.
Ctrl-C or SIGTERM keeps the log and writes the best design found so far, summary.json and
report.md marked partial (exit 130). ``--resume LOG`` reuses the global-search evaluations of
an earlier run's iterations.csv (exact decision vectors; the search seeds are fixed, so the
same points recur); ``--resume`` alone resumes from DIR/iterations.csv.

Multi-start: ``--seeds 1,2,3`` runs one independent global search per seed, ``--starts N``
N of them from the problem's seed (seed, seed + 1, ...); default: the problem's
[global_search] ``starts`` (1). The report and summary.json say "optimum established" only
when the starts' best designs are feasible and agree within the problem's ``agreement``.

Progress: one plain line on stderr for the baseline, each global-search generation and the
gradient solver (``--no-progress``: none); the result line goes to stdout.
"""

from __future__ import annotations

import argparse
import sys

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
    starts = parser.add_mutually_exclusive_group()
    starts.add_argument("--seeds", default=None, metavar="S1,S2,...",
                        help="one global-search start per seed, e.g. 1,2,3")
    starts.add_argument("--starts", type=int, default=None, metavar="N",
                        help="N global-search starts from the problem's seed (seed, seed+1, ...)")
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

    report = _reporter(args.progress, progress)
    summary = tune(args.problem, args.out, scheduler=args.scheduler, workers=args.workers,
                   global_search_on=not args.no_global, gradient_on=not args.no_gradient,
                   figures=not args.no_figures, resume=resume, progress=report,
                   seeds=_seeds(args))
    search = summary.get("global_search")
    if search:
        print(f"onboard tune: global search {search['verdict']} "
              f"({len(search['seeds'])} start(s), spread {search['spread']:.3g}, "
              f"{search['feasible_transient_evaluations']}/{search['transient_evaluations']} "
              f"transient evaluations feasible, {search['screened']} designs screened out)")
    tuned = summary["tuned"]
    objectives = ", ".join(f"{k} {v:.4g}" for k, v in tuned["objectives"].items())
    print(f"onboard tune: {'partial, ' if summary['interrupted'] else ''}best design "
          f"({tuned['solver']}, {summary['evaluations']} evaluations): {objectives} -> "
          f"{summary['model']}, {summary['report']}")
    return 130 if summary["interrupted"] else 0


def _seeds(args) -> list[int] | None:
    """The seeds of --seeds (distinct comma-separated integers >= 0) or --starts N (the
    problem's seed, seed + 1, ...); None: the problem's own."""
    from onboard.errors import InputError

    if args.seeds is not None:
        try:
            seeds = [int(text) for text in args.seeds.split(",")]
        except ValueError:
            seeds = []
        if not seeds or any(seed < 0 for seed in seeds) or len(set(seeds)) != len(seeds):
            raise InputError(None, "--seeds", args.seeds,
                             "distinct integers >= 0 separated by commas, e.g. 1,2,3")
        return seeds
    if args.starts is not None:
        if args.starts < 1:
            raise InputError(None, "--starts", args.starts, "a number of starts >= 1")
        from onboard.design.optimise.problem import load_problem
        seed = load_problem(args.problem).global_search.seed
        return [seed + k for k in range(args.starts)]
    return None


def _reporter(flag, progress):
    """The progress callback: nothing (--no-progress), one plain line per generation and
    solver on stderr (not a terminal), or on a terminal a tqdm bar whose text is the latest
    line (generations counted; a line that is not a generation's is printed above it)."""
    mode = progress.mode(flag)
    if mode is False:
        return lambda text: None
    if mode == progress.LINES:
        return lambda text: progress.line(NAME, text)
    from tqdm import tqdm
    bar = tqdm(desc="onboard tune", unit=" generations", leave=False)

    def report(text):
        if ": generation " in text:
            bar.update(1)
            bar.set_postfix_str(text.split(": ", 1)[-1], refresh=True)
        else:
            bar.write(f"onboard tune: {text}", file=sys.stderr)
    return report
