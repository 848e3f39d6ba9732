"""``onboard simulate SCENARIO.toml [--out FILE.nc] [--plots DIR] [--progress/--no-progress]
[--states]``

Runs a scenario file: model -> compiled right-hand side (cached) -> chunked integration ->
netCDF results (default: ``<scenario name>.nc`` in the current directory) and optional plots.
Exit codes: 0 completed; 2 bad input (one line); 3 diverged (one line naming the time and
the state; the results so far are written, marked ``diverged``); 130 interrupted (Ctrl-C or
SIGTERM; the results so far are written, marked ``partial``).

Before the run (docs/reliability.md): ``--check`` validates the scenario, its model, its
records and the stability of the levitated closed loop
(:func:`design.levitation_check.check_stability`, simulate.linearise) and stops (exit 0, or
one line and exit 2); without it an unstable closed loop is a one-line warning on stdout
before the run, which then stops as ``diverged`` (exit 3) with its results written.
``--no-stability-check`` skips the linearisation.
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
    parser.add_argument("--check", action="store_true",
                        help="only validate the scenario, model, records and the stability "
                             "of the levitated closed loop; exit 0 or one line and exit 2")
    parser.add_argument("--no-stability-check", action="store_true",
                        help="skip the linearised stability check before the run")


def preflight(args, simulation) -> int | None:
    """``--check`` / the stability warning before the run (module docstring) on the prepared
    simulation: an exit code when the command stops here, None when the run goes on."""
    check = getattr(args, "check", False)
    if getattr(args, "no_stability_check", False) and not check:
        return None
    from onboard.design import levitation_check

    scenario = simulation.scenario
    contact = any(e.contact for e in simulation.system.elements)
    levitated = None if contact else simulation.system     # one build without contact
    if getattr(args, "no_stability_check", False):
        problem = None
    else:
        problem = levitation_check.check_stability(scenario, levitated)
    if check:
        if contact:
            levitation_check.levitated_system(scenario)   # the levitated build must succeed too
        if problem is not None:
            raise problem
        print(f"onboard simulate: check passed: {args.scenario} (model {scenario.model_file})")
        return 0
    if problem is not None:
        print(f"onboard simulate: warning: {problem}")
    return None


def run(args) -> int:
    from onboard.errors import InputError
    from onboard.simulate.prepared import prepare
    from onboard.simulate.run import run_scenario

    scenario = Path(args.scenario)
    if not scenario.is_file():
        raise InputError(None, "scenario", str(scenario), "an existing scenario file")
    simulation = prepare(scenario)
    code = preflight(args, simulation)
    if code is not None:
        return code
    out = Path(args.out) if args.out else Path.cwd() / (scenario.stem + ".nc")
    result = run_scenario(scenario, out=out, progress=args.progress,
                          include_states=args.states, simulation=simulation)
    ds = result.dataset
    summary = (f"{result.status}: {ds.sizes.get('time', 0)} samples to "
               f"t = {float(ds['time'][-1]) if ds.sizes.get('time', 0) else 0.0:.6g} s, "
               f"{result.n_steps} steps, integration {result.stats['wall_time']:.3g} s, "
               f"compile {result.compile_time:.3g} s{' (cached)' if result.cache_hit else ''}"
               f" -> {out}")
    print(f"onboard simulate: {summary}")
    if args.plots and ds.sizes.get("time", 0):
        from onboard.simulate.plots import save_all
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
