"""Integration of ``rhs(t, x, u, p)`` through output times, in chunks of time.

Python hands the integration chunks of output times, never single steps; one loop
(:meth:`Integrator.run`) does the chunks of every run: their length (about
``chunk_wall_time`` of wall time each, so progress updates and Ctrl-C wait at most that
long), the totals, the progress bar, stop requests and the divergence message. Methods:

``dopri5``  Dormand-Prince 5(4), PI step control, dense output at the output times
            (the default; chosen by measurement, see ``bench/``),
``rk4``     classical fixed-step Runge-Kutta (the seed's setup: explicit RK, 5 us),
``rk5``     fixed-step 5th-order Runge-Kutta (the Dormand-Prince 5th-order formula),
``cvodes``  SUNDIALS CVODES (BDF, Newton) through ``casadi.integrator`` with the compiled
            Jacobian ``jac_onboard_rhs``, for stiff cases,
``etdrk4``  exponential Runge-Kutta (Cox-Matthews ETDRK4, adaptive on a dyadic step grid,
            dense output): the stiff linear blocks of the Jacobian at the start exactly, the
            rest explicit (:mod:`simulate.exponential`, ``codegen/c_templates/etd.c``), for
            many kept modes; compiled driver only, output times on a uniform grid.

The first three run in the C driver ``codegen/c_templates/driver.c`` compiled together with
the CasADi C of the right-hand side (:mod:`codegen.driver` is its Python side); without a
compiler they run on CasADi's own evaluation (:mod:`simulate.fallback`: scipy's RK45 for
``dopri5``, the same fixed steps for ``rk4`` / ``rk5``).

Exogenous inputs u(t) (e.g. an accelerogram) are a table (t_k, u_k) interpolated linearly in
time inside the driver and held constant outside it. This keeps recorded signals out of the
generated code (no rebuild for a new record) while the inputs stay exact at the samples.
Analytic base motions (sine, shock pulses) are written in the rhs as functions of t and p.

Divergence (a non-finite state, ``|x_i|`` beyond ``state_limit[i]``, or a step below
``h_min``) stops the integration; the :class:`Solution` holds what was computed, the time and
the state component that blew up.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field

import casadi
import numpy as np

from onboard.codegen.driver import Call, Status, pointer
from onboard.errors import InputError

from . import interrupt
from .chunk import Chunk, first_bad, output_buffers, per_state
from .exponential import EtdDriver
from .fallback import AdaptiveFallback, FixedStepFallback
from .progress import Progress

METHODS = ("dopri5", "rk4", "rk5", "cvodes", "etdrk4")
INTERRUPTED = "interrupted (Ctrl-C or SIGTERM)"

_RUNAWAY_HINT = ("check the model with `onboard simulate --check` (an unstable controller or "
                 "a wrong sign makes the rotor run away); for a contact stiffer than the step "
                 "allows, lower [solver] max_step or step, or use method = \"cvodes\"")
#: What to try, per stop status: the fixes a rotordynamics user can act on.
STATUS_HINT = {
    Status.NONFINITE: _RUNAWAY_HINT,
    Status.LIMIT: _RUNAWAY_HINT,
    Status.HMIN: "the system is stiff here (hard contact, high modes): use method = "
                 "\"cvodes\", keep fewer modes, or soften the contact smoothing",
    Status.MAXSTEPS: "raise [solver] max_step or use method = \"cvodes\" for a stiff system",
    Status.EVAL: "a force law was evaluated outside its domain; check the model's fields",
}


@dataclass
class SolverSettings:
    """Integrator settings (SI: times in s).

    rtol, atol : relative and absolute tolerances of the adaptive methods (error per step,
        RMS norm over the states of e_i / (atol_i + rtol |x_i|)); atol is a number or one
        number per state (states of different units: m, A, N, rad/s).
    step : fixed step of ``rk4`` / ``rk5`` in s (the seed used 5 us).
    h_min, max_step : bounds of the adaptive step in s.
    max_steps : steps allowed in one chunk.
    state_limit : |x_i| beyond this stops the run as diverged (scalar or one per state).
    """

    method: str = "dopri5"
    rtol: float = 1e-6
    atol: float = 1e-9
    step: float = 5e-6
    h_min: float = 1e-13
    max_step: float = math.inf
    max_steps: int = 50_000_000
    state_limit: object = math.inf

    def __post_init__(self):
        if self.method not in METHODS:
            raise InputError(None, "solver.method", self.method, f"one of {', '.join(METHODS)}")
        for name in ("rtol", "step", "max_step"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and value > 0):
                raise InputError(None, f"solver.{name}", value, "a positive number")
        atol = np.asarray(self.atol, dtype=float) if not isinstance(self.atol, str) else None
        if atol is None or atol.ndim > 1 or not np.all(atol > 0):
            raise InputError(None, "solver.atol", self.atol,
                             "a positive number or one positive number per state")
        if not (self.h_min >= 0):
            raise InputError(None, "solver.h_min", self.h_min, "a non-negative number")

    def attributes(self) -> dict:
        """Flat, netCDF-friendly description of the settings."""
        out = asdict(self)
        for name in ("state_limit", "atol"):
            value = np.asarray(getattr(self, name), dtype=float)
            out[name] = float(value) if value.ndim == 0 else [float(v) for v in value]
        return out


@dataclass
class Solution:
    """Outputs at the requested times, with statistics and the final status.

    status : "completed", "partial" (interrupted) or "diverged".
    message : one line; for a diverged run it names the time and the state component.
    stats : totals over the chunks: n_steps, n_rejected, n_rhs, wall_time (s), chunks.
    """

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    status: str
    message: str = ""
    n_steps: int = 0
    n_rejected: int = 0
    n_rhs: int = 0
    wall_time: float = 0.0
    bad_component: int = -1
    t_bad: float = math.nan
    stats: dict = field(default_factory=dict)


# ------------------------------------------------------------------------- drivers
class _InputTable:
    """Exogenous inputs u(t): times t_k (s, strictly increasing) and values u_k (nu each)."""

    def __init__(self, nu: int, u_table):
        if u_table is None:
            self.t = np.zeros(0)
            self.u = np.zeros((0, nu))
        else:
            t_u, values = u_table
            self.t = np.ascontiguousarray(np.asarray(t_u, dtype=float).ravel())
            self.u = np.ascontiguousarray(np.asarray(values, dtype=float).reshape(len(self.t), nu))
            if len(self.t) > 1 and np.any(np.diff(self.t) <= 0):
                raise InputError(None, "inputs.time", "not increasing", "strictly increasing times")

    def __call__(self, t: float) -> np.ndarray:
        """Linear interpolation, constant outside the table (same rule as the C driver)."""
        if self.u.shape[1] == 0 or len(self.t) == 0:
            return np.zeros(self.u.shape[1])
        return np.array([np.interp(t, self.t, self.u[:, j]) for j in range(self.u.shape[1])])


class _CDriver:
    """The compiled driver of a library; holds its state buffer between chunks."""

    def __init__(self, library, system, settings: SolverSettings, t0, x0, p, table: _InputTable):
        self.driver = library.driver
        self.system = system
        nx = system.nx
        # arrays the call structure points into: kept alive with the instance
        self.state = self.driver.new_state(t0, x0)
        self.p = np.ascontiguousarray(p, dtype=float)
        self.table = table
        self.atol = per_state(settings.atol, nx)
        self.limit = per_state(settings.state_limit, nx)
        self.call = Call(
            method=self.driver.method_codes[settings.method], nx=nx, nu=system.nu,
            ny=system.ny, p=pointer(self.p), n_table=len(table.t), t_table=pointer(table.t),
            u_table=pointer(table.u), rtol=settings.rtol, atol=pointer(self.atol),
            h_fixed=settings.step, h_min=settings.h_min, h_max=settings.max_step,
            max_steps=settings.max_steps, x_limit=pointer(self.limit),
            state=pointer(self.state))

    #: advance() writes into caller buffers (Integrator.run: no copy of the chunks)
    writes_into = True

    def advance(self, t_out: np.ndarray, buffers=None) -> Chunk:
        nx, ny = self.system.nx, self.system.ny
        t_out = np.ascontiguousarray(t_out, dtype=float)
        n = len(t_out)
        x_out, y_out = output_buffers(n, nx, ny, buffers)
        call = self.call
        call.n_out, call.t_out = n, pointer(t_out)
        call.x_out, call.y_out = pointer(x_out), pointer(y_out)
        start = time.perf_counter()
        status = self.driver.integrate(call)
        wall = time.perf_counter() - start
        done = call.n_done
        return Chunk(t=t_out[:done], x=x_out[:done], y=y_out[:done, :ny], status=status,
                     n_steps=call.n_steps, n_rejected=call.n_rejected, n_rhs=call.n_rhs,
                     bad_component=call.bad_component, t_bad=call.t_bad, wall_time=wall)

    @property
    def current_state(self):
        return self.driver.read_state(self.state, self.system.nx)


# ---------------------------------------------------------------------------- CVODES driver
class _CvodesDriver:
    """CVODES through ``casadi.integrator`` (restarted at each chunk)."""

    def __init__(self, library, system, settings: SolverSettings, t0, x0, p, table: _InputTable):
        self.system, self.s, self.table = system, settings, table
        # the compiled rhs when its library carries the state Jacobian (compile_system(...,
        # jacobian=True)); else CasADi's own evaluation, which CasADi differentiates itself
        if library is not None and "jac_onboard_rhs" in library.functions:
            rhs = library.functions["onboard_rhs"]
        else:
            rhs = system.rhs
        self.rhs = rhs
        self.p = np.asarray(p, dtype=float)
        self.t = float(t0)
        self.x = np.array(x0, dtype=float)
        self.limit = per_state(settings.state_limit, system.nx)
        t = casadi.MX.sym("t")
        x = casadi.MX.sym("x", system.nx)
        pp = casadi.MX.sym("p", system.np)
        if system.nu and len(table.t) > 1:
            interp = casadi.interpolant("u_of_t", "linear", [table.t], table.u.ravel(order="F"))
            u = interp(casadi.fmin(casadi.fmax(t, table.t[0]), table.t[-1]))
        elif system.nu and len(table.t) == 1:
            u = casadi.DM(table.u[0])
        else:
            u = casadi.DM.zeros(system.nu, 1)
        self.dae = {"t": t, "x": x, "p": pp, "ode": rhs(t, x, u, pp)}
        self.out = (library.functions["onboard_out"] if library is not None
                    and "onboard_out" in library.functions else system.out)

    def advance(self, t_out) -> Chunk:
        start = time.perf_counter()
        t_out = np.asarray(t_out, dtype=float)
        grid = t_out[t_out > self.t]
        xs = np.zeros((len(t_out), self.system.nx))
        head = len(t_out) - len(grid)
        xs[:head] = self.x
        status, bad, t_bad, steps = Status.OK, -1, math.nan, 0
        if len(grid):
            # CVODES takes one absolute tolerance here: the smallest of a per-state atol
            opts = {"abstol": float(np.min(np.asarray(self.s.atol, dtype=float))),
                    "reltol": self.s.rtol, "max_num_steps": 10 ** 9,
                    "newton_scheme": "direct", "linear_solver": "csparse"}
            if math.isfinite(self.s.max_step):
                opts["max_step_size"] = self.s.max_step
            try:
                solver = casadi.integrator("cvodes_chunk", "cvodes", self.dae, self.t, grid, opts)
                result = solver(x0=self.x, p=self.p)
                xs[head:] = np.asarray(result["xf"]).T
                stats = solver.stats()
                steps = int(stats.get("nsteps", 0))
            except RuntimeError:
                status, t_bad = Status.HMIN, self.t
                xs = xs[:head]
        n = len(xs)
        rows = np.flatnonzero(np.any(~np.isfinite(xs) | (np.abs(xs) > self.limit), axis=1))
        if rows.size:
            n = int(rows[0])
            bad, status = first_bad(xs[n], self.limit)
            t_bad = float(t_out[n])
        xs = xs[:n]
        if n:
            self.t, self.x = float(t_out[n - 1]), xs[-1].copy()
        ys = np.zeros((n, self.system.ny))
        if n and self.system.ny:
            outmap = self.out.map(n)
            ys = np.asarray(outmap(t_out[:n].reshape(1, -1),
                                   xs.T, np.column_stack([self.table(t) for t in t_out[:n]])
                                   if self.system.nu else np.zeros((0, n)), self.p)).T
        return Chunk(t=t_out[:n], x=xs, y=ys, status=status, n_steps=steps, n_rejected=0,
                     n_rhs=0, bad_component=bad, t_bad=t_bad, wall_time=time.perf_counter() - start)

    @property
    def current_state(self):
        return self.t, self.x.copy()


# ---------------------------------------------------------------------------------- public
class Integrator:
    """One run: holds the driver state so that successive :meth:`advance` calls continue it.

    Parameters
    ----------
    system, library : from :func:`codegen.compile.compile_system`.
    settings : SolverSettings
    t0 : float, initial time (s); x0 : initial state; p : parameter vector.
    u_table : (t_k, u_k) with u_k of shape (len(t_k), nu), or None for no inputs / zeros.
    """

    def __init__(self, system, library, settings: SolverSettings, t0: float, x0, p,
                 u_table=None):
        x0 = np.asarray(x0, dtype=float).ravel()
        p = np.asarray(p, dtype=float).ravel()
        if x0.size != system.nx:
            raise InputError(None, "initial_state", f"{x0.size} values", f"{system.nx} values")
        if p.size != system.np:
            raise InputError(None, "parameters", f"{p.size} values", f"{system.np} values")
        table = _InputTable(system.nu, u_table)
        self.system, self.settings = system, settings
        self.t_last = float(t0)
        compiled = library is not None and library.compiled
        if settings.method == "etdrk4":
            self.driver = EtdDriver(library if compiled else None, system, settings, t0, x0,
                                    p, table)
        elif settings.method == "cvodes":
            self.driver = _CvodesDriver(library if compiled else None, system, settings, t0, x0,
                                        p, table)
        elif compiled:
            self.driver = _CDriver(library, system, settings, t0, x0, p, table)
        elif settings.method == "dopri5":
            self.driver = AdaptiveFallback(system, settings, t0, x0, p, table)
        else:
            self.driver = FixedStepFallback(system, settings, t0, x0, p, table)

    def advance(self, t_out, buffers=None) -> Chunk:
        """Integrate through the output times ``t_out`` (ascending, >= the last output).
        ``buffers``: (x, y) arrays of at least len(t_out) rows (see :func:`output_buffers`)
        that a compiled driver writes the chunk's states and outputs into (the chunk's x
        and y are then views of them); other drivers ignore them."""
        t_out = np.asarray(t_out, dtype=float).ravel()
        if t_out.size and (t_out[0] < self.t_last or np.any(np.diff(t_out) < 0)):
            raise InputError(None, "output_times", f"{t_out[0]!r}...",
                             f"ascending times from {self.t_last!r} on")
        if buffers is not None and getattr(self.driver, "writes_into", False):
            chunk = self.driver.advance(t_out, buffers)
        else:
            chunk = self.driver.advance(t_out)
        if chunk.t.size:
            self.t_last = float(chunk.t[-1])
        return chunk

    @property
    def current_state(self):
        """(time in s, state) where the driver stands."""
        return self.driver.current_state

    def run(self, t_out, *, progress=False, chunk_wall_time: float = 0.25,
            first_chunk_duration: float = 1e-3, chunk_outputs: int | None = None,
            state_names=None) -> Solution:
        """Integrate through all output times ``t_out`` (s), chunk after chunk.

        The first chunk spans ``first_chunk_duration`` (s) of output times; each next one is
        scaled by ``chunk_wall_time / wall time of the last chunk`` (within x0.25 .. x4, at
        least one output), so that a chunk takes about ``chunk_wall_time`` s.
        ``chunk_outputs`` fixes the chunk length instead (CVODES restarts at every chunk,
        so its results depend on the chunk boundaries; the other methods' do not).
        ``progress``: the progress bar (True, False, None: on a terminal). SIGINT / SIGTERM
        stop the run after the chunk in flight (status "partial"); a divergence stops it
        with a one-line message naming the time and the state (``state_names``).
        """
        t_out = np.asarray(t_out, dtype=float).ravel()
        schedule = _ChunkSchedule(t_out, chunk_wall_time, first_chunk_duration, chunk_outputs)
        parts = _Parts(self.system, t_out.size)
        duration = float(t_out[-1] - t_out[0]) if t_out.size else 0.0
        with Progress(duration, progress) as bar, interrupt.stop_requests():
            try:
                index = 0
                while index < t_out.size:
                    chunk = self.advance(t_out[index:index + schedule.length],
                                         parts.buffers(index))
                    index += schedule.length
                    parts.add(chunk)
                    if chunk.t.size:
                        bar.update_to(float(chunk.t[-1] - t_out[0]))
                    if chunk.status != Status.OK:
                        parts.diverged(chunk, divergence_message(
                            chunk, state_names, self.current_state[1],
                            self.settings.state_limit))
                        break
                    if interrupt.requested():
                        parts.status, parts.message = "partial", INTERRUPTED
                        break
                    schedule.adapt(chunk.wall_time)
            except KeyboardInterrupt:
                parts.status, parts.message = "partial", INTERRUPTED
        return parts.solution()


class _ChunkSchedule:
    """Number of output times in the next chunk (see :meth:`Integrator.run`)."""

    def __init__(self, t_out, chunk_wall_time, first_chunk_duration, chunk_outputs):
        self.fixed = chunk_outputs is not None
        self.chunk_wall_time = chunk_wall_time
        if self.fixed:
            self.length = int(chunk_outputs)
        else:
            dt_out = float(np.median(np.diff(t_out))) if t_out.size > 1 else 1.0
            self.length = max(1, int(round(first_chunk_duration / dt_out)))

    def adapt(self, wall_time: float) -> None:
        if not self.fixed and wall_time > 0:
            factor = min(4.0, max(0.25, self.chunk_wall_time / wall_time))
            self.length = max(1, int(self.length * factor))


class _Parts:
    """The chunks of a run so far, their totals and the run's status. The states and
    outputs go into arrays of the whole run (allocated once: no concatenation at the end);
    a compiled driver writes into them directly (:meth:`buffers`), the others' chunks are
    copied in."""

    def __init__(self, system, n_out: int):
        self.system = system
        self.ts = []
        self.x = np.zeros((n_out, system.nx))
        self.y = np.zeros((n_out, max(system.ny, 1)))
        self.count = 0
        self.totals = {"n_steps": 0, "n_rejected": 0, "n_rhs": 0, "wall_time": 0.0,
                       "chunks": 0}
        self.status, self.message = "completed", ""
        self.bad_component, self.t_bad = -1, math.nan

    def buffers(self, index: int):
        """(x, y) views from output ``index`` on, for the next chunk to write into."""
        return self.x[index:], self.y[index:]

    def add(self, chunk: Chunk) -> None:
        n, ny = len(chunk.t), self.system.ny
        self.ts.append(chunk.t)
        x, y = self.x[self.count:self.count + n], self.y[self.count:self.count + n, :ny]
        if not np.shares_memory(chunk.x, x):
            x[:] = chunk.x
        if ny and not np.shares_memory(chunk.y, y):
            y[:] = chunk.y
        self.count += n
        for key in ("n_steps", "n_rejected", "n_rhs", "wall_time"):
            self.totals[key] += getattr(chunk, key)
        self.totals["chunks"] += 1

    def diverged(self, chunk: Chunk, message: str) -> None:
        self.status, self.message = "diverged", message
        self.bad_component, self.t_bad = chunk.bad_component, chunk.t_bad

    def solution(self) -> Solution:
        totals, n, ny = self.totals, self.count, self.system.ny
        full = n == len(self.x)
        return Solution(
            t=np.concatenate(self.ts) if self.ts else np.zeros(0),
            x=self.x if full else self.x[:n].copy(),
            y=self.y[:, :ny] if full and ny == self.y.shape[1] else self.y[:n, :ny].copy(),
            status=self.status, message=self.message, bad_component=self.bad_component,
            t_bad=self.t_bad, stats=totals, n_steps=totals["n_steps"],
            n_rejected=totals["n_rejected"], n_rhs=totals["n_rhs"],
            wall_time=totals["wall_time"])


def divergence_message(chunk: Chunk, state_names=None, state=None, state_limit=None) -> str:
    """One line: what stopped the run, when, and which state component(s).

    With the state at the stop (``state``) and the limits, every component that is
    non-finite or beyond its limit is named (up to five), the first one found first."""
    def label(i):
        return (state_names[i] if state_names is not None and i < len(state_names)
                else f"x[{i}]")

    bad = [chunk.bad_component] if chunk.bad_component >= 0 else []
    if state is not None and chunk.status in (Status.NONFINITE, Status.LIMIT):
        x = np.asarray(state, dtype=float)
        limit = np.broadcast_to(np.asarray(math.inf if state_limit is None else state_limit,
                                           dtype=float), x.shape)
        others = np.flatnonzero(~np.isfinite(x) | (np.abs(x) > limit))
        bad += [int(i) for i in others if int(i) not in bad]
    text = Status(chunk.status).text
    names = ", ".join(label(i) for i in bad[:5]) + (f" (+{len(bad) - 5} more)" if len(bad) > 5 else "")
    where = (f" in state {names}" if len(bad) == 1 else f" in states {names}") if bad else ""
    hint = STATUS_HINT.get(chunk.status)
    return (f"diverged at t = {chunk.t_bad:.9g} s: {text}{where}"
            + (f"; hint: {hint}" if hint else ""))


def integrate(system, library, t_out, x0, p, settings: SolverSettings | None = None, *,
              u_table=None, chunk_outputs: int = 2000, state_names=None) -> Solution:
    """Integrate from ``t_out[0]`` (s) through all output times in chunks of
    ``chunk_outputs`` output times: :meth:`Integrator.run` of a new :class:`Integrator`."""
    settings = settings or SolverSettings()
    t_out = np.asarray(t_out, dtype=float).ravel()
    integrator = Integrator(system, library, settings, t_out[0], x0, p, u_table)
    return integrator.run(t_out, chunk_outputs=chunk_outputs, state_names=state_names)
