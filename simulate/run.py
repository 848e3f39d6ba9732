"""Runner: system -> compiled library -> parameters -> chunked integration -> Dataset.

:func:`run_system` runs a built :class:`codegen.rhs.System` with given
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
from onboard.codegen.limits import check_count
from onboard.errors import InputError

from .caps import check_rotor_held, memory_estimate, output_width

from .integrate import Integrator, SolverSettings
from .prepared import DEFAULT_STATE_LIMIT, refuse_unread
from .results import results_content, write_netcdf


@dataclass
class RunResult:
    """A run's results: ``content`` (a :class:`simulate.results_file.ResultsContent`, or the
    ``xarray.Dataset`` once :attr:`dataset` was asked for or set) and its statistics."""

    content: object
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

    @property
    def dataset(self):
        """The results ``xarray.Dataset`` (made from :attr:`content` on first use: xarray
        is imported only then; writing :attr:`content` needs no xarray)."""
        from .results_file import ResultsContent

        if isinstance(self.content, ResultsContent):
            self.content = self.content.to_dataset()
        return self.content

    @dataset.setter
    def dataset(self, value) -> None:
        self.content = value


def file_hash(path) -> str:
    """SHA-256 of a file's bytes ("" when there is no file)."""
    if not path:
        return ""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


#: state unit -> which absolute tolerance of :func:`state_tolerances` it takes
TOLERANCE_OF_UNIT = {"m": "displacement", "m*kg^0.5": "displacement", "1": "displacement",
                     "m/s": "rate", "m*kg^0.5/s": "rate", "A": "current",
                     "rad/s": "speed", "rad": "speed", "N": "force", "m/s^2": "acceleration"}


def state_tolerances(system, displacement: float = 1e-8, current: float = 1e-6,
                     speed: float = 1e-3, force: float = 1e-4,
                     acceleration: float = 1e-4) -> np.ndarray:
    """Absolute tolerance per state from its declared unit (for
    :class:`simulate.integrate.SolverSettings` ``atol``; :data:`TOLERANCE_OF_UNIT`):
    ``displacement`` (m) on lengths (the controller states, TDB races), on the modal
    coordinates (mass-normalised modes: m kg^0.5, i.e. m for 1 kg of modal mass) and on the
    base-orientation quaternion (1); ``displacement`` / 1 ms on rates (m/s, modal
    m kg^0.5/s); ``current`` (A) on the amplifier outputs; ``speed`` (rad/s) on the TDB race
    speeds and on the spin angle (rad); ``force`` (N) on force states (the generalised Dahl
    ribbon); ``acceleration`` (m/s^2) on the accelerometer states of the feedforward
    (codegen.accelerometer: 1e-4 m/s^2 times the rig's |K_ff| ~ 0.03 A s^2/m is 3e-6 A, the
    order of the current tolerance). A scalar atol treats 1e-9 rad/s of race speed like 1e-9 m of displacement.
    Measured on the shock benchmark with TDB contact (bench/RESULTS.md): at rtol 1e-3 this
    form (displacement 1e-8 m) costs what the scalar atol 1e-7 costs, with peak-force errors
    of 0.08 % (AMB) and 0.09 % (contact). A unit outside the table is refused (one line)."""
    values = {"displacement": displacement, "rate": displacement / 1e-3, "current": current,
              "speed": speed, "force": force, "acceleration": acceleration}
    atol = np.empty(system.nx)
    for i, (name, unit) in enumerate(zip(system.state_names, system.state_units)):
        if unit not in TOLERANCE_OF_UNIT:
            raise InputError(None, f"states.{name}.unit", unit,
                             "a unit with a tolerance: " + ", ".join(TOLERANCE_OF_UNIT))
        atol[i] = values[TOLERANCE_OF_UNIT[unit]]
    return atol


def _run_attributes(system, settings, p, message, library, wall, totals, extra) -> dict:
    """Provenance attributes of a run's Dataset (structure, solver, p, counts, build)."""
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
    attrs.update(build_provenance(library))
    attrs.update(extra or {})
    return attrs


def run_system(system, t_out, *, parameters: dict | None = None, x0=None,
               settings: SolverSettings | None = None, u_table=None, progress=None,
               compiled=None, attributes: dict | None = None, out=None,
               chunk_wall_time: float = 0.25, first_chunk_duration: float = 1e-3,
               include_states: bool = True, driver_state=None) -> RunResult:
    """Integrate a built system through the output times ``t_out`` (s) and make the Dataset.

    ``parameters``: overrides {name: SI value} of the system's parameter defaults;
    ``x0``: initial state (default: the system's); ``compiled``: (functions, library) from
    :func:`codegen.compile.compile_system` to reuse one build; ``out``: netCDF path written at the end
    (also after an interruption or a divergence). ``include_states`` writes the whole state
    history (variable ``state``, dims time x state_name); without it only ``final_state``
    (the state at the last output, to restart from) is written. A partial run of the
    compiled driver also writes ``driver_state`` (its state buffer where it stopped: time,
    state, step size, ...); ``driver_state`` = (that buffer, the last output time done)
    given, with ``x0`` the state there and ``t_out`` the outputs still to do, continues from that buffer exactly as the
    interrupted run would have (simulate/resume.py).
    """
    settings = settings or SolverSettings()
    t_out = np.asarray(t_out, dtype=float).ravel()
    if t_out.size < 1 or np.any(np.diff(t_out) <= 0):
        raise InputError(None, "output_times", f"{t_out.size} times", "increasing output times")
    functions, library = compiled or compile_system(system.rhs, system.outputs,
                                                    system.structure_key)
    limit = np.asarray(settings.state_limit, dtype=float)
    if limit.ndim == 0 and math.isfinite(float(limit)):
        # the spin angle grows without bound by design (Omega t): never a divergence
        vector = np.full(system.nx, float(limit))
        vector[[i for i, n in enumerate(system.state_names) if n == "spin_angle"]] = math.inf
        settings = dataclasses.replace(settings, state_limit=vector)
    ny = output_width(system)
    check_count("output_bytes", memory_estimate(t_out.size, system.nx, ny, include_states),
                field="output_times", shown=f"{t_out.size} samples x ({system.nx} states, "
                                            f"{ny} outputs)")
    p = system.parameter_vector(parameters or {})
    refuse_unread(system, p)
    x0 = system.state_initial.copy() if x0 is None else np.asarray(x0, dtype=float)
    integrator = Integrator(functions, library, settings, t_out[0], x0, p, u_table)
    if driver_state is not None:
        restore_driver(integrator, *driver_state)
    start = time.perf_counter()
    solution = integrator.run(t_out, progress=progress, chunk_wall_time=chunk_wall_time,
                              first_chunk_duration=first_chunk_duration,
                              state_names=system.state_names)
    wall = time.perf_counter() - start
    status, message, totals = solution.status, solution.message, solution.stats
    t, x, y = solution.t, solution.x, solution.y
    if status == "partial" and t.size == t_out.size:
        status, message = "completed", ""    # the stop request came after the last output
    attrs = _run_attributes(system, settings, p, message, library, wall, totals, attributes)
    dataset = results_content(t, y, system.output_layout, x=x if include_states else None,
                              state_names=system.state_names if include_states else None,
                              state_units=system.state_units, attributes=attrs,
                              status=status)
    if not include_states and x.shape[0]:
        dataset.add_variable("final_state", ("state_name",), x[-1],
                             {"units": "SI (see state_units)", "time": float(t[-1])})
        dataset.add_coordinate("state_name", [str(n) for n in system.state_names])
    buffer = driver_buffer(integrator)
    if status == "partial" and buffer is not None:
        dataset.add_variable("driver_state", ("driver_state_index",), buffer.copy(), {
            "long_name": "state buffer of the compiled driver where the run stopped (time, "
                         "state, step size, ...: onboard simulate --resume)", "units": "1"})
    path = write_netcdf(dataset, out) if out else None
    return RunResult(content=dataset, status=status, message=message, t=t, x=x, y=y,
                     compile_time=library.compile_time, cache_hit=library.cache_hit,
                     compiled=library.compiled, wall_time=wall, n_steps=totals["n_steps"],
                     n_rejected=totals["n_rejected"], n_rhs=totals["n_rhs"], path=path,
                     stats=totals)


def driver_buffer(integrator):
    """The state buffer (float array) of a compiled driver, or None (CVODES, no compiler:
    those cannot continue bit for bit)."""
    driver = integrator.driver
    buffer = getattr(driver, "state", None)
    if hasattr(driver, "call") and isinstance(buffer, np.ndarray):
        return buffer
    return None


def restore_driver(integrator, saved, t_last: float) -> None:
    """Put a saved driver state buffer into the integrator's compiled driver (in place: the
    driver's call structure points into the buffer); ``t_last`` (s) is the last output time
    done (the driver itself may stand a step beyond it, its dense output covers the gap)."""
    buffer = driver_buffer(integrator)
    saved = np.asarray(saved, dtype=float)
    if buffer is None or buffer.shape != saved.shape:
        raise InputError(None, "driver_state", f"{saved.size} values",
                         "a partial results file of this compiled library and method")
    buffer[:] = saved
    integrator.t_last = float(t_last)


#: a model file up to this size (bytes) is copied into the results (attribute model_text)
MODEL_TEXT_LIMIT = 64 * 1024
#: environment variables that set the thread count of OpenMP and the BLAS libraries
THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                    "BLIS_NUM_THREADS", "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")


def thread_settings() -> dict:
    """The thread settings of this process: the variables of :data:`THREAD_VARIABLES` (""
    when unset), the CPU count and the CPUs this process may run on. The modal basis comes
    from LAPACK, whose threaded kernels sum in another order with another thread count
    (docs/reliability.md: OMP_NUM_THREADS 1 vs 2 moved the basis by 2.4e-10 relative)."""
    import os

    out = {name: os.environ.get(name, "") for name in THREAD_VARIABLES}
    out["cpu_count"] = os.cpu_count()
    if hasattr(os, "sched_getaffinity"):
        out["cpus_usable"] = len(os.sched_getaffinity(0))
    return out


def build_provenance(library) -> dict:
    """Results attributes of how the right-hand side was built and run: the compiler (path
    and ``--version`` first line, from the library's manifest), its flags (e.g.
    ``-march=native``: the numbers may differ on another CPU) and the thread settings."""
    manifest = getattr(library, "manifest", None) or {}
    if library.compiled:
        compiler = manifest.get("compiler") or library.compiler or ""
        version = manifest.get("compiler_version", "")
        flags = list(manifest.get("flags") or library.flags)
    else:
        compiler, version, flags = "none (CasADi Functions evaluated directly)", "", []
    return {"compiler": compiler, "compiler_version": version, "compiler_flags": flags,
            "threads": thread_settings()}


def provenance(simulation, path) -> dict:
    """Results-file attributes of a scenario file's run: the scenario's, its text, the
    model file's full SHA-256 (``model_file_hash``) and, when the model file is smaller than
    :data:`MODEL_TEXT_LIMIT`, its text (``model_text``; else the attribute says its size)."""
    attributes = dict(simulation.scenario.attributes())
    model_file = simulation.scenario.model_file
    attributes.update({"scenario": Path(path).read_text(),
                       "scenario_name": simulation.scenario.name,
                       "model_file_hash": file_hash(model_file)})
    if model_file:
        data = Path(model_file).read_bytes()
        attributes["model_text"] = (data.decode("utf-8") if len(data) < MODEL_TEXT_LIMIT else
                                    f"<not copied: {len(data)} bytes, at least "
                                    f"{MODEL_TEXT_LIMIT} (see model_file and model_file_hash)>")
    return attributes


def run_scenario(path, *, out=None, progress=None, settings: SolverSettings | None = None,
                 include_states: bool = False, simulation=None):
    """Load a scenario file, prepare it (:func:`simulate.prepared.prepare`: build, compile;
    or use ``simulation``, prepared from that file), integrate from its initial state and
    return the :class:`RunResult` (written to ``out`` if given). The state history is left
    out of the results by default (49 states at 10 kHz are 3.9 MB per simulated second);
    ``final_state`` is always there. A diverged run's hint names the likeliest cause
    (:func:`simulate.divergence.closed_loop_hint`)."""
    from .divergence import name_the_cause
    from .prepared import prepare

    if simulation is None:
        simulation = prepare(path, jacobian=None if settings is None
                             else settings.method == "cvodes")
    check_rotor_held(simulation.scenario)
    if settings is not None and np.all(np.asarray(settings.state_limit) == math.inf):
        settings = dataclasses.replace(settings, state_limit=DEFAULT_STATE_LIMIT)
    result = simulation.run(progress=progress, include_states=include_states,
                            attributes=provenance(simulation, path), settings=settings)
    if result.status == "diverged":
        name_the_cause(result, simulation)
    if out:
        result.path = write_netcdf(result.content, out)
    return result
