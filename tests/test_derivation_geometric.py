"""Geometric stiffness per unit tension (K_geo_*) and the axial tension of a shaft on a
rotating / accelerating base (derivation.axial_force), against closed forms.

* K_geo_k: q^T K_geo_k q = int (s/l)^k (u'^2 + w'^2) ds for deflections that the cubic
  Hermite functions represent exactly (u, w cubic polynomials): exact polynomial integrals
  evaluated independently with numpy.polynomial, rtol 1e-12.
* A pinned-pinned Euler-Bernoulli string-beam under constant tension N:
  omega_1 = (pi/L)^2 sqrt(E I/(rho S)) sqrt(1 + N L^2/(pi^2 E I)); 20 elements, translational
  mass only, shear switched off (G large): discretisation error < 1e-6, test at 1e-5.
* Tension of a uniform shaft spun about x: closed form N(y) = rho S omega^2 (y_end^2 - y^2)/2
  held at y = 0, and the same with discs and with the thrust in the middle; A.51 as the
  node-1 value of that closed form.
"""

import math

import numpy as np
import pytest
from numpy.polynomial import polynomial as P

from onboard.derivation import axial_force, elements


def test_k_geo_energy_exact_for_cubics():
    rng = np.random.default_rng(3)
    l = 0.37
    sh = elements.shaft(length=l, outer_diameter=0.05, density=7800, young_modulus=2e11,
                        shear_modulus=8e10, shear_coefficient=0.9, position=0.2)
    for _ in range(5):
        cu, cw = rng.normal(size=4), rng.normal(size=4)   # u(s), w(s) cubic coefficients
        du, dw = P.polyder(cu), P.polyder(cw)
        u = lambda s: P.polyval(s, cu)
        w = lambda s: P.polyval(s, cw)
        # nodal values: theta = dw/ds, phi = -du/ds
        q = np.array([u(0), w(0), P.polyval(0, dw), -P.polyval(0, du),
                      u(l), w(l), P.polyval(l, dw), -P.polyval(l, du)])
        for k in range(3):
            weight = np.zeros(k + 1)
            weight[k] = 1.0 / l**k
            integrand = P.polymul(weight, P.polyadd(P.polymul(du, du), P.polymul(dw, dw)))
            exact = P.polyval(l, P.polyint(integrand))
            assert q @ sh[f"K_geo_{k}"] @ q == pytest.approx(exact, rel=1e-12)


def test_tensioned_pinned_beam_frequency():
    L, D, rho, E, n_el = 1.2, 0.03, 7800.0, 2.1e11, 20
    S, I = math.pi * D**2 / 4, math.pi * D**4 / 64
    N = 5.0e4   # tension (N), N L^2/(pi^2 E I) ~ 0.8
    l = L / n_el
    n_dof = 4 * (n_el + 1)
    M = np.zeros((n_dof, n_dof))
    K = np.zeros((n_dof, n_dof))
    for e in range(n_el):
        sh = elements.shaft(length=l, outer_diameter=D, density=rho, young_modulus=E,
                            shear_modulus=1e6 * E, shear_coefficient=1.0, position=e * l)
        idx = slice(4 * e, 4 * e + 8)
        M[idx, idx] += sh["M_tr"]
        K[idx, idx] += sh["K_e"] + N * sh["K_geo_0"]
    # plane w only, pinned ends: w = 0 at both ends
    w_dofs = [d for d in range(n_dof) if d % 4 in (1, 2)]
    keep = [d for d in w_dofs if d not in (1, n_dof - 3)]
    Mr, Kr = M[np.ix_(keep, keep)], K[np.ix_(keep, keep)]
    ev = np.sort(np.real(np.linalg.eigvals(np.linalg.solve(Mr, Kr))))
    omega1 = math.sqrt(ev[0])
    exact = (math.pi / L) ** 2 * math.sqrt(E * I / (rho * S)) * math.sqrt(1 + N * L**2 / (math.pi**2 * E * I))
    assert omega1 == pytest.approx(exact, rel=1e-5)
    # and tension raises it above the untensioned beam
    assert omega1 > 1.3 * (math.pi / L) ** 2 * math.sqrt(E * I / (rho * S))


def _uniform(L, n, mu, start=0.0):
    l = L / n
    return [(start + k * l, l, mu) for k in range(n)]


def _tension_at(coeffs, elems, y, family):
    for (a, l, _), c in zip(elems, coeffs):
        if a <= y <= a + l:
            xi = (y - a) / l
            n0, n1, n2 = c[family]
            return n0 + n1 * xi + n2 * xi**2
    raise ValueError(y)


def test_tension_uniform_shaft_held_at_origin_and_a51():
    L, mu, n = 0.645, 7800 * math.pi * 0.025**2 / 4, 12
    elems = _uniform(L, n, mu)
    coeffs = axial_force.tension_coefficients(elems, thrust_position=0.0)
    for y in np.linspace(0.001, L - 0.001, 17):
        assert _tension_at(coeffs, elems, y, "rotation") == pytest.approx(mu * (L**2 - y**2) / 2, rel=1e-12)
        # axial family: N(y) = mu (L - y) per unit A (line load mu A towards +y, held at 0)
        assert _tension_at(coeffs, elems, y, "axial") == pytest.approx(mu * (L - y), rel=1e-12)
    # A.51: rho S (l^2 - y^2)/2 is this tension at node 1 with l the *shaft* length
    for (a, l, _), c in zip(elems, coeffs):
        assert c["rotation"][0] == pytest.approx(mu * (L**2 - a**2) / 2, rel=1e-12)
        # with the element length, as printed, it is wrong (negative beyond y = l)
        if a > l:
            assert mu * (l**2 - a**2) / 2 < 0 < c["rotation"][0]


def test_tension_with_disc_and_middle_thrust():
    L, mu, n = 1.0, 3.0, 10
    elems = _uniform(L, n, mu, start=-0.5)
    m_disc, y_disc = 4.0, 0.3
    coeffs = axial_force.tension_coefficients(elems, [(y_disc, m_disc)], thrust_position=0.0)
    for y in np.linspace(-0.499, 0.499, 23):
        # free ends at -0.5 and 0.5: N(y) = integral from y to the free end of mu y' dy',
        # plus the disc's m y_d for 0 < y < y_d (its load passes through the section)
        expected = mu * (0.25 - y**2) / 2
        if 0 < y < y_disc:
            expected += m_disc * y_disc
        assert _tension_at(coeffs, elems, y, "rotation") == pytest.approx(expected, rel=1e-12, abs=1e-12)


def test_axial_load_factors():
    """a_Oy of a base spinning about z with the origin off the axis: a point at rest in R at
    x0 on a base turning at omega_z has the centripetal acceleration -omega_z^2 x0 along x
    and none along y; with y0 the centripetal part along y is -omega_z^2 y0."""
    f = axial_force.axial_load_factors(omega_z=3.0, y0=0.2, gravity_y=-1.0)
    assert f["rotation"] == pytest.approx(9.0)
    assert f["axial"] == pytest.approx(-1.0 - (-0.2 * 9.0))
    # Coriolis: x0_dot with omega_z gives 2 omega_z x0_dot along y
    f = axial_force.axial_load_factors(omega_z=2.0, x0_dot=0.5)
    assert f["axial"] == pytest.approx(-2.0)


def test_bad_layout_raises():
    from onboard.errors import InputError
    with pytest.raises(InputError, match="thrust_position"):
        axial_force.tension_coefficients(_uniform(1.0, 4, 1.0), thrust_position=0.1)
    with pytest.raises(InputError, match="point_masses"):
        axial_force.tension_coefficients(_uniform(1.0, 4, 1.0), [(0.3, 1.0)])
