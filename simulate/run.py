"""Runner: system -> compiled library -> parameters -> chunked integration -> Dataset.

:func:`run_system` runs a built :class:`codegen.rhs.System` (part C's builder) with given
parameter overrides, initial state, output times and solver settings; :func:`run_scenario`
does the whole chain from a scenario file (:mod:`simulate.scenario`).

The integration goes in chunks of output times; the chunk length adapts so that one chunk
takes about ``chunk_wall_time`` seconds of wall time (0.25 s), which bounds the delay of a
progress update and of Ctrl-C: Ctrl-C or SIGTERM during a run ends it after the chunk in
flight, and what was computed so far is returned (and written) with status ``partial``. A
diverging run (non-finite state, a state beyond its limit, a collapsing step) stops at the
time and state component that blew up: status ``diverged`` with a one-line message.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from onboard.codegen.compile import compile_system
from onboard.codegen.errors import InputError

from .equilibrium import newton_equilibrium
from .integrate import Integrator, SolverSettings
from .results import build_dataset, write_netcdf


#: |x_i| beyond this (SI units) stops a scenario run as diverged
DEFAULT_STATE_LIMIT = 1e6


@dataclass
class RunResult:
    dataset: object
    status: str
    message: str
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    compile_time: float
    cache_hit: bool
    compiled: bool
    wall_time: float
    n_steps: int
    n_rejected: int
    n_rhs: int
    path: Path | None = None
    stats: dict = field(default_factory=dict)
    scenario: object = None
    system: object = None


def file_hash(path) -> str:
    """SHA-256 of a file's bytes ("" when there is no file)."""
    if not path:
        return ""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def compile_model_system(system, flags=None):
    """Compile part C's System (rhs + outputs) with the driver; returns (functions, library)."""
    return compile_system(system.rhs, system.outputs, system.structure_key, flags=flags)


def state_tolerances(system, displacement: float = 1e-8, current: float = 1e-6,
                     speed: float = 1e-3, force: float = 1e-4) -> np.ndarray:
    """Absolute tolerance per state, in each state's own unit (for
    :class:`simulate.integrate.SolverSettings` ``atol``): ``displacement`` (m) on the modal
    coordinates (mass-normalised modes: m kg^0.5, i.e. m for 1 kg of modal mass), the
    controller states (m) and any other length state (TDB races); ``displacement`` / 1 ms
    on the modal velocities; ``current`` (A) on the amplifier outputs; ``speed`` (rad/s) on
    the TDB race speeds and on the spin angle (rad); ``force`` (N) on force states (the
    generalised Dahl ribbon). A scalar atol treats 1e-9 rad/s of race
    speed like 1e-9 m of displacement. Measured on the shock benchmark with TDB contact
    (bench/RESULTS.md): at rtol 1e-3 this form (displacement 1e-8 m) costs what the scalar
    atol 1e-7 costs, with peak-force errors of 0.08 % (AMB) and 0.09 % (contact)."""
    atol = np.empty(system.nx)
    for i, name in enumerate(system.state_names):
        if name.startswith("q_dot."):
            atol[i] = displacement / 1e-3
        elif name.endswith("control_current"):
            atol[i] = current
        elif name.endswith("race_speed") or name == "spin_angle":
            atol[i] = speed
        elif name.endswith("_dot"):
            atol[i] = displacement / 1e-3
        elif "force" in name:          # Dahl ribbon forces (N)
            atol[i] = force
        else:
            atol[i] = displacement
    return atol


def levitated_state(system, p, *, t: float = 0.0, tolerance: float = 1e-9,
                    max_iterations: int = 40) -> np.ndarray:
    """The static equilibrium of the levitated rotor (x, SI): Newton on rhs(t, x, p) = 0 over
    every state except the spin angle and the TDB states (``tdb.*``: out of contact they
    carry no force; they keep their initial values), at zero spin speed (the unbalance load
    Omega^2 m r vanishes; gravity and the AMB currents that carry it remain). Without it a
    run starts from the undeflected rotor with zero currents and the AMBs catch it from a
    fall, a transient that reaches the TDBs of the example rotor (34 N at the NDE TDB).
    Raises InputError (one line) when Newton does not converge, e.g. AMBs that cannot carry
    the weight within their current limits."""
    p = np.array(p, dtype=float)
    for name in ("speed", "speed_final", "speed_ramp_rate"):
        if name in system.parameter_names:
            p[system.parameter_index(name)] = 0.0
    keep = [i for i, name in enumerate(system.state_names)
            if name != "spin_angle" and not name.startswith("tdb.")]
    x, residual, converged = newton_equilibrium(system, p, keep, t=t, tolerance=tolerance,
                                                max_iterations=max_iterations)
    if converged:
        return x
    raise InputError(None, "initial_state", f"max |rhs| = {residual:.3g}",
                     "a levitated static equilibrium (Newton did not converge)")


def _refuse_unread(system, p):
    """An override of a p entry that neither the rhs nor the outputs read changes nothing:
    refuse it (one line) instead of running with a silent default."""
    if not hasattr(system, "parameters_read"):
        return
    changed = [name for name, value, default in
               zip(system.parameter_names, p, system.parameter_defaults) if value != default]
    if not changed:
        return
    read = system.parameters_read()
    for name in changed:
        if name not in read:
            raise InputError(None, f"parameters.{name}", float(p[system.parameter_index(name)]),
                             "a parameter the built system reads (this one changes nothing; "
                             "it is structure or unused)")


def run_system(system, t_out, *, parameters: dict | None = None, x0=None,
               settings: SolverSettings | None = None, u_table=None, progress=None,
               compiled=None, attributes: dict | None = None, out=None,
               chunk_wall_time: float = 0.25, first_chunk_duration: float = 1e-3,
               include_states: bool = True) -> RunResult:
    """Integrate a built system through the output times ``t_out`` (s) and make the Dataset.

    ``parameters``: overrides {name: SI value} of the system's parameter defaults;
    ``x0``: initial state (default: the system's); ``compiled``: (functions, library) from
    :func:`compile_model_system` to reuse one build; ``out``: netCDF path written at the end
    (also after an interruption or a divergence). ``include_states`` writes the whole state
    history (variable ``state``, dims time x state_name); without it only ``final_state``
    (the state at the last output, to restart from) is written.
    """
    settings = settings or SolverSettings()
    t_out = np.asarray(t_out, dtype=float).ravel()
    if t_out.size < 1 or np.any(np.diff(t_out) <= 0):
        raise InputError(None, "output_times", f"{t_out.size} times", "increasing output times")
    functions, library = compiled or compile_model_system(system)
    limit = np.asarray(settings.state_limit, dtype=float)
    if limit.ndim == 0 and math.isfinite(float(limit)):
        # the spin angle grows without bound by design (Omega t): never a divergence
        vector = np.full(system.nx, float(limit))
        vector[[i for i, n in enumerate(system.state_names) if n == "spin_angle"]] = math.inf
        settings = dataclasses.replace(settings, state_limit=vector)
    p = system.parameter_vector(parameters or {})
    _refuse_unread(system, p)
    x0 = system.state_initial.copy() if x0 is None else np.asarray(x0, dtype=float)
    integrator = Integrator(functions, library, settings, t_out[0], x0, p, u_table)
    start = time.perf_counter()
    solution = integrator.run(t_out, progress=progress, chunk_wall_time=chunk_wall_time,
                              first_chunk_duration=first_chunk_duration,
                              state_names=system.state_names)
    wall = time.perf_counter() - start
    status, message, totals = solution.status, solution.message, solution.stats
    t, x, y = solution.t, solution.x, solution.y
    attrs = {
        "model_structure_hash": system.structure_key,
        "solver": settings.attributes(),
        "parameters": {n: float(v) for n, v in zip(system.parameter_names, p)},
        "message": message,
        "compiled": int(bool(library.compiled)),
        "compile_time_s": float(library.compile_time),
        "cache_hit": int(bool(library.cache_hit)),
        "wall_time_s": wall,
        "integration_wall_time_s": totals["wall_time"],
        "n_steps": totals["n_steps"], "n_rejected": totals["n_rejected"],
        "n_rhs": totals["n_rhs"], "n_chunks": totals["chunks"],
    }
    attrs.update(attributes or {})
    dataset = build_dataset(t, y, system.output_layout, x=x if include_states else None,
                            state_names=system.state_names if include_states else None,
                            state_units=getattr(system, "state_units", None),
                            attributes=attrs, status=status)
    if not include_states and x.shape[0]:
        dataset["final_state"] = (("state_name",), x[-1], {"units": "SI (see state_units)",
                                                          "time": float(t[-1])})
        dataset = dataset.assign_coords(state_name=[str(n) for n in system.state_names])
    path = write_netcdf(dataset, out) if out else None
    return RunResult(dataset=dataset, status=status, message=message, t=t, x=x, y=y,
                     compile_time=library.compile_time, cache_hit=library.cache_hit,
                     compiled=library.compiled, wall_time=wall, n_steps=totals["n_steps"],
                     n_rejected=totals["n_rejected"], n_rhs=totals["n_rhs"], path=path,
                     stats=totals)


# ------------------------------------------------------------------------------ scenarios
def scenario_parameters(scenario, system) -> dict:
    """Parameter overrides {name: SI value} of a scenario for a built system: what
    :meth:`simulate.scenario.Scenario.parameter_values` sets (speed profile, AMB shutdown,
    [overrides]), checked against the system. A model quantity that is not in p (structure:
    :func:`build_scenario_system` rebuilt the model with it, so the built system already
    holds the value) is left out; any other name the system does not read is an error (it
    would change nothing: a silent default)."""
    names = set(system.parameter_names)
    model_values = getattr(system, "model_values", {}) or {}
    values: dict[str, float] = {}
    for name, value in scenario.parameter_values().items():
        if name in names:
            values[name] = float(value)
            continue
        if name in model_values and abs(model_values[name] - float(value)) <= \
                1e-12 * max(1.0, abs(float(value))):
            continue  # structure, applied by the rebuild
        if name in scenario.overrides:
            raise InputError(scenario.file, f"overrides.{name}", value,
                             "a parameter name of the built model (one of its p entries)")
        if name == "speed_ramp_start":
            raise InputError(scenario.file, "speed.start_time", value,
                             "0 s (the engine ramps from t = 0)")
        if name.startswith("ambs."):
            raise InputError(scenario.file, "amb_shutdown.ambs", name.split(".")[1],
                             f"an AMB of the model with parameter {name}")
        raise InputError(scenario.file, f"overrides.{name}", value,
                         "a parameter name of the built model (one of its p entries)")
    return values


def parameters_in_use(system) -> set:
    """Names of the parameters that the compiled rhs or outputs actually read
    (:meth:`codegen.rhs.System.parameters_read`)."""
    return set(system.parameters_read())


def build_scenario_system(scenario):
    """The :class:`codegen.rhs.System` of a scenario.

    The system is built from the model file's nominal values and the scenario's overrides
    act through p, so that every variant of a study shares one compiled library (the
    pseudo-modal basis is then the nominal model's, like the seed's basis at a nominal
    bearing stiffness). Only when an override names a model quantity that the built system
    does not read from p (structure: geometry, a sampling delay, ...) is the system rebuilt
    from the overridden model.

    Plug-in point of the touchdown-bearing scenarios: a kind's ``options`` object may define
    ``force_elements(model)`` and ``extra_stations(model)``.
    """
    from onboard.codegen.rhs import build_system

    options = scenario.options

    def build(model):
        elements = list(options.force_elements(model)) if hasattr(options, "force_elements") else []
        stations = list(options.extra_stations(model)) if hasattr(options, "extra_stations") else []
        return build_system(model, extra_elements=elements, base_motion=scenario.base_motion,
                            extra_stations=stations,
                            gravity_follows_base=bool(getattr(scenario, "gravity_follows_base",
                                                              False)))

    system = build(scenario.model)
    model_names = set(scenario.model.parameters())
    overridden = [name for name in scenario.overrides if name in model_names]
    if overridden:
        in_p = system.parameters_read()
        if any(name not in in_p for name in overridden):
            system = build(scenario.model_with_overrides())
    return system


def _starts_levitated(scenario) -> bool:
    """A scenario whose kind adds force elements (the TDB kinds) on a model with AMBs that
    are not shut down at t = 0 starts from :func:`levitated_state`: contact must come from
    the scenario (a shutdown, base motion), not from the AMBs catching the rotor at t = 0.
    Other scenarios keep the undeflected start (their figures in bench/ and the rig notes)."""
    if not hasattr(scenario.options, "force_elements") or not scenario.model.ambs:
        return False
    shutdown = scenario.amb_shutdown
    return shutdown is None or shutdown.time > 0.0


def run_scenario(path, *, out=None, progress=None, settings: SolverSettings | None = None,
                 include_states: bool = False):
    """Load a scenario file, build, compile, integrate and return the :class:`RunResult`
    (written to ``out`` if given). TDB scenarios start levitated (:func:`_starts_levitated`). The state history is left out of the results by default
    (49 states at 10 kHz are 3.9 MB per simulated second); ``final_state`` is always there."""
    from .scenario import load_scenario

    scenario = load_scenario(path)
    system = build_scenario_system(scenario)
    settings = settings or scenario.solver.settings()
    if np.all(np.asarray(settings.state_limit) == math.inf):
        # a state beyond 1e6 (SI: m, rad, A, modal m kg^0.5) has blown up by any measure
        settings = dataclasses.replace(settings, state_limit=DEFAULT_STATE_LIMIT)
    parameters = scenario_parameters(scenario, system)
    compiled = compile_system(system.rhs, system.outputs, system.structure_key,
                              jacobian=settings.method == "cvodes")
    text = Path(path).read_text()
    attributes = dict(scenario.attributes())
    attributes.update({"scenario": text, "scenario_name": scenario.name,
                       "model_file_hash": file_hash(scenario.model_file)})
    x0 = None
    if _starts_levitated(scenario):
        x0 = levitated_state(system, system.parameter_vector(parameters))
        attributes["initial_state"] = "levitated static equilibrium (simulate.run.levitated_state)"
    result = run_system(system, scenario.output_times, parameters=parameters, x0=x0,
                        settings=settings, progress=progress, compiled=compiled,
                        attributes=attributes, out=out, include_states=include_states)
    result.scenario = scenario
    result.system = system
    return result
