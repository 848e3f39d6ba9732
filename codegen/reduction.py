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

Eigen-solvers (docs/fe_scale.md)
-------------------------------
Up to :data:`DENSE_MAX_DOF` FE DOFs (every committed model: at most 180) the basis is the
dense LAPACK solution (``scipy.linalg.eigh`` with ``subset_by_index``) of the densified
matrices, bit for bit what it was before the matrices became sparse, so the committed
models' results and compile-cache keys do not change. Above it (and when fewer than a
quarter of the DOFs are kept) the sparse path: ``scipy.sparse.linalg.eigsh`` in shift-invert
mode on the csr matrices, K phi = w^2 M phi with a negative shift sigma (so K - sigma M is
positive definite even for free-free rotors, whose rigid-body modes have w = 0, and the
eigenvalues nearest sigma are the lowest), a few modes more than asked
(:data:`EXTRA_MODES`: a repeated pair cut at the last kept mode is not split by the solver),
a fixed start vector (reproducible), then a Rayleigh-Ritz step on the found subspace (the
small dense eigh of psi^T K psi, psi^T M psi: M-orthonormal vectors, eigenvalues in
order). Each found mode's residual |K phi - w^2 M phi| / |K phi| (|.| the 2-norm, against
``|K| |phi|`` for rigid modes) is checked against :data:`SPARSE_RESIDUAL`; a larger
residual falls back to the dense path with a warning. Cost: one sparse LU of the banded
K - sigma M (O(n)) and a few dozen solves, memory O(n_dof x modes).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse

from onboard.errors import InputError

#: largest FE DOF count reduced by the dense LAPACK eigen-solution (see the module docstring)
DENSE_MAX_DOF = 1000
#: modes computed beyond the ones kept on the sparse path
EXTRA_MODES = 6
#: largest relative residual accepted from the sparse path
SPARSE_RESIDUAL = 1e-8
#: the sparse path's shift is -SHIFT_FRACTION * max_i K_ii / M_ii (rad^2/s^2): far below the
#: lowest mode of any mesh of a real rotor, far above the round-off of K (1e-16 max K_ii/M_ii)
SHIFT_FRACTION = 1e-10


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
    eigen_solver: str = "lapack"        # "lapack" (dense) or "eigsh" (sparse shift-invert)

    @property
    def n_modes(self) -> int:
        return self.modes.shape[1]

    def project_rows(self, rows: np.ndarray) -> np.ndarray:
        """Rows in physical DOFs (r, n_dof) -> rows in modal coordinates (r, n)."""
        return rows @ self.modes


def reduction_stiffness(assembled, supports) -> scipy.sparse.csr_array:
    """K_r (N/m, sparse n_dof x n_dof) from ``supports``: iterable of (position m, k_x N/m,
    k_z N/m) placed through the Hermite rows T at the positions:
    K_r = sum k_x T_u^T T_u + k_z T_w^T T_w."""
    n = assembled.n_dof
    K = scipy.sparse.csr_array((n, n))
    for position, k_x, k_z in supports:
        T = scipy.sparse.csr_array(
            assembled.interpolation(position, field="reduction.support.position"))
        u, w = T[[0]], T[[1]]
        K = K + (float(k_x) * (u.T @ u) + float(k_z) * (w.T @ w))
    return K.tocsr()


def _dense(X) -> np.ndarray:
    return X.toarray() if scipy.sparse.issparse(X) else np.asarray(X, dtype=float)


def uses_sparse_path(n_dof: int, n_modes: int) -> bool:
    """True where :func:`modal_basis` takes the sparse eigen-solution (module docstring)."""
    return n_dof > DENSE_MAX_DOF and n_modes + EXTRA_MODES <= n_dof // 4


def modal_basis(mass, stiffness, n_modes: int, reduction_stiffness=None, *, file=None,
                field_name: str = "reduction.modes") -> ModalBasis:
    """First ``n_modes`` mass-normalised modes of (K_e + K_r, M), see the module docstring;
    the matrices dense (ndarray) or sparse (scipy.sparse).

    BLAS and LAPACK run on one thread here (threadpoolctl): the basis is compiled into the
    code and hashed into its cache key, and a multi-threaded OpenBLAS sums in an order that
    depends on the thread count (a basis differing by 2e-10 relative with 1 and 2 threads, so
    another structure hash and step count); on a 180-DOF rotor the one-thread solve is also
    faster (3 ms against 0.15 - 0.4 s for 2 threads on a busy machine: thread start-up and
    spinning dominate such small problems).

    scipy.linalg (0.12 s of imports, not needed by a System from the build cache) is imported
    here, before the limits: threadpoolctl limits only the BLAS libraries already loaded,
    and scipy's OpenBLAS imported inside the block would run on every thread (another
    basis: found by the before/after comparison of docs/reliability.md section 6).

    Raises :class:`InputError` if ``n_modes`` is not in 1 .. n_dof.
    """
    import scipy.linalg   # before the limits: threadpoolctl limits only the BLAS loaded
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):
        return _modal_basis(mass, stiffness, n_modes, reduction_stiffness, file, field_name)


def _modal_basis(mass, stiffness, n_modes, reduction_stiffness, file, field_name) -> ModalBasis:
    n_dof = mass.shape[0]
    if isinstance(n_modes, bool) or not isinstance(n_modes, (int, np.integer)) \
            or not 1 <= int(n_modes) <= n_dof:
        raise InputError(file, field_name, n_modes,
                         f"an integer number of modes between 1 and the {n_dof} FE DOFs")
    n_modes = int(n_modes)
    solver = "lapack"
    if uses_sparse_path(n_dof, n_modes):
        M = scipy.sparse.csr_array(mass)
        K = scipy.sparse.csr_array(stiffness)
        K_r = K if reduction_stiffness is None else K + scipy.sparse.csr_array(
            reduction_stiffness)
        found = _sparse_modes(0.5 * (K_r + K_r.T), 0.5 * (M + M.T), n_modes)
        if found is not None:
            values, vectors = found
            solver = "eigsh"
    if solver == "lapack":
        M, K = _dense(mass), _dense(stiffness)
        K_r = K if reduction_stiffness is None else K + _dense(reduction_stiffness)
        values, vectors = _dense_modes(0.5 * (K_r + K_r.T), 0.5 * (M + M.T), n_modes, file)
    vectors = _separate_planes(values, vectors)
    # deterministic signs: largest-magnitude component positive
    for j in range(vectors.shape[1]):
        k = int(np.argmax(np.abs(vectors[:, j])))
        if vectors[k, j] < 0:
            vectors[:, j] = -vectors[:, j]
    psi = vectors
    frequencies = np.sqrt(np.clip(values, 0.0, None))
    M_psi = _project(psi, M)
    K_psi = _project(psi, K)
    diag_k = np.clip(np.diag(K_psi), 0.0, None)
    C_unit = np.diag(2.0 * np.sqrt(diag_k * np.diag(M_psi)))
    return ModalBasis(modes=psi, frequencies=frequencies, mass=M_psi, stiffness=K_psi,
                      damping_per_ratio=C_unit, eigen_solver=solver)


def _dense_modes(Ks, Ms, n_modes, file):
    """The first ``n_modes`` eigenpairs of (Ks, Ms), dense LAPACK."""
    import scipy.linalg   # loaded by modal_basis (0.12 s that a cached System never needs)

    try:
        return scipy.linalg.eigh(Ks, Ms, subset_by_index=[0, n_modes - 1])
    except (np.linalg.LinAlgError, ValueError) as error:
        # e.g. a unit typo that makes one part 1e9 times heavier than the rest, or a DOF
        # without mass: the generalised eigenproblem needs M positive definite
        reason = " ".join(str(error).split())[:60]
        raise InputError(file, "mass and stiffness matrices", f"eigen-solution failed ({reason})",
                         "a positive-definite, well-conditioned mass matrix: check the shaft "
                         "sections, discs and added masses for wrong units or zero mass") from None


def _sparse_modes(Ks, Ms, n_modes):
    """The first ``n_modes`` eigenpairs of (Ks, Ms) by shift-invert Lanczos (module
    docstring), or None if the solver fails or a residual exceeds :data:`SPARSE_RESIDUAL`
    (the caller then takes the dense path)."""
    import scipy.linalg
    import scipy.sparse.linalg   # here: 0.4 s of imports that a dense-path build never needs

    n = Ks.shape[0]
    ratio = Ks.diagonal() / Ms.diagonal()
    if not np.all(np.isfinite(ratio)) or np.any(Ms.diagonal() <= 0.0):
        return None
    shift = -SHIFT_FRACTION * float(np.max(np.abs(ratio)))
    start = np.random.default_rng(0).standard_normal(n)   # fixed: reproducible
    try:
        _, found = scipy.sparse.linalg.eigsh(Ks, k=n_modes + EXTRA_MODES, M=Ms, sigma=shift,
                                             which="LM", v0=start, tol=0.0)
    except (RuntimeError, ValueError, scipy.sparse.linalg.ArpackError) as error:
        warnings.warn(f"sparse eigen-solution failed ({error}); dense LAPACK instead",
                      RuntimeWarning, stacklevel=3)
        return None
    # Rayleigh-Ritz on the found subspace: M-orthonormal, ordered, eigenvalues refined
    values, small = scipy.linalg.eigh(_project(found, Ks), _project(found, Ms))
    vectors = found @ small
    values, vectors = values[:n_modes], vectors[:, :n_modes]
    K_phi = Ks @ vectors
    scale = np.maximum(np.linalg.norm(K_phi, axis=0),
                       scipy.sparse.linalg.norm(Ks, 1) * np.linalg.norm(vectors, axis=0))
    residual = np.linalg.norm(K_phi - (Ms @ vectors) * values, axis=0) / scale
    if np.max(residual) > SPARSE_RESIDUAL:
        warnings.warn(f"sparse eigen-solution residual {np.max(residual):.1e} > "
                      f"{SPARSE_RESIDUAL:g}; dense LAPACK instead", RuntimeWarning, stacklevel=3)
        return None
    return values, vectors


def _project(psi, X) -> np.ndarray:
    """psi^T X psi, X dense or sparse: dense up to :data:`DENSE_MAX_DOF` DOFs (the former
    products bit for bit), else psi^T (X psi) with X sparse."""
    if psi.shape[0] <= DENSE_MAX_DOF:
        return psi.T @ _dense(X) @ psi
    return psi.T @ np.asarray(X @ psi)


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
        basis.matrices[name] = _project(psi, X)
    for name, F in vectors.items():
        basis.vectors[name] = psi.T @ F
    return basis
