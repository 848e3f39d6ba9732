"""The ``onboard`` command line.

Sub-commands are discovered from ``onboard.commands``. Bad input (a wrong model file, a
missing field, a wrong unit) is reported as one line naming the file, the field, the
value and what was expected, with exit code 2; never a traceback. Any other exception
(a bug, not the user's input) is one line too, exit code 1, with the hint to set
``ONBOARD_DEBUG=1`` for the traceback.

``onboard simulate`` gets two options here, before the command runs (docs/reliability.md):
``--check`` validates the scenario, its model, its records and the stability of the
levitated closed loop (:func:`check_stability`, design.linearise) and stops (exit 0, or
one line and exit 2); without it an unstable closed loop is a one-line warning on stdout
before the run, which then stops as ``diverged`` (exit 3) with its results written.
``--no-stability-check`` skips the linearisation.
"""

from __future__ import annotations

import argparse
import importlib
import math
import os
import pkgutil
import sys

from codegen.errors import InputError

from . import __version__, commands


def _command_modules():
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        if hasattr(module, "NAME") and hasattr(module, "run"):
            yield module


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="onboard",
        description="Transient dynamics and design of on-board rotors on active magnetic "
        "bearings with touchdown bearings.",
    )
    parser.add_argument("--version", action="version", version=f"onboard {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in _command_modules():
        p = sub.add_parser(module.NAME, help=getattr(module, "HELP", ""),
                           description=getattr(module, "HELP", ""))
        module.add_arguments(p)
        if module.NAME == "simulate":
            p.add_argument("--check", action="store_true",
                           help="only validate the scenario, model, records and the stability "
                                "of the levitated closed loop; exit 0 or one line and exit 2")
            p.add_argument("--no-stability-check", action="store_true",
                           help="skip the linearised stability check before the run")
        p.set_defaults(_run=module.run)
    return parser


#: growth rates below max(STABILITY_ABSOLUTE, STABILITY_RELATIVE * ||A||_1) (1/s) count as
#: neutral: the eigenvalues of A are computed with a backward error of order eps ||A||
#: (LAPACK), ||A||_1 is ~1e8 1/s on the benchmark rotor (bending modes, amplifier), so
#: 1e-10 ||A|| stays far above round-off while a controller that fails to levitate gives
#: growth rates of tens to thousands of 1/s
STABILITY_ABSOLUTE = 1e-6
STABILITY_RELATIVE = 1e-10


def _without_tdb(scenario):
    import dataclasses
    from types import MappingProxyType
    return dataclasses.replace(scenario, options=None, overrides=MappingProxyType(
        {k: v for k, v in scenario.overrides.items() if not k.startswith("tdb.")}))


def levitated_system(scenario):
    """The scenario's system without the TDB elements a kind adds (levitated means inside
    the clearances: no contact; their states and smoothed laws are NaN-prone in Newton's
    iterations) and without their overrides (tdb.*). A mass matrix that the modal reduction
    cannot factor (a unit typo such as "50 km" for "50 mm") is reported by the reduction
    itself as a one-line input error of the model file."""
    from simulate.run import build_scenario_system

    return build_scenario_system(_without_tdb(scenario))


def check_stability(scenario, system=None, speeds_count: int = 5):
    """Linearised stability of the levitated rotor of a scenario (design.linearise).

    Returns None when the closed loop is stable at every checked speed (the scenario's
    constant speed, or ``speeds_count`` speeds across a ramp) or when the check does not
    apply (no AMBs, AMBs shut down at t = 0); else an InputError naming the model file, the
    controllers and the fastest-growing mode (speed, frequency, growth rate). Overrides of
    the scenario (gains, corners) are applied through p, as in the run."""
    import numpy as np

    from codegen.errors import InputError
    from design.linearise import Linearizer
    from simulate.run import scenario_parameters

    model = scenario.model
    if system is None:
        system = levitated_system(scenario)
        scenario = _without_tdb(scenario)
    if not model.ambs:
        return None
    if scenario.amb_shutdown is not None and scenario.amb_shutdown.time <= 0.0:
        return None
    parameters = scenario_parameters(scenario, system)
    speed = scenario.speed
    if speed.profile == "constant":
        speeds = [speed.initial]
    else:
        speeds = list(np.linspace(speed.initial, speed.maximum, speeds_count))
    controllers = sorted({line.controller for amb in model.ambs for line in amb.action_lines})
    file, field = model.file, "controllers." + ",".join(controllers)
    overridden = sorted(k for k in scenario.overrides if k.startswith(("controllers.", "ambs.")))
    if overridden:  # the scenario changed the loop: name its overrides, not the model file
        file, field = scenario.file, "overrides." + ",".join(overridden)
    gains = "; ".join(
        f"{name}: K_P = {parameters.get(f'controllers.{name}.proportional_gain', model.controllers[name].proportional_gain):g} A/m"
        for name in controllers)
    linearizer = Linearizer(system)
    for omega in speeds:
        rpm = omega * 60.0 / (2.0 * math.pi)
        try:
            linear = linearizer.linearise(parameters, speed=float(omega))
        except InputError as error:
            if error.field == "equilibrium":
                return InputError(file, field, gains,
                                  f"controllers that levitate the rotor: no equilibrium at "
                                  f"{rpm:.6g} rpm ({error.value})")
            raise
        eigenvalues = np.linalg.eigvals(linear.state_matrix)
        worst = eigenvalues[int(np.argmax(eigenvalues.real))]
        limit = max(STABILITY_ABSOLUTE,
                    STABILITY_RELATIVE * float(np.linalg.norm(linear.state_matrix, 1)))
        if worst.real > limit:
            return InputError(
                file, field, gains,
                f"controllers that keep the levitated rotor stable: at {rpm:.6g} rpm the "
                f"linearised closed loop has a mode at {abs(worst.imag) / (2 * math.pi):.4g} Hz "
                f"growing at {worst.real:.4g} 1/s (design.linearise; --no-stability-check "
                "to run anyway)")
    return None


def _simulate_preflight(args) -> int | None:
    """``--check`` / the warning before ``onboard simulate`` (module docstring)."""
    check = getattr(args, "check", False)
    if getattr(args, "no_stability_check", False) and not check:
        return None
    from pathlib import Path

    from codegen.errors import InputError
    from simulate.scenario import load_scenario

    path = Path(args.scenario)
    if not path.is_file():
        raise InputError(None, "scenario", str(path), "an existing scenario file")
    scenario = load_scenario(path)
    if getattr(args, "no_stability_check", False):
        levitated_system(scenario)  # --check still builds: assembly and reduction errors
        problem = None
    else:
        problem = check_stability(scenario)
    if check:
        if problem is not None:
            raise problem
        print(f"onboard simulate: check passed: {path} (model {scenario.model_file})")
        return 0
    if problem is not None:
        print(f"onboard simulate: warning: {problem}")
    return None


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "_run", None):
        parser.print_help()
        return 1
    try:
        if args.command == "simulate":
            code = _simulate_preflight(args)
            if code is not None:
                return code
        return int(args._run(args) or 0)
    except InputError as error:
        print(f"onboard {args.command}: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"onboard {args.command}: interrupted", file=sys.stderr)
        return 130
    except Exception as error:  # a bug, not bad input: still one line unless debugging
        if os.environ.get("ONBOARD_DEBUG", "").strip() not in ("", "0"):
            raise
        text = " ".join(f"{type(error).__name__}: {error}".split())
        if len(text) > 300:
            text = text[:297] + "..."
        print(f"onboard {args.command}: internal error: {text} (a bug: please report it; "
              "ONBOARD_DEBUG=1 shows the traceback)", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
