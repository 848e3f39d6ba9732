"""TDB contact kinematics and normal laws on a rigid mass (seed eq. 2.70 - 2.89, 3.5).

Oracles: closed forms of the static sag of springs in series, vector identities of the
kinematics, and the sign of the force (no traction) over simulated bounces. The rigid mass
is integrated with CasADi's CVODES on the symbolic laws (the same expressions the compiled
right-hand side uses).
"""

import math

import casadi as ca
import numpy as np
import pytest

from onboard.codegen.tdb import normal_laws as nl
from onboard.codegen.tdb.kinematics import contact_force_components, contact_kinematics

G = 9.80665
# academic rig (seed Tables 4.4 - 4.6), k_brg of the rig's TDB at 31.9 N (Guay, 6.1e7 N/m)
K_RD, C_RD, DELTA_RD = 3e6, 1e3, 20e-6
K_BRG, C_BRG = 6.1e7, 610.0
CLEARANCE = 100e-6


def _law(name):
    """f_n(delta, delta_dot) of each law with rig-like numbers."""
    chi = nl.restitution_damping_factor(0.5, 0.05)
    return {
        "contact_law": lambda d, v: nl.ribbon_bearing_contact(
            d, v, K_RD, C_RD, K_BRG, C_BRG, DELTA_RD, DELTA_RD / 1e4, 1e-7),
        "kelvin_voigt": lambda d, v: nl.kelvin_voigt(d, v, K_RD, C_RD),
        "smoothed_kelvin_voigt": lambda d, v: nl.kelvin_voigt(d, v, K_RD, C_RD, 1e-7),
        "hunt_crossley": lambda d, v: nl.hunt_crossley(d, v, 1e10, chi),
        "hertz": lambda d, v: nl.hertz(d, 1e10),
    }[name]


LAWS = ("contact_law", "kelvin_voigt", "smoothed_kelvin_voigt", "hunt_crossley", "hertz")


def _drop(law, mass, t_end, drop_velocity=0.0, n_out=2000, start_z=0.0):
    """Point mass (x, z) in a TDB of radial clearance CLEARANCE under gravity, released at
    (0, start_z) with vertical velocity -drop_velocity. Returns t, states, f_n, delta."""
    s = ca.SX.sym("s", 4)
    kin = contact_kinematics(s[0], s[1], s[2], s[3], clearance=CLEARANCE)
    f_n = law(kin.penetration, kin.penetration_rate)
    fx, fz = contact_force_components(kin, f_n, 0.0)
    ode = ca.vertcat(s[2], s[3], fx / mass, fz / mass - G)
    grid = np.linspace(0.0, t_end, n_out)[1:]
    F = ca.integrator("drop", "cvodes", {"x": s, "ode": ode}, 0.0, grid,
                      {"abstol": 1e-12, "reltol": 1e-9, "max_num_steps": 200000})
    x0 = [0.0, start_z, 0.0, -drop_velocity]
    xs = np.hstack([np.array(x0)[:, None], np.array(F(x0=x0)["xf"])])
    force = ca.Function("f", [s], [f_n, kin.penetration])
    fn, pen = (np.array(v).ravel() for v in force.map(xs.shape[1])(xs))
    return np.concatenate([[0.0], grid]), xs, fn, pen


def test_series_stiffness_and_damping_closed_forms():
    # k_eq: springs in series; c_eq: first-order expansion of the series impedance
    k_eq = nl.series_stiffness(K_RD, K_BRG)
    assert k_eq == pytest.approx(1.0 / (1.0 / K_RD + 1.0 / K_BRG), rel=1e-14)
    c_eq = nl.series_damping(K_RD, C_RD, K_BRG, C_BRG)
    # independent: numerical derivative of Z(s) = Z1 Z2 / (Z1 + Z2) at s = 0
    h = 1e-3
    Z = lambda s: (K_RD + C_RD * s) * (K_BRG + C_BRG * s) / (K_RD + K_BRG + (C_RD + C_BRG) * s)
    assert c_eq == pytest.approx((Z(h) - Z(-h)) / (2 * h), rel=1e-6)
    assert Z(0.0) == pytest.approx(k_eq, rel=1e-14)


@pytest.mark.parametrize("mass, crushed", [(3.25, False), (20.0, True)])
def test_rigid_mass_resting_on_contact_law(mass, crushed):
    """Static load = weight (1 %), static sag = closed form of ribbon + bearing in series.

    3.25 kg (half the rig rotor, 31.9 N) stays below the crushing capacity:
    delta = W / k_eq. 20 kg (196 N) crushes the ribbon: delta = delta_rd + (W - k_eq
    delta_rd) / k_brg. Tolerance 1 %: the arctangent smoothing of the stiffness step (width
    w = delta_rd/1e4, the config default) shifts the force by about
    (k_brg - k_eq) (w/pi) ln(delta_rd/(delta_rd - delta)) < 0.03 N here; the mean over the
    last 0.1 s removes what is left of the lightly damped (c_brg) oscillation.
    """
    weight = mass * G
    t, xs, fn, pen = _drop(_law("contact_law"), mass, 0.8, n_out=4000)
    k_eq = nl.series_stiffness(K_RD, K_BRG)
    expected = weight / k_eq if not crushed else DELTA_RD + (weight - k_eq * DELTA_RD) / K_BRG
    assert (weight / k_eq < DELTA_RD) != crushed
    tail = t > 0.7
    assert np.ptp(pen[tail]) < 2e-3 * expected, "not at rest"
    assert np.mean(fn[tail]) == pytest.approx(weight, rel=0.01)
    assert np.mean(pen[tail]) == pytest.approx(expected, rel=0.01)
    # rotor centre at the bottom of the clearance: z = -(clearance + sag), x = 0
    assert np.mean(xs[1, tail]) == pytest.approx(-(CLEARANCE + expected), rel=1e-3)
    assert abs(np.mean(xs[0, tail])) < 1e-12


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("drop_velocity", [0.0, 1.0])
def test_no_traction_over_a_bounce(law, drop_velocity):
    """f_n >= 0 at every output sample of a drop (at rest and at 1 m/s impact)."""
    t, xs, fn, pen = _drop(_law(law), 3.25, 0.05, drop_velocity, n_out=5000)
    assert np.max(fn) > 3.25 * G, "the mass never touched"
    assert np.min(fn) >= 0.0
    assert np.all(fn[pen <= 0.0] == 0.0), "force out of contact"


@pytest.mark.parametrize("law", LAWS)
def test_no_traction_on_a_grid(law):
    """Any penetration and any rate, including fast separation: f_n >= 0."""
    f = _law(law)
    for d in np.linspace(-50e-6, 50e-6, 41):
        for v in (-10.0, -1.0, -0.1, 0.0, 0.1, 1.0, 10.0):
            assert float(f(d, v)) >= 0.0


def test_contact_law_has_no_jump_at_first_touch():
    """The plain Kelvin-Voigt law jumps by c v at delta = 0+ (Figure 2.26); the smoothed
    laws start from zero: at delta = 1e-12 m and 1 m/s, f_n < 1e-2 N against c v = 1000 N."""
    assert float(_law("kelvin_voigt")(1e-12, 1.0)) == pytest.approx(C_RD * 1.0, rel=1e-6)
    for law in ("contact_law", "smoothed_kelvin_voigt", "hunt_crossley"):
        assert float(_law(law)(1e-12, 1.0)) < 1e-2
    # and the elastic part of eq. 3.5 is continuous and monotonic across delta_rd
    d = np.linspace(0.0, 2 * DELTA_RD, 4001)
    f = np.array([float(nl.ribbon_bearing_elastic(x, K_RD, K_BRG, DELTA_RD, DELTA_RD / 1000))
                  for x in d])
    assert np.all(np.diff(f) > 0.0)
    assert np.max(np.abs(np.diff(f))) < 1.01 * K_BRG * (d[1] - d[0])


def test_contact_law_piecewise_limits():
    """Far from the smoothing zones the law is eq. 3.5: k_eq delta + c_eq v below delta_rd,
    k_brg (delta - delta_rd) + c_brg v + k_eq delta_rd above (0.5 % tolerance: the entry
    step is 0.994 at 100 widths, the crush step's arctangent tail adds < 0.03 N)."""
    k_eq = nl.series_stiffness(K_RD, K_BRG)
    c_eq = nl.series_damping(K_RD, C_RD, K_BRG, C_BRG)
    f = _law("contact_law")
    for d, v in ((10e-6, 0.01), (10e-6, -0.005), (40e-6, 0.01), (40e-6, -0.01)):
        expected = (k_eq * d + c_eq * v) if d < DELTA_RD else (
            K_BRG * (d - DELTA_RD) + C_BRG * v + k_eq * DELTA_RD)
        assert float(f(d, v)) == pytest.approx(expected, rel=5e-3)


def test_kinematics_identities():
    """n unit and from the TDB centre to the rotor; t = e_y x n; penetration with the
    misalignment offsets; eq. 2.74 - 2.75 as projections of the relative velocity."""
    x, z, vx, vz = 30e-6, -95e-6, 0.02, -0.01
    cx, cz = 8e-6, 20e-6
    k = contact_kinematics(x, z, vx, vz, clearance=108e-6, centre_x=cx, centre_z=cz,
                           speed=1000.0, rotor_radius=0.0125, race_speed=200.0,
                           race_radius=0.0126)
    r = math.hypot(x - cx, z - cz)
    assert k.distance == pytest.approx(r, rel=1e-9)
    assert k.penetration == pytest.approx(r - 108e-6, rel=1e-6)
    n = np.array([k.normal_x, 0.0, k.normal_z])
    t = np.array([k.tangent_x, 0.0, k.tangent_z])
    # regularised norm: |n| = r / sqrt(r^2 + eps^2) = 1 - eps^2/(2 r^2), eps = 1 nm
    assert np.linalg.norm(n) == pytest.approx(1.0, rel=1e-10)
    assert np.allclose(np.cross([0.0, 1.0, 0.0], n), t)
    v = np.array([vx, 0.0, vz])
    assert k.penetration_rate == pytest.approx(v @ n, rel=1e-9)
    assert k.whirl_velocity == pytest.approx(v @ t, rel=1e-9)
    assert k.sliding_velocity == pytest.approx(1000.0 * 0.0125 + v @ t - 200.0 * 0.0126,
                                               rel=1e-12)
    # a positive spin about +y moves the material point at +x towards -z: omega e_y x r
    surface = np.cross([0.0, 1000.0, 0.0], 0.0125 * np.array([1.0, 0.0, 0.0]))
    k0 = contact_kinematics(1e-4, 0.0, 0.0, 0.0, clearance=1e-4, speed=1000.0,
                            rotor_radius=0.0125)
    assert surface @ np.array([k0.tangent_x, 0.0, k0.tangent_z]) == pytest.approx(12.5)


def test_kinematics_regular_at_the_centre():
    """At the exact centre the regularised distance keeps everything finite."""
    s = ca.SX.sym("s", 4)
    k = contact_kinematics(s[0], s[1], s[2], s[3], clearance=1e-4)
    f = ca.Function("k", [s], [k.normal_x, k.penetration_rate, k.whirl_velocity,
                               ca.jacobian(k.penetration_rate, s)])
    out = f([0.0, 0.0, 0.1, 0.1])
    assert all(np.all(np.isfinite(np.array(o))) for o in out)
