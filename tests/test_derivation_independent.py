"""Independent check of the base-motion terms: Newton-Euler with sympy.physics.mechanics.

The independent model does not use derivation/: a rigid disc (and, slice by slice, a short
shaft element; and an unbalance point mass) on a base whose origin is at (x0, y0, z0) and
whose angular velocity is (omega_x, omega_y, omega_z), both in the base frame B, built with
sympy.physics.mechanics (points, frames, body-fixed ZXY rotation phi, theta, psi of the
section). Its generalised inertia forces are formed from accelerations (Kane / Newton-Euler:
F*_r = -m a . dv/dq_dot_r - (I alpha + omega x I omega) . domega/dq_dot_r), not from the
energies; they are linearised in the rotor DOFs by differentiation at q = 0, with the base
kinematics left arbitrary. The residual -F*_r - Q_r (Q: gravity) must equal
M q_dd + C q_d + K q - F of derivation.elements at random states; tolerance 1e-9 relative to
the largest term (both sides are exact; double rounding only).

For the shaft element the slice equations are weighted by the Hermite functions and
integrated over the element with 6-point Gauss-Legendre quadrature (exact: the integrand is
a polynomial of degree <= 7 in s). The strain energy (K_e) does not depend on the base
motion and is left out of both sides.
"""

import math

import numpy as np
import pytest
import sympy as sp
import sympy.physics.mechanics as me

from onboard.derivation import elements

t = me.dynamicsymbols._t


ANGLE_NAMES = ["a1", "a2", "a3", "a1_dot", "a2_dot", "a3_dot", "a1_ddot", "a2_ddot", "a3_ddot"]
ORIGIN_NAMES = ["X", "Y", "Z", "X_dot", "Y_dot", "Z_dot", "X_ddot", "Y_ddot", "Z_ddot"]
INPUT_NAMES = ANGLE_NAMES + ORIGIN_NAMES + ["Omega", "Omega_dot", "spin_angle",
                                            "gravity_x", "gravity_y", "gravity_z"]


def _newton_euler(kind):
    """Lambdified linearised residual of one section, and the base kinematics it implies.

    The base frame B is oriented in the Galilean frame N by body-fixed XYZ angles
    a1, a2, a3 (functions of t) and its origin is at X, Y, Z (components in N); the section
    frame D is oriented in B by body-fixed ZXY angles (phi, theta, psi). kind 'rigid': a body
    (m, I_d, I_p) at axial position y; 'unbalance': a point mass at radius d, phase eta,
    first order in m d (the d^0 part is a point mass on the axis), q-independent part.
    Returns (residual(q, qd, qdd, inputs, m, Id, Ip, y, eta), base(inputs)) where base gives
    the values of elements.force_coefficients' keywords (x0.., omega.., in B).
    """
    a = me.dynamicsymbols("a1 a2 a3")
    XYZ = me.dynamicsymbols("X Y Z")
    psi = me.dynamicsymbols("psi")
    q = me.dynamicsymbols("u w theta phi")
    m, Id, Ip, y, gx, gy, gz, d, eta = sp.symbols("m I_d I_p y g_x g_y g_z d eta", real=True)
    N = me.ReferenceFrame("N")
    B = me.ReferenceFrame("B")
    B.orient_body_fixed(N, a, "XYZ")
    D = me.ReferenceFrame("D")
    D.orient_body_fixed(B, (q[3], q[2], psi), "ZXY")
    Og = me.Point("Og")
    Og.set_vel(N, 0)
    O = Og.locatenew("O", XYZ[0] * N.x + XYZ[1] * N.y + XYZ[2] * N.z)
    P = O.locatenew("P", q[0] * B.x + y * B.y + q[1] * B.z)
    qd = [qi.diff(t) for qi in q]
    g = gx * B.x + gy * B.y + gz * B.z
    res = []
    if kind == "rigid":
        v = P.pos_from(Og).dt(N)
        acc = v.dt(N)
        om = D.ang_vel_in(N)
        al = om.dt(N)
        inertia = me.inertia(D, Id, Ip, Id)
        torque = -(inertia.dot(al) + om.cross(inertia.dot(om)))
        for r in range(4):
            vr = v.diff(qd[r], N)
            wr = om.diff(qd[r], N)
            f_star = (-m * acc).dot(vr) + torque.dot(wr)
            res.append(-f_star - (m * g).dot(vr))
    else:
        Q = P.locatenew("Q", d * (sp.sin(eta) * D.x + sp.cos(eta) * D.z))
        v = Q.pos_from(Og).dt(N)
        acc = v.dt(N)
        for r in range(4):
            vr = v.diff(qd[r], N)
            res.append(sp.diff(-(-m * acc).dot(vr), d).subs(d, 0))
    # base kinematics in B implied by the angles and the origin motion
    r_O = O.pos_from(Og)
    comps = [r_O.dot(B.x), r_O.dot(B.y), r_O.dot(B.z)]
    omega_B = B.ang_vel_in(N)
    w_comps = [omega_B.dot(B.x), omega_B.dot(B.y), omega_B.dot(B.z)]
    base_exprs = {"x0": comps[0], "y0": comps[1], "z0": comps[2]}
    for n, c in zip(("x0", "y0", "z0"), comps):
        base_exprs[n + "_dot"] = c.diff(t)
        base_exprs[n + "_ddot"] = c.diff(t, 2)
    for n, c in zip(("omega_x", "omega_y", "omega_z"), w_comps):
        base_exprs[n] = c
        base_exprs[n + "_dot"] = c.diff(t)
    # plain symbols
    Q0, Q1, Q2 = sp.symbols("q0:4"), sp.symbols("qd0:4"), sp.symbols("qdd0:4")
    inputs = sp.symbols(" ".join(INPUT_NAMES))
    S = dict(zip(INPUT_NAMES, inputs))
    rep = {}
    for i in range(4):
        rep[q[i].diff(t, 2)], rep[q[i].diff(t)], rep[q[i]] = Q2[i], Q1[i], Q0[i]
    for i, f in enumerate(a):
        n = f"a{i + 1}"
        rep[f.diff(t, 2)], rep[f.diff(t)], rep[f] = S[n + "_ddot"], S[n + "_dot"], S[n]
    for f, n in zip(XYZ, ("X", "Y", "Z")):
        rep[f.diff(t, 2)], rep[f.diff(t)], rep[f] = S[n + "_ddot"], S[n + "_dot"], S[n]
    rep[psi.diff(t, 2)], rep[psi.diff(t)], rep[psi] = S["Omega_dot"], S["Omega"], S["spin_angle"]
    rep[gx], rep[gy], rep[gz] = S["gravity_x"], S["gravity_y"], S["gravity_z"]
    zero = {s: 0 for s in (*Q0, *Q1, *Q2)}
    lin = []
    for e in res:
        e = me.msubs(e, rep)
        e0 = e.subs(zero)
        if kind == "rigid":
            e0 += sum(sp.diff(e, s).subs(zero) * s for s in (*Q0, *Q1, *Q2))
        lin.append(e0)
    residual = sp.lambdify((*Q0, *Q1, *Q2, *inputs, m, Id, Ip, y, eta), lin, "numpy")
    names = list(base_exprs)
    base_fn = sp.lambdify(inputs, [me.msubs(base_exprs[n], rep) for n in names], "numpy")

    def base(values):
        out = dict(zip(names, map(float, base_fn(*[values[n] for n in INPUT_NAMES]))))
        for n in ("Omega", "Omega_dot", "spin_angle", "gravity_x", "gravity_y", "gravity_z"):
            out[n] = values[n]
        return out

    return residual, base


@pytest.fixture(scope="module")
def rigid():
    return _newton_euler("rigid")


@pytest.fixture(scope="module")
def unbalance_model():
    return _newton_euler("unbalance")


rng = np.random.default_rng(7)


def scenario(name):
    """Inputs (angles of B in N, origin of B in N, spin, gravity) of one random instant."""
    k = {n: 0.0 for n in INPUT_NAMES}
    k["Omega"], k["Omega_dot"] = rng.uniform(50, 500), rng.uniform(-50, 50)
    k["spin_angle"] = rng.uniform(0, 2 * math.pi)
    k["gravity_x"], k["gravity_y"], k["gravity_z"] = rng.normal(size=3) * 5
    if name == "constant omega_y":
        rate = rng.uniform(-5, 5)         # a2 = rate t
        k["a2_dot"], k["a2"] = rate, rate * rng.uniform(0, 1)
    elif name == "harmonic pitching omega_x":
        amp, nu, time = 0.3, 2 * math.pi * rng.uniform(1, 20), rng.uniform(0, 1)
        k["a1"] = amp * math.sin(nu * time)
        k["a1_dot"] = amp * nu * math.cos(nu * time)
        k["a1_ddot"] = -amp * nu**2 * math.sin(nu * time)
    elif name == "translations":
        for n in ORIGIN_NAMES:
            k[n] = rng.normal()
    elif name == "combined":
        for n in ANGLE_NAMES + ORIGIN_NAMES:
            k[n] = rng.normal() * (3.0 if n.startswith("a") and n != "a" else 1.0)
    return k


SCENARIOS = ["constant omega_y", "harmonic pitching omega_x", "translations", "combined"]


def residual_derived(terms, k, q, qd, qdd):
    M, C, K, F = elements.assemble_element(terms, **k)
    parts = [M @ qdd, C @ qd, K @ q, F]
    return parts[0] + parts[1] + parts[2] - parts[3], max(np.abs(p).max() for p in parts)


def independent_args(k, q, qd, qdd, **params):
    return (*q, *qd, *qdd, *[k[n] for n in INPUT_NAMES], params.get("m", 0.0),
            params.get("Id", 0.0), params.get("Ip", 0.0), params.get("y", 0.0),
            params.get("eta", 0.0))


@pytest.mark.parametrize("name", SCENARIOS)
def test_disc_against_newton_euler(rigid, name):
    model, base = rigid
    for _ in range(5):
        inputs = scenario(name)
        k = base(inputs)
        m, Id, Ip, y = rng.uniform(1, 20), rng.uniform(0.01, 0.5), rng.uniform(0.01, 0.9), rng.uniform(-0.5, 0.5)
        q, qd, qdd = rng.normal(size=4) * 1e-3, rng.normal(size=4) * 0.1, rng.normal(size=4) * 10
        terms = elements.disc(mass=m, diametral_inertia=Id, polar_inertia=Ip, position=y)
        r_der, scale = residual_derived(terms, k, q, qd, qdd)
        r_ind = np.array(model(*independent_args(inputs, q, qd, qdd, m=m, Id=Id, Ip=Ip, y=y)), dtype=float)
        np.testing.assert_allclose(r_der, r_ind, rtol=0, atol=1e-9 * scale)


@pytest.mark.parametrize("name", SCENARIOS)
def test_shaft_element_against_newton_euler_slices(rigid, name):
    """A stiff short steel element (l = 0.05 m, D = 0.04 m) on the moving base."""
    l, D, dens, y_i = 0.05, 0.04, 7800.0, rng.uniform(-0.3, 0.3)
    area, mom = math.pi * D**2 / 4, math.pi * D**4 / 64
    terms = elements.shaft(length=l, outer_diameter=D, inner_diameter=0.0, density=dens,
                           young_modulus=2.1e11, shear_modulus=8.1e10, shear_coefficient=0.9,
                           position=y_i)
    terms = {k: v for k, v in terms.items() if k != "K_e"}
    nodes, weights = np.polynomial.legendre.leggauss(6)
    s_pts, w_pts = 0.5 * l * (nodes + 1), 0.5 * l * weights

    def hermite(s):
        n1 = 1 - 3 * s**2 / l**2 + 2 * s**3 / l**3
        n2 = -s + 2 * s**2 / l - s**3 / l**2
        n3 = 3 * s**2 / l**2 - 2 * s**3 / l**3
        n4 = s**2 / l - s**3 / l**2
        d1 = -6 * s / l**2 + 6 * s**2 / l**3
        d2 = -1 + 4 * s / l - 3 * s**2 / l**2
        d3 = -d1
        d4 = 2 * s / l - 3 * s**2 / l**2
        nu = np.array([n1, 0, 0, n2, n3, 0, 0, n4])
        nw = np.array([0, n1, -n2, 0, 0, n3, -n4, 0])
        nth = np.array([0, d1, -d2, 0, 0, d3, -d4, 0])
        nph = -np.array([d1, 0, 0, d2, d3, 0, 0, d4])
        return np.vstack([nu, nw, nth, nph])

    model, base = rigid
    for _ in range(3):
        inputs = scenario(name)
        k = base(inputs)
        q, qd, qdd = rng.normal(size=8) * 1e-3, rng.normal(size=8) * 0.1, rng.normal(size=8) * 10
        r_der, scale = residual_derived(terms, k, q, qd, qdd)
        r_ind = np.zeros(8)
        for s, wgt in zip(s_pts, w_pts):
            Nm = hermite(s)
            e = np.array(model(*independent_args(inputs, Nm @ q, Nm @ qd, Nm @ qdd, m=dens * area,
                                                 Id=dens * mom, Ip=2 * dens * mom, y=y_i + s)),
                         dtype=float)
            r_ind += wgt * Nm.T @ e
        np.testing.assert_allclose(r_der, r_ind, rtol=0, atol=1e-9 * scale)


@pytest.mark.parametrize("name", SCENARIOS)
def test_unbalance_against_newton_euler(unbalance_model, name):
    """q-independent forces of an unbalance, first order in m_u r_u."""
    model, base = unbalance_model
    for _ in range(5):
        inputs = scenario(name)
        k = base(inputs)
        mr, eta, y = rng.uniform(1e-5, 1e-3), rng.uniform(0, 2 * math.pi), rng.uniform(-0.5, 0.5)
        terms = elements.unbalance(mass_radius=mr, phase=eta, position=y)
        fc = elements.force_coefficients(**k)
        F = sum(terms[n] * fc[n] for n in terms)
        zero = np.zeros(4)
        # the independent model is linear in m d: evaluate with m = m_u r_u, d-derivative taken
        r_ind = np.array(model(*independent_args(inputs, zero, zero, zero, m=mr, y=y, eta=eta)),
                         dtype=float)
        np.testing.assert_allclose(-F, r_ind, rtol=0, atol=1e-9 * np.abs(F).max())
