"""Floquet stability of linear periodic systems x' = A(t) x, and stability maps.

The monodromy matrix Phi(T) (Phi' = A(t) Phi, Phi(0) = I) is computed by a fixed-step
classical Runge-Kutta map of the whole period built as ONE CasADi Function (the step is an
SX function, repeated with ``mapaccum``), so that a point of a map costs one call of compiled
code; the period and the parameters p are inputs, so one build serves a whole map. With
``jit=True`` the step is compiled to C by CasADi's JIT (system compiler), else it runs in
CasADi's virtual machine.

The Floquet multipliers are the eigenvalues of Phi(T); the system is asymptotically stable
iff all |multiplier| < 1. RK4 with h |lambda|_max <= ~1 keeps the error in the multipliers of
order (h |lambda|)^4 per period; :class:`Monodromy` picks the number of steps from a bound of
the rates (``max_rate``, rad/s) unless ``steps`` is given.

Maps:
- :func:`base_rotation_map`: largest |multiplier| over (base frequency, amplitude) of a
  harmonic base rotation omega_(x|y|z)(t) = amplitude sin(2 pi f t), given A(t, p) whose p
  contains the frequency and the amplitude (e.g. the Jacobian of the compiled right-hand side
  with the base-motion parameters in p);
- :func:`spectral_abscissa_map`: max Re(lambda) of a constant closed-loop A(p) over two
  controller parameters (e.g. K_P and K_D).
Both run on :func:`design.sweep.run_sweep` (local processes or Dask).
"""

from __future__ import annotations

import math

import casadi
import numpy as np
import xarray as xr

from onboard.errors import InputError

from . import sweep


def _rk4_step(state_matrix: casadi.Function, n: int, n_p: int) -> casadi.Function:
    phi = casadi.SX.sym("phi", n, n)
    t = casadi.SX.sym("t")
    h = casadi.SX.sym("h")
    p = casadi.SX.sym("p", n_p)
    a1 = state_matrix(t, p)
    a2 = state_matrix(t + h / 2, p)
    a4 = state_matrix(t + h, p)
    k1 = casadi.mtimes(a1, phi)
    k2 = casadi.mtimes(a2, phi + h / 2 * k1)
    k3 = casadi.mtimes(a2, phi + h / 2 * k2)
    k4 = casadi.mtimes(a4, phi + h * k3)
    return casadi.Function("rk4_matrix_step", [phi, t, h, p],
                           [phi + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), t + h],
                           ["phi", "t", "h", "p"], ["phi_next", "t_next"])


class Monodromy:
    """Monodromy matrices of x' = A(t, p) x over a period T.

    Parameters
    ----------
    state_matrix : casadi.Function (t, p) -> A (n x n)
        A(t, p) in 1/s; t in s; p a column of parameters.
    steps : int, optional
        RK4 steps per period (fixed). Without it, the steps are chosen per period from
        ``max_rate``: N = max(min_steps, ceil(T max_rate / courant)), rounded up to a power
        of two (one compiled map per N, cached).
    max_rate : float, optional
        Bound on |lambda(A)| in rad/s (default: estimated from A(0, p) at the first call).
    courant : float
        h * max_rate per step (1.0 keeps RK4 accurate to ~1e-2 per step on the fastest,
        usually heavily damped, mode and much better on the slow ones).
    jit : bool
        Compile the step with CasADi's JIT (needs a C compiler; falls back silently).
    method : "rk4" or "magnus4"
        "magnus4" (numpy backend): fourth-order Magnus with matrix exponentials, for stiff
        closed loops with lightly damped fast modes (see :meth:`_magnus_period`).
    backend : "casadi" or "numpy"
        "casadi": the whole period is one CasADi Function (mapaccum of the SX RK4 step);
        "numpy": A(t) at all stage times from one mapped CasADi call (or a sampler object's
        ``sample(times, p)``), the same RK4 products in BLAS, faster for dense A of more
        than ~20 states. Both give the same Phi to round-off.
    """

    def __init__(self, state_matrix, *, steps: int | None = None,
                 max_rate: float | None = None, courant: float = 1.0, min_steps: int = 64,
                 jit: bool = False, backend: str = "casadi", method: str = "rk4"):
        if backend not in ("casadi", "numpy"):
            raise InputError(None, "backend", backend, "'casadi' or 'numpy'")
        if method not in ("rk4", "magnus4"):
            raise InputError(None, "method", method, "'rk4' or 'magnus4'")
        self.method = method
        if method == "magnus4":
            backend = "numpy"
        if not isinstance(state_matrix, casadi.Function):
            if hasattr(state_matrix, "sample") and hasattr(state_matrix, "n"):
                backend = "numpy"   # a sampler: A at many times in one call
            else:
                raise InputError(None, "state_matrix", type(state_matrix).__name__,
                                 "a casadi.Function (t, p) -> A or a sampler with sample()")
        self.backend = backend
        if not isinstance(state_matrix, casadi.Function):
            self.state_matrix = state_matrix
            self.n, self.n_p = int(state_matrix.n), int(state_matrix.n_p)
            self.steps, self.max_rate, self.courant = steps, max_rate, courant
            self.min_steps, self.jit = min_steps, False
            self._maps, self._step = {}, None
            return
        if state_matrix.n_in() != 2 or state_matrix.size1_in(0) * state_matrix.size2_in(0) != 1:
            raise InputError(None, "state_matrix", state_matrix.name(),
                             "a Function of two inputs, t (scalar) and p")
        n = state_matrix.size1_out(0)
        if state_matrix.size2_out(0) != n:
            raise InputError(None, "state_matrix", state_matrix.size_out(0), "a square A")
        if steps is not None and (int(steps) != steps or steps < 1):
            raise InputError(None, "steps", steps, "a positive integer")
        self.state_matrix = state_matrix
        self.n = n
        self.n_p = state_matrix.numel_in(1)
        self.steps = steps
        self.max_rate = max_rate
        self.courant = courant
        self.min_steps = min_steps
        self.jit = jit
        self._maps: dict[int, casadi.Function] = {}
        self._step = None

    # pickling for process pools: CasADi Functions serialise; compiled maps are rebuilt
    def __getstate__(self):
        state = self.__dict__.copy()
        if isinstance(self.state_matrix, casadi.Function):
            state["state_matrix"] = ("casadi", self.state_matrix.serialize())
        state["_maps"] = {}
        state["_step"] = None
        return state

    def __setstate__(self, state):
        matrix = state["state_matrix"]
        if isinstance(matrix, tuple) and len(matrix) == 2 and matrix[0] == "casadi":
            state["state_matrix"] = casadi.Function.deserialize(matrix[1])
        self.__dict__.update(state)

    def sample(self, times, p) -> np.ndarray:
        """A at every time of ``times``: (len(times), n, n)."""
        times = np.asarray(times, dtype=float).ravel()
        if not isinstance(self.state_matrix, casadi.Function):
            return np.asarray(self.state_matrix.sample(times, p), dtype=float)
        key = ("map", len(times))
        if key not in self._maps:
            self._maps[key] = self.state_matrix.map(len(times))
        big = np.array(self._maps[key](times.reshape(1, -1),
                                       np.tile(np.asarray(p, float).reshape(-1, 1),
                                               (1, len(times)))))
        return big.reshape(self.n, len(times), self.n).transpose(1, 0, 2)

    def _numpy_period(self, period, p, steps) -> np.ndarray:
        """RK4 of Phi' = A Phi with A sampled once at all stage times (2N + 1 of them);
        the matrix products run in BLAS."""
        h = period / steps
        mats = self.sample(np.arange(2 * steps + 1) * (h / 2), p)
        phi = np.eye(self.n)
        for k in range(steps):
            a1, a2, a4 = mats[2 * k], mats[2 * k + 1], mats[2 * k + 2]
            k1 = a1 @ phi
            k2 = a2 @ (phi + (h / 2) * k1)
            k3 = a2 @ (phi + (h / 2) * k2)
            k4 = a4 @ (phi + h * k3)
            phi = phi + (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4)
        return phi

    def _step_function(self):
        if self._step is None:
            step = _rk4_step(self.state_matrix, self.n, self.n_p)
            if self.jit:
                try:
                    step = casadi.Function(
                        "rk4_matrix_step_jit", step.mx_in(), step.call(step.mx_in()),
                        {"jit": True, "compiler": "shell",
                         "jit_options": {"flags": ["-O2"], "verbose": False}})
                    step(np.eye(self.n), 0.0, 1e-3, np.zeros(self.n_p))
                except Exception:  # no compiler: CasADi's virtual machine
                    step = _rk4_step(self.state_matrix, self.n, self.n_p)
            self._step = step
        return self._step

    def _magnus_period(self, period, p, steps) -> np.ndarray:
        """Fourth-order Magnus integrator: per step Phi <- expm(Omega) Phi with
        Omega = h/2 (A1 + A2) + sqrt(3)/12 h^2 [A2, A1], A1, A2 at the Gauss points
        t + (1/2 -+ sqrt(3)/6) h (Blanes, Casas & Ros 2009). Exact for a constant A, so it
        has no stability limit and no numerical damping of lightly damped fast modes (RK4
        damps a mode of frequency w by ~(h w)^6 / 144 per step); the steps only resolve the
        time variation of A."""
        from scipy.linalg import expm, matrix_balance

        h = period / steps
        c1, c2 = 0.5 - math.sqrt(3) / 6, 0.5 + math.sqrt(3) / 6
        k = np.arange(steps)
        times = np.empty(2 * steps)
        times[0::2] = (k + c1) * h
        times[1::2] = (k + c2) * h
        mats = self.sample(times, p)
        # balance once (diagonal similarity D from A at the first Gauss point): badly scaled
        # states (modal coordinates vs currents) inflate ||h A|| and so the squarings of expm;
        # Phi is transformed back at the end, the multipliers do not change.
        _, (scale, _) = matrix_balance(mats[0], permute=False, separate=True)
        mats = mats * (1.0 / scale)[None, :, None] * scale[None, None, :]
        phi = np.eye(self.n)
        factor = math.sqrt(3) / 12 * h * h
        for j in range(steps):
            a1, a2 = mats[2 * j], mats[2 * j + 1]
            omega = (h / 2) * (a1 + a2) + factor * (a2 @ a1 - a1 @ a2)
            phi = expm(omega) @ phi
        return scale[:, None] * phi / scale[None, :]

    def steps_for(self, period: float, p) -> int:
        """Steps used over a period T (s): ``steps`` if given; for Magnus 32 (they resolve
        the variation of A over its period, not its fastest mode); for RK4 from max_rate."""
        if self.steps is not None:
            return int(self.steps)
        if self.method == "magnus4":
            return 32
        if self.max_rate is None:
            a0 = self.sample([0.0], p)[0]
            self.max_rate = float(np.max(np.abs(np.linalg.eigvals(a0))))
        n = max(self.min_steps, math.ceil(period * self.max_rate / self.courant))
        return 1 << (n - 1).bit_length()

    def period_map(self, steps: int) -> casadi.Function:
        """The compiled Function (period, p) -> Phi(T) for ``steps`` RK4 steps."""
        if steps not in self._maps:
            step = self._step_function()
            period = casadi.MX.sym("period")
            p = casadi.MX.sym("p", self.n_p)
            h = period / steps
            accumulated = step.mapaccum("rk4_period", steps, 2)
            phi, _ = accumulated(casadi.MX.eye(self.n), 0.0, casadi.repmat(h, 1, steps),
                                 casadi.repmat(p, 1, steps))
            self._maps[steps] = casadi.Function("monodromy", [period, p],
                                                [phi[:, -self.n:]], ["period", "p"], ["phi"])
        return self._maps[steps]

    def __call__(self, period: float, p=()) -> np.ndarray:
        """Phi(T) for the period T (s) and parameters p."""
        period = float(period)
        if not (period > 0 and np.isfinite(period)):
            raise InputError(None, "period", period, "a positive period in s")
        p = np.asarray(p, dtype=float).ravel()
        if p.size != self.n_p:
            raise InputError(None, "p", p.size, f"{self.n_p} parameters")
        steps = self.steps_for(period, p)
        if self.method == "magnus4":
            return self._magnus_period(period, p, steps)
        if self.backend == "numpy":
            return self._numpy_period(period, p, steps)
        return np.array(self.period_map(steps)(period, p))

    def multipliers(self, period: float, p=()) -> np.ndarray:
        """Floquet multipliers (eigenvalues of Phi(T)), sorted by decreasing modulus."""
        mu = np.linalg.eigvals(self(period, p))
        return mu[np.argsort(-np.abs(mu))]

    def largest_multiplier(self, period: float, p=()) -> float:
        """max |multiplier| (> 1: unstable)."""
        return float(np.max(np.abs(np.linalg.eigvals(self(period, p)))))


def _base_rotation_point(frequency, amplitude, monodromy, parameters, frequency_index,
                         amplitude_index):
    p = np.array(parameters, dtype=float)
    p[frequency_index] = frequency
    p[amplitude_index] = amplitude
    mu = monodromy.multipliers(1.0 / frequency, p)
    return {"largest_multiplier": float(np.abs(mu[0])),
            "growth_rate": float(np.log(np.abs(mu[0])) * frequency)}


def base_rotation_map(monodromy: Monodromy, frequencies, amplitudes, parameters,
                      frequency_index: int, amplitude_index: int, *, scheduler=None,
                      workers=None, progress=True, output=None, resume=False) -> xr.Dataset:
    """Largest Floquet multiplier over a grid of (base frequency, amplitude).

    Parameters
    ----------
    monodromy : Monodromy of A(t, p), periodic with period 1/f when p[frequency_index] = f
    frequencies : base rotation frequencies f (Hz, > 0)
    amplitudes : amplitudes of the base angular velocity (rad/s)
    parameters : the full p (other entries held)
    frequency_index, amplitude_index : positions of f and of the amplitude in p

    Returns
    -------
    Dataset (frequency, amplitude): largest_multiplier, growth_rate = f ln|mu| (1/s),
    unstable (|mu| > 1), error/done of the sweep.
    """
    frequencies = np.asarray(frequencies, dtype=float).ravel()
    if np.any(frequencies <= 0):
        raise InputError(None, "frequencies", frequencies, "positive base frequencies in Hz")
    data = sweep.run_sweep(
        _base_rotation_point, {"frequency": frequencies, "amplitude": np.asarray(amplitudes)},
        fixed={"monodromy": monodromy, "parameters": list(np.asarray(parameters, float)),
               "frequency_index": frequency_index, "amplitude_index": amplitude_index},
        scheduler=scheduler, workers=workers, progress=progress, output=output, resume=resume,
        description="Floquet map")
    data["frequency"].attrs["units"] = "Hz"
    data["amplitude"].attrs["units"] = "rad/s"
    data["unstable"] = data["largest_multiplier"] > 1.0
    return data


def _abscissa_point(state_matrix=None, names=(), parameters=(), indices=(), **point):
    p = np.array(parameters, dtype=float)
    for name, index in zip(names, indices):
        p[index] = point[name]
    a = np.array(state_matrix(p)) if isinstance(state_matrix, casadi.Function) \
        else np.asarray(state_matrix(p))
    lam = np.linalg.eigvals(a)
    return {"spectral_abscissa": float(np.max(lam.real)),
            "min_damping_ratio": float(np.min(-lam.real / np.maximum(np.abs(lam), 1e-300)))}


class _SerialisedFunction:
    """A casadi.Function wrapped for pickling (process pools, Dask)."""

    def __init__(self, function: casadi.Function):
        self.function = function

    def __getstate__(self):
        return {"blob": self.function.serialize()}

    def __setstate__(self, state):
        self.function = casadi.Function.deserialize(state["blob"])

    def __call__(self, p):
        return np.array(self.function(p))


def spectral_abscissa_map(state_matrix, grid: dict, parameters, indices: dict, *,
                          scheduler=None, workers=None, progress=True,
                          output=None) -> xr.Dataset:
    """Closed-loop spectral abscissa max Re(lambda(A(p))) over a grid of two (or more)
    parameters, e.g. {"proportional_gain": [...], "derivative_gain": [...]}.

    Parameters
    ----------
    state_matrix : casadi.Function p -> A, or a picklable callable p -> A
    grid : dict name -> values
    parameters : the full p (the grid entries overwrite it)
    indices : dict name -> position in p
    """
    if set(grid) != set(indices):
        raise InputError(None, "indices", sorted(indices), f"one index per grid name {sorted(grid)}")
    function = _SerialisedFunction(state_matrix) if isinstance(state_matrix, casadi.Function) \
        else state_matrix
    names = list(grid)
    data = sweep.run_sweep(
        _abscissa_point, grid,
        fixed={"state_matrix": function, "names": names,
               "parameters": list(np.asarray(parameters, float)),
               "indices": [indices[n] for n in names]},
        scheduler=scheduler, workers=workers, progress=progress, output=output,
        description="spectral abscissa map")
    data["spectral_abscissa"].attrs["units"] = "1/s"
    data["stable"] = data["spectral_abscissa"] < 0.0
    return data


def plot_map(data: xr.Dataset, variable: str = "largest_multiplier", path=None, *,
             level: float | None = 1.0, title: str | None = None, log: bool = False):
    """Colour map of a 2-D sweep variable with the stability contour (``level``)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    field = data[variable]
    if field.ndim != 2:
        raise InputError(None, "variable", variable, "a variable on two grid dimensions")
    xdim, ydim = field.dims
    x, y = data[xdim].values, data[ydim].values
    z = field.values.T
    fig, ax = plt.subplots(figsize=(6.5, 5))
    shown = np.log10(z) if log else z
    mesh = ax.pcolormesh(x, y, shown, shading="auto", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label=("log10 " if log else "") + variable)
    if level is not None and np.nanmin(z) < level < np.nanmax(z):
        ax.contour(x, y, z, levels=[level], colors="r", linewidths=1.2)
    ax.set_xlabel(f"{xdim} ({data[xdim].attrs.get('units', '')})")
    ax.set_ylabel(f"{ydim} ({data[ydim].attrs.get('units', '')})")
    ax.set_title(title or variable)
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=120)
        plt.close(fig)
    return fig
