"""``onboard simulate`` with a signal sent to itself at a chosen phase (tests/test_signals.py).

Usage: python simulate_signal_at.py PHASE SIGNAL [SECOND_SIGNAL] -- ARGS...

PHASE is where the process signals itself (os.kill, delivered to the main thread's handler
like a signal from outside): ``parser`` (building the parser: the command modules'
imports), ``load`` (reading the scenario), ``build`` (building the system), ``check`` (the
stability check), ``compile`` (0.3 s after the C sources are written, i.e. while the C compiler runs,
from a timer thread),
``write`` (SIGNAL, then SECOND_SIGNAL, inside the final netCDF write, which then sleeps
0.3 s before writing) and ``run+write`` (SIGNAL just before the integration, SECOND_SIGNAL
inside the final write); ``run:K`` (SIGNAL as the integration's K-th chunk starts: the run
stops after that chunk, partial). Each patch wraps the real function and calls it.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time


def send(number: int) -> None:
    os.kill(os.getpid(), number)
    time.sleep(0.05)              # let the handler run before the phase goes on


def wrap(owner, name, before):
    original = getattr(owner, name)

    def patched(*args, **kwargs):
        before()
        return original(*args, **kwargs)
    setattr(owner, name, patched)


def main() -> int:
    phase, first = sys.argv[1], getattr(signal, sys.argv[2])
    rest = sys.argv[3:]
    second = getattr(signal, rest.pop(0)) if rest and rest[0] != "--" else None
    argv = rest[rest.index("--") + 1:]
    from onboard import cli

    if phase == "parser":
        wrap(cli, "build_parser", lambda: send(first))
    elif phase == "load":
        from onboard.simulate import scenario
        wrap(scenario, "load_scenario", lambda: send(first))
    elif phase == "build":
        from onboard.simulate import prepared
        wrap(prepared, "build_scenario_system", lambda: send(first))
    elif phase == "check":
        from onboard.design import levitation_check
        wrap(levitation_check, "check_stability", lambda: send(first))
    elif phase == "compile":
        from onboard.codegen import compile as compile_module

        generate = compile_module._Build._generate

        def generated_then_timer(self, directory):
            command = generate(self, directory)     # the compiler starts right after this
            threading.Timer(0.3, os.kill, (os.getpid(), first)).start()
            return command
        compile_module._Build._generate = generated_then_timer
    elif phase in ("write", "run+write"):
        import xarray

        def during_write():
            if phase == "write":
                send(first)
            if second is not None:
                send(second)
            time.sleep(0.3)
        from onboard.simulate.results_file import ResultsContent

        wrap(xarray.Dataset, "to_netcdf", during_write)     # a Dataset (e.g. --resume)
        wrap(ResultsContent, "write", during_write)         # a run's results (no xarray)
        if phase == "run+write":
            from onboard.simulate.prepared import Simulation
            wrap(Simulation, "initial_state", lambda: send(first))
    elif phase.startswith("run:"):
        from onboard.simulate.integrate import Integrator
        calls = {"n": 0}
        at = int(phase.split(":")[1])

        def count():
            calls["n"] += 1
            if calls["n"] == at:
                send(first)
        wrap(Integrator, "advance", count)
    else:
        raise SystemExit(f"unknown phase {phase}")
    return cli.main(argv)


if __name__ == "__main__":
    sys.exit(main())
