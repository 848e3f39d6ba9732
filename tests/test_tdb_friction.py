"""TDB friction (seed eq. 2.91 - 2.93) and the backward whirl it drives.

Oracles: the Stribeck law's peak and asymptote derived in closed form below; oddness and
limits of the regularised Coulomb law; the direction of the friction force from the
kinematics; a simulated drop of a spinning point mass on a non-rotating TDB.
"""

import math

import casadi as ca
import numpy as np
import pytest

from onboard.codegen.tdb import friction as fr
from onboard.codegen.tdb import normal_laws as nl
from onboard.codegen.tdb.kinematics import contact_force_components, contact_kinematics

G = 9.80665
V_REF = 0.01


def test_regularised_coulomb_limits():
    mu = 0.2
    assert float(fr.regularised_coulomb(1e3, mu, V_REF)) == pytest.approx(mu, rel=1e-5)
    assert float(fr.regularised_coulomb(-1e3, mu, V_REF)) == pytest.approx(-mu, rel=1e-5)
    assert float(fr.regularised_coulomb(0.0, mu, V_REF)) == 0.0
    h = 1e-8   # slope at 0: 2 mu / (pi v_ref)
    assert float(fr.regularised_coulomb(h, mu, V_REF)) / h == pytest.approx(
        2 * mu / (math.pi * V_REF), rel=1e-6)


def test_stribeck_peak_asymptote_slope():
    """Eq. 2.93 with s = sqrt(1 - mu_dyn/mu_dry): writing y = |v| (1 - s)/(2 v_ref mu_dyn),
    mu = mu_dyn [y/(1+y) + (1+s)/(1-s) y/(1+y)^2]; d mu/dy = 0 at y = 1/s, where
    mu = mu_dyn / (1 - s^2) = mu_dry. So the peak is mu_dry at |v| = 2 v_ref mu_dyn/(s (1-s)),
    the limit is mu_dyn, the slope at 0 is 1/v_ref. Academic rig: 0.3 / 0.2 (4.4.3)."""
    dry, dyn = 0.3, 0.2
    s = math.sqrt(1 - dyn / dry)
    v_peak = 2 * V_REF * dyn / (s * (1 - s))
    v = np.linspace(0.0, 20 * v_peak, 200001)
    mu = np.array(ca.Function("mu", [x := ca.SX.sym("v")],
                              [fr.stribeck(x, dry, dyn, V_REF)]).map(v.size)(v)).ravel()
    assert mu.max() == pytest.approx(dry, rel=1e-8)
    assert v[mu.argmax()] == pytest.approx(v_peak, rel=1e-3)
    assert float(fr.stribeck(1e6, dry, dyn, V_REF)) == pytest.approx(dyn, rel=1e-4)
    assert float(fr.stribeck(-0.3, dry, dyn, V_REF)) == pytest.approx(
        -float(fr.stribeck(0.3, dry, dyn, V_REF)), rel=1e-15)
    h = 1e-9
    assert float(fr.stribeck(h, dry, dyn, V_REF)) / h == pytest.approx(1 / V_REF, rel=1e-6)


@pytest.mark.parametrize("speed", [1000.0, -1000.0])
def test_friction_opposes_sliding_on_a_non_rotating_race(speed):
    """Rotor pressed on the bottom of a race at rest, spinning: the tangential force on the
    rotor is opposite to the sliding velocity, and its reaction drives the race in the
    sense of the spin (torque -f_t R_ir has the sign of Omega)."""
    clearance, r_rotor = 100e-6, 0.0125
    k = contact_kinematics(0.0, -(clearance + 10e-6), 0.0, 0.0, clearance=clearance,
                           speed=speed, rotor_radius=r_rotor, race_speed=0.0,
                           race_radius=r_rotor + clearance)
    f_n = float(nl.kelvin_voigt(k.penetration, k.penetration_rate, 3e6, 0.0))
    mu = float(fr.regularised_coulomb(k.sliding_velocity, 0.3, V_REF))
    f_t = float(fr.tangential_force(f_n, mu))
    assert f_n == pytest.approx(30.0)
    assert np.sign(k.sliding_velocity) == np.sign(speed)
    assert f_t * k.sliding_velocity < 0.0
    assert abs(f_t) == pytest.approx(0.3 * f_n, rel=1e-3)
    assert np.sign(-f_t * (r_rotor + clearance)) == np.sign(speed)
    # at the bottom the spin moves the rotor surface along -x for Omega > 0, so the
    # friction pushes the rotor centre towards +x: the start of a backward whirl
    fx, fz = contact_force_components(k, f_n, f_t)
    assert np.sign(fx) == np.sign(speed)
    assert fz == pytest.approx(f_n)


@pytest.mark.parametrize("speed", [1000.0, -1000.0])
def test_spinning_drop_on_a_non_rotating_tdb_whirls_backward(speed):
    """Point mass (3.25 kg, half the rig rotor) spinning at +-1000 rad/s dropped onto a TDB
    whose race cannot turn (Omega_tdb = 0), the rig's contact law, mu = 0.3. The orbit angle
    swept *while in contact* (integral of w_rs / r where f_n > 0; the free flights across the
    clearance are left out) has the opposite sign of Omega at every sample from 10 to 50 ms
    and exceeds 0.1 rad: friction drives a backward whirl (qualitative check of the sign
    chain kinematics -> friction -> force; measured: -0.34 rad at 10 ms, -1.35 at 35 ms)."""
    clearance, r_rotor, mass = 100e-6, 0.0125, 3.25
    s = ca.SX.sym("s", 5)    # x, z, x_dot, z_dot, swept angle in contact
    kin = contact_kinematics(s[0], s[1], s[2], s[3], clearance=clearance, speed=speed,
                             rotor_radius=r_rotor, race_speed=0.0,
                             race_radius=r_rotor + clearance)
    f_n = nl.ribbon_bearing_contact(kin.penetration, kin.penetration_rate, 3e6, 1e3, 6.1e7,
                                    610.0, 20e-6, 2e-9, 1e-7)
    mu = fr.regularised_coulomb(kin.sliding_velocity, 0.3, V_REF)
    fx, fz = contact_force_components(kin, f_n, fr.tangential_force(f_n, mu))
    in_contact = ca.sign(f_n)
    ode = ca.vertcat(s[2], s[3], fx / mass, fz / mass - G,
                     in_contact * kin.whirl_velocity / kin.distance)
    grid = np.linspace(0.01, 0.05, 9)
    F = ca.integrator("drop", "cvodes", {"x": s, "ode": ode}, 0.0, grid,
                      {"abstol": 1e-12, "reltol": 1e-8, "max_num_steps": 500000})
    swept = np.array(F(x0=[0, 0, 0, 0, 0])["xf"])[4]
    assert np.all(np.sign(swept) == -np.sign(speed))
    assert np.all(np.abs(swept) > 0.1)


def test_tangential_viscous_term_opposes_whirl():
    """Seed 3.2.2: the contact law's viscous tangential force counteracts the whirl: with
    mu = 0 and c_t = 50 N s/m the tangential force is -c_t w_rs (full contact gate)."""
    k = contact_kinematics(110e-6, 0.0, 0.0, 0.02, clearance=100e-6)   # at +x, moving up
    gate = float(nl.entry_step(k.penetration, 1e-7))
    f_t = float(fr.tangential_force(30.0, 0.0, k.whirl_velocity, 50.0, gate))
    assert k.whirl_velocity == pytest.approx(-0.02)    # t = (0, -1) at +x: upward = backward
    assert f_t == pytest.approx(-50.0 * k.whirl_velocity * gate)
    assert f_t * k.whirl_velocity < 0.0
    assert gate > 0.99
