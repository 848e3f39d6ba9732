"""Classical (no base motion) terms against Lalanne & Ferraris, symbolically and numerically.

Oracle: M. Lalanne, G. Ferraris, Rotordynamics Prediction in Engineering, 2nd ed. (1998),
chapter 2: the shaft element mass, rotary-inertia, gyroscopic and shear-deformable
stiffness matrices, the disc matrices and the unbalance force, typed here from the
textbook form (DOF order u1, w1, theta1, psi1, u2, w2, theta2, psi2 with psi = phi here).
Symbolic comparisons are exact (difference simplifies to 0); numeric comparisons of the
generated code use rtol 1e-12 (double rounding of rational entries only).
"""

import math

import numpy as np
import pytest
import sympy as sp

from onboard.derivation import disc as disc_sym
from onboard.derivation import elements
from onboard.derivation import shaft as shaft_sym
from onboard.derivation import unbalance as unbalance_sym

l = shaft_sym.l
rho, S, I, E, G, kS = shaft_sym.rho, shaft_sym.S, shaft_sym.I, shaft_sym.E, shaft_sym.G, shaft_sym.k_S


def lf_translational_mass():
    return rho * S * l / 420 * sp.Matrix([
        [156, 0, 0, -22 * l, 54, 0, 0, 13 * l],
        [0, 156, 22 * l, 0, 0, 54, -13 * l, 0],
        [0, 22 * l, 4 * l**2, 0, 0, 13 * l, -3 * l**2, 0],
        [-22 * l, 0, 0, 4 * l**2, -13 * l, 0, 0, -3 * l**2],
        [54, 0, 0, -13 * l, 156, 0, 0, 22 * l],
        [0, 54, 13 * l, 0, 0, 156, -22 * l, 0],
        [0, -13 * l, -3 * l**2, 0, 0, -22 * l, 4 * l**2, 0],
        [13 * l, 0, 0, -3 * l**2, 22 * l, 0, 0, 4 * l**2]])


def lf_rotary_mass():
    return rho * I / (30 * l) * sp.Matrix([
        [36, 0, 0, -3 * l, -36, 0, 0, -3 * l],
        [0, 36, 3 * l, 0, 0, -36, 3 * l, 0],
        [0, 3 * l, 4 * l**2, 0, 0, -3 * l, -l**2, 0],
        [-3 * l, 0, 0, 4 * l**2, 3 * l, 0, 0, -l**2],
        [-36, 0, 0, 3 * l, 36, 0, 0, 3 * l],
        [0, -36, -3 * l, 0, 0, 36, -3 * l, 0],
        [0, 3 * l, -l**2, 0, 0, -3 * l, 4 * l**2, 0],
        [-3 * l, 0, 0, -l**2, 3 * l, 0, 0, 4 * l**2]])


def lf_gyroscopic():
    """L&F's C (the matrix multiplying Omega in Omega C q_dot)."""
    return rho * I / (15 * l) * sp.Matrix([
        [0, -36, -3 * l, 0, 0, 36, -3 * l, 0],
        [36, 0, 0, -3 * l, -36, 0, 0, -3 * l],
        [3 * l, 0, 0, -4 * l**2, -3 * l, 0, 0, l**2],
        [0, 3 * l, 4 * l**2, 0, 0, -3 * l, -l**2, 0],
        [0, 36, 3 * l, 0, 0, -36, 3 * l, 0],
        [-36, 0, 0, 3 * l, 36, 0, 0, 3 * l],
        [3 * l, 0, 0, l**2, -3 * l, 0, 0, -4 * l**2],
        [0, 3 * l, -l**2, 0, 0, -3 * l, 4 * l**2, 0]])


def lf_stiffness():
    a = 12 * E * I / (G * kS * S * l**2)
    return E * I / ((1 + a) * l**3) * sp.Matrix([
        [12, 0, 0, -6 * l, -12, 0, 0, -6 * l],
        [0, 12, 6 * l, 0, 0, -12, 6 * l, 0],
        [0, 6 * l, (4 + a) * l**2, 0, 0, -6 * l, (2 - a) * l**2, 0],
        [-6 * l, 0, 0, (4 + a) * l**2, 6 * l, 0, 0, (2 - a) * l**2],
        [-12, 0, 0, 6 * l, 12, 0, 0, 6 * l],
        [0, -12, -6 * l, 0, 0, 12, -6 * l, 0],
        [0, 6 * l, (2 - a) * l**2, 0, 0, -6 * l, (4 + a) * l**2, 0],
        [-6 * l, 0, 0, (2 - a) * l**2, 6 * l, 0, 0, (4 + a) * l**2]])


U_PLANE = [0, 3, 4, 7]   # u1, phi1, u2, phi2
W_PLANE = [1, 2, 5, 6]   # w1, theta1, w2, theta2


def lf_omega_dot():
    """L&F variable speed: T contains 2 rho I Omega int psi_dot theta dy, so d/dt of its
    psi-derivative gives Omega_dot (2 rho I int N_psi^T N_theta) q: the block of L&F's C with
    rows in the u plane (u, psi) and columns in the w plane (w, theta)."""
    c = lf_gyroscopic()
    k = sp.zeros(8, 8)
    for i in U_PLANE:
        for j in W_PLANE:
            k[i, j] = c[i, j]
    return k


def assert_equal(derived, oracle):
    diff = (derived - oracle).applyfunc(sp.simplify)
    assert diff == sp.zeros(*oracle.shape), diff


@pytest.fixture(scope="module")
def shaft_terms():
    return shaft_sym.derive()[0]


def test_shaft_translational_mass(shaft_terms):
    assert_equal(shaft_terms["M_tr"], lf_translational_mass())


def test_shaft_rotary_mass(shaft_terms):
    assert_equal(shaft_terms["M_ro"], lf_rotary_mass())
    assert_equal(shaft_terms["M"], lf_translational_mass() + lf_rotary_mass())


def test_shaft_gyroscopic(shaft_terms):
    assert_equal(shaft_terms["C_g"], lf_gyroscopic())


def test_shaft_stiffness_with_shear(shaft_terms):
    assert_equal(shaft_terms["K_e"], lf_stiffness())


def test_shaft_omega_dot(shaft_terms):
    assert_equal(shaft_terms["K_Omega_dot"], lf_omega_dot())


def test_shaft_stiffness_euler_bernoulli_limit(shaft_terms):
    """G -> infinity (no shear): K_e -> int E I N''^T N'' of the Hermite functions (A.34)."""
    from onboard.derivation.shape_functions import hermite, integrate, s
    n = hermite()
    eb = E * I * ((n[0, :].diff(s, 2)).T * n[0, :].diff(s, 2)
                  + (n[1, :].diff(s, 2)).T * n[1, :].diff(s, 2)).applyfunc(integrate)
    lim = shaft_terms["K_e"].applyfunc(lambda e: sp.limit(e, G, sp.oo))
    assert_equal(lim, eb)


def test_timoshenko_shape_functions_reduce_to_hermite():
    """The interdependent functions at a = 0 are the Hermite functions of A.34 (plane w:
    (w1, theta1, w2, theta2) <-> (N1, -N2, N3, -N4)), and beta = v' there."""
    from onboard.derivation.shape_functions import hermite_functions, s, timoshenko_plane
    n_v, n_b = timoshenko_plane(sp.Integer(0))
    n1, n2, n3, n4 = hermite_functions()
    assert_equal(n_v, sp.Matrix([[n1, -n2, n3, -n4]]))
    assert_equal(n_b, n_v.diff(s))


def test_disc_classical():
    terms = disc_sym.derive()[0]
    m, Id, Ip = disc_sym.m, disc_sym.I_d, disc_sym.I_p
    assert_equal(terms["M"], sp.diag(m, m, Id, Id))
    assert_equal(terms["M_tr"], sp.diag(m, m, 0, 0))
    assert_equal(terms["M_ro"], sp.diag(0, 0, Id, Id))
    c = sp.zeros(4, 4)
    c[2, 3], c[3, 2] = -Ip, Ip
    assert_equal(terms["C_g"], c)
    k = sp.zeros(4, 4)
    k[3, 2] = Ip
    assert_equal(terms["K_Omega_dot"], k)


def test_unbalance_spin_force():
    """Point mass at (d sin(psi + eta), d cos(psi + eta)) in the x-z plane: the force on the
    rotor is m d (Omega^2 sin - Omega_dot cos, Omega^2 cos + Omega_dot sin)(psi + eta)."""
    terms, coeff = unbalance_sym.derive()
    md, eta = unbalance_sym.mass_radius, unbalance_sym.eta
    W, Wd, psi = sp.symbols("Omega Omega_dot psi", real=True)
    cp, spsi = sp.symbols("cos_psi sin_psi", real=True)
    total = sp.zeros(4, 1)
    for name, vec in terms.items():
        if name.startswith("F_mu_") and not name.startswith("F_mu_bm"):
            total += vec * coeff[name]
    total = total.subs({cp: sp.cos(psi), spsi: sp.sin(psi)})
    ph = psi + eta
    expected = md * sp.Matrix([W**2 * sp.sin(ph) - Wd * sp.cos(ph),
                               W**2 * sp.cos(ph) + Wd * sp.sin(ph), 0, 0])
    assert_equal((total - expected).applyfunc(sp.expand_trig), sp.zeros(4, 1))


def test_gravity_force_shaft(shaft_terms):
    """Consistent load of a uniform weight rho S g_z on a beam: rho S g_z l/12 (0, 6, l, 0,
    0, 6, -l, 0) (theta = dw/dy), and the same pattern in the u plane with phi = -du/dy."""
    assert_equal(shaft_terms["F_g_gz"], rho * S * l / 12 * sp.Matrix([0, 6, l, 0, 0, 6, -l, 0]))
    assert_equal(shaft_terms["F_g_gx"], rho * S * l / 12 * sp.Matrix([6, 0, 0, -l, 6, 0, 0, l]))


def test_generated_shaft_matches_textbook_numerically():
    """The generated numeric code equals the typed textbook matrices (rtol 1e-12)."""
    rng = np.random.default_rng(1)
    for _ in range(5):
        D = rng.uniform(0.01, 0.2)
        d = rng.uniform(0, 0.8) * D
        vals = dict(length=rng.uniform(0.01, 0.5), density=rng.uniform(2000, 9000),
                    E=rng.uniform(7e10, 2.2e11), G=rng.uniform(2.6e10, 8.1e10), k=rng.uniform(0.5, 0.9))
        sh = elements.shaft(length=vals["length"], outer_diameter=D, inner_diameter=d,
                            density=vals["density"], young_modulus=vals["E"],
                            shear_modulus=vals["G"], shear_coefficient=vals["k"], position=0.3)
        area = math.pi * (D**2 - d**2) / 4
        mom = math.pi * (D**4 - d**4) / 64
        sub = {l: vals["length"], rho: vals["density"], S: area, I: mom, E: vals["E"],
               G: vals["G"], kS: vals["k"]}
        for name, oracle in [("M_tr", lf_translational_mass()), ("M_ro", lf_rotary_mass()),
                             ("C_g", lf_gyroscopic()), ("K_e", lf_stiffness()),
                             ("K_Omega_dot", lf_omega_dot())]:
            expected = np.array(oracle.subs(sub).evalf(), dtype=float)
            scale = np.abs(expected).max()
            np.testing.assert_allclose(sh[name], expected, rtol=0, atol=1e-12 * scale, err_msg=name)
        np.testing.assert_allclose(sh["M"], sh["M_tr"] + sh["M_ro"], rtol=1e-14)


def test_generated_disc_and_unbalance_numeric():
    d = elements.disc(mass=3.0, diametral_inertia=0.02, polar_inertia=0.035, position=0.1)
    np.testing.assert_array_equal(d["M"], np.diag([3.0, 3.0, 0.02, 0.02]))
    assert d["C_g"][2, 3] == -0.035 and d["C_g"][3, 2] == 0.035
    ub = elements.unbalance(mass_radius=1e-4, phase=0.3, position=0.1)
    c = elements.force_coefficients(Omega=100.0, spin_angle=0.7, gravity_z=0.0)
    force = sum(ub[k] * c[k] for k in ub)
    expected = 1e-4 * 100.0**2 * np.array([math.sin(1.0), math.cos(1.0), 0, 0])
    np.testing.assert_allclose(force, expected, rtol=1e-12, atol=1e-15)
