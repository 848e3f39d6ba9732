"""Exponential integration (method ``etdrk4``): the stiff linear part exactly, the rest explicit.

Splitting (any constant A, exact): x' = f(t, x) = A x + N(t, x), N = f - A x. A is the
Jacobian J = d f / d x at the run's start (t0, x0, p), so at the start's spin speed: the
gyroscopic terms of A are those of Omega(t0); a speed change (Omega(t) - Omega(t0)) G q' is
part of N. The integration runs in the real eigenbasis of J (:func:`real_eigenbasis`):
x = T z, z' = B z + N_z, B = T^-1 J T block-diagonal with 1 x 1 (real eigenvalue) and
2 x 2 [[alpha, beta], [-beta, alpha]] (complex pair) blocks, whose phi-functions have a
closed form (:func:`phi_scalar`). When T is ill-conditioned (cond > COND_LIMIT: a defective
J, e.g. free rigid modes) z = x and A keeps only the *stiff blocks* of J
(:func:`stiff_blocks`: states joined by a two-way coupling of loop frequency
sqrt(|J_ab J_ba|) >= rho(J) / BLOCK_RATIO, e.g. a stiff mode's (q_i, q_dot_i) pair, and every
diagonal entry); their phi-functions come from the matrix exponential of the augmented block
(:func:`batched_expm`).

The C driver (``codegen/c_templates/etd.c``) runs ETDRK4 of Cox & Matthews (2002) with an
error estimate from its stages and a bound of its quadrature error, step sizes H 2^-l on a
dyadic grid of the output spacing H (l from -4, 16 H, to 30) and dense output inside coarse
steps; the phi-function matrices of a level (at h, h/2 and the output fractions of a coarse
step) are computed here when the driver first needs that level. Equations, measured
figures and when to use it: docs/integration.md.

The output times must lie on a uniform grid t0 + j H (the scenario's output times do); the
method needs the compiled driver (no CasADi-only fallback).
"""

from __future__ import annotations

import ctypes
import math
import time

import casadi
import numpy as np
import scipy.sparse

from onboard.codegen.driver import Call, EtdOperator, Status, pointer
from onboard.errors import InputError

from .chunk import Chunk, output_buffers, per_state

#: a two-way coupling of loop frequency >= rho(J) / BLOCK_RATIO joins a stiff block
BLOCK_RATIO = 30.0
#: the real eigenbasis is used when its condition number is at most this (else the stiff
#: blocks of J itself): round-off in x = T z is about cond(T) 1e-16 relative
COND_LIMIT = 1e9
#: |t_j - t0 - j H| / H allowed for an output time on the grid
GRID_TOLERANCE = 1e-6


_BLAS_CONTROLLER = None


def one_blas_thread():
    """Context in which BLAS / LAPACK run on one thread: the set-up's matrices are small
    (nx <= ~100), and threaded BLAS only spins against the integration (measured on the
    loaded 2-core machine: an 83 x 83 product 11.9 ms CPU threaded, 0.07 ms on one thread).
    The threadpoolctl controller is made once per process (4 ms; then 0.1 ms a context)."""
    global _BLAS_CONTROLLER
    if _BLAS_CONTROLLER is None:
        from threadpoolctl import ThreadpoolController
        _BLAS_CONTROLLER = ThreadpoolController()
    return _BLAS_CONTROLLER.limit(limits=1, user_api="blas")


def state_jacobian(functions, t0: float, x0, u0, p) -> np.ndarray:
    """d f / d x (dense, SI) of the system's ``rhs`` at (t0, x0, u0, p); the CasADi Function
    is built once per compiled system and kept on it."""
    jac = getattr(functions, "_etd_jacobian", None)
    if jac is None:
        rhs = functions.rhs
        inputs = rhs.sx_in() if rhs.is_a("SXFunction") else rhs.mx_in()
        xdot = rhs.call(inputs)[0]
        jac = casadi.Function("etd_jac", inputs, [casadi.jacobian(xdot, inputs[1])])
        functions._etd_jacobian = jac
    return np.array(jac(t0, x0, u0, p), dtype=float)


def stiff_blocks(J: np.ndarray, ratio: float | None = None) -> list[np.ndarray]:
    """State index blocks of the linear part: connected components of the graph whose edges
    join a != b with |J_ab J_ba| >= (rho(J) / ratio)^2 (a loop frequency, units 1/s^2
    whatever the states' units); every other state is a block of its own."""
    ratio = BLOCK_RATIO if ratio is None else ratio
    nx = J.shape[0]
    rho = float(np.max(np.abs(np.linalg.eigvals(J)))) if nx else 0.0
    loop = np.abs(J * J.T)
    np.fill_diagonal(loop, 0.0)
    edges = scipy.sparse.csr_matrix(loop >= (rho / ratio) ** 2 if rho > 0 else loop > np.inf)
    from scipy.sparse.csgraph import connected_components   # here: it imports
    # scipy.sparse.linalg (0.4 s), which a run with another method never needs

    count, labels = connected_components(edges, directed=False)
    return [np.flatnonzero(labels == k) for k in range(count)]


def real_eigenbasis(J: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]] | None:
    """(T, blocks) with T^-1 J T block-diagonal: the real eigenbasis of J (a real eigenvalue
    a 1 x 1 block; a pair alpha +- i beta with eigenvector v_r +- i v_i the columns v_r, v_i
    and the block [[alpha, beta], [-beta, alpha]]); None when T is ill-conditioned
    (cond > COND_LIMIT: a defective or nearly defective J, e.g. free rigid modes)."""
    nx = J.shape[0]
    values, vectors = np.linalg.eig(J)
    order = np.argsort(-np.abs(values))
    values, vectors = values[order], vectors[:, order]
    scale = np.maximum(np.abs(values), 1.0)
    real = np.abs(values.imag) <= 1e-12 * scale
    upper = ~real & (values.imag > 0)
    # LAPACK returns the eigenvalues of a real matrix in exact conjugate pairs; check it
    lower = ~real & ~upper
    if upper.sum() != lower.sum() or not np.all(
            np.abs(np.sort_complex(values[upper]) - np.sort_complex(np.conj(values[lower])))
            <= 1e-9 * scale.max(initial=1.0)):
        return None
    kept = np.flatnonzero(real | upper)        # one column (real) or two (pair) each
    widths = np.where(real[kept], 1, 2)
    starts = np.concatenate([[0], np.cumsum(widths)[:-1]])
    T = np.zeros((nx, int(widths.sum())))
    T[:, starts] = vectors[:, kept].real
    pairs = widths == 2
    T[:, starts[pairs] + 1] = vectors[:, kept[pairs]].imag
    blocks = [np.arange(start, start + width) for start, width in zip(starts, widths)]
    if T.shape[1] != nx or (nx and not np.linalg.cond(T) <= COND_LIMIT):
        return None
    return T, blocks


def rotation_blocks(B: np.ndarray, blocks) -> np.ndarray:
    """B with its 2 x 2 diagonal blocks made exactly [[a, b], [-b, a]] (means of the
    round-off pairs) and everything outside the blocks zero: the linear part used (the
    splitting is exact for any A; this one has closed-form phi-functions)."""
    out = np.zeros_like(B)
    for b in blocks:
        if len(b) == 2:
            i, j = b
            a, c = 0.5 * (B[i, i] + B[j, j]), 0.5 * (B[i, j] - B[j, i])
            out[i, i] = out[j, j] = a
            out[i, j], out[j, i] = c, -c
        else:
            out[np.ix_(b, b)] = B[np.ix_(b, b)]
    return out


def _phi(Z: np.ndarray) -> list[np.ndarray]:
    """[e^Z, phi1(Z), phi2(Z), phi3(Z)] of a stack of b x b matrices Z (n, b, b)."""
    n, b, _ = Z.shape
    M = np.zeros((n, 4 * b, 4 * b))
    M[:, :b, :b] = Z
    eye = np.eye(b)
    for k in range(3):
        M[:, k * b:(k + 1) * b, (k + 1) * b:(k + 2) * b] = eye
    X = batched_expm(M)
    return [X[:, :b, k * b:(k + 1) * b] for k in range(4)]


#: 1 / (j + 3)!, j = 0 .. 19: the series of phi3
_PHI3_SERIES = np.array([1.0 / math.factorial(j + 3) for j in range(20)])


def phi_scalar(z: np.ndarray) -> list[np.ndarray]:
    """[e^z, phi1(z), phi2(z), phi3(z)] of complex z. For |z| <= 1 the series phi3(z) =
    sum_j z^j / (j + 3)! (20 terms: truncation < 1/23!) and the backward recurrence
    phi_k = z phi_{k+1} + 1/k! (stable there: errors scaled by |z| <= 1); beyond, the
    forward recurrence phi_{k+1} = (phi_k - 1/k!) / z from e^z (cancellation at most a
    factor e / |z|^k <= e). The same numpy calls whatever the number of z."""
    z = np.asarray(z, dtype=complex)
    small = np.abs(z) <= 1.0
    zs = np.where(small, z, 0.0)
    zl = np.where(small, 1.0, z)
    series3 = np.zeros_like(z)
    for c in _PHI3_SERIES[::-1]:   # Horner: no high powers of a tiny z (subnormals)
        series3 = series3 * zs + c
    series2 = zs * series3 + 0.5
    series1 = zs * series2 + 1.0
    out = [np.exp(z)]
    for k, series in ((1, series1), (2, series2), (3, series3)):
        recurrence = (out[k - 1] - 1.0 / math.factorial(k - 1)) / zl
        out.append(np.where(small, series, recurrence))
    return out


def _phi_rotation(Z: np.ndarray, values=None) -> list[np.ndarray]:
    """The phi-functions of a stack of 1 x 1 blocks or of 2 x 2 blocks [[a, b], [-b, a]]:
    f(a I + b J) = Re f(a + i b) I + Im f(a + i b) J with J^2 = -I (``values``:
    phi_scalar of :func:`_rotation_values` when already computed)."""
    if values is None:
        values = phi_scalar(_rotation_values(Z))
    if Z.shape[1] == 1:
        return [v.real[:, None, None] for v in values]
    out = []
    for v in values:
        m = np.empty(Z.shape)
        m[:, 0, 0] = m[:, 1, 1] = v.real
        m[:, 0, 1] = v.imag
        m[:, 1, 0] = -v.imag
        out.append(m)
    return out


def _rotation_values(Z: np.ndarray) -> np.ndarray:
    """The complex numbers a + i b of a stack of 1 x 1 blocks [a] or 2 x 2 blocks
    [[a, b], [-b, a]]."""
    return Z[:, 0, 0].astype(complex) if Z.shape[1] == 1 else Z[:, 0, 0] + 1j * Z[:, 0, 1]


def _rotation_form(Z: np.ndarray) -> bool:
    """1 x 1 blocks, or 2 x 2 blocks of the form [[a, b], [-b, a]] (to round-off)."""
    if Z.shape[1] == 1:
        return True
    if Z.shape[1] != 2:
        return False
    scale = np.max(np.abs(Z), axis=(1, 2)) + 1e-300
    return bool(np.all(np.abs(Z[:, 0, 0] - Z[:, 1, 1]) <= 1e-12 * scale)
                and np.all(np.abs(Z[:, 0, 1] + Z[:, 1, 0]) <= 1e-12 * scale))


def batched_expm(M: np.ndarray) -> np.ndarray:
    """e^M of a stack of small matrices (n, m, m): scaling and squaring with a degree-16
    Taylor polynomial at norm <= 1/2 (truncation < 1e-19 relative), each matrix scaled by
    its own power of two; numpy on the whole stack (scipy's expm loops over a stack)."""
    norms = np.max(np.sum(np.abs(M), axis=-1), axis=-1)
    squarings = np.maximum(0, np.ceil(np.log2(np.maximum(norms, 1e-300) / 0.5))).astype(int)
    S = M / (2.0 ** squarings)[:, None, None]
    eye = np.broadcast_to(np.eye(M.shape[-1]), M.shape)
    X = eye + S / 16.0
    for k in range(15, 0, -1):
        X = eye + (S @ X) / k
    for step in range(int(squarings.max(initial=0))):
        more = squarings > step
        X[more] = X[more] @ X[more]
    return X


class LinearPart:
    """The block-diagonal A and its phi-function matrices per step-size level (module
    docstring); arrays laid out as ``etd_operator_t`` of etd.c wants them."""

    def __init__(self, J: np.ndarray, blocks: list[np.ndarray]):
        self.nx = J.shape[0]
        self.blocks = blocks
        sizes = np.array([len(b) for b in blocks], dtype=np.intc)
        self.index = np.ascontiguousarray(np.concatenate(blocks).astype(np.intc))
        self.block_start = np.ascontiguousarray(np.concatenate([[0], np.cumsum(sizes)]).astype(np.intc))
        self.matrix_start = np.ascontiguousarray(
            np.concatenate([[0], np.cumsum(sizes ** 2)]).astype(np.intc))
        self._functions = {}
        self.by_size = {}
        for i, b in enumerate(blocks):
            self.by_size.setdefault(len(b), []).append(i)
        #: per block size: the stacked block matrices and their places in a packed vector
        self.stacks, self.positions = {}, {}
        for size, members in self.by_size.items():
            rows = np.stack([blocks[i] for i in members])            # (n, size)
            self.stacks[size] = J[rows[:, :, None], rows[:, None, :]]
            self.positions[size] = (self.matrix_start[members][:, None]
                                    + np.arange(size * size)).ravel()
        self.A = self._scatter(self.stacks)

    @property
    def block_doubles(self) -> int:
        return int(self.matrix_start[-1])

    def pack(self, matrices) -> np.ndarray:
        """Block matrices (one per block, in block order) -> the packed vector."""
        return np.concatenate([np.ravel(m) for m in matrices]) if matrices else np.zeros(0)

    def _scatter(self, by_size: dict) -> np.ndarray:
        """{block size: stack of that size's block matrices} -> the packed vector."""
        packed = np.empty(self.block_doubles)
        for size, stack in by_size.items():
            packed[self.positions[size]] = stack.reshape(-1)
        return packed

    def functions(self, h: float) -> dict:
        """{block size: [e^{hA}, phi1, phi2, phi3] stacked over the blocks of that size} at
        h A (kept: the half step of one level is the step of the next, the dense-output
        times q H recur in every coarse level)."""
        self.compute([h])
        return self._functions[h]

    def compute(self, steps) -> None:
        """The phi-functions of every step in ``steps`` (s) not computed yet, in one batch
        per block size (one numpy evaluation over all steps and blocks: a level of 16
        dense-output times costs about as much as one step size)."""
        missing = list(dict.fromkeys(h for h in steps if h not in self._functions))
        if not missing:
            return
        hs = np.asarray(missing, dtype=float)
        results = [dict() for _ in missing]
        stacks = {size: (hs[:, None, None, None] * stack[None]).reshape(-1, size, size)
                  for size, stack in self.stacks.items()}
        rotation = [size for size, Z in stacks.items() if _rotation_form(Z)]
        # one phi_scalar call for the blocks of every rotation-form size
        scalars = [_rotation_values(stacks[size]) for size in rotation]
        values = phi_scalar(np.concatenate(scalars)) if scalars else []
        ends = np.cumsum([0] + [len(v) for v in scalars])
        for size, Z in stacks.items():
            if size in rotation:
                k = rotation.index(size)
                part = _phi_rotation(Z, [v[ends[k]:ends[k + 1]] for v in values])
            else:
                part = _phi(Z)
            for k, result in enumerate(results):
                result[size] = [v.reshape(len(missing), *self.stacks[size].shape)[k]
                                for v in part]
        for h, result in zip(missing, results):
            self._functions[h] = result

    def level(self, h: float, outputs_per_step: int) -> np.ndarray:
        """Packed [E, Eh, Ph, F1, F2, F3] of step h (s) (etd.c), and for a coarse step over
        ``outputs_per_step`` output intervals [E_tau, G1, G2, G3] at each interior output
        tau = q h / outputs_per_step (each matrix packed as :meth:`pack`, one after the
        other; per block size one numpy evaluation over all matrices)."""
        taus = np.array([h * q / outputs_per_step for q in range(1, outputs_per_step)])
        self.compute([h, 0.5 * h, *taus])
        n_parts = 6 + 4 * len(taus)
        packed = np.empty((n_parts, self.block_doubles))
        for size in self.by_size:
            full, half = self.functions(h)[size], self.functions(0.5 * h)[size]
            parts = [full[0], half[0], 0.5 * h * half[1],
                     h * (full[1] - 3 * full[2] + 4 * full[3]),
                     2 * h * (full[2] - 2 * full[3]), h * (4 * full[3] - full[2])]
            if len(taus):
                at = [np.stack([self._functions[tau][size][k] for tau in taus]) for k in range(4)]
                shape = (-1,) + (1,) * (at[0].ndim - 1)
                dense = np.stack([at[0], taus.reshape(shape) * at[1],
                                  (taus ** 2 / h).reshape(shape) * at[2],
                                  (2 * taus ** 3 / h ** 2).reshape(shape) * at[3]], axis=1)
                parts = np.concatenate([np.stack(parts), dense.reshape(-1, *full[0].shape)])
            else:
                parts = np.stack(parts)
            packed[:, self.positions[size]] = parts.reshape(n_parts, -1)
        return np.ascontiguousarray(packed.ravel())


def output_grid(t0: float, t_out: np.ndarray, spacing: float | None) -> tuple[float, np.ndarray]:
    """(H, j) with t_out = t0 + j H: H the first output spacing unless given; InputError when
    the output times are off the grid."""
    t_out = np.asarray(t_out, dtype=float)
    if spacing is None:
        gaps = np.diff(np.concatenate([[t0], t_out]))
        gaps = gaps[gaps > 0]
        spacing = float(gaps[0]) if gaps.size else 1.0
    j = np.rint((t_out - t0) / spacing)
    if np.any(np.abs(t_out - t0 - j * spacing) > GRID_TOLERANCE * spacing):
        raise InputError(None, "output_times", "not on a uniform grid",
                         f"output times t0 + j H (H = {spacing:g} s) for method etdrk4")
    return spacing, j.astype(np.longlong)


class EtdDriver:
    """The ``etdrk4`` driver of :class:`simulate.integrate.Integrator`: holds the linear part,
    the level matrices computed so far and the C state buffer between chunks."""

    def __init__(self, library, system, settings, t0, x0, p, table):
        if library is None or not library.compiled or library.driver is None \
                or library.driver.etd is None:
            raise InputError(None, "solver.method", "etdrk4",
                             "a C compiler (the exponential integrator runs in the compiled "
                             "driver; use dopri5 without one)")
        self.etd = library.driver.etd
        self.system, self.settings, self.table = system, settings, table
        self.t0, self.x0 = float(t0), np.array(x0, dtype=float)
        self.p = np.ascontiguousarray(p, dtype=float)
        nx = system.nx
        start = time.perf_counter()
        with one_blas_thread():
            self._linear_part(state_jacobian(system, self.t0, self.x0, table(self.t0), self.p))
        self.setup_time = time.perf_counter() - start
        self.atol = per_state(settings.atol, nx)
        self.limit = per_state(settings.state_limit, nx)
        self.call = Call(method=0, nx=nx, nu=system.nu, ny=system.ny, p=pointer(self.p),
                         n_table=len(table.t), t_table=pointer(table.t),
                         u_table=pointer(table.u), rtol=settings.rtol, atol=pointer(self.atol),
                         h_fixed=settings.step, h_min=settings.h_min, h_max=settings.max_step,
                         max_steps=settings.max_steps, x_limit=pointer(self.limit))
        self.state = None
        self.spacing = None
        self.set_linear(self.linear)

    def _linear_part(self, J: np.ndarray) -> None:
        """T, T^-1 and the block-diagonal linear part from the Jacobian J (module docstring)."""
        basis = real_eigenbasis(J)
        if basis is None:      # z = x, the stiff blocks of J
            self.T = self.T_inv = None
            self.linear = LinearPart(J, stiff_blocks(J))
        else:                  # z = T^-1 x, B = T^-1 J T block-diagonal
            T, blocks = basis
            T_inv = np.linalg.inv(T)
            self.linear = LinearPart(rotation_blocks(T_inv @ J @ T, blocks), blocks)
            # etd.c takes them column-major (its vectorised product)
            self.T = np.ascontiguousarray(T.T)
            self.T_inv = np.ascontiguousarray(T_inv.T)

    def set_linear(self, linear: LinearPart) -> None:
        """Use ``linear`` (blocks in the coordinates z of T) for the run, before its start:
        the C operator is built from it, no level computed yet."""
        self.linear, self.levels = linear, {}
        self.pointers = (ctypes.POINTER(ctypes.c_double) * self.etd.levels)()
        int_p = ctypes.POINTER(ctypes.c_int)
        self.operator = EtdOperator(nx=linear.nx, n_blocks=len(linear.blocks),
                                    index=linear.index.ctypes.data_as(int_p),
                                    block_start=linear.block_start.ctypes.data_as(int_p),
                                    matrix_start=linear.matrix_start.ctypes.data_as(int_p),
                                    block_doubles=linear.block_doubles, A=pointer(linear.A),
                                    T=None if self.T is None else pointer(self.T),
                                    Tinv=None if self.T is None else pointer(self.T_inv),
                                    level=self.pointers)

    def _start(self, t_out):
        self.spacing, _ = output_grid(self.t0, t_out, None)
        l_min = -self.etd.coarse
        if math.isfinite(self.settings.max_step):
            l_min = max(l_min, math.ceil(math.log2(self.spacing / self.settings.max_step) - 1e-12))
        if l_min > self.etd.fine:
            raise InputError(None, "solver.max_step", self.settings.max_step,
                             f"at least {self.spacing * 2.0 ** -self.etd.fine:g} s")
        self.operator.l_min = l_min
        # the phi-functions of the likely levels in one batch (steps 16 H .. H / 128 and the
        # dense-output times q H of the coarse steps); any other level comes when needed
        start = time.perf_counter()
        coarse = [self.spacing * q for q in range(1, 2 ** -l_min)] if l_min < 0 else []
        self.linear.compute([self.spacing * 2.0 ** -l for l in range(l_min, 9)] + coarse)
        self.setup_time += time.perf_counter() - start
        z0 = self.x0 if self.T is None else self.T_inv.T @ self.x0
        # first step: one output spacing (no coarse-level matrices unless the run needs them)
        self.state = self.etd.new_state(self.t0, z0, self.x0, self.spacing, max(l_min, 0))
        self.call.state = pointer(self.state)

    def _add_level(self, level: int) -> None:
        h = self.spacing * 2.0 ** -level
        start = time.perf_counter()
        data = self.linear.level(h, 2 ** -level if level < 0 else 1)
        self.setup_time += time.perf_counter() - start
        self.levels[level] = data
        self.pointers[level + self.etd.coarse] = pointer(data)

    #: advance() writes into caller buffers (simulate.integrate.Integrator.run)
    writes_into = True

    def advance(self, t_out, buffers=None) -> Chunk:
        t_out = np.ascontiguousarray(t_out, dtype=float)
        if self.state is None:
            if not np.any(t_out > self.t0):      # outputs at the start only: H not known yet
                return self._at_start(t_out)
            self._start(t_out)
        _, index = output_grid(self.t0, t_out, self.spacing)
        nx, ny, n = self.system.nx, self.system.ny, len(t_out)
        x_out, y_out = output_buffers(n, nx, ny, buffers)
        totals = dict(n_steps=0, n_rejected=0, n_rhs=0)
        done, status, start = 0, Status.OK, time.perf_counter()
        while done < n:
            index_part = np.ascontiguousarray(index[done:])
            times = np.ascontiguousarray(t_out[done:])
            xs, ys = x_out[done:], y_out[done:]
            self.operator.out_index = index_part.ctypes.data_as(ctypes.POINTER(ctypes.c_longlong))
            call = self.call
            call.n_out, call.t_out = n - done, pointer(times)
            call.x_out, call.y_out = pointer(xs), pointer(ys)
            status = self.etd.integrate(call, self.operator)
            for key in totals:
                totals[key] += getattr(call, key)
            done += call.n_done
            if status != Status.OK or self.operator.need_level == -1000:
                break
            self._add_level(self.operator.need_level)
        return Chunk(t=t_out[:done], x=x_out[:done], y=y_out[:done, :ny], status=status,
                     bad_component=self.call.bad_component, t_bad=self.call.t_bad,
                     wall_time=time.perf_counter() - start, **totals)

    def _at_start(self, t_out) -> Chunk:
        """Outputs at t0 (before the first step): x0 and the outputs there."""
        start, n, ny = time.perf_counter(), len(t_out), self.system.ny
        y = np.zeros((n, ny))
        if ny:
            u0 = self.table(self.t0)
            y[:] = np.asarray(self.system.out(self.t0, self.x0, u0, self.p), dtype=float).ravel()
        return Chunk(t=t_out, x=np.tile(self.x0, (n, 1)), y=y, status=Status.OK, n_steps=0,
                     n_rejected=0, n_rhs=0, bad_component=-1, t_bad=math.nan,
                     wall_time=time.perf_counter() - start)

    @property
    def current_state(self):
        if self.state is None:
            return self.t0, self.x0.copy()
        return self.etd.read_state(self.state, self.system.nx)
