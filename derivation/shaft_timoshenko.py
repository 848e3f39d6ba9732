"""Symbolic terms of the consistent two-node Timoshenko shaft element (``element = "timoshenko"``).

Nelson (1980) and Friswell, Penny, Garvey & Lees (2010, "Dynamics of Rotating Machines",
ch. 5): the deflection v and the rotation of the cross-section beta are two fields, each
with its own shape functions, the interdependent functions of
:func:`derivation.shape_functions.timoshenko_plane` (the exact static solutions of the
homogeneous Timoshenko equations; v cubic, beta quadratic in s, both with the factor
1 / (1 + Phi), Phi = 12 E I / (k_S G S l^2)). They are used in EVERY energy term:

* kinetic energy: the same section energy as the seed's element
  (:func:`derivation.section.rigid_section`, a thin rigid disc of m = rho S, I_d = rho I,
  I_p = 2 rho I per unit length on the moving base), with the section *centre* (u, w) from
  N_v and the section *orientation* (theta, phi) from N_beta, so translational and rotary
  inertia, gyroscopic, and every base-motion matrix and force vector follow the section
  rotation, not the slope of the deflection;
* strain energy: 1/2 int (E I beta'^2 + k_S G S (v' - beta)^2) ds per plane, the same K_e
  as the seed's element (written here with Phi: k_S G S = 12 E I / (Phi l^2), and
  v' - beta = Phi g(s) with g polynomial, so the shear term is 12 E I Phi g^2 / l^2);
* geometric stiffness: 1/2 int N(s) (u'^2 + w'^2) ds with u', w' the slopes of the
  deflection (Engesser's form: the axial force works on the axis' shortening), per unit
  tension (s/l)^k, k = 0, 1, 2 (names K_geo_k, as for the seed's element).

Planes and signs (docs/ARCHITECTURE.md): plane (w, theta): v = w, beta = theta; plane
(u, phi): v = u, beta = -phi. At the nodes theta and phi are section rotations; with
Phi -> 0 they are the slopes dw/dy and -du/dy and every term is the seed's Hermite term
(tests/test_timoshenko_element.py). The interpolation is (1 + Phi)^-1 times a polynomial
in s, Phi and l, so every integral is exact: int N^T A N ds = (1 + Phi)^-2 int Nn^T A Nn ds.

Symbols: as :mod:`derivation.shaft` (l, rho, S, I, E, G, k_S, y_i) and Phi, which the
generated function computes first from its arguments (:data:`LOCALS`).
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from . import naming, section
from .shaft import ARGUMENTS as _SEED_ARGUMENTS
from .shaft import E, G, I, S, k_S, rho, y_i
from .shape_functions import integrate, l, s, timoshenko_plane

#: the generated function's arguments: the seed element's, so both have one signature
ARGUMENTS = _SEED_ARGUMENTS

#: shear factor Phi = 12 E I / (k_S G S l^2) (-) of Nelson (1980) and Friswell et al. (2010, ch. 5)
Phi = sp.Symbol("Phi", nonnegative=True)

#: local variables of the generated function: (symbol, name, expression in the arguments)
LOCALS = ((Phi, "shear_factor", 12 * E * I / (k_S * G * S * l**2)),)

#: plane DOF k of (v1, beta1, v2, beta2) -> (element DOF, sign): plane value = sign * element DOF
_PLANE_W = ((1, 1), (2, 1), (5, 1), (6, 1))          # (w1, theta1, w2, theta2)
_PLANE_U = ((0, 1), (3, -1), (4, 1), (7, -1))         # (u1, -phi1, u2, -phi2)


@lru_cache(maxsize=None)
def plane_numerators():
    """(n_v, n_beta, n_shear): 1x4 polynomials in s, Phi, l with
    N_v = n_v / (1 + Phi), N_beta = n_beta / (1 + Phi) and N_v' - N_beta = Phi n_shear / (1 + Phi)."""
    n_v, n_b = timoshenko_plane(Phi)
    n_v = n_v.applyfunc(lambda e: sp.expand(sp.cancel(e * (1 + Phi))))
    n_b = n_b.applyfunc(lambda e: sp.expand(sp.cancel(e * (1 + Phi))))
    n_shear = (n_v.diff(s) - n_b).applyfunc(lambda e: sp.expand(sp.cancel(e / Phi)))
    return n_v, n_b, n_shear


@lru_cache(maxsize=None)
def interpolation_numerator():
    """4x8 Nn(s): (u, w, theta, phi)(s) = Nn(s) q / (1 + Phi), element DOF order
    (u1, w1, theta1, phi1, u2, w2, theta2, phi2); rows u, w from N_v, rows theta, phi
    (section rotations) from N_beta (theta = beta_w, phi = -beta_u)."""
    n_v, n_b, _ = plane_numerators()
    out = sp.zeros(4, 8)
    for k, (dof, sign) in enumerate(_PLANE_W):
        out[1, dof] = sign * n_v[k]
        out[2, dof] = sign * n_b[k]
    for k, (dof, sign) in enumerate(_PLANE_U):
        out[0, dof] = sign * n_v[k]
        out[3, dof] = -sign * n_b[k]
    return out


def interpolation():
    """4x8 N(s) of the consistent element (rational in Phi)."""
    return interpolation_numerator() / (1 + Phi)


@lru_cache(maxsize=None)
def _pair_integral(a, b):
    """int_0^l Nn_a^T Nn_b ds (8x8) for the rows a, b of :func:`interpolation_numerator`."""
    n = interpolation_numerator()
    return (n[a, :].T * n[b, :]).applyfunc(integrate)


@lru_cache(maxsize=None)
def _moment(a, power):
    """int_0^l Nn_a^T s^power ds (8x1)."""
    n = interpolation_numerator()
    return (n[a, :].T * s**power).applyfunc(integrate)


def _form(numerator, power):
    """numerator / (1 + Phi)^power in a cheap canonical form: sum_j m_j P_j(Phi) /
    (1 + Phi)^k with m_j the monomials free of Phi, each P_j factored (univariate) and the
    factors (1 + Phi) common to all P_j cancelled (a multivariate sympy.factor of every
    entry would take most of `onboard derive`)."""
    numerator = sp.expand(numerator)
    if numerator == 0:
        return sp.Integer(0)
    groups: dict = {}
    for term in sp.Add.make_args(numerator):
        free, with_phi = term.as_independent(Phi)
        number, monomial = free.as_coeff_Mul()
        groups[monomial] = groups.get(monomial, 0) + number * with_phi
    polys = {m: sp.Poly(p, Phi) for m, p in groups.items()}
    divisor = sp.Poly(1 + Phi, Phi)
    while power > 0 and all(p.rem(divisor).is_zero for p in polys.values()):
        polys = {m: p.quo(divisor) for m, p in polys.items()}
        power -= 1
    total = sum(m * sp.factor(p.as_expr()) for m, p in polys.items())
    return total / (1 + Phi) ** power


#: the generator prints the entries as they are (derivation/generate.py)
def SOURCE_FORM(expr):  # noqa: N802 (a module attribute read by generate.py)
    return expr


def _integral_matrix(density):
    """int N^T density N ds for a 4x4 density constant in s."""
    out = sp.zeros(8, 8)
    for a in range(4):
        for b in range(4):
            if density[a, b] != 0:
                out += density[a, b] * _pair_integral(a, b)
    return out.applyfunc(lambda e: _form(e, 2))


def _integral_vector(density):
    """int N^T f(s) ds for a 4-vector f of polynomials in s."""
    out = sp.zeros(8, 1)
    for a in range(4):
        if density[a] == 0:
            continue
        for (power,), coeff in sp.Poly(sp.expand(density[a]), s).terms():
            out += coeff * _moment(a, power)
    return out.applyfunc(lambda e: _form(e, 1))


def _to_element(plane_matrix):
    """8x8 element matrix from the same 4x4 plane matrix in both planes (signs of beta)."""
    out = sp.zeros(8, 8)
    for mapping in (_PLANE_W, _PLANE_U):
        for i, (gi, si) in enumerate(mapping):
            for j, (gj, sj) in enumerate(mapping):
                out[gi, gj] += si * sj * plane_matrix[i, j]
    return out


def stiffness():
    """K_e (8x8): E I / (1 + Phi)^2 int (n_beta'^T n_beta' + 12 Phi / l^2 n_shear^T n_shear) ds
    per plane (bending + shear strain energy with k_S G S = 12 E I / (Phi l^2))."""
    _, n_b, n_shear = plane_numerators()
    plane = sp.zeros(4, 4)
    for i in range(4):
        for j in range(4):
            dens = n_b[i].diff(s) * n_b[j].diff(s) + 12 * Phi / l**2 * n_shear[i] * n_shear[j]
            plane[i, j] = E * I * integrate(dens)
    return _to_element(plane).applyfunc(lambda e: _form(e, 2))


def geometric_stiffness(power):
    """K_geo_power = int (s/l)^power (N_u'^T N_u' + N_w'^T N_w') ds (1/m), deflection slopes."""
    n = interpolation_numerator()
    du, dw = n[0, :].diff(s), n[1, :].diff(s)
    weight = (s / l) ** power
    out = (weight * (du.T * du + dw.T * dw)).applyfunc(integrate)
    return out.applyfunc(lambda e: _form(e, 2))


@lru_cache(maxsize=None)
def derive():
    """All named terms of the consistent element: ({name: sympy Matrix}, {name: monomial}),
    the same names and monomials as :func:`derivation.shaft.derive`."""
    matrices, forces = section.rigid_section()
    subs = {section.mass: rho * S, section.diametral: rho * I, section.polar: 2 * rho * I}
    out, coeff = {}, {}
    for (kind, mono), dens in matrices.items():
        name = naming.matrix_name(kind, mono)
        out[name] = _integral_matrix(dens.subs(subs))
        coeff[name] = mono
        if kind == "qdd":
            translational = dens.applyfunc(lambda e: e.coeff(section.mass)) * rho * S
            rotary = dens.applyfunc(lambda e: e.coeff(section.diametral)) * rho * I
            out["M_tr"] = _integral_matrix(translational)
            out["M_ro"] = _integral_matrix(rotary)
            coeff["M_tr"] = coeff["M_ro"] = mono
    out["K_e"] = stiffness()
    coeff["K_e"] = sp.Integer(1)
    for power in range(3):
        out[f"K_geo_{power}"] = geometric_stiffness(power)
    for mono, vec in forces.items():
        name = naming.force_name(mono)
        out[name] = _integral_vector(vec.subs(subs).subs(section.y, y_i + s))
        coeff[name] = mono
    return out, coeff
