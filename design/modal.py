"""Modal analysis of a linear(ised) state-space model x' = A x.

Written against plain matrices so that it serves any source of A: a model built by hand, the
Jacobian of the compiled right-hand side (``simulate.linearise``), or a reduced model.

Conventions (docs/ARCHITECTURE.md, seed 2.1): spin axis y, lateral x (horizontal) and z
(vertical). A rotation about +y (right-handed) turns z into x, so the angular momentum of an
orbit about +y is proportional to ``z x' - x z'``. A mode whose orbit turns in that sense is
*forward* for a positive spin speed, the other sense is *backward*.

For an eigenvalue ``lambda = sigma + j omega`` (omega > 0) and the complex amplitudes ``X, Z``
of the lateral displacements at a station, the motion is ``x = Re(X exp(lambda t))``,
``z = Re(Z exp(lambda t))`` and the cycle average of ``z x' - x z'`` is
``omega Im(conj(X) Z)`` (times the decay envelope). The *whirl ratio*

    w = 2 Im(conj(X) Z) / (|X|^2 + |Z|^2)        in [-1, 1]

is +1 for a circular forward orbit, -1 for a circular backward orbit and 0 for a straight line.
Over several stations the numerators and denominators are summed (amplitude-weighted).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from onboard.errors import InputError

FORWARD = "forward"
BACKWARD = "backward"
PLANAR = "planar"   # straight-line orbit: no whirl sense (e.g. degenerate pair at standstill)
NONE = "none"       # no lateral motion at the stations (e.g. a controller mode)
REAL = "real"       # a real eigenvalue: a non-oscillating motion, no whirl sense

#: Re(lambda) above this fraction of |lambda| marks a mode unstable: eig round-off on an undamped
#: mode is about 1e-14 |lambda|; a physical growth rate is many orders larger.
STABILITY_TOLERANCE = 1e-9

#: A real eigenvalue (or |Im| below this fraction of |lambda|) is treated as non-oscillatory.
OSCILLATORY_TOLERANCE = 1e-7

#: A pair with damping ratio zeta at or above this (log decrement above 140, |Im lambda| below
#: 4.5 % of |lambda|) is *overdamped* in practice: it decays before completing a cycle. Such
#: pairs are usually two real poles (x and z) that the gyroscopic coupling splits into a
#: complex pair (exactly real at standstill); their whirl sense is that of the split.
OVERDAMPED_DAMPING = 0.999

#: Eigenvalues closer than this fraction of |lambda| form a degenerate cluster (e.g. the
#: forward/backward pair of an isotropic rotor at standstill): any basis of its eigenspace is
#: an eigenvector basis, so the basis is rotated into the combinations of extreme whirl ratio
#: (circular forward and backward orbits), which makes the labels and the tracking defined.
DEGENERATE_TOLERANCE = 1e-6


@dataclass
class Modes:
    """The modes of one state matrix, one entry per eigenvalue with Im(lambda) >= 0.

    Attributes
    ----------
    eigenvalues : complex ndarray (n_modes,)
        lambda = sigma + j omega in rad/s, sorted by |Im| then Re.
    frequencies : ndarray (n_modes,)
        Damped natural frequencies Im(lambda) / (2 pi) in Hz.
    natural_frequencies : ndarray (n_modes,)
        Undamped natural frequencies |lambda| / (2 pi) in Hz.
    damping_ratios : ndarray (n_modes,)
        zeta = -Re(lambda) / |lambda| (negative for an unstable mode).
    log_decrements : ndarray (n_modes,)
        delta = -2 pi Re(lambda) / Im(lambda) (inf for a non-oscillatory mode).
    whirl_ratios : ndarray (n_modes,)
        w in [-1, 1] (module docstring); NaN when no lateral outputs were given.
    whirl : list of str
        "forward", "backward", "planar", "real" (a real eigenvalue with lateral motion) or
        "none" (no lateral motion).
    vectors : complex ndarray (n_states, n_modes)
        State eigenvectors, unit 2-norm.
    shapes_x, shapes_z : complex ndarray (n_stations, n_modes) or None
        Lateral displacement mode shapes at the stations.
    """

    eigenvalues: np.ndarray
    frequencies: np.ndarray
    natural_frequencies: np.ndarray
    damping_ratios: np.ndarray
    log_decrements: np.ndarray
    whirl_ratios: np.ndarray
    whirl: list
    vectors: np.ndarray
    shapes_x: np.ndarray | None = None
    shapes_z: np.ndarray | None = None
    oscillatory: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))

    @property
    def overdamped(self) -> np.ndarray:
        """True for real eigenvalues and pairs with damping ratio >= OVERDAMPED_DAMPING."""
        return ~self.oscillatory | (self.damping_ratios >= OVERDAMPED_DAMPING)

    @property
    def unstable(self) -> np.ndarray:
        """True where Re(lambda) > STABILITY_TOLERANCE |lambda| (round-off of an undamped
        mode is not an instability)."""
        return is_unstable(self.eigenvalues)

    def __len__(self) -> int:
        return len(self.eigenvalues)


def is_unstable(eigenvalues) -> np.ndarray:
    """True where Re(lambda) > STABILITY_TOLERANCE * |lambda|."""
    lam = np.asarray(eigenvalues, dtype=complex)
    return lam.real > STABILITY_TOLERANCE * np.abs(lam)


def _eigenpairs(a):
    """(eigenvalues, unit-norm eigenvectors, oscillatory) of A: one eigenvalue per complex
    pair (Im > 0) and each real one (made exactly real), sorted by |Im| then by Re."""
    values, vectors = np.linalg.eig(a)
    scale = np.maximum(np.abs(values), 1e-300)
    oscillatory = np.abs(values.imag) > OSCILLATORY_TOLERANCE * scale
    keep = (values.imag > 0) | ~oscillatory
    values, vectors, oscillatory = values[keep], vectors[:, keep], oscillatory[keep]
    values = np.where(oscillatory, values, values.real + 0j)
    order = np.lexsort((values.real, np.abs(values.imag)))
    values, vectors, oscillatory = values[order], vectors[:, order], oscillatory[order]
    return values, vectors / np.linalg.norm(vectors, axis=0, keepdims=True), oscillatory


def _classify(ratios, whirl, shapes_x, shapes_z, oscillatory, sense, planar_tolerance,
              motion_tolerance) -> None:
    """Fill the whirl ratio and label of each mode whose lateral amplitude
    sqrt(sum |x|^2 + |z|^2) exceeds ``motion_tolerance`` times the largest (in place): the
    whirl ratio and :func:`classify_whirl` label of an oscillatory mode, REAL for a real
    eigenvalue."""
    amplitude = np.sqrt(np.sum(np.abs(shapes_x) ** 2 + np.abs(shapes_z) ** 2, axis=0))
    largest = float(np.max(amplitude)) if len(amplitude) else 0.0
    for k in range(len(ratios)):
        if amplitude[k] <= motion_tolerance * largest:
            continue
        if not oscillatory[k]:
            whirl[k] = REAL
            continue
        ratios[k] = sense * whirl_ratio(shapes_x[:, k], shapes_z[:, k])
        whirl[k] = classify_whirl(ratios[k], planar_tolerance)


def _as_square(matrix, name="state_matrix") -> np.ndarray:
    a = np.asarray(matrix, dtype=float)
    if a.ndim != 2 or a.shape[0] != a.shape[1] or a.shape[0] == 0:
        raise InputError(None, name, getattr(a, "shape", a), "a square, non-empty matrix")
    if not np.all(np.isfinite(a)):
        raise InputError(None, name, "non-finite entries", "finite numbers")
    return a


def _as_rows(rows, n_states, name) -> np.ndarray | None:
    if rows is None:
        return None
    r = np.atleast_2d(np.asarray(rows, dtype=float))
    if r.shape[1] != n_states:
        raise InputError(None, name, r.shape, f"a matrix with {n_states} columns (one per state)")
    return r


def whirl_ratio(shape_x, shape_z) -> float:
    """Amplitude-weighted whirl ratio of complex lateral mode shapes (module docstring).

    Parameters
    ----------
    shape_x, shape_z : complex array (n_stations,)
        Complex amplitudes of the displacements along x and z at the stations (m, any scale).

    Returns
    -------
    float in [-1, 1]; +1 circular forward, -1 circular backward; NaN without motion.
    """
    x = np.atleast_1d(np.asarray(shape_x, dtype=complex))
    z = np.atleast_1d(np.asarray(shape_z, dtype=complex))
    denominator = float(np.sum(np.abs(x) ** 2 + np.abs(z) ** 2))
    if denominator == 0.0:
        return float("nan")
    return float(2.0 * np.sum(np.imag(np.conj(x) * z)) / denominator)


def classify_whirl(ratio: float, planar_tolerance: float = 0.05) -> str:
    """"forward" if ratio > tol, "backward" if ratio < -tol, "planar" between, "none" for NaN."""
    if not np.isfinite(ratio):
        return NONE
    if ratio > planar_tolerance:
        return FORWARD
    if ratio < -planar_tolerance:
        return BACKWARD
    return PLANAR


def modal_analysis(state_matrix, x_rows=None, z_rows=None, *, spin_direction: float = 1.0,
                   planar_tolerance: float = 0.05, motion_tolerance: float = 1e-8) -> Modes:
    """Eigenvalues, frequencies, damping ratios, log decrements and whirl of x' = A x.

    Parameters
    ----------
    state_matrix : (n, n) array
        A, in 1/s.
    x_rows, z_rows : (n_stations, n) arrays, optional
        Output rows giving the lateral displacement along x and along z of each station as a
        linear function of the state (m per state unit). Without them no whirl is classified.
    spin_direction : float
        Sign of the spin speed; the whirl sense is relative to it (a negative spin speed swaps
        forward and backward).
    planar_tolerance : float
        |whirl ratio| below this is "planar" (straight-line orbit).
    motion_tolerance : float
        A mode whose lateral amplitude is below this fraction of the largest lateral amplitude
        among all modes (per unit-norm eigenvector) is "none" (e.g. a controller mode).

    Returns
    -------
    Modes
        One entry per eigenvalue with Im >= 0 (one per complex-conjugate pair, and each real
        eigenvalue), sorted by damped frequency then by real part.
    """
    a = _as_square(state_matrix)
    n = a.shape[0]
    cx = _as_rows(x_rows, n, "x_rows")
    cz = _as_rows(z_rows, n, "z_rows")
    if (cx is None) != (cz is None) or (cx is not None and cx.shape != cz.shape):
        raise InputError(None, "z_rows", None if cz is None else cz.shape,
                         "x_rows and z_rows both given, with the same shape")
    values, vectors, oscillatory = _eigenpairs(a)
    frequencies = values.imag / (2 * np.pi)
    modulus = np.abs(values)
    natural = modulus / (2 * np.pi)
    with np.errstate(divide="ignore", invalid="ignore"):
        damping = np.where(modulus > 0, -values.real / np.where(modulus > 0, modulus, 1.0), 0.0)
        log_decrement = np.where(oscillatory,
                                 -2 * np.pi * values.real / np.where(oscillatory, values.imag, 1.0),
                                 np.inf)
    ratios = np.full(len(values), np.nan)
    whirl = [NONE] * len(values)
    shapes_x = shapes_z = None
    if cx is not None:
        vectors = _rotate_degenerate(values, vectors, oscillatory, cx, cz)
        shapes_x = cx @ vectors
        shapes_z = cz @ vectors
        _classify(ratios, whirl, shapes_x, shapes_z, oscillatory,
                  1.0 if spin_direction >= 0 else -1.0, planar_tolerance, motion_tolerance)

    return Modes(eigenvalues=values, frequencies=frequencies, natural_frequencies=natural,
                 damping_ratios=damping, log_decrements=log_decrement, whirl_ratios=ratios,
                 whirl=whirl, vectors=vectors, shapes_x=shapes_x, shapes_z=shapes_z,
                 oscillatory=oscillatory)


def _rotate_degenerate(values, vectors, oscillatory, cx, cz):
    """Within each cluster of (numerically) equal oscillatory eigenvalues, replace the
    eigenvectors by the combinations that extremise the whirl ratio: with P = Cx V, Q = Cz V,
    the ratio of V c is c^H H c / c^H G c with H = -j (P^H Q - Q^H P) (Hermitian) and
    G = P^H P + Q^H Q, so the extremes are the generalised eigenvectors of (H, G)."""
    from scipy.linalg import eigh

    vectors = vectors.copy()
    used = np.zeros(len(values), bool)
    for k in range(len(values)):
        if used[k] or not oscillatory[k]:
            continue
        close = np.flatnonzero(oscillatory & ~used & (np.abs(values - values[k])
                                                       <= DEGENERATE_TOLERANCE * abs(values[k])))
        used[close] = True
        if len(close) < 2:
            continue
        v = vectors[:, close]
        p, q = cx @ v, cz @ v
        g = p.conj().T @ p + q.conj().T @ q
        h = -1j * (p.conj().T @ q - q.conj().T @ p)
        if np.linalg.cond(g) > 1e10:
            continue   # some combination has no lateral motion: leave the basis alone
        _, c = eigh(h, g)
        rotated = v @ c
        vectors[:, close] = rotated / np.linalg.norm(rotated, axis=0, keepdims=True)
    return vectors


def spectral_abscissa(state_matrix) -> float:
    """max Re(lambda) of A, in 1/s (negative: asymptotically stable)."""
    return float(np.max(np.linalg.eigvals(_as_square(state_matrix)).real))


def mac(vector_a, vector_b) -> float:
    """Modal assurance criterion |a^H b|^2 / (|a|^2 |b|^2) of two complex vectors, in [0, 1]."""
    a = np.asarray(vector_a, dtype=complex).ravel()
    b = np.asarray(vector_b, dtype=complex).ravel()
    denominator = np.vdot(a, a).real * np.vdot(b, b).real
    return float(abs(np.vdot(a, b)) ** 2 / denominator) if denominator > 0 else 0.0
