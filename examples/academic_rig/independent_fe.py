"""A small, self-contained Timoshenko rotor FE used as an independent cross-check.

This module deliberately does NOT use the project's ``derivation.elements`` or
``codegen.assembly``: it re-implements the classical textbook element (Friswell, Penny,
Garvey & Lees, *Dynamics of Rotating Machines*, 2010, sec. 5.4, with the Timoshenko shear
factor Phi = 12 E I / (k_S G A l^2), the seed's eq. A.58 corrected as in
docs/../shared/reference/seed_notes.md) so that the geometry reconstruction of the
academic rig can be explored before the project's FE exists, and so that the project's
FE can later be checked against it (an independent derivation).

Conventions (docs/ARCHITECTURE.md, seed eq. A.29): spin axis y, node DOFs
(u, w, theta, phi) with theta = dw/dy (rotation about x) and phi = -du/dy (rotation
about z). SI units throughout.

Rigid disc kinetic energy (Lalanne & Ferraris, eq. 2.4 of the seed for the disc)::

    T = 1/2 m (du^2 + dw^2) + 1/2 I_d (dtheta^2 + dphi^2) + I_p Omega dphi theta

gives the gyroscopic block G[theta, phi] = -I_p, G[phi, theta] = +I_p (times Omega).
The shaft element uses the same term with the polar inertia per unit length and the
rotary-inertia interpolation of the Timoshenko element.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg


def shear_coefficient_circular(inner_diameter: float, outer_diameter: float, poisson: float) -> float:
    """Cowper's (1966) shear coefficient of a circular tube (dimensionless).

    k = 6 (1 + nu) (1 + m^2)^2 / ((7 + 6 nu)(1 + m^2)^2 + (20 + 12 nu) m^2),
    m = inner / outer diameter. For a solid section (m = 0) it is 6(1+nu)/(7+6nu).
    """
    m = inner_diameter / outer_diameter
    a = (1.0 + m * m) ** 2
    return 6.0 * (1.0 + poisson) * a / ((7.0 + 6.0 * poisson) * a + (20.0 + 12.0 * poisson) * m * m)


def _planar_matrices(length, outer_diameter, inner_diameter, density, young, shear_modulus, shear_coeff):
    """Planar Timoshenko element (v1, psi1, v2, psi2) with psi = dv/dy-like section rotation.

    Returns (K, M_translation, M_rotation_unit) where M_rotation_unit is the rotary
    inertia matrix per unit of (density * second moment of area) so that the diametral
    rotary matrix is rho*I*M_rotation_unit and the gyroscopic one uses rho*2I.
    Friswell et al. (2010), eqs. 5.61-5.63.
    """
    L = length
    area = np.pi / 4.0 * (outer_diameter**2 - inner_diameter**2)
    inertia = np.pi / 64.0 * (outer_diameter**4 - inner_diameter**4)
    phi = 12.0 * young * inertia / (shear_coeff * shear_modulus * area * L**2)
    k = young * inertia / ((1.0 + phi) * L**3)
    K = k * np.array([
        [12.0, 6 * L, -12.0, 6 * L],
        [6 * L, (4 + phi) * L**2, -6 * L, (2 - phi) * L**2],
        [-12.0, -6 * L, 12.0, -6 * L],
        [6 * L, (2 - phi) * L**2, -6 * L, (4 + phi) * L**2],
    ])
    m1 = 312 + 588 * phi + 280 * phi**2
    m2 = (44 + 77 * phi + 35 * phi**2) * L
    m3 = 108 + 252 * phi + 140 * phi**2
    m4 = -(26 + 63 * phi + 35 * phi**2) * L
    m5 = (8 + 14 * phi + 7 * phi**2) * L**2
    m6 = -(6 + 14 * phi + 7 * phi**2) * L**2
    Mt = density * area * L / (840.0 * (1 + phi) ** 2) * np.array([
        [m1, m2, m3, m4],
        [m2, m5, -m4, m6],
        [m3, -m4, m1, -m2],
        [m4, m6, -m2, m5],
    ])
    m7 = 36.0
    m8 = (3 - 15 * phi) * L
    m9 = (4 + 5 * phi + 10 * phi**2) * L**2
    m10 = (-1 - 5 * phi + 5 * phi**2) * L**2
    Mr_unit = inertia / (30.0 * (1 + phi) ** 2 * L) * np.array([
        [m7, m8, -m7, m8],
        [m8, m9, -m8, m10],
        [-m7, -m8, m7, -m8],
        [m8, m10, -m8, m9],
    ])
    return K, Mt, density * Mr_unit


# Global DOF indices of the two planes inside an 8-DOF element (u1,w1,th1,ph1,u2,w2,th2,ph2).
_W_PLANE = np.array([1, 2, 5, 6])   # (w, theta): theta = dw/dy, standard planar element
_U_PLANE = np.array([0, 3, 4, 7])   # (u, phi): phi = -du/dy, so psi = -phi
_U_SIGN = np.diag([1.0, -1.0, 1.0, -1.0])


@dataclass
class Rotor:
    """Assembled free-free rotor: node positions y (m), M, G (per rad/s), K (SI)."""

    node_positions: np.ndarray
    mass_matrix: np.ndarray
    gyroscopic_matrix: np.ndarray
    stiffness_matrix: np.ndarray
    total_mass: float
    notes: list = field(default_factory=list)

    @property
    def n_dof(self) -> int:
        return self.mass_matrix.shape[0]

    def node_index(self, position: float) -> int:
        """Index of the node at an axial position (m); it must exist within 1e-9 m."""
        i = int(np.argmin(np.abs(self.node_positions - position)))
        if abs(self.node_positions[i] - position) > 1e-9:
            raise ValueError(f"no node at y = {position} m")
        return i


def assemble(elements, discs, density, young, poisson):
    """Assemble a rotor.

    elements : sequence of (y_left, length, outer_diameter, inner_diameter[, extra_mass,
        extra_inertia]) in m (and kg/m, kg m); contiguous (y_left of one = y_left + length of
        the previous). extra_* is a distributed mass without stiffness over the element
        (mass per length, diametral inertia per length; polar = 2 x diametral, a thin ring
        section), interpolated like the shaft's own (consistent mass).
    discs : sequence of (y, mass, diametral_inertia, polar_inertia) in m, kg, kg m^2.
    """
    shear_modulus = young / (2.0 * (1.0 + poisson))
    nodes = [elements[0][0]] + [e[0] + e[1] for e in elements]
    nodes = np.array(nodes)
    for i, e in enumerate(elements):
        if abs(e[0] - nodes[i]) > 1e-9:
            raise ValueError("elements must be contiguous")
    n = 4 * len(nodes)
    M = np.zeros((n, n))
    G = np.zeros((n, n))
    K = np.zeros((n, n))
    total_mass = 0.0
    for i, element in enumerate(elements):
        y0, L, do, di = element[:4]
        # optional distributed mass without stiffness (lamination stack on this element):
        # (mass per length kg/m, diametral inertia per length kg m)
        extra_mass, extra_inertia = (element[4], element[5]) if len(element) > 4 else (0.0, 0.0)
        kc = shear_coefficient_circular(di, do, poisson)
        Ke, Mte, Mre = _planar_matrices(L, do, di, density, young, shear_modulus, kc)
        area = np.pi / 4.0 * (do**2 - di**2)
        inertia = np.pi / 64.0 * (do**4 - di**4)
        # same interpolation, scaled mass and rotary inertia per length
        Mte = Mte * (1.0 + extra_mass / (density * area))
        Mre = Mre * (1.0 + extra_inertia / (density * inertia))
        idx = 4 * i + np.arange(8)
        wi = idx[_W_PLANE]
        ui = idx[_U_PLANE]
        Me = Mte + Mre
        K[np.ix_(wi, wi)] += Ke
        M[np.ix_(wi, wi)] += Me
        K[np.ix_(ui, ui)] += _U_SIGN @ Ke @ _U_SIGN
        M[np.ix_(ui, ui)] += _U_SIGN @ Me @ _U_SIGN
        # Gyroscopic term from T_g = Omega * int rho Ip' phi_dot theta dy with
        # phi = -(psi_u), theta = psi_w and Ip' = 2 I: T_g = -Omega q_u_dot^T A q_w in the
        # planar coordinates, A = 2 * Mr. Lagrange: G_uw = -A, G_wu = +A (planar coords).
        A = 2.0 * Mre
        G[np.ix_(ui, wi)] += _U_SIGN @ (-A)
        G[np.ix_(wi, ui)] += A @ _U_SIGN
        total_mass += (density * area + extra_mass) * L
    for (y, m, Id, Ip) in discs:
        j = int(np.argmin(np.abs(nodes - y)))
        if abs(nodes[j] - y) > 1e-9:
            raise ValueError(f"no node at disc position {y}")
        b = 4 * j
        M[b, b] += m
        M[b + 1, b + 1] += m
        M[b + 2, b + 2] += Id
        M[b + 3, b + 3] += Id
        G[b + 2, b + 3] += -Ip
        G[b + 3, b + 2] += Ip
        total_mass += m
    return Rotor(nodes, M, G, K, total_mass)


def bearing_stiffness_matrix(rotor: Rotor, positions, stiffness: float) -> np.ndarray:
    """Isotropic direct stiffness (N/m) in u and w at the nodes at the given positions."""
    K = np.zeros_like(rotor.stiffness_matrix)
    for y in positions:
        b = 4 * rotor.node_index(y)
        K[b, b] += stiffness
        K[b + 1, b + 1] += stiffness
    return K


def whirl_frequencies(rotor: Rotor, extra_stiffness: np.ndarray, spin_speed: float, count: int):
    """Lowest ``count`` natural frequencies (Hz) at spin speed (rad/s), undamped.

    Returns (frequencies, forward) where forward[k] is True when the mode whirls in the
    spin direction. Whirl direction: spin about +y turns z toward x, so a forward orbit
    has u = Re(U e^{i w t}) lagging w by 90 deg, i.e. Im(U conj(W)) < 0 summed over nodes.
    """
    M = rotor.mass_matrix
    K = rotor.stiffness_matrix + extra_stiffness
    C = spin_speed * rotor.gyroscopic_matrix
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    lam, vec = scipy.linalg.eig(A)
    keep = lam.imag > 1e-6
    lam = lam[keep]
    vec = vec[:, keep]
    order = np.argsort(lam.imag)
    lam = lam[order][:count]
    vec = vec[:, order][:, :count]
    U = vec[0:n:4, :]
    W = vec[1:n:4, :]
    measure = np.sum(np.imag(U * np.conj(W)), axis=0)
    return lam.imag / (2.0 * np.pi), measure < 0.0


def whirl_frequencies_reduced(rotor: Rotor, extra_stiffness: np.ndarray, spin_speed: float,
                              count: int, kept_modes: int = 40):
    """As :func:`whirl_frequencies`, on the ``kept_modes`` lowest non-rotating modes.

    The gyroscopic coupling is projected on the undamped non-rotating modes (the seed's
    pseudo-modal reduction, eq. 2.5 - 2.10); used by the geometry fit for speed. With 40
    modes the lowest 12 frequencies agree with the full model to better than 0.01 %.
    """
    K = rotor.stiffness_matrix + extra_stiffness
    w2, phi = scipy.linalg.eigh(K, rotor.mass_matrix, subset_by_index=[0, kept_modes - 1])
    Gr = phi.T @ rotor.gyroscopic_matrix @ phi * spin_speed
    n = kept_modes
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.diag(w2), -Gr]])
    lam, vec = scipy.linalg.eig(A)
    keep = lam.imag > 1e-6
    lam, vec = lam[keep], vec[:, keep]
    order = np.argsort(lam.imag)[:count]
    lam, vec = lam[order], vec[:, order]
    full = phi @ vec[:n, :]
    U = full[0::4, :]
    W = full[1::4, :]
    measure = np.sum(np.imag(U * np.conj(W)), axis=0)
    return lam.imag / (2.0 * np.pi), measure < 0.0
