"""Integration of ``rhs(t, x, u, p)`` in compiled code, in chunks of time (issue 3, item 7).

Python hands the compiled code chunks of output times, never single steps. Methods:

``dopri5``  Dormand-Prince 5(4), PI step control, dense output at the output times
            (the default; chosen by measurement, see ``bench/``),
``rk4``     classical fixed-step Runge-Kutta (the seed's setup: explicit RK, 5 us),
``rk5``     fixed-step 5th-order Runge-Kutta (the Dormand-Prince 5th-order formula),
``cvodes``  SUNDIALS CVODES (BDF, Newton) through ``casadi.integrator`` with the compiled
            Jacobian ``jac_onboard_rhs``, for stiff cases.

The first three run in the C driver ``codegen/c_templates/driver.c`` compiled together with
the CasADi C of the right-hand side; without a compiler the same algorithms run in Python on
CasADi's own evaluation (:class:`_PythonDriver`, same tableau, same step control).

Exogenous inputs u(t) (e.g. an accelerogram) are a table (t_k, u_k) interpolated linearly in
time inside the driver and held constant outside it. This keeps recorded signals out of the
generated code (no rebuild for a new record) while the inputs stay exact at the samples.
Analytic base motions (sine, shock pulses) are written in the rhs as functions of t and p.

Divergence (a non-finite state, ``|x_i|`` beyond ``state_limit[i]``, or a step below
``h_min``) stops the integration; the :class:`Solution` holds what was computed, the time and
the state component that blew up.
"""

from __future__ import annotations

import ctypes
import math
import time
from dataclasses import asdict, dataclass, field

import casadi
import numpy as np

from onboard.codegen.errors import InputError

METHODS = ("dopri5", "rk4", "rk5", "cvodes")
_METHOD_CODE = {"dopri5": 0, "rk4": 1, "rk5": 2}
STATUS_TEXT = {0: "ok", 1: "non-finite state", 2: "state beyond its limit",
               3: "step size below h_min", 4: "too many steps in one chunk",
               5: "evaluation of rhs or outputs failed"}

# What to try, per stop status: the fixes a rotordynamics user can act on.
STATUS_HINT = {
    1: "check the model with `onboard simulate --check` (an unstable controller or a wrong "
       "sign makes the rotor run away); for a contact stiffer than the step allows, lower "
       "[solver] max_step or step, or use method = \"cvodes\"",
    2: "check the model with `onboard simulate --check` (an unstable controller or a wrong "
       "sign makes the rotor run away); for a contact stiffer than the step allows, lower "
       "[solver] max_step or step, or use method = \"cvodes\"",
    3: "the system is stiff here (hard contact, high modes): use method = \"cvodes\", keep "
       "fewer modes, or soften the contact smoothing",
    4: "raise [solver] max_step or use method = \"cvodes\" for a stiff system",
    5: "a force law was evaluated outside its domain; check the model's fields",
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
class Chunk:
    """What one call of the compiled driver returned."""

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    status: int
    n_steps: int
    n_rejected: int
    n_rhs: int
    bad_component: int
    t_bad: float
    wall_time: float


@dataclass
class Solution:
    """Outputs at the requested times, with statistics and the final status.

    status : "completed", "partial" (interrupted) or "diverged".
    message : one line; for a diverged run it names the time and the state component.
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


# ------------------------------------------------------------------------- C driver (ctypes)
_DOUBLE_P = ctypes.POINTER(ctypes.c_double)


def _ptr(array: np.ndarray):
    return array.ctypes.data_as(_DOUBLE_P)


class _InputTable:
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
    """Holds the driver state buffer between chunks; one instance per run."""

    def __init__(self, library, system, settings: SolverSettings, t0, x0, p, table: _InputTable):
        self.lib = library.driver
        fn = self.lib.onboard_integrate
        fn.restype = ctypes.c_int
        fn.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_int, _DOUBLE_P,
                       ctypes.c_int, _DOUBLE_P, _DOUBLE_P, ctypes.c_int, _DOUBLE_P, _DOUBLE_P,
                       _DOUBLE_P, _DOUBLE_P, _DOUBLE_P, _DOUBLE_P, _DOUBLE_P, _DOUBLE_P]
        self.fn = fn
        self.system = system
        self.method = _METHOD_CODE[settings.method]
        nx = system.nx
        self.state = np.zeros(self.lib.onboard_state_size(nx))
        self.state[0] = t0
        self.state[5:5 + nx] = x0
        self.p = np.ascontiguousarray(p, dtype=float)
        self.table = table
        self.atol = np.ascontiguousarray(np.broadcast_to(
            np.asarray(settings.atol, dtype=float), (nx,)).copy())
        self.settings = np.array([settings.rtol, float(np.min(self.atol)), settings.step,
                                  settings.h_min, min(settings.max_step, 1e300),
                                  float(settings.max_steps)])
        self.limit = np.ascontiguousarray(np.broadcast_to(
            np.asarray(settings.state_limit, dtype=float), (nx,)).copy())

    def advance(self, t_out: np.ndarray) -> Chunk:
        nx, ny = self.system.nx, self.system.ny
        t_out = np.ascontiguousarray(t_out, dtype=float)
        n = len(t_out)
        x_out = np.zeros((n, nx))
        y_out = np.zeros((n, max(ny, 1)))
        info = np.zeros(8)
        start = time.perf_counter()
        status = self.fn(self.method, nx, self.system.nu, ny, _ptr(self.p),
                         len(self.table.t), _ptr(self.table.t), _ptr(self.table.u),
                         n, _ptr(t_out), _ptr(self.settings), _ptr(self.atol), _ptr(self.limit),
                         _ptr(self.state), _ptr(x_out), _ptr(y_out), _ptr(info))
        wall = time.perf_counter() - start
        done = int(info[0])
        return Chunk(t=t_out[:done], x=x_out[:done], y=y_out[:done, :ny], status=int(status),
                     n_steps=int(info[1]), n_rejected=int(info[2]), n_rhs=int(info[3]),
                     bad_component=int(info[4]), t_bad=float(info[5]), wall_time=wall)

    @property
    def current_state(self):
        nx = self.system.nx
        return float(self.state[0]), self.state[5:5 + nx].copy()


# ---------------------------------------------------------------- Python mirror of the driver
_A = [[], [1 / 5], [3 / 40, 9 / 40], [44 / 45, -56 / 15, 32 / 9],
      [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729],
      [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656]]
_A = [np.array(row) for row in _A]   # once, not at every stage of every step
_C = [0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1]
_B = np.array([35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0])
_E = np.array([-71 / 57600, 0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
_P = np.array([
    [1, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
    [0, 0, 0, 0],
    [0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
    [0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
    [0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
    [0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
    [0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423]])


class _PythonDriver:
    """The C driver's algorithms on CasADi's own evaluation (no compiler)."""

    def __init__(self, system, settings: SolverSettings, t0, x0, p, table: _InputTable):
        self.system, self.s, self.table = system, settings, table
        self.p = np.asarray(p, dtype=float)
        self.t = float(t0)
        self.x = np.array(x0, dtype=float)
        self.h = 0.0
        self.err_old = 1e-4
        self.mode = 0
        self.K = np.zeros((7, system.nx))
        self.t_old, self.x_old = self.t, self.x.copy()
        self.limit = np.broadcast_to(np.asarray(settings.state_limit, dtype=float), (system.nx,))
        self.atol = np.broadcast_to(np.asarray(settings.atol, dtype=float), (system.nx,))
        self.n_rhs = 0

    def f(self, t, x):
        self.n_rhs += 1
        return np.asarray(self.system.rhs(t, x, self.table(t), self.p)).ravel()

    def y(self, t, x):
        if self.system.ny == 0:
            return np.zeros(0)
        return np.asarray(self.system.out(t, x, self.table(t), self.p)).ravel()

    def _bad(self, x):
        for i, v in enumerate(x):
            if not np.isfinite(v):
                return i, 1
            if abs(v) > self.limit[i]:
                return i, 2
        return -1, 0

    def advance(self, t_out) -> Chunk:
        start = time.perf_counter()
        self.n_rhs = 0
        t_out = np.asarray(t_out, dtype=float)
        xs, ys = [], []
        steps = rejected = 0
        status, bad, t_bad = 0, -1, math.nan
        s = self.s
        if s.method == "dopri5":
            if self.mode == 0:
                bad, status = self._bad(self.x)
                if status:
                    t_bad = self.t
                    return self._chunk(t_out, xs, ys, status, steps, rejected, bad, t_bad, start)
                self.K[0] = self.f(self.t, self.x)
                if self.h <= 0:
                    sc = self.atol + s.rtol * np.abs(self.x)
                    d0 = np.sqrt(np.mean((self.x / sc) ** 2))
                    d1 = np.sqrt(np.mean((self.K[0] / sc) ** 2))
                    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
                    h0 = min(h0, s.max_step)
                    f1 = self.f(self.t + h0, self.x + h0 * self.K[0])
                    d2 = np.sqrt(np.mean(((f1 - self.K[0]) / sc) ** 2)) / h0
                    h1 = (max(1e-6, h0 * 1e-3) if (d1 <= 1e-15 and d2 <= 1e-15)
                          else (0.01 / max(d1, d2)) ** 0.2)
                    self.h = min(100 * h0, h1, s.max_step)
                self.mode = 1
            for to in t_out:
                while self.t < to:
                    if steps + rejected >= s.max_steps:
                        status, t_bad = 4, self.t
                        return self._chunk(t_out, xs, ys, status, steps, rejected, bad, t_bad, start)
                    if self.mode == 2:
                        self.K[0] = self.K[6]
                        self.mode = 1
                    h = min(self.h, s.max_step)
                    t, x, K = self.t, self.x, self.K
                    for i in range(1, 6):
                        K[i] = self.f(t + _C[i] * h, x + h * (_A[i] @ K[:i]))
                    xn = x + h * (_B[:6] @ K[:6])
                    K[6] = self.f(t + h, xn)
                    scaled = h * (_E @ K) / (self.atol + s.rtol * np.maximum(np.abs(x), np.abs(xn)))
                    err = float(np.sqrt(np.mean(scaled ** 2)))
                    if not (np.isfinite(err) and err <= 1.0):
                        rejected += 1
                        self.h = h * (max(0.2, 0.9 * err ** -0.14) if np.isfinite(err) else 0.25)
                        if self.h < s.h_min:
                            t_bad = t
                            bad, kind = self._bad(xn)
                            status = 1 if kind == 1 else 3
                            if status == 3:
                                bad = int(np.argmax(np.abs(scaled)))
                            return self._chunk(t_out, xs, ys, status, steps, rejected, bad,
                                               t_bad, start)
                        continue
                    fac = 5.0 if err == 0 else 0.9 * err ** -0.14 * self.err_old ** 0.08
                    fac = min(5.0, max(0.2, fac))
                    self.err_old = max(err, 1e-4)
                    steps += 1
                    self.t_old, self.x_old = t, x.copy()
                    self.t, self.x = t + h, xn
                    self.mode = 2
                    self.h = h * fac
                    bad, status = self._bad(self.x)
                    if status:
                        t_bad = self.t
                        return self._chunk(t_out, xs, ys, status, steps, rejected, bad, t_bad, start)
                if to == self.t or self.mode != 2:
                    xo = self.x.copy()
                else:
                    hh = self.t - self.t_old
                    sig = (to - self.t_old) / hh
                    xo = self.x_old + hh * (self.K.T @ (_P @ sig ** np.arange(1, 5)))
                xs.append(xo)
                ys.append(self.y(to, xo))
        else:
            bad, status = self._bad(self.x)
            if status:
                return self._chunk(t_out, xs, ys, status, steps, rejected, bad, self.t, start)
            for to in t_out:
                dt = to - self.t
                if dt > 0:
                    n = max(1, math.ceil(dt / s.step - 1e-9))
                    hs = dt / n
                    t0 = self.t
                    for k in range(n):
                        ts, x = t0 + k * hs, self.x
                        if s.method == "rk4":
                            k1 = self.f(ts, x)
                            k2 = self.f(ts + hs / 2, x + hs / 2 * k1)
                            k3 = self.f(ts + hs / 2, x + hs / 2 * k2)
                            k4 = self.f(ts + hs, x + hs * k3)
                            self.x = x + hs / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
                        else:
                            K = np.zeros((6, len(x)))
                            K[0] = self.f(ts, x)
                            for i in range(1, 6):
                                K[i] = self.f(ts + _C[i] * hs, x + hs * (_A[i] @ K[:i]))
                            self.x = x + hs * (_B[:6] @ K)
                        steps += 1
                        bad, status = self._bad(self.x)
                        if status:
                            self.t = to if k + 1 == n else t0 + (k + 1) * hs
                            return self._chunk(t_out, xs, ys, status, steps, rejected, bad,
                                               self.t, start)
                    self.t = to
                xs.append(self.x.copy())
                ys.append(self.y(to, self.x))
        return self._chunk(t_out, xs, ys, status, steps, rejected, bad, t_bad, start)

    def _chunk(self, t_out, xs, ys, status, steps, rejected, bad, t_bad, start):
        n = len(xs)
        nx, ny = self.system.nx, self.system.ny
        return Chunk(t=np.asarray(t_out[:n]), x=np.array(xs).reshape(n, nx),
                     y=np.array(ys).reshape(n, ny), status=status, n_steps=steps,
                     n_rejected=rejected, n_rhs=self.n_rhs, bad_component=bad, t_bad=t_bad,
                     wall_time=time.perf_counter() - start)

    @property
    def current_state(self):
        return self.t, self.x.copy()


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
        self.limit = np.broadcast_to(np.asarray(settings.state_limit, dtype=float), (system.nx,))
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
        status, bad, t_bad, steps = 0, -1, math.nan, 0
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
                status, t_bad = 3, self.t
                xs = xs[:head]
        n = len(xs)
        for j in range(len(xs)):
            row = xs[j]
            bad_idx = np.flatnonzero(~np.isfinite(row) | (np.abs(row) > self.limit))
            if bad_idx.size:
                bad = int(bad_idx[0])
                status = 1 if not np.isfinite(row[bad]) else 2
                t_bad = float(t_out[j])
                n = j
                break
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
        if settings.method == "cvodes":
            self.driver = _CvodesDriver(library if (library and library.compiled) else None,
                                        system, settings, t0, x0, p, table)
        elif library is not None and library.compiled:
            self.driver = _CDriver(library, system, settings, t0, x0, p, table)
        else:
            self.driver = _PythonDriver(system, settings, t0, x0, p, table)

    def advance(self, t_out) -> Chunk:
        """Integrate through the output times ``t_out`` (ascending, >= the last output)."""
        t_out = np.asarray(t_out, dtype=float).ravel()
        if t_out.size and (t_out[0] < self.t_last or np.any(np.diff(t_out) < 0)):
            raise InputError(None, "output_times", f"{t_out[0]!r}...",
                             f"ascending times from {self.t_last!r} on")
        chunk = self.driver.advance(t_out)
        if chunk.t.size:
            self.t_last = float(chunk.t[-1])
        return chunk

    @property
    def current_state(self):
        return self.driver.current_state


def divergence_message(chunk: Chunk, state_names=None, state=None, state_limit=None) -> str:
    """One line: what stopped the run, when, and which state component(s).

    With the state at the stop (``state``) and the limits, every component that is
    non-finite or beyond its limit is named (up to five), the first one found first."""
    def label(i):
        return (state_names[i] if state_names is not None and i < len(state_names)
                else f"x[{i}]")

    bad = [chunk.bad_component] if chunk.bad_component >= 0 else []
    if state is not None and chunk.status in (1, 2):
        x = np.asarray(state, dtype=float)
        limit = np.broadcast_to(np.asarray(math.inf if state_limit is None else state_limit,
                                           dtype=float), x.shape)
        others = np.flatnonzero(~np.isfinite(x) | (np.abs(x) > limit))
        bad += [int(i) for i in others if int(i) not in bad]
    text = STATUS_TEXT.get(chunk.status, f"status {chunk.status}")
    names = ", ".join(label(i) for i in bad[:5]) + (f" (+{len(bad) - 5} more)" if len(bad) > 5 else "")
    where = (f" in state {names}" if len(bad) == 1 else f" in states {names}") if bad else ""
    hint = STATUS_HINT.get(chunk.status)
    return (f"diverged at t = {chunk.t_bad:.9g} s: {text}{where}"
            + (f"; hint: {hint}" if hint else ""))


def integrate(system, library, t_out, x0, p, settings: SolverSettings | None = None, *,
              u_table=None, chunk_outputs: int = 2000, state_names=None, on_chunk=None,
              integrator: Integrator | None = None) -> Solution:
    """Integrate from ``t_out[0]`` through all output times, in chunks of ``chunk_outputs``.

    ``on_chunk(chunk)`` is called after each chunk (progress bars). A KeyboardInterrupt
    between or during chunks returns what was computed so far with status "partial".
    """
    settings = settings or SolverSettings()
    t_out = np.asarray(t_out, dtype=float).ravel()
    if integrator is None:
        integrator = Integrator(system, library, settings, t_out[0], x0, p, u_table)
    ts, xs, ys = [], [], []
    totals = {"n_steps": 0, "n_rejected": 0, "n_rhs": 0, "wall_time": 0.0}
    status, message, bad, t_bad = "completed", "", -1, math.nan
    try:
        for start in range(0, len(t_out), chunk_outputs):
            chunk = integrator.advance(t_out[start:start + chunk_outputs])
            ts.append(chunk.t); xs.append(chunk.x); ys.append(chunk.y)
            totals["n_steps"] += chunk.n_steps
            totals["n_rejected"] += chunk.n_rejected
            totals["n_rhs"] += chunk.n_rhs
            totals["wall_time"] += chunk.wall_time
            if on_chunk is not None:
                on_chunk(chunk)
            if chunk.status != 0:
                status = "diverged"
                message = divergence_message(chunk, state_names, integrator.current_state[1],
                                             settings.state_limit)
                bad, t_bad = chunk.bad_component, chunk.t_bad
                break
    except KeyboardInterrupt:
        status, message = "partial", "interrupted"
    ny = system.ny
    return Solution(
        t=np.concatenate(ts) if ts else np.zeros(0),
        x=np.concatenate(xs) if xs else np.zeros((0, system.nx)),
        y=np.concatenate(ys) if ys else np.zeros((0, ny)),
        status=status, message=message, bad_component=bad, t_bad=t_bad, stats=totals,
        n_steps=totals["n_steps"], n_rejected=totals["n_rejected"], n_rhs=totals["n_rhs"],
        wall_time=totals["wall_time"])
