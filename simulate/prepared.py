"""One prepared simulation: a scenario's built system, its compiled functions and its p table.

``sim = prepare(scenario)`` (or ``onboard.prepare("scenario.toml")``) builds the model's
system once (every force element of the model file, :func:`codegen.rhs.build_system`),
compiles it once (:func:`codegen.compile.compile_system`, cached on disk) and holds the
scenario's parameter values; every caller then shares it:

    sim.run(parameters={...}, x0=None, t=None)     -> simulate.run.RunResult
    sim.equilibrium(parameters={...})              -> levitated static state x (SI)
    sim.initial_state(parameters={...})            -> the scenario's start (x0)
    sim.linearise(parameters={...}, speed=...)     -> simulate.linearise.Linearisation

``parameters`` are p overrides {name: SI value} on top of the scenario's own (speed profile,
AMB shutdown, [overrides]); one compiled library serves a whole study. The system is
built from the model file's nominal values and the scenario's overrides act through p (the
pseudo-modal basis is the nominal model's, like the seed's basis at a nominal bearing
stiffness); only an override of a model quantity that the built system does not read from
p (structure: geometry, a sampling delay without Pade section) rebuilds from the overridden
model.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from onboard.errors import InputError

from .equilibrium import newton_equilibrium
from .linearise import contact_state_indices

#: |x_i| beyond this (SI units) stops a scenario run as diverged
DEFAULT_STATE_LIMIT = 1e6


def levitated_state(system, p, *, t: float = 0.0, tolerance: float = 1e-9,
                    max_iterations: int = 40) -> np.ndarray:
    """The static equilibrium of the levitated rotor (x, SI): Newton on rhs(t, x, p) = 0 over
    every state except the spin angle and the states of the contact elements (out of contact
    they carry no force; they keep their initial values), at zero spin speed (the unbalance
    load Omega^2 m r vanishes; gravity and the AMB currents that carry it remain). Raises
    InputError (one line) when Newton does not converge, e.g. AMBs that cannot carry the
    weight within their current limits."""
    p = np.array(p, dtype=float)
    for name in ("speed", "speed_final", "speed_ramp_rate"):
        if name in system.parameter_names:
            p[system.parameter_index(name)] = 0.0
    skip = set(contact_state_indices(system)) | {system.nx - 1}   # the spin angle is last
    keep = [i for i in range(system.nx) if i not in skip]
    x, residual, converged = newton_equilibrium(system, p, keep, t=t, tolerance=tolerance,
                                                max_iterations=max_iterations)
    if converged:
        return x
    raise InputError(None, "initial_state", f"max |rhs| = {residual:.3g}",
                     "a levitated static equilibrium (Newton did not converge)")


def build_scenario_system(scenario, *, tdbs=None, cache: bool = False):
    """The :class:`codegen.rhs.System` of a scenario: the model's elements (its TDBs, or
    ``tdbs`` when given, else the scenario's selection), the base motion; rebuilt from the
    overridden model only when an override names model structure (module docstring).
    ``cache``: take the System from the signed build cache when these inputs were built
    before (:mod:`simulate.build_cache`; ``onboard simulate``), else build and store it."""
    selection = scenario.tdbs if tdbs is None else tdbs

    def build(model):
        def run_build():
            from onboard.codegen.rhs import build_system

            return build_system(model, base_motion=scenario.base_motion, tdbs=selection,
                                gravity_follows_base=scenario.gravity_follows_base)
        if not cache:
            return run_build()
        from .build_cache import cached_system

        return cached_system((model, scenario.base_motion, selection,
                              scenario.gravity_follows_base), run_build)

    system = build(scenario.model)
    model_names = set(scenario.model.parameters())
    overridden = [name for name in scenario.overrides if name in model_names]
    if overridden and any(name not in system.parameters_read() for name in overridden):
        system = build(scenario.model_with_overrides())
    return system


def _check_table_speeds(scenario, system) -> None:
    """A speed-tabulated element (codegen/linear_element.py) is refused in one line when the
    scenario's speed profile leaves its table (else its forces are NaN and the run stops as
    diverged): the profile is monotone (constant or a ramp to a maximum), so its ends are
    checked."""
    if not any(getattr(e, "table", None) is not None for e in system.elements):
        return
    from onboard.codegen.linear_element import check_speeds

    speed = scenario.speed
    check_speeds(system.elements, [speed.speed(0.0), speed.speed(float(scenario.duration))],
                 field="speed")


def scenario_parameters(scenario, system) -> dict:
    """Parameter overrides {name: SI value} of a scenario for a built system: what
    :meth:`simulate.scenario.Scenario.parameter_values` sets (speed profile, AMB shutdown,
    [overrides]), checked against the system. A model quantity that is not in p (structure,
    already applied by the rebuild of :func:`build_scenario_system`) is left out; any other
    name the system does not have is an error (it would change nothing: a silent default)."""
    names = set(system.parameter_names)
    model_values = system.model_values or {}
    values: dict[str, float] = {}
    for name, value in scenario.parameter_values().items():
        if name in names:
            values[name] = float(value)
            continue
        if name in model_values and abs(model_values[name] - float(value)) <= \
                1e-12 * max(1.0, abs(float(value))):
            continue  # structure, applied by the rebuild
        if name == "speed_ramp_start":
            raise InputError(scenario.file, "speed.start_time", value,
                             "0 s (the engine ramps from t = 0)")
        if name.startswith("ambs.") and name not in scenario.overrides:
            raise InputError(scenario.file, "amb_shutdown.ambs", name.split(".")[1],
                             f"an AMB of the model with parameter {name}")
        raise InputError(scenario.file, f"overrides.{name}", value,
                         "a parameter name of the built model (one of its p entries)")
    return values


def refuse_unread(system, p) -> None:
    """An entry of p changed from its default that neither the rhs nor the outputs read
    changes nothing: refuse it (one line) instead of running with a silent default."""
    read = None
    for name, value, default in zip(system.parameter_names, p, system.parameter_defaults):
        if value == default:
            continue
        read = system.parameters_read() if read is None else read
        if name not in read:
            raise InputError(None, f"parameters.{name}", float(value),
                             "a parameter the built system reads (this one changes nothing; "
                             "it is structure or unused)")


class Simulation:
    """A scenario prepared once: ``system``, ``compiled`` (functions, library; compiled on
    first use), the scenario's p values ``parameters`` and solver ``settings`` (module
    docstring). ``jacobian`` adds the compiled state Jacobian (default: for cvodes);
    ``build_cache`` takes the system from the signed build cache (:mod:`simulate.build_cache`)."""

    def __init__(self, scenario, system=None, *, jacobian: bool | None = None, flags=None,
                 build_cache: bool = False):
        self.scenario = scenario
        self.system = build_scenario_system(scenario, cache=build_cache) if system is None \
            else system
        settings = scenario.solver.settings()
        if np.all(np.asarray(settings.state_limit) == math.inf):
            # a state beyond 1e6 (SI: m, rad, A, modal m kg^0.5) has blown up by any measure
            settings = dataclasses.replace(settings, state_limit=DEFAULT_STATE_LIMIT)
        self.settings = settings
        self.parameters = scenario_parameters(scenario, self.system)
        _check_table_speeds(scenario, self.system)
        self._jacobian = settings.method == "cvodes" if jacobian is None else jacobian
        self._flags = flags
        self._compiled = None
        self._linearizer = None

    @property
    def compiled(self):
        """(functions, library) of :func:`codegen.compile.compile_system`, compiled (or
        taken from the disk cache) on first use."""
        if self._compiled is None:
            from onboard.codegen.compile import compile_system

            self._compiled = compile_system(self.system.rhs, self.system.outputs,
                                            self.system.structure_key, jacobian=self._jacobian,
                                            flags=self._flags)
        return self._compiled

    # ---------------------------------------------------------------------------- p, x0
    def parameter_values(self, parameters: dict | None = None) -> dict:
        """The scenario's p overrides with ``parameters`` on top {name: SI value}."""
        values = dict(self.parameters)
        values.update(parameters or {})
        return values

    def parameter_vector(self, parameters: dict | None = None) -> np.ndarray:
        return self.system.parameter_vector(self.parameter_values(parameters))

    @property
    def starts_levitated(self) -> bool:
        """The scenario's ``initial_state``, or its default (simulate.scenario docstring)."""
        if self.scenario.initial_state is not None:
            return self.scenario.initial_state == "levitated"
        has_contact = any(e.contact for e in self.system.elements)
        return has_contact and self.scenario.amb_on_at_start()

    def equilibrium(self, parameters: dict | None = None) -> np.ndarray:
        """The levitated static equilibrium (:func:`levitated_state`) for these parameters."""
        return levitated_state(self.system, self.parameter_vector(parameters))

    def initial_state(self, parameters: dict | None = None) -> np.ndarray:
        """The scenario's start: the levitated equilibrium or the declared initial states."""
        if self.starts_levitated:
            return self.equilibrium(parameters)
        return self.system.state_initial.copy()

    # ---------------------------------------------------------------------------- runs
    def run(self, parameters: dict | None = None, *, x0=None, t=None, out=None,
            progress=None, include_states: bool = False, attributes: dict | None = None,
            settings=None, driver_state=None):
        """Integrate from ``x0`` (default :meth:`initial_state`) through the output times
        ``t`` (s, default the scenario's) -> :class:`simulate.run.RunResult` (written to
        ``out`` when given, also after an interruption or a divergence). ``driver_state``:
        (buffer, last output time) of a partial run to continue (simulate/resume.py)."""
        from .run import run_system

        values = self.parameter_values(parameters)
        if x0 is None:
            x0 = self.initial_state(parameters)
        attributes = dict(attributes or {})
        if self.starts_levitated:
            attributes.setdefault("initial_state", "levitated static equilibrium "
                                  "(simulate.prepared.levitated_state)")
        result = run_system(self.system, self.scenario.output_times if t is None else t,
                            parameters=values, x0=x0, settings=settings or self.settings,
                            progress=progress, compiled=self.compiled, attributes=attributes,
                            out=out, include_states=include_states,
                            driver_state=driver_state)
        result.scenario = self.scenario
        result.system = self.system
        return result

    def linearise(self, parameters: dict | None = None, speed: float | None = None, **options):
        """The linearised closed loop about the levitated equilibrium
        (:class:`simulate.linearise.Linearizer` on this very system: the states of the
        contact elements are held and left out, no second build without them)."""
        from .linearise import Linearizer

        if self._linearizer is None:
            self._linearizer = Linearizer(self.system)
        names = set(self._linearizer.system.parameter_names)
        values = {k: v for k, v in self.parameter_values(parameters).items() if k in names}
        return self._linearizer.linearise(values, speed=speed, **options)


def prepare(scenario, **options) -> Simulation:
    """A :class:`Simulation` of a scenario (a :class:`simulate.scenario.Scenario` or the path
    of a scenario file)."""
    if isinstance(scenario, (str, Path)):
        from .scenario import load_scenario
        scenario = load_scenario(scenario)
    return Simulation(scenario, **options)
