"""Pseudo-modal reduction of the FE rotor (seed eq. 2.5 - 2.10).

The modal basis psi (n_dof x n) is made of the first n modes of the *non-rotating* rotor on
a *reduction stiffness*:

    (K_e + K_r) psi_j = w_j^2 M psi_j,     psi_j^T M psi_j = 1,

K_e the structural stiffness of eq. 2.4 and K_r the bearings' static stiffness placed at their
stations (linear bearings: their k; AMB rotors: a user-given reduction stiffness per AMB,
e.g. the closed-loop stiffness; nothing: free-free, the four rigid-body modes first). K_r
only chooses the basis: it is *not* part of the reduced model, where every bearing acts
through its force element. The reduced equations are eq. 2.5:

    M_psi q'' + C_psi q' + K_psi q = -(sum_c c(t) X_psi,c) (q or q') + psi^T F,

with M_psi = psi^T M psi (= I), K_psi = psi^T K_e psi, every time-dependent or parametric
matrix X of eq. 2.4 projected as psi^T X psi (moved to the right-hand side as in eq. 2.5) and
every force vector as psi^T F.

Modal damping: C_psi = 2 alpha sqrt(K_psi M_psi) (eq. 2.5) is read on the diagonal with
K_psi the structural modal stiffness, C_psi = 2 alpha diag(sqrt(k_j m_j)), k_j, m_j the
diagonals of K_psi, M_psi; so rigid-body modes get no damping from it, and the damping does
not depend on the reduction stiffness K_r. It is returned per unit alpha so that alpha can be
a parameter.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from onboard.errors import InputError


@dataclass
class ModalBasis:
    """Modal basis and projected matrices (see the module docstring)."""

    modes: np.ndarray                   # psi, (n_dof, n)
    frequencies: np.ndarray             # w_j of the reduction problem, rad/s (n,)
    mass: np.ndarray                    # M_psi (n, n)
    stiffness: np.ndarray               # K_psi = psi^T K_e psi (n, n)
    damping_per_ratio: np.ndarray       # C_psi / alpha (n, n)
    matrices: dict = field(default_factory=dict)   # name -> psi^T X psi
    vectors: dict = field(default_factory=dict)    # name -> psi^T F

    @property
    def n_modes(self) -> int:
        return self.modes.shape[1]

    def project_rows(self, rows: np.ndarray) -> np.ndarray:
        """Rows in physical DOFs (r, n_dof) -> rows in modal coordinates (r, n)."""
        return rows @ self.modes


def reduction_stiffness(assembled, supports) -> np.ndarray:
    """K_r from ``supports``: iterable of (position m, k_x N/m, k_z N/m) placed through the
    Hermite rows at the positions."""
    n = assembled.n_dof
    K = np.zeros((n, n))
    for position, k_x, k_z in supports:
        T = assembled.interpolation(position, field="reduction.support.position")
        K += float(k_x) * np.outer(T[0], T[0]) + float(k_z) * np.outer(T[1], T[1])
    return K


def modal_basis(mass: np.ndarray, stiffness: np.ndarray, n_modes: int,
                reduction_stiffness: np.ndarray | None = None, *, file=None,
                field_name: str = "reduction.modes") -> ModalBasis:
    """First ``n_modes`` mass-normalised modes of (K_e + K_r, M), see the module docstring.

    Raises :class:`InputError` if ``n_modes`` is not in 1 .. n_dof.
    """
    M = np.asarray(mass, dtype=float)
    K = np.asarray(stiffness, dtype=float)
    n_dof = M.shape[0]
    if isinstance(n_modes, bool) or not isinstance(n_modes, (int, np.integer)) \
            or not 1 <= int(n_modes) <= n_dof:
        raise InputError(file, field_name, n_modes,
                         f"an integer number of modes between 1 and the {n_dof} FE DOFs")
    n_modes = int(n_modes)
    K_r = K if reduction_stiffness is None else K + np.asarray(reduction_stiffness, float)
    Ms = 0.5 * (M + M.T)
    Ks = 0.5 * (K_r + K_r.T)
    try:
        values, vectors = scipy.linalg.eigh(Ks, Ms, subset_by_index=[0, n_modes - 1])
    except (np.linalg.LinAlgError, ValueError) as error:
        # e.g. a unit typo that makes one part 1e9 times heavier than the rest, or a DOF
        # without mass: the generalised eigenproblem needs M positive definite
        reason = " ".join(str(error).split())[:60]
        raise InputError(file, "mass and stiffness matrices", f"eigen-solution failed ({reason})",
                         "a positive-definite, well-conditioned mass matrix: check the shaft "
                         "sections, discs and added masses for wrong units or zero mass") from None
    vectors = _separate_planes(values, vectors)
    # deterministic signs: largest-magnitude component positive
    for j in range(vectors.shape[1]):
        k = int(np.argmax(np.abs(vectors[:, j])))
        if vectors[k, j] < 0:
            vectors[:, j] = -vectors[:, j]
    psi = vectors
    frequencies = np.sqrt(np.clip(values, 0.0, None))
    M_psi = psi.T @ M @ psi
    K_psi = psi.T @ K @ psi
    diag_k = np.clip(np.diag(K_psi), 0.0, None)
    C_unit = np.diag(2.0 * np.sqrt(diag_k * np.diag(M_psi)))
    return ModalBasis(modes=psi, frequencies=frequencies, mass=M_psi, stiffness=K_psi,
                      damping_per_ratio=C_unit)


def _separate_planes(values, vectors, tolerance=1e-8):
    """Rotate each pair of equal eigenvalues (an isotropic rotor's x and z modes, returned by
    the eigensolver as arbitrary mixtures) into one mode with the most u (x-plane) content and
    one with the least. A rotation inside the pair keeps the basis M-orthonormal; it makes the
    projected matrices block-sparse (no x-z coupling where the rotor has none), which gives a
    smaller right-hand side."""
    vectors = vectors.copy()
    u_dofs = np.arange(0, vectors.shape[0], 4)
    j = 0
    while j < len(values) - 1:
        scale = max(abs(values[j]), abs(values[j + 1]), 1e-300)
        if abs(values[j + 1] - values[j]) <= tolerance * scale and abs(values[j]) > 0:
            pair = vectors[:, j:j + 2]
            _, _, vt = np.linalg.svd(pair[u_dofs], full_matrices=False)
            vectors[:, j:j + 2] = pair @ vt.T
            j += 2
        else:
            j += 1
    return vectors


def project(basis: ModalBasis, matrices: dict, vectors: dict) -> ModalBasis:
    """Fill ``basis.matrices`` (psi^T X psi) and ``basis.vectors`` (psi^T F) in place."""
    psi = basis.modes
    for name, X in matrices.items():
        basis.matrices[name] = psi.T @ X @ psi
    for name, F in vectors.items():
        basis.vectors[name] = psi.T @ F
    return basis
