"""Linearised stability of the levitated closed loop of a scenario, checked before a run
(``onboard simulate``, ``--check``; docs/reliability.md).

The levitated rotor is inside the clearances, so the model's TDB elements (and the
scenario's ``tdb.*`` overrides) are left out: their states and smoothed laws are NaN-prone in Newton's
iterations and carry no force at the equilibrium. The closed loop is linearised with
simulate.linearise (the same CasADi model as the simulator) and its eigenvalues are checked.
"""

from __future__ import annotations

import dataclasses
import math
from types import MappingProxyType


def without_contact(scenario):
    """The scenario without its TDBs (levitated means inside the clearances) and without
    its ``tdb.*`` overrides."""
    return dataclasses.replace(scenario, tdbs=(), overrides=MappingProxyType(
        {k: v for k, v in scenario.overrides.items() if not k.startswith("tdb.")}))


def levitated_system(scenario):
    """The scenario's system without its contact elements (levitated means inside the
    clearances: no contact; their states and smoothed laws are NaN-prone in Newton's
    iterations) and without their overrides (tdb.*). A mass matrix that the modal reduction
    cannot factor (a unit typo such as "50 km" for "50 mm") is reported by the reduction
    itself as a one-line input error of the model file."""
    from onboard.simulate.prepared import build_scenario_system

    return build_scenario_system(without_contact(scenario))


def check_stability(scenario, system=None, speeds_count: int = 5):
    """Linearised stability of the levitated rotor of a scenario (simulate.linearise).

    Returns None when the closed loop is stable at every checked speed (the scenario's
    constant speed, or ``speeds_count`` speeds across a ramp) or when the check does not
    apply (no AMBs, AMBs shut down at t = 0); else an InputError naming the model file, the
    controllers and the fastest-growing mode (speed, frequency, growth rate). Overrides of
    the scenario (gains, corners) are applied through p, as in the run."""
    import numpy as np

    from onboard.errors import InputError
    from onboard.simulate.linearise import Linearizer
    from onboard.simulate.prepared import scenario_parameters

    model = scenario.model
    if system is None:
        system = levitated_system(scenario)
        scenario = without_contact(scenario)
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
        from onboard.simulate.linearise import least_stable
        worst, unstable = least_stable(linear.state_matrix)
        if unstable:
            return InputError(
                file, field, gains,
                f"controllers that keep the levitated rotor stable: at {rpm:.6g} rpm the "
                f"linearised closed loop has a mode at {abs(worst.imag) / (2 * math.pi):.4g} Hz "
                f"growing at {worst.real:.4g} 1/s (simulate.linearise; --no-stability-check "
                "to run anyway)")
    return None
