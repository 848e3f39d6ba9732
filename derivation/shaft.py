"""Symbolic matrices and force vectors of the two-node Timoshenko shaft element.

Choice of interpolation (documented and tested in tests/test_derivation_shaft.py):

* kinetic energy: the cubic Hermite functions of eq. A.33 - A.34 for (u, w) and their
  slopes for (theta, phi), as in Lalanne & Ferraris. The kinetic energy density of a slice
  is that of a thin rigid disc with m = rho S, I_d = rho I, I_p = 2 rho I per unit length
  (:mod:`derivation.section`), so every kinetic term (classical and base motion) of the
  element is ``integral_0^l N(s)^T A N(s) ds`` with the 4x4 density matrix A.
* strain energy: bending + shear, 1/2 int (E I beta'^2 + k_S G S (v' - beta)^2) ds in each
  plane, with the interdependent Timoshenko interpolation of
  :func:`derivation.shape_functions.timoshenko_plane` (plane (w, theta): v = w,
  beta = theta; plane (u, phi): v = u, beta = -phi). This gives the classic K_e with
  a = 12 E I / (k_S G S l^2); its a -> 0 limit is the Euler-Bernoulli stiffness of the
  Hermite functions. (Hermite functions alone cannot produce the (4 + a), (2 - a) terms.)
* geometric stiffness (A.51 is replaced, see docs/errata.md): the strain energy of a
  tension N(s) is 1/2 int N (u'^2 + w'^2) ds. With N(s) = n0 + n1 (s/l) + n2 (s/l)^2 the
  element matrix is n0 K_geo_0 + n1 K_geo_1 + n2 K_geo_2 with
  K_geo_k = int (s/l)^k (N_u'^T N_u' + N_w'^T N_w') ds (Hermite slopes, unit 1/m).
  :mod:`derivation.axial_force` gives the tension coefficients of a shaft on a rotating,
  accelerating base.

Symbols: l (m), rho (kg/m^3), S (m^2), I (m^4, diametral second moment of area),
E, G (Pa), k_S (-), y_i (m, axial position of node 1 in the base frame).
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from . import naming, section
from .shape_functions import (hermite, hermite_moment, hermite_pair_integral, integrate, l, s,
                              timoshenko_plane)

rho, S, I, E, G, k_S, y_i = sp.symbols("rho S I E G k_S y_i", real=True)
shear_factor = 12 * E * I / (k_S * G * S * l**2)

#: the generated function's argument for each symbol
ARGUMENTS = {l: "length", rho: "density", S: "area", I: "area_moment", E: "young_modulus",
             G: "shear_modulus", k_S: "shear_coefficient", y_i: "position"}


def _integral_matrix(density, n_mat=None):
    """int N^T density N ds, density a 4x4 matrix constant in s (Hermite N)."""
    out = sp.zeros(8, 8)
    for a in range(4):
        for b in range(4):
            if density[a, b] != 0:
                out += density[a, b] * hermite_pair_integral(a, b)
    return out


def _integral_vector(density):
    """int N^T f(s) ds, f a 4-vector of polynomials in s (Hermite N)."""
    out = sp.zeros(8, 1)
    for a in range(4):
        if density[a] == 0:
            continue
        for (power,), coeff in sp.Poly(sp.expand(density[a]), s).terms():
            out += coeff * hermite_moment(a, power)
    return out


def stiffness():
    """K_e (8x8) from bending + shear strain energy, interdependent interpolation."""
    a = sp.Symbol("a", positive=True)
    n_v, n_b = timoshenko_plane(a)
    # the interdependent functions share the denominator (1 + a): integrate numerators
    n_v = n_v.applyfunc(lambda e: sp.cancel(e * (1 + a)))
    n_b = n_b.applyfunc(lambda e: sp.cancel(e * (1 + a)))
    k_plane = sp.zeros(4, 4)
    for i in range(4):
        for j in range(4):
            dens = E * I * n_b[i].diff(s) * n_b[j].diff(s) \
                + k_S * G * S * (n_v[i].diff(s) - n_b[i]) * (n_v[j].diff(s) - n_b[j])
            k_plane[i, j] = integrate(dens) / (1 + a) ** 2
    # map the plane DOFs (v1, beta1, v2, beta2) to the element DOFs
    # plane w: (w1, theta1, w2, theta2) = (v1, beta1, v2, beta2)
    # plane u: (u1, -phi1, u2, -phi2)
    k = sp.zeros(8, 8)
    w_map = [(1, 1), (2, 1), (5, 1), (6, 1)]
    u_map = [(0, 1), (3, -1), (4, 1), (7, -1)]
    for mapping in (w_map, u_map):
        for i, (gi, si) in enumerate(mapping):
            for j, (gj, sj) in enumerate(mapping):
                k[gi, gj] += si * sj * k_plane[i, j]
    # substitute a = 12 E I / (k_S G S l^2) and simplify, writing 1/(1 + a) explicitly
    return k.applyfunc(lambda e: sp.factor(sp.cancel(e.subs(a, shear_factor))))


def geometric_stiffness(power):
    """K_geo_power = int (s/l)^power (N_u'^T N_u' + N_w'^T N_w') ds (1/m)."""
    n = hermite()
    du = n[0, :].diff(s)
    dw = n[1, :].diff(s)
    weight = (s / l) ** power
    return (weight * (du.T * du + dw.T * dw)).applyfunc(integrate)


@lru_cache(maxsize=None)
def derive():
    """All named terms of the shaft element: {name: sympy Matrix}, and the coefficient
    (monomial) of each, {name: monomial}."""
    matrices, forces = section.rigid_section()
    n = hermite()
    subs = {section.mass: rho * S, section.diametral: rho * I, section.polar: 2 * rho * I}
    out = {}
    coeff = {}
    for (kind, mono), dens in matrices.items():
        name = naming.matrix_name(kind, mono)
        out[name] = _integral_matrix(dens.subs(subs), n).applyfunc(sp.factor)
        coeff[name] = mono
        if kind == "qdd":
            tr = dens.applyfunc(lambda e: e.coeff(section.mass)) * rho * S
            ro = dens.applyfunc(lambda e: e.coeff(section.diametral)) * rho * I
            out["M_tr"] = _integral_matrix(tr, n).applyfunc(sp.factor)
            out["M_ro"] = _integral_matrix(ro, n).applyfunc(sp.factor)
            coeff["M_tr"] = coeff["M_ro"] = mono
    out["K_e"] = stiffness()
    coeff["K_e"] = sp.Integer(1)
    for power in range(3):
        out[f"K_geo_{power}"] = geometric_stiffness(power).applyfunc(sp.factor)
    for mono, vec in forces.items():
        name = naming.force_name(mono)
        dens = vec.subs(subs).subs(section.y, y_i + s)
        out[name] = _integral_vector(dens).applyfunc(sp.factor)
        coeff[name] = mono
    return out, coeff
