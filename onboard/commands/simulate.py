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
``--no-stability-check`` skips the linearisation. Resource caps (codegen/limits.py,
simulate/caps.py: record file size, output memory, shaft elements, shocks) are checked
before the build, ``--check`` prints the memory estimate, ``--no-caps`` lifts the caps.

``--resume`` continues the partial results file at ``--out`` (an interrupted run of the same
scenario, model, parameters and solver; simulate/resume.py) from the compiled driver's state
where it stopped, to the file the uninterrupted run writes (every variable bit for bit).

Signals (docs/reliability.md): SIGINT / SIGTERM before the run end the command (one line,
exit 130, no results); a compile is broken off (the compiler
killed, its build directory removed); during the final write they wait for the write.

Progress (simulate.progress): a run names each phase on stderr (loading and building,
stability check, compiling or the cached library, integrating, writing); the integration is a
tqdm bar on a terminal and two plain lines otherwise. ``--no-progress`` and ``--check`` print
no phase lines (a check's only stderr line is its error).
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path

NAME = "simulate"
HELP = "run a scenario file and write the results (netCDF) and plots"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help="scenario file (TOML)")
    parser.add_argument("--out", help="results file (netCDF); default: ./<scenario stem>.nc")
    parser.add_argument("--plots", metavar="DIR", help="write the standard plots into DIR")
    parser.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                        help="tqdm bar for the integration (--no-progress: silent; default: "
                             "the bar on a terminal, else one plain line per phase on stderr)")
    parser.add_argument("--states", action="store_true",
                        help="also write the whole state history (variable 'state')")
    parser.add_argument("--check", action="store_true",
                        help="only validate the scenario, model, records and the stability "
                             "of the levitated closed loop; exit 0 or one line and exit 2")
    parser.add_argument("--no-stability-check", action="store_true",
                        help="skip the linearised stability check before the run")
    parser.add_argument("--resume", action="store_true",
                        help="continue the partial results file at --out (an interrupted "
                             "run of this scenario) to the file of the uninterrupted run")
    parser.add_argument("--no-caps", action="store_true",
                        help="lift the resource caps (record file size, output memory, shaft "
                             "elements, shocks; codegen/limits.py)")


def preflight(args, simulation) -> int | None:
    """``--check`` / the stability warning before the run (module docstring) on the prepared
    simulation: an exit code when the command stops here, None when the run goes on."""
    check = getattr(args, "check", False)
    if getattr(args, "no_stability_check", False) and not check:
        return None
    from onboard.design import levitation_check

    scenario = simulation.scenario
    if getattr(args, "no_stability_check", False):
        problem = None
    else:   # on the run's own system: the linearisation holds the TDB states (one build)
        problem = levitation_check.check_stability(scenario, simulation.system)
        if problem is not None:
            problem = truncation_named(problem, simulation)
    if check:
        if problem is not None:
            raise overrides_named(problem, scenario)
        print(f"onboard simulate: check passed: {args.scenario} (model {scenario.model_file})")
        return 0
    if problem is not None:
        print(f"onboard simulate: warning: {overrides_named(problem, scenario)}")
    return None


def truncation_named(problem, simulation):
    """An unstable closed loop that the kept modes make unstable (simulate.divergence.
    spillover: stable on fewer modes) is named as the truncation, field ``reduction.modes``
    of the model file (issue 12 item 4), not as the controllers' gains; else ``problem``."""
    from onboard.errors import InputError
    from onboard.simulate.divergence import spillover

    found = spillover(simulation)
    if found is None:
        return problem
    spill, rpm = found
    return InputError(simulation.scenario.model_file, "reduction.modes", spill.kept,
                      f"kept modes the controllers keep stable: at {rpm:.6g} rpm "
                      f"{spill.describe()} (simulate.linearise; --no-stability-check to run "
                      "anyway)")


def overrides_named(problem, scenario):
    """A stability refusal caused by the scenario's overrides names the override (its field
    and its value as written in the scenario file) instead of the controllers' gains: was
    ``overrides.ambs.DE.bias_current = augmented_pid: K_P = ...``."""
    from onboard.codegen.fields import read_toml_file
    from onboard.errors import InputError
    from onboard.simulate.overrides import flatten

    if not problem.field.startswith("overrides."):
        return problem
    names = problem.field[len("overrides."):].split(",")
    written = {}
    if scenario.file:
        _, data = read_toml_file(scenario.file, "scenario file")
        written = flatten(data.get("overrides", {}))
    shown = {name: written.get(name, scenario.overrides.get(name)) for name in names}
    field = "overrides." + names[0]
    others = "".join(f"; with overrides.{n} = {v}" for n, v in list(shown.items())[1:])
    return InputError(problem.file, field, shown[names[0]],
                      f"{problem.expected} [{problem.value}{others}]")


class Interrupted(Exception):
    """A stop request (SIGINT / SIGTERM) seen at a phase boundary before the run."""


def stop_point(phase: str) -> None:
    """A phase boundary before the integration: a pending stop request ends the command
    here (:func:`run`: one line, exit 130, no results file)."""
    from onboard.simulate import interrupt

    if interrupt.requested():
        raise Interrupted(phase)


def run(args) -> int:
    """The command under :func:`simulate.interrupt.stop_requests` from its first import on
    (docs/reliability.md, signals): SIGINT / SIGTERM before the run (loading, build,
    stability check, compile) end it at once (``interrupt.raising``; a signal that a CasADi
    call swallows is still recorded and ends it at the next phase boundary) with one line
    and exit 130 (a compile is broken off: subprocess.run kills the compiler and
    codegen.compile removes its build directory); during the run they stop the integration
    (partial results, exit 130); during the final write they wait for the write."""
    from onboard.codegen import limits
    from onboard.simulate import interrupt

    _WRITTEN.clear()
    _STATE.clear()
    with interrupt.stop_requests():
        try:
            lifted = limits.disabled() if getattr(args, "no_caps", False) \
                else contextlib.nullcontext()
            with lifted:             # --no-caps: for the loading, the build and the run
                return _run(args)
        except (Interrupted, KeyboardInterrupt) as stop:
            phase = stop.args[0] if isinstance(stop, Interrupted) else \
                _STATE.get("phase", "before the run")
            return _interrupted(phase)
        except Exception:
            if interrupt.requested():   # an exception that a signal caused inside a call
                return _interrupted(_STATE.get("phase", "before the run"))
            raise


def _signal_name() -> str:
    from onboard.simulate import interrupt

    number = interrupt.requested_signal()
    return {2: "SIGINT", 15: "SIGTERM"}.get(number, f"signal {number}" if number else "a signal")


def _interrupted(phase: str) -> int:
    written = _WRITTEN.get("path")
    where = f"results in {written}" if written else "no results written"
    print(f"onboard simulate: interrupted by {_signal_name()} {phase}; {where}",
          file=sys.stderr)
    return 130


#: the results file once the final write finished (for the message of a later interrupt)
_WRITTEN: dict = {}
#: the phase the command is in (for the message of an interrupt that raised)
_STATE: dict = {}


def _run(args) -> int:
    from onboard.errors import InputError
    from onboard.simulate import interrupt, progress
    from onboard.simulate.results import check_output_path, write_netcdf
    from onboard.simulate.run import run_scenario

    scenario = Path(args.scenario)
    if not scenario.is_file():
        raise InputError(None, "scenario", str(scenario), "an existing scenario file")
    out = check_output_path(Path(args.out) if args.out else Path.cwd() / (scenario.stem + ".nc"))
    mode = False if args.check else progress.mode(args.progress)

    def phase(text):
        if mode is not False:
            progress.line(NAME, text)
    phase(f"loading {scenario} and building its model")
    stop_point("while loading")
    # before the run a signal raises at once (interrupt.raising): in CasADi it may be lost
    # or turned into another error, but it is recorded either way and run() sees it
    with interrupt.raising():
        _STATE["phase"] = "while loading and building the model"
        simulation = _prepare_within_caps(args, scenario)
        stop_point("after building the model")
        if not args.no_stability_check:
            phase("checking the stability of the levitated closed loop")
        _STATE["phase"] = "during the stability check"
        code = preflight(args, simulation)
        if code is not None:
            return code
        stop_point("after the stability check")
        phase("compiling the right-hand side")
        _STATE["phase"] = "while compiling"      # the compiler is killed (codegen.compile)
        _, library = simulation.compiled
        stop_point("after compiling")
    _STATE["phase"] = "before the run"
    phase("compiled library taken from the cache" if library.cache_hit
          else f"compiled in {library.compile_time:.3g} s")
    if getattr(args, "resume", False):
        from onboard.simulate.resume import resume_scenario
        result = resume_scenario(scenario, out, simulation, progress=mode,
                                 include_states=args.states)
    else:
        result = run_scenario(scenario, progress=mode, include_states=args.states,
                              simulation=simulation)
    phase(f"writing {out}")
    with interrupt.shielded():       # a (second) signal now waits for the write
        write_netcdf(result.content, out)   # no xarray needed unless it is a Dataset
    _WRITTEN["path"] = out
    _STATE["phase"] = "after the write"
    return _report(args, scenario, result, out)


def _prepare_within_caps(args, path: Path):
    """Load the scenario, check its caps and supports before the build, build it and check
    the memory of its run (simulate/caps.py); ``--check`` prints the estimate."""
    from onboard.codegen import limits
    from onboard.simulate import caps
    from onboard.simulate.prepared import prepare
    from onboard.simulate.scenario import load_scenario

    scenario = load_scenario(path)
    caps.check_samples(scenario)
    caps.check_rotor_held(scenario)
    simulation = prepare(scenario, build_cache=True)   # a warm start loads the built system
    ny = caps.output_width(simulation.system)
    estimate = caps.memory_estimate(caps.output_samples(scenario), simulation.system.nx, ny,
                                    args.states)
    if limits.enabled():
        caps.check_memory(scenario, simulation.system, args.states)
    if args.check:
        steps = caps.fixed_steps(scenario)
        print(f"onboard simulate: estimate: {caps.output_samples(scenario)} output samples x "
              f"({simulation.system.nx} states, {ny} outputs): "
              f"{estimate / 1e6:.4g} MB of memory for the results (simulate/caps.py); "
              + (f"{steps} fixed steps" if steps else "time: not estimated (adaptive steps)"))
    return simulation


def _report(args, scenario: Path, result, out: Path) -> int:
    """The summary line (stdout), the plots, and the exit code of a finished run."""
    times = _output_times(result.content)
    samples = times.size
    last = float(times[-1]) if samples else 0.0
    summary = (f"{result.status}: {samples} samples to t = {last:.6g} s, "
               f"{result.n_steps} steps, integration {result.stats['wall_time']:.3g} s, "
               f"compile {result.compile_time:.3g} s{' (cached)' if result.cache_hit else ''}"
               f" -> {out}")
    print(f"onboard simulate: {summary}")
    from onboard.simulate import interrupt

    if interrupt.requested() and result.status == "completed":
        print(f"onboard simulate: {_signal_name()} after the last output: the run and its "
              f"write finished, the results in {out} are complete", file=sys.stderr)
    if args.plots and samples and not interrupt.requested():
        from onboard.simulate.plots import save_all
        written = save_all(result.dataset, args.plots, model=result.scenario.model)
        print(f"onboard simulate: {len(written)} plots in {args.plots}")
    if result.status == "diverged":
        print(f"onboard simulate: error: {scenario}: {result.message}", file=sys.stderr)
        return 3
    if result.status == "partial":
        print(f"onboard simulate: interrupted at t = {last:.6g} s; partial results in {out}",
              file=sys.stderr)
        return 130
    return 0


def _output_times(content):
    """The output times (s) of a result's content: a ResultsContent or an xarray Dataset."""
    from onboard.simulate.results_file import ResultsContent

    if isinstance(content, ResultsContent):
        return content.values("time")          # always a coordinate (results_content)
    if "time" not in content.sizes:
        import numpy as np
        return np.zeros(0)
    return content["time"].values
