"""TDB spin-up (seed eq. 2.53 - 2.69): equivalent inertia, resistance torque, speed equation.

Oracles: the closed-form solution of eq. 2.69 under a constant torque; rigid-body
kinematics of rolling without slipping solved independently; Palmgren's M_1 formula.
"""

import math

import casadi as ca
import numpy as np
import pytest

from onboard.codegen.tdb import friction as fr
from onboard.codegen.tdb import normal_laws as nl
from onboard.codegen.tdb import spin_up as su
from onboard.codegen.tdb.kinematics import contact_kinematics

# academic rig (Tables 4.4 - 4.6); Phi is not given by the seed: 1e-5 N m s (our default)
J_EQ, PHI, C_S, D_M = 1.4e-5, 1e-5, 8200.0, 45.5e-3
R_ROTOR, CLEARANCE = 12.5e-3, 100e-6
R_RACE = R_ROTOR + CLEARANCE


def test_spin_up_under_constant_friction_follows_eq_2_69():
    """Rotor at 1000 rad/s held on the race with a constant normal load N = 30 N
    (penetration fixed), race from rest, regularised Coulomb mu = 0.2 with v_ref = 1e-4 m/s,
    M_1 of the rig's deep-groove TDB. While the sliding velocity is large the friction force
    is the constant mu N, so Omega_tdb(t) = (T/Phi) (1 - exp(-Phi t / J)) with
    T = mu N R_ir - M_1 (eq. 2.69 solved). Tolerance 1e-3: the arctangent gives
    mu (1 - (2/pi) v_ref / v_s + ...), < 2e-4 for v_s > 0.5 m/s (the window compared)."""
    speed, load, mu = 1000.0, 30.0, 0.2
    k = 3e6
    penetration = load / k
    w = ca.SX.sym("w")
    kin = contact_kinematics(0.0, -(CLEARANCE + penetration), 0.0, 0.0, clearance=CLEARANCE,
                             speed=speed, rotor_radius=R_ROTOR, race_speed=w,
                             race_radius=R_RACE)
    f_n = nl.kelvin_voigt(kin.penetration, kin.penetration_rate, k, 0.0)
    f_t = fr.tangential_force(f_n, fr.regularised_coulomb(kin.sliding_velocity, mu, 1e-4))
    m1 = su.resistance_torque(f_n, C_S, D_M)
    rate = su.spin_acceleration(w, -f_t * R_RACE, m1, J_EQ, PHI, reference_speed=1.0)
    torque = mu * load * R_RACE - float(su.resistance_torque(load, C_S, D_M))
    sync = speed * R_ROTOR / R_RACE
    t_sync = J_EQ * sync / torque
    grid = np.linspace(0.02, 0.95, 40) * t_sync
    F = ca.integrator("spin", "cvodes", {"x": w, "ode": rate}, 0.0, grid,
                      {"abstol": 1e-10, "reltol": 1e-10})
    omega = np.array(F(x0=0.0)["xf"]).ravel()
    closed = np.array([float(su.spin_up_closed_form(t, torque, J_EQ, PHI)) for t in grid])
    window = (speed * R_ROTOR - omega * R_RACE) > 0.5
    assert window.sum() > 30
    np.testing.assert_allclose(omega[window], closed[window], rtol=1e-3)
    print(f"t_sync = {t_sync:.4f} s for N = {load} N, mu = {mu}")
    # once synchronous the race stays slightly below the rotor surface speed: the slip that
    # balances Phi Omega + M_1 (< 1 % of the speed)
    F_long = ca.integrator("spin", "cvodes", {"x": w, "ode": rate}, 0.0, 3 * t_sync,
                           {"abstol": 1e-10, "reltol": 1e-10})
    final = float(F_long(x0=0.0)["xf"])
    assert final < sync
    assert final == pytest.approx(sync, rel=1e-2)


def test_closed_form_solves_eq_2_69():
    """Independent check of the closed form itself: residual of J w' + Phi w = T."""
    t = ca.SX.sym("t")
    w = su.spin_up_closed_form(t, 0.07, J_EQ, PHI, initial_speed=50.0)
    residual = ca.Function("r", [t], [J_EQ * ca.jacobian(w, t) + PHI * w - 0.07, w])
    for time in (0.0, 0.1, 1.0, 5.0):
        r, value = residual(time)
        assert abs(float(r)) < 1e-15
    assert float(residual(0.0)[1]) == pytest.approx(50.0)
    assert float(su.spin_up_closed_form(2.0, 0.07, J_EQ, 0.0)) == pytest.approx(0.07 * 2 / J_EQ)


def _inertia_from_kinematics(m_ir, d_ir, r_ir, m_b, D, d_m, Z):
    """2 T / omega_ir^2 with the ball velocities solved from the two no-slip conditions:
    inner contact (radius d_m/2 - D/2): v_c - omega_b D/2 = omega_ir (d_m - D)/2;
    outer contact (fixed race): v_c + omega_b D/2 = 0."""
    omega_ir = 1.0
    A = np.array([[1.0, -D / 2], [1.0, D / 2]])
    v_c, omega_b = np.linalg.solve(A, [omega_ir * (d_m - D) / 2, 0.0])
    j_ir = 0.5 * m_ir * ((d_ir / 2) ** 2 + r_ir**2)
    j_b = 0.4 * m_b * (D / 2) ** 2
    energy = 0.5 * j_ir * omega_ir**2 + Z * (0.5 * m_b * v_c**2 + 0.5 * j_b * omega_b**2)
    return 2 * energy / omega_ir**2


def test_equivalent_inertia_against_rolling_kinematics():
    """Eq. 2.62 as implemented (corrected J_c and ball spin) equals the kinetic energy of
    the independently solved rolling kinematics (1e-12). The seed's printed eq. 2.58-2.59
    over-estimate the ball terms; we report by how much for the rig's bearing."""
    D, d_m, Z = 4.7e-3, 45.5e-3, 23
    m_b = 3200.0 * math.pi / 6 * D**3           # Si3N4 balls, 3200 kg/m^3
    m_ir, d_ir, r_ir = 0.03, d_m - D, 0.0126    # an inner ring of 30 g (not given by the seed)
    ours = su.equivalent_inertia(m_ir, d_ir, r_ir, m_b, D, d_m, Z)
    assert ours == pytest.approx(_inertia_from_kinematics(m_ir, d_ir, r_ir, m_b, D, d_m, Z),
                                 rel=1e-12)
    seed = su.equivalent_inertia(m_ir, d_ir, r_ir, m_b, D, d_m, Z, seed_kinematics=True)
    j_ir = 0.5 * m_ir * ((d_ir / 2) ** 2 + r_ir**2)
    ratio = (seed - j_ir) / (ours - j_ir)
    print(f"ball contribution: ours {ours - j_ir:.3e}, seed as printed {seed - j_ir:.3e} "
          f"kg m^2 (x{ratio:.2f}); J_eq ours {ours:.3e}")
    assert ratio > 2.0


def test_resistance_torque_and_its_sign():
    """M_1 = z (F/C_s)^y F d_m (eq. 2.63 - 2.66, z = 0.0005, y = 0.55), and it opposes the
    rotation: a loaded race coasting without drive decelerates to rest and does not spin
    backwards (|Omega| stays below the smoothing speed 1 rad/s after stopping)."""
    load = 370.0
    assert float(su.resistance_torque(load, C_S, D_M)) == pytest.approx(
        0.0005 * (load / C_S) ** 0.55 * load * D_M, rel=1e-14)
    assert float(su.resistance_torque(-5.0, C_S, D_M)) == 0.0
    w = ca.SX.sym("w")
    rate = su.spin_acceleration(w, 0.0, su.resistance_torque(load, C_S, D_M), J_EQ, PHI)
    for start in (300.0, -300.0):
        F = ca.integrator("coast", "cvodes", {"x": w, "ode": rate}, 0.0,
                          np.linspace(0.01, 2.0, 50), {"abstol": 1e-10, "reltol": 1e-8})
        omega = np.array(F(x0=start)["xf"]).ravel()
        assert np.all(omega * np.sign(start) > -1e-9)
        assert abs(omega[-1]) < 1.0


def test_resistance_torque_derivative_finite_near_zero_load():
    """d M_1/dF by CasADi AD is finite at F = 0 (out of contact: 0, the true one-sided
    derivative) and equals central finite differences of the printed form
    z (F/C_s)^y F d_m just above 0. Closed form of the derivative: (1 + y) z (F/C_s)^y d_m.
    Tolerance: central differences with step h = F/1000 have relative truncation error
    ~ (y (y - 1)/6) (h/F)^2 ~ 1e-8 here; 1e-6 leaves room for rounding."""
    f = ca.SX.sym("f")
    grad = ca.Function("g", [f], [ca.jacobian(su.resistance_torque(f, C_S, D_M), f)])
    assert np.isfinite(float(grad(0.0))) and float(grad(0.0)) == 0.0
    assert np.isfinite(float(grad(-3.0))) and float(grad(-3.0)) == 0.0

    def printed(load):
        return 0.0005 * (load / C_S) ** 0.55 * load * D_M

    for load in (1e-6, 1e-3, 0.1, 10.0):
        h = load / 1000.0
        finite_difference = (printed(load + h) - printed(load - h)) / (2 * h)
        closed = 1.55 * 0.0005 * (load / C_S) ** 0.55 * D_M
        assert float(grad(load)) == pytest.approx(finite_difference, rel=1e-6)
        assert float(grad(load)) == pytest.approx(closed, rel=1e-12)
