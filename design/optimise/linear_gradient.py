"""The linear constraints of a design problem as smooth functions of the design with exact
derivatives (issue 11, item 3): eigenvalue sensitivities and the adjoint of the modal
sensitivity function, no finite differences.

Chain, for the unit-cube design z (``Problem.unit``) at every speed of the grid:

1. p(z): the entries of p the design sets (a variable, the coupled-mode section's
   coefficients of :mod:`design.optimise.tdb_mode`), as a CasADi SX expression; dp/dz is its
   exact Jacobian (log-scaled variables: d value / dz = value ln(upper / lower)).
2. The equilibrium moves with z (the integral action re-balances gravity with other
   currents when, e.g., a bias current changes): rhs(x_eq, p) = 0 on the kept states, so by
   the implicit function theorem dx_eq = -A^-1 (d rhs / dp) dp, A = d rhs / dx there (the
   state matrix itself). For controller gains dx_eq is zero or nearly so (the currents that
   hold the rotor do not depend on them); for a bias current it is not
   (tests/test_tune_linear_gradient.py measures both).
3. dA = (d A / dx) dx_eq + (d A / dp) dp: CasADi forward AD (``jtimes``) of the SX Jacobian
   of the model's rhs, i.e. of the same expression :class:`simulate.linearise.Linearizer`
   evaluates. The loop-breaking pair of line j, b_j c_j = B_j (the controller rows times
   the modal columns, rank one, |c_j| = 1), has d beta_j = dB_j c_j^T and
   dc_j = (beta_j^T dB_j - (beta_j^T dbeta_j) c_j) / |beta_j|^2 (exact for a block that
   stays rank one, which the Linearizer checks at every design).
4. A = V diag(lambda) V^-1, W = V^-1: D = W dA V; a simple eigenvalue has
   d lambda_k = D_kk = w_k dA v_k / (w_k v_k).

Repeated eigenvalues (the x/z pairs of the symmetric rotor at standstill, split by 1e-9
relative on the rig at 0 rpm): eigenvalues within ``cluster_tolerance`` (1e-6) of each other,
relative to their modulus, are one cluster and the cluster is represented by its mean,
whose derivative is the mean of its D_kk (the trace of the spectral projector times dA,
smooth even where the single eigenvalues are not). Replacing a split pair by its mean moves
a damping ratio by at most half the split (5e-7 relative).

Smooth aggregates (objectives.log_sum_exp, max v <= LSE <= max v + ln(N)/k):

* least damping ratio: soft min -LSE(-zeta) with k = damping_sharpness / max(zeta_min, 1e-3)
  over the oscillatory clusters (Im > 1e-6 |mu|, one per conjugate pair) of every speed and
  the constant 1 (as :func:`design.optimise.constraints.damping_constraint`); bias at most
  ln(N) / k below the true minimum (conservative); g = zeta_min - softmin;
  zeta = -Re mu / |mu|, d zeta = -d a / r + a (a d a + b d b) / r^3 (mu = a + ib, r = |mu|);
* spectral abscissa: LSE of Re mu over all clusters and speeds with
  k = abscissa_sharpness (1/(1/s)), reported (not a constraint of the problem file);
* ISO 14839-3 peak: LSE of |S_j(j w)| over the frequency grid plus five points
  Im mu + c |Re mu|, c = -1, -0.5, 0, 0.5, 1, in the half-power band of every oscillatory
  cluster inside the grid's range (a lightly damped peak is
  narrower than the grid's 0.7 % steps: on the rig a step of the default IPOPT filter
  reached a design whose refined peak was 6.28 with the grid LSE at 4.64; 6.18 with the
  modal points), every line and
  every speed, k = sensitivity_sharpness per unit |S| (bias at most ln(N)/k: 200 and the
  rig's ~1350 x 4 x 5 values give 0.051 at most; the overshoot measured is smaller since
  few values lie near the peak); g = LSE / S_max - 1. A modal point moves with z: its
  term adds dS/ds j d(Im mu + c |Re mu|). With S_j(s) = 1 + (c_j V) diag(r) (W b_j),
  r_k = 1 / (s - lambda_k) (:class:`design.optimise.constraints.ModalSensitivity`),
  dS_j = (dc_j V) r (W b_j) + (c_j V) r (W db_j) + (c_j V) diag(r) D diag(r) (W b_j)
  (no division by lambda_k - lambda_l: valid for repeated eigenvalues) and
  d LSE = Re sum kappa dS, kappa = softmax(k |S|) conj(S) / |S|, summed over the grid first
  (an n x n adjoint per speed), then contracted with each direction's D; grid points whose
  softmax weights are all below 1e-16 are left out of that sum (their terms are below
  1e-16 relative each).

Every derivative is checked against central differences of the same functions
(tests/test_tune_linear_gradient.py).
"""

from __future__ import annotations

import math

import casadi
import numpy as np

from .objectives import log_sum_exp
from .problem import CLEARANCE_RATIO, SECTION_PREFIX

#: eigenvalues closer than this (relative to |lambda|) are one cluster
CLUSTER_TOLERANCE = 1e-6


def design_parameter_jacobian(evaluator, system, unit) -> np.ndarray:
    """d p / d z (np x n_variables) of ``system`` at the unit-cube design ``unit``: the
    design's entries of p (the variables it reads, the section's coefficients) as SX
    expressions of z, differentiated exactly; entries the system does not read (the TDB
    clearance ratio in a system without TDBs) have zero rows."""
    problem = evaluator.problem
    z = casadi.SX.sym("z", len(problem.variables))
    values = {v.name: v.from_unit(z[k]) for k, v in enumerate(problem.variables)}
    names = system.parameter_names
    entries = [casadi.SX(0.0) for _ in names]
    for name, value in evaluator.section_parameters(values).items():
        if name in names:
            entries[names.index(name)] = value
    for name, value in values.items():
        if name.startswith(SECTION_PREFIX):
            continue
        if name == CLEARANCE_RATIO:
            for t in evaluator.tdbs:
                key = f"tdb.{t.name}.clearance"
                if key in names:
                    entries[names.index(key)] = value * evaluator.air_gap[t.name]
        elif name in names:
            entries[names.index(name)] = value
    jac = casadi.Function("dp_dz", [z], [casadi.jacobian(casadi.vertcat(*entries), z)])
    return np.array(jac(np.asarray(unit, float)), dtype=float)


class StateMatrixDerivatives:
    """dA/dz (with the equilibrium's motion) and the loop-breaking pairs' derivatives of the
    linear system of an :class:`design.optimise.evaluate.Evaluator` (module docstring,
    steps 2 - 3)."""

    def __init__(self, evaluator):
        self.evaluator = evaluator
        self.system = system = evaluator.linear["system"]
        self.linearizer = linearizer = evaluator.linear["linearizer"]
        self.keep = linearizer.keep
        t, x, u, p, x_dot = system.symbols
        m = len(evaluator.problem.variables)
        seed_x = casadi.SX.sym("dx", system.nx, m)
        seed_p = casadi.SX.sym("dp", system.np, m)
        a = casadi.jacobian(x_dot, x)
        inputs = [t, x, u, p]
        self._rhs_p = casadi.Function("drhs_dp", inputs + [seed_p],
                                      [casadi.jtimes(x_dot, p, seed_p)])
        self._a_forward = casadi.Function(
            "dA", inputs + [seed_x, seed_p],
            [casadi.jtimes(casadi.vec(a), casadi.vertcat(x, p), casadi.vertcat(seed_x, seed_p))])
        position = {k: i for i, k in enumerate(self.keep)}
        self.q_positions = [position[k] for k in linearizer.q_columns]
        self.line_positions = {line: [position[k] for k in states]
                               for line, states in linearizer.line_states.items()}

    def __call__(self, lin, dp_dz, *, equilibrium: bool = True) -> dict:
        """{"dA": (m, n, n), "db": (m, n, lines), "dc": (m, lines, n), "dx": (m, nx)} at the
        linearisation ``lin`` (simulate.linearise.Linearisation) for the directions
        dp/dz (np x m). ``equilibrium=False`` leaves out dx_eq (for the test that shows
        whether it matters)."""
        system, keep = self.system, self.keep
        m = dp_dz.shape[1]
        u = np.zeros(system.nu)
        x, p = lin.equilibrium, lin.parameters
        dx = np.zeros((system.nx, m))
        if equilibrium:
            f_p = np.array(self._rhs_p(0.0, x, u, p, dp_dz), dtype=float)
            dx[keep] = -np.linalg.solve(lin.state_matrix, f_p[keep])
        flat = np.array(self._a_forward(0.0, x, u, p, dx, dp_dz), dtype=float)
        da = np.stack([flat[:, i].reshape((system.nx, system.nx), order="F")[np.ix_(keep, keep)]
                       for i in range(m)])
        db = np.zeros((m,) + lin.disturbance_inputs.shape)
        dc = np.zeros((m,) + lin.measured_rows.shape)
        q = self.q_positions
        for j, line in enumerate(lin.lines):
            rows = self.line_positions[line]
            beta = lin.disturbance_inputs[rows, j]
            c = lin.measured_rows[j, q]
            for i in range(m):
                d_block = da[i][np.ix_(rows, q)]
                d_beta = d_block @ c / (c @ c)
                d_c = (beta @ d_block - (beta @ d_beta) * c) / (beta @ beta)
                db[i, rows, j] = d_beta
                dc[i, j, q] = d_c
        return {"dA": da, "db": db, "dc": dc, "dx": dx.T}


def eigen_clusters(eigenvalues, tolerance: float = CLUSTER_TOLERANCE) -> list[list[int]]:
    """Indices grouped into clusters: the connected components of the relation
    |lambda_i - lambda_j| <= tolerance max(|lambda_i|, |lambda_j|) (single linkage), in the
    order of their first member."""
    from scipy.sparse.csgraph import connected_components
    lam = np.asarray(eigenvalues, dtype=complex)
    size = np.maximum(np.abs(lam)[:, None], np.abs(lam)[None, :])
    close = np.abs(lam[:, None] - lam[None, :]) <= tolerance * np.maximum(size, 1e-300)
    _, labels = connected_components(close, directed=False)
    clusters: dict[int, list[int]] = {}
    for k, label in enumerate(labels):
        clusters.setdefault(int(label), []).append(k)
    return list(clusters.values())


class ModalDerivatives:
    """Eigen-decomposition of A with the directional derivatives of its cluster means
    (module docstring, step 4)."""

    def __init__(self, state_matrix, d_state_matrix, tolerance: float = CLUSTER_TOLERANCE):
        a = np.asarray(state_matrix, dtype=float)
        self.eigenvalues, self.vectors = np.linalg.eig(a)
        self.left = np.linalg.inv(self.vectors)                     # W = V^-1
        self.projected = self.left[None] @ np.asarray(d_state_matrix) @ self.vectors[None]
        diagonal = np.einsum("ikk->ik", self.projected)             # d lambda_k per direction
        self.clusters = eigen_clusters(self.eigenvalues, tolerance)
        self.means = np.array([self.eigenvalues[c].mean() for c in self.clusters])
        self.mean_derivatives = np.array([diagonal[:, c].mean(axis=1) for c in self.clusters])


def damping_ratios(modal: ModalDerivatives):
    """(zeta, d zeta (clusters, m)) of the oscillatory clusters (Im mu > 1e-6 |mu|)."""
    mu, d_mu = modal.means, modal.mean_derivatives
    keep = mu.imag > 1e-6 * np.abs(mu)
    a, b, r = mu.real[keep], mu.imag[keep], np.abs(mu[keep])
    da, dbb = d_mu[keep].real, d_mu[keep].imag
    zeta = -a / r
    d_zeta = -da / r[:, None] + (a[:, None] * (a[:, None] * da + b[:, None] * dbb)) / r[:, None] ** 3
    return zeta, d_zeta


def _softmax(values, k):
    w = np.exp(k * (values - np.max(values)))
    return w / np.sum(w)


def soft_min_damping(modals, min_damping_ratio: float, sharpness: float):
    """(g, dg/dz, least zeta) with g = zeta_min - softmin zeta (module docstring)."""
    parts = [damping_ratios(m) for m in modals]
    m = modals[0].mean_derivatives.shape[1]
    zeta = np.concatenate([z for z, _ in parts] + [np.array([1.0])])
    d_zeta = np.concatenate([d for _, d in parts] + [np.zeros((1, m))])
    scale = max(min_damping_ratio, 1e-3)
    soft = -log_sum_exp(-zeta, sharpness, scale)
    weights = _softmax(-zeta, sharpness / scale)
    return float(min_damping_ratio - soft), -(weights @ d_zeta), float(np.min(zeta))


def smooth_abscissa(modals, sharpness: float):
    """(LSE of Re mu over all clusters and speeds (1/s), its gradient, the true abscissa)."""
    re = np.concatenate([m.means.real for m in modals])
    d_re = np.concatenate([m.mean_derivatives.real for m in modals])
    return float(log_sum_exp(re, sharpness, 1.0)), _softmax(re, sharpness) @ d_re, float(np.max(re))


#: modal points at Im mu + c |Re mu| (inside the half-power band, where the peak of |S| is)
MODAL_OFFSETS = (-1.0, -0.5, 0.0, 0.5, 1.0)


def _modal_points(modal, frequencies):
    """(s = j (Im mu + c |Re mu|), cluster index, c) of the oscillatory clusters inside the
    grid's range: the peaks of |S| sit in the modes' half-power bands, which a log grid of
    0.7 % steps misses for modes with zeta below ~0.004 (band 2 zeta)."""
    f0, f1 = float(np.min(frequencies)), float(np.max(frequencies))
    mu = modal.means
    index = [k for k, value in enumerate(mu) if value.imag > 1e-6 * abs(value)
             and f0 <= value.imag / (2 * np.pi) <= f1]
    points = [(k, c) for k in index for c in MODAL_OFFSETS]
    s = np.array([1j * (mu[k].imag + c * abs(mu[k].real)) for k, c in points], dtype=complex)
    return s, [k for k, _ in points], np.array([c for _, c in points])


def smooth_sensitivity_peak(modals, pairs, derivatives, frequencies, sharpness: float):
    """(LSE of |S| over the grid plus the damped frequencies of the modes, lines and speeds,
    its gradient (m,), max |S| over those points). ``pairs``: [(b (n, lines), c (lines, n))]
    per speed; ``derivatives``: the :class:`StateMatrixDerivatives` results per speed
    (module docstring). A modal point moves with the design: its term adds
    dS/ds j d(Im mu + c |Re mu|), dS/ds = -(c V) diag(r^2) (W b)."""
    grid = 2j * np.pi * np.asarray(frequencies, dtype=float)
    pieces = []
    for modal, (b, c) in zip(modals, pairs):
        extra, index, offsets = _modal_points(modal, frequencies)
        s = np.concatenate([grid, extra])
        r = 1.0 / (s[:, None] - modal.eigenvalues[None, :])        # (N, n)
        cv, wb = c @ modal.vectors, modal.left @ b                  # (lines, n), (n, lines)
        pieces.append((r, cv, wb, 1.0 + r @ (cv.T * wb), (index, offsets)))  # S (N, lines)
    magnitudes = np.concatenate([np.abs(p[3]).ravel() for p in pieces])
    value = log_sum_exp(magnitudes, sharpness, 1.0)
    weights = _softmax(magnitudes, sharpness)
    m = modals[0].mean_derivatives.shape[1]
    gradient, offset = np.zeros(m), 0
    for modal, (r, cv, wb, sens, (index, offsets)), d in zip(modals, pieces, derivatives):
        size = sens.size
        share = weights[offset:offset + size].reshape(sens.shape)
        offset += size
        kappa_all = share * np.conj(sens) / np.abs(sens)
        if index:                                # the modal points' motion with Im mu
            rm, km = r[-len(index):], kappa_all[-len(index):]
            ds = -(rm * rm) @ (cv.T * wb)                           # dS/ds (points, lines)
            moving = np.sum(km * ds, axis=1) * 1j                   # per point
            d_mu = modal.mean_derivatives[index]                     # (points, m)
            sign = np.sign(modal.means[index].real)[:, None]
            d_omega = d_mu.imag + offsets[:, None] * sign * d_mu.real   # d (Im mu + c |Re mu|)
            gradient += (moving[:, None] * d_omega).sum(axis=0).real
        # points whose softmax weights are all below 1e-16 (the weights sum to 1) add
        # less than 1e-16 relative each: left out of the adjoint (on the rig ~95 % of them)
        rows = np.max(share, axis=1) >= 1e-16
        if not np.any(rows):
            continue
        r, kappa = r[rows], kappa_all[rows]
        rho = kappa.T @ r                                           # (lines, n)
        adjoint = np.zeros((r.shape[1], r.shape[1]), dtype=complex)
        for j in range(cv.shape[0]):
            q = (r * kappa[:, j:j + 1]).T @ r                       # sum_w kappa r_k r_l
            adjoint += np.outer(cv[j], wb[:, j]) * q
        for i in range(m):
            d_cv = d["dc"][i] @ modal.vectors
            d_wb = modal.left @ d["db"][i]
            term = np.sum(rho * (d_cv * wb.T + cv * d_wb.T)) + np.sum(adjoint * modal.projected[i])
            gradient[i] += term.real
    return float(value), gradient, float(np.max(magnitudes))


_CONTROLLER = []


def _blas_controller():
    """threadpoolctl's controller, made once (its library scan takes milliseconds)."""
    if not _CONTROLLER:
        from threadpoolctl import ThreadpoolController
        _CONTROLLER.append(ThreadpoolController())
    return _CONTROLLER[0]


class LinearGradient:
    """The smooth linear constraints of an Evaluator's problem with exact gradients in the
    unit cube (module docstring). ``__call__(unit)`` -> {"g": {name: g}, "dg": {name: (m,)},
    "details": {...}} with the names of the Evaluator's linear constraints
    (``min_damping_ratio``, ``sensitivity_peak``) for those the problem sets."""

    def __init__(self, evaluator, *, damping_sharpness: float = 50.0,
                 sensitivity_sharpness: float = 200.0, abscissa_sharpness: float = 1.0,
                 cluster_tolerance: float = CLUSTER_TOLERANCE):
        self.evaluator = evaluator
        self.derivatives = StateMatrixDerivatives(evaluator)
        self.damping_sharpness = damping_sharpness
        self.sensitivity_sharpness = sensitivity_sharpness
        self.abscissa_sharpness = abscissa_sharpness
        self.cluster_tolerance = cluster_tolerance
        f0, f1, n = evaluator.problem.constraints.sensitivity_frequencies
        self.frequencies = np.geomspace(f0, f1, n)

    def __call__(self, unit, *, equilibrium: bool = True) -> dict:
        """One BLAS thread: the matrices are 60 x 60 on the rig, where OpenBLAS's threads
        cost more than they bring (measured 2.1 s against 0.17 s for the rig's 5 speeds
        while the machine was loaded)."""
        with _blas_controller().limit(limits=1, user_api="blas"):
            return self._evaluate(unit, equilibrium)

    def _evaluate(self, unit, equilibrium: bool) -> dict:
        ev = self.evaluator
        problem, c = ev.problem, ev.problem.constraints
        unit = np.asarray(unit, dtype=float)
        lins = ev.linearisations(problem.physical(unit))
        dp_dz = design_parameter_jacobian(ev, self.derivatives.system, unit)
        derivs = [self.derivatives(l, dp_dz, equilibrium=equilibrium) for l in lins]
        modals = [ModalDerivatives(l.state_matrix, d["dA"], self.cluster_tolerance)
                  for l, d in zip(lins, derivs)]
        g, dg = {}, {}
        alpha, d_alpha, alpha_true = smooth_abscissa(modals, self.abscissa_sharpness)
        details = {"spectral_abscissa": alpha_true, "spectral_abscissa_smooth": alpha,
                   "spectral_abscissa_gradient": d_alpha}
        if c.min_damping_ratio is not None:
            g["min_damping_ratio"], dg["min_damping_ratio"], least = soft_min_damping(
                modals, c.min_damping_ratio, self.damping_sharpness)
            details["min_damping_ratio"] = least
        if c.max_sensitivity is not None:
            pairs = [(l.disturbance_inputs, l.measured_rows) for l in lins]
            value, gradient, grid_max = smooth_sensitivity_peak(
                modals, pairs, derivs, self.frequencies, self.sensitivity_sharpness)
            g["sensitivity_peak"] = value / c.max_sensitivity - 1.0
            dg["sensitivity_peak"] = gradient / c.max_sensitivity
            details.update(sensitivity_peak_smooth=value, sensitivity_peak_grid=grid_max)
        return {"g": g, "dg": dg, "details": details}


def finite_difference_gradient(evaluator, unit, *, sharpness: float = 50.0, step: float = 1e-6):
    """The former path for comparison: forward differences of the Evaluator's smooth linear
    constraints (``linear_constraints(values, smooth=sharpness)``), one analysis per
    variable plus one. Returns ({name: g}, {name: gradient})."""
    problem = evaluator.problem
    z = np.asarray(unit, dtype=float)
    g0, _ = evaluator.linear_constraints(problem.physical(z), smooth=sharpness)
    grads = {name: np.zeros(z.size) for name in g0}
    for k in range(z.size):
        e = z.copy()
        e[k] += step if e[k] + step <= 1.0 else -step
        gk, _ = evaluator.linear_constraints(problem.physical(e), smooth=sharpness)
        for name in g0:
            grads[name][k] = (gk[name] - g0[name]) / (e[k] - z[k])
    return g0, grads
