"""``onboard simulate SCENARIO.toml [--out FILE.nc] [--plots DIR] [--progress/--no-progress]
[--states]``

Runs a scenario file: model -> compiled right-hand side (cached) -> chunked integration ->
netCDF results (default: ``<scenario name>.nc`` in the current directory) and optional plots.
Exit codes: 0 completed; 2 bad input (one line); 3 diverged (one line naming the time and
the state; the results so far are written, marked ``diverged``); 130 interrupted (Ctrl-C or
SIGTERM; the results so far are written, marked ``partial``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

NAME = "simulate"
HELP = "run a scenario file and write the results (netCDF) and plots"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help="scenario file (TOML)")
    parser.add_argument("--out", help="results file (netCDF); default: ./<scenario stem>.nc")
    parser.add_argument("--plots", metavar="DIR", help="write the standard plots into DIR")
    parser.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                        help="progress bar (default: only on a terminal)")
    parser.add_argument("--states", action="store_true",
                        help="also write the whole state history (variable 'state')")


def run(args) -> int:
    from codegen.errors import InputError
    from simulate.run import run_scenario

    scenario = Path(args.scenario)
    if not scenario.is_file():
        raise InputError(None, "scenario", str(scenario), "an existing scenario file")
    out = Path(args.out) if args.out else Path.cwd() / (scenario.stem + ".nc")
    result = run_scenario(scenario, out=out, progress=args.progress,
                          include_states=args.states)
    ds = result.dataset
    summary = (f"{result.status}: {ds.sizes.get('time', 0)} samples to "
               f"t = {float(ds['time'][-1]) if ds.sizes.get('time', 0) else 0.0:.6g} s, "
               f"{result.n_steps} steps, integration {result.stats['wall_time']:.3g} s, "
               f"compile {result.compile_time:.3g} s{' (cached)' if result.cache_hit else ''}"
               f" -> {out}")
    print(f"onboard simulate: {summary}")
    if args.plots and ds.sizes.get("time", 0):
        from simulate.plots import save_all
        written = save_all(ds, args.plots, model=result.scenario.model)
        print(f"onboard simulate: {len(written)} plots in {args.plots}")
    if result.status == "diverged":
        print(f"onboard simulate: error: {scenario}: {result.message}", file=sys.stderr)
        return 3
    if result.status == "partial":
        print(f"onboard simulate: interrupted at t = {float(ds['time'][-1]) if ds.sizes.get('time', 0) else 0.0:.6g} s; "
              f"partial results in {out}", file=sys.stderr)
        return 130
    return 0
