"""Constraints of a design problem, each as g <= 0 (dimensionless).

Linear (closed loop linearised about the equilibrium under gravity, :mod:`simulate.linearise`,
at each speed of the grid, unbalance off):

* stability and damping: eigenvalues lambda of A(Omega); the damping ratio of an oscillatory
  mode is zeta = -Re(lambda)/|lambda|; g = zeta_min - min zeta (a mode with Re > 0 has
  zeta < 0, so the damping constraint also flags instability); the spectral abscissa
  max Re(lambda) is reported;
* ISO 14839-3 zone A: per action line j, S_j(jw) = 1 + c_j (jw I - A)^-1 b_j (loop broken
  at the controller input of line j, the others closed, as :mod:`design.sensitivity`),
  evaluated here through the eigen-decomposition A = V diag(lambda) V^-1:
  S_j(jw) = 1 + sum_k (c_j v_k)(w_k b_j)/(jw - lambda_k), on a log frequency grid;
  g = max_j,w |S_j| / S_max - 1.

Transient (from the load-case simulations, over each load case's window):

* current saturation: the amplifier output i_c of every line within the coils' range,
  |i_c| <= min(I0 - i_min, i_max - I0) (coil currents I0 -/+ i_c, :mod:`codegen.amb`);
  g = max |i_c| / limit - 1;
* AMB load capacity: |f_amb| <= F_cap with F_cap = |eq. 2.17| at the centre with one coil at
  i_max and the other at i_min; g = max |f_amb| / F_cap - 1;
* TDB static capacity: f_n <= C_s (``tdb.NAME.static_capacity``); g = max f_n / C_s - 1.

Derivatives for the gradient solver: the smooth surrogates of the linear constraints (soft
min of zeta, log-sum-exp of |S| over the frequency grid, lines and speeds) with exact
derivatives are in :mod:`design.optimise.linear_gradient` (eigenvalue sensitivities; the
repeated eigenvalues of the symmetric rotor at standstill through their cluster means).
"""

from __future__ import annotations

import math

import casadi
import numpy as np

from onboard.codegen import amb as amb_physics

from .objectives import log_sum_exp


def oscillatory_damping(eigenvalues, relative_imaginary: float = 1e-6):
    """(damping ratios, frequencies Hz) of the oscillatory eigenvalues (Im > 0 of each pair)."""
    lam = np.asarray(eigenvalues, dtype=complex)
    keep = lam.imag > relative_imaginary * np.abs(lam)
    lam = lam[keep]
    return -lam.real / np.abs(lam), lam.imag / (2 * np.pi)


def spectral_summary(state_matrix, min_frequency: float = 0.0) -> dict:
    """Spectral abscissa (1/s), least damping ratio and its frequency (Hz) of A."""
    lam = np.linalg.eigvals(np.asarray(state_matrix, dtype=float))
    zeta, freq = oscillatory_damping(lam)
    keep = freq >= min_frequency
    zeta, freq = zeta[keep], freq[keep]
    k = int(np.argmin(zeta)) if zeta.size else None
    return {"spectral_abscissa": float(np.max(lam.real)),
            "min_damping_ratio": float(zeta[k]) if k is not None else 1.0,
            "min_damping_frequency_hz": float(freq[k]) if k is not None else float("nan"),
            "eigenvalues": lam, "damping_ratios": zeta}


def damping_constraint(summaries, min_damping_ratio: float, smooth: float | None = None) -> float:
    """g = zeta_min - min over speeds and modes of zeta (<= 0 when satisfied). With
    ``smooth`` (sharpness), the min is the log-sum-exp soft min over all modes, in units of
    zeta_min (a lower bound of the true min: the constraint stays conservative)."""
    values = np.concatenate([s["damping_ratios"] for s in summaries] +
                            [np.array([1.0])])
    if smooth is None:
        least = float(np.min(values))
    else:
        scale = max(min_damping_ratio, 1e-3)
        least = -log_sum_exp(-values, smooth, scale)
    return float(min_damping_ratio - least)


class ModalSensitivity:
    """|S_j(j 2 pi f)| of every line from one eigen-decomposition (module docstring)."""

    def __init__(self, state_matrix, inputs, rows):
        a = np.asarray(state_matrix, dtype=float)
        lam, v = np.linalg.eig(a)
        w = np.linalg.solve(v, np.asarray(inputs, dtype=float))     # V^-1 B (n, lines)
        cv = np.asarray(rows, dtype=float) @ v                      # C V (lines, n)
        self.eigenvalues = lam
        self.residues = cv * w.T                                    # c_j v_k w_k b_j

    def __call__(self, frequencies):
        s = 2j * np.pi * np.atleast_1d(np.asarray(frequencies, dtype=float))
        return np.abs(1.0 + (1.0 / (s[:, None] - self.eigenvalues[None, :])) @ self.residues.T)

    def candidate_grid(self, frequencies):
        """(grid f Hz with the damped frequencies of the lightly damped modes inside it
        merged in, |S| on it (points, lines), the indices of those modes' points): the
        candidates :meth:`peaks` refines."""
        f = np.asarray(frequencies, dtype=float)
        lam = self.eigenvalues
        sharp = (lam.imag > 1e-6 * np.abs(lam)) & (-lam.real < 0.02 * np.abs(lam))
        modal = lam.imag[sharp] / (2 * np.pi)
        modal = modal[(modal > f.min()) & (modal < f.max())]
        f = np.unique(np.concatenate([f, modal]))
        return f, self(f), np.searchsorted(f, modal)

    def peaks(self, frequencies):
        """[(peak |S_j|, frequency Hz)] per line: the grid maximum and the damped frequencies
        Im(lambda)/2 pi of the lightly damped modes (zeta < 0.02) inside the grid, each
        refined by a bounded scalar search in log f between its neighbours; the largest.
        A lightly damped peak is narrower than a log grid's step: on the academic rig a
        570.9 Hz peak of 3.83 lay between the points of the 1200-point grid, whose
        refinement around the grid maximum reported 2.91 (baseline: 2.886 at 570.5 Hz
        against 2.806 at 96 Hz)."""
        f, mag, starts = self.candidate_grid(frequencies)
        out = []
        for j in range(mag.shape[1]):
            top = int(np.argmax(mag[:, j]))
            candidates = list({top} | {int(k) for k in starts})   # the former set order
            bounds = self.interval_bounds(f, mag, candidates, j)
            # in decreasing order of their upper bounds, until no bound can beat the best so
            # far: the same maximum as refining all (ties: the first in the set order)
            found, best = {}, -math.inf
            for position in np.argsort(-bounds, kind="stable"):
                if bounds[position] < best:
                    break
                k = candidates[position]
                found[k] = self._refine(f, mag, k, j)
                best = max(best, found[k][0])
            out.append(max((found[k] for k in candidates if k in found), key=lambda p: p[0]))
        return out

    def interval_bounds(self, f, mag, candidates, j) -> np.ndarray:
        """Upper bounds of |S_j| on [f[k-1], f[k+1]] for each candidate k (the interval the
        refinement searches), with a relative margin of 1e-9 for rounding. With
        T_i(w) = r_ij / (jw - lambda_i), c_i = |jw_k - lambda_i|, d_i the distance of
        lambda_i to the segment j[w_lo, w_hi] and D = max |w - w_k| on it, the triangle
        inequality on T_i(w) - T_i(w_k) = r_ij (jw_k - jw) / ((jw - l_i)(jw_k - l_i)) gives

            |S_j(jw)| <= |S_j(jw_k)| + sum_i e_i,   e_i = |r_ij| min(D / (d_i c_i), 1/d_i + 1/c_i),

        and, taking the mode m nearest to resonance (largest |r_mj| / d_m) apart,

            |S_j(jw)| <= |S_j(jw_k) - T_m(w_k)| + |r_mj| / d_m + sum_(i != m) e_i;

        the smaller of the two. A refinement whose bound is below the best value found
        cannot change the peak (:meth:`peaks`)."""
        k = np.asarray(candidates, dtype=int)
        w = 2 * np.pi * f
        lo, hi, wc = w[np.maximum(k - 1, 0)], w[np.minimum(k + 1, f.size - 1)], w[k]
        lam = self.eigenvalues[None, :]
        r = self.residues[j][None, :]
        nearest = np.clip(lam.imag, lo[:, None], hi[:, None])
        d = np.abs(1j * nearest - lam)
        c = np.abs(1j * wc[:, None] - lam)
        spread = np.maximum(wc - lo, hi - wc)[:, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            e = np.abs(r) * np.minimum(spread / (d * c), 1.0 / d + 1.0 / c)
            e = np.where(d > 0, e, np.inf)
            terms = r / (1j * wc[:, None] - lam)
            value = 1.0 + terms.sum(axis=1)
            m = np.argmax(np.abs(r) / d, axis=1)
            rows = np.arange(k.size)
            apart = (np.abs(value - terms[rows, m]) + np.abs(r[0, m]) / d[rows, m]
                     + e.sum(axis=1) - e[rows, m])
        bound = np.minimum(mag[k, j] + e.sum(axis=1), np.where(np.isfinite(apart), apart, np.inf))
        return bound * (1.0 + 1e-9) + 1e-12

    def _refine(self, f, mag, k, j):
        """(|S_j|, f) of the bounded scalar maximum in log f between f[k-1] and f[k+1]."""
        from .bounded_minimum import bounded_minimum
        best, best_f = float(mag[k, j]), float(f[k])
        lo, hi = f[max(k - 1, 0)], f[min(k + 1, f.size - 1)]
        if hi > lo:
            # scipy's minimize_scalar(method="bounded", xatol=1e-10), step for step
            x, fun = bounded_minimum(lambda lf: -float(self(np.exp(lf))[0, j]),
                                     np.log(lo), np.log(hi), xatol=1e-10)
            if -fun > best:
                best, best_f = float(-fun), float(np.exp(x))
        return best, best_f


def sensitivity_functions(state_matrix, inputs, rows, frequencies):
    """|S_j(j 2 pi f)| (frequency, line) via the eigen-decomposition of A (module docstring)."""
    return ModalSensitivity(state_matrix, inputs, rows)(frequencies)


def sensitivity_peak(state_matrix, inputs, rows, frequencies) -> tuple[float, float, int]:
    """(peak |S|, its frequency Hz, line index) over all lines, refined between grid points."""
    peaks = ModalSensitivity(state_matrix, inputs, rows).peaks(frequencies)
    j = int(np.argmax([p for p, _ in peaks]))
    return peaks[j][0], peaks[j][1], j


def sensitivity_constraint(peaks, max_sensitivity: float) -> float:
    """g = max peak / S_max - 1."""
    return float(max(peaks) / max_sensitivity - 1.0)


def _number_or_symbol(value):
    return value if isinstance(value, (casadi.SX, casadi.MX)) else float(value)


def current_headroom(bias_current, current_min, current_max, current_range="both_coils"):
    """Largest |i_c| (A) with both coil currents I0 -/+ i_c inside [i_min, i_max]
    (``current_range`` "both_coils"), or with the driven coil I0 + |i_c| at most i_max
    ("amplifier_maximum": the other coil may be cut off at i_min). Numbers give a float;
    CasADi symbols (a limit that is a design variable in the differentiable path,
    design.optimise.transient_gradient) give an expression."""
    if current_range == "amplifier_maximum":
        return _number_or_symbol(current_max - bias_current)
    return _number_or_symbol(casadi.fmin(bias_current - current_min, current_max - bias_current))


def saturation_constraint(control_current, headroom: float) -> float:
    return float(np.max(np.abs(control_current)) / headroom - 1.0)


def amb_capacity(electromagnet, current_min, current_max):
    """F_cap (N): |eq. 2.17| at the centre with one coil at i_max, the other at i_min
    (numbers or CasADi symbols, as :func:`current_headroom`)."""
    return _number_or_symbol(casadi.fabs(
        amb_physics.coil_force(electromagnet, current_min, current_max, 0.0)))


def amb_capacity_constraint(amb_force, capacity: float) -> float:
    return float(np.max(np.abs(amb_force)) / capacity - 1.0)


def tdb_capacity_constraint(normal_force, static_capacity: float) -> float:
    return float(np.max(normal_force) / static_capacity - 1.0)
