"""codegen.amb: magnetic force laws, sign of the negative stiffness, amplifier, saturation,
linearity deviation, shutdown and Pade delay.

Oracles: seed Table 4.3 (k_i = -104.8 N/A, k_x = 2.18e5 N/m from Table 4.2), an independent
reluctance/Maxwell-stress derivation written out in this file, finite differences, the
exponential step response of a first-order system, python-control's own Pade approximant.
"""

import math

import casadi
import control
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from onboard.codegen import amb
from onboard.codegen.model.schema import Electromagnet

MU0 = 4e-7 * math.pi
TABLE_4_2 = Electromagnet(pole_angle=math.pi / 8, pole_area=233e-6, turns=138,
                          air_gap=0.432e-3, relative_permeability=5000.0,
                          iron_path_length=0.114)
BIAS = 1.0  # A, seed 4.1.2


def test_stiffnesses_match_seed_table_4_3():
    # 0.5 %: Table 4.3 prints 4 significant figures for k_i and 3 for k_x
    assert amb.current_stiffness(TABLE_4_2, BIAS) == pytest.approx(-104.8, rel=5e-3)
    assert amb.negative_stiffness(TABLE_4_2, BIAS) == pytest.approx(2.18e5, rel=5e-3)


def maxwell_force(upper_current, lower_current, x):
    """Independent derivation: each magnet's circuit has reluctance
    (L / mu_r + 2 g) / (mu0 S) with g = g0 -+ x cos(alpha) (the gap of a pole at angle alpha
    closes by x cos alpha), flux density B = mu0 2 N i / (L / mu_r + 2 g), force on the rotor
    from the two poles 2 (B^2 / (2 mu0)) S along each pole axis, cos(alpha) of it along the
    action line; the upper magnet pulls along +e, the lower along -e."""
    e = TABLE_4_2
    ca = math.cos(e.pole_angle)

    def attraction(current, gap):
        flux_density = MU0 * 2 * e.turns * current / (e.iron_path_length / e.relative_permeability + 2 * gap)
        return 2 * flux_density**2 / (2 * MU0) * e.pole_area * ca

    return attraction(upper_current, e.air_gap - x * ca) - attraction(lower_current, e.air_gap + x * ca)


@pytest.mark.parametrize("control_current, x", [(0.0, 0.0), (0.3, 0.0), (0.0, 50e-6),
                                                 (-0.7, -120e-6), (1.5, 200e-6)])
def test_nonlinear_force_equals_independent_maxwell_derivation(control_current, x):
    expected = maxwell_force(BIAS - control_current, BIAS + control_current, x)
    got = amb.nonlinear_force(TABLE_4_2, BIAS, control_current, x)
    assert got == pytest.approx(expected, rel=1e-12, abs=1e-12)  # same arithmetic, rounding only


def test_stiffnesses_are_the_derivatives_of_the_nonlinear_law():
    h_i, h_x = 1e-6, 1e-9  # central differences: truncation ~ h^2, far below 1e-6 relative
    f = lambda i, x: amb.nonlinear_force(TABLE_4_2, BIAS, i, x)  # noqa: E731
    k_i = (f(h_i, 0.0) - f(-h_i, 0.0)) / (2 * h_i)
    k_x = (f(0.0, h_x) - f(0.0, -h_x)) / (2 * h_x)
    assert k_i == pytest.approx(amb.current_stiffness(TABLE_4_2, BIAS), rel=1e-6)
    assert k_x == pytest.approx(amb.negative_stiffness(TABLE_4_2, BIAS), rel=1e-6)
    # static current I_W: d f / d x at i_c = I_W gives eq. 2.20 with I0^2 + I_W^2
    i_w = 0.4
    k_x_w = (f(i_w, h_x) - f(i_w, -h_x)) / (2 * h_x)
    assert k_x_w == pytest.approx(amb.negative_stiffness(TABLE_4_2, BIAS, i_w), rel=1e-6)


def test_sign_negative_stiffness_pulls_towards_the_closer_magnet():
    # rotor moved towards the upper (+e) magnet, no control current: pulled further (+e)
    assert amb.nonlinear_force(TABLE_4_2, BIAS, 0.0, 50e-6) > 0
    assert amb.nonlinear_force(TABLE_4_2, BIAS, 0.0, -50e-6) < 0
    assert amb.negative_stiffness(TABLE_4_2, BIAS) > 0
    # positive control current weakens the upper magnet: force along -e
    assert amb.nonlinear_force(TABLE_4_2, BIAS, 0.2, 0.0) < 0
    assert amb.current_stiffness(TABLE_4_2, BIAS) < 0
    # a positive proportional gain K_P > k_x / |k_i| restores: f = (k_i K_P + k_x) x < 0
    k_i, k_x = amb.current_stiffness(TABLE_4_2, BIAS), amb.negative_stiffness(TABLE_4_2, BIAS)
    kp = 2.0 * k_x / abs(k_i)
    assert amb.nonlinear_force(TABLE_4_2, BIAS, kp * 10e-6, 10e-6) < 0
    assert amb.linear_force(k_i, k_x, kp * 10e-6, 10e-6) < 0


def test_linear_law_is_the_first_order_of_the_nonlinear_law():
    k_i, k_x = amb.current_stiffness(TABLE_4_2, BIAS), amb.negative_stiffness(TABLE_4_2, BIAS)
    direction = (0.3, 40e-6)
    errors = []
    for h in (1.0, 0.5, 0.25):
        i, x = h * direction[0], h * direction[1]
        errors.append(abs(amb.nonlinear_force(TABLE_4_2, BIAS, i, x) - amb.linear_force(k_i, k_x, i, x)))
    # eq. 2.17 is odd in (i_c, x) jointly (swapping the magnets), so the even Taylor terms
    # vanish and the remainder of the linear law is third order: halving h divides it by ~8;
    # the band [7, 9] allows the fifth-order terms at these amplitudes. A wrong k_i or k_x
    # would leave a first-order remainder (ratio 2).
    assert amb.nonlinear_force(TABLE_4_2, BIAS, -0.3, -40e-6) == pytest.approx(
        -amb.nonlinear_force(TABLE_4_2, BIAS, 0.3, 40e-6), rel=1e-12)
    assert 7.0 < errors[0] / errors[1] < 9.0
    assert 7.0 < errors[1] / errors[2] < 9.0


def test_force_laws_work_on_casadi_symbols():
    i, x, bias = casadi.SX.sym("i"), casadi.SX.sym("x"), casadi.SX.sym("I0")
    f = casadi.Function("f", [i, x, bias], [amb.nonlinear_force(TABLE_4_2, bias, i, x)])
    assert float(f(0.4, 80e-6, 1.2)) == pytest.approx(
        amb.nonlinear_force(TABLE_4_2, 1.2, 0.4, 80e-6), rel=1e-14)
    mx = casadi.MX.sym("x")
    g = casadi.Function("g", [mx], [amb.linear_force(-100.0, 2e5, 0.1, mx)])
    assert float(g(1e-5)) == pytest.approx(-10.0 + 2.0, rel=1e-14)


def test_linearity_deviation_figure_2_10():
    assert amb.linearity_deviation(TABLE_4_2, BIAS, 0.0, 0.0) == 0.0
    # small amplitudes: the two laws agree within 1 %
    assert abs(amb.linearity_deviation(TABLE_4_2, BIAS, 0.01, 1e-6)) < 0.01
    # large displacement towards a pole: beyond the 10 % limit (seed 2.2.1)
    assert abs(amb.linearity_deviation(TABLE_4_2, BIAS, 0.0, 250e-6)) > amb.LINEARITY_LIMIT
    # pure displacement: deviation = k_x x / f_nl - 1, checked against the Maxwell oracle
    x = 100e-6
    expected = amb.negative_stiffness(TABLE_4_2, BIAS) * x / maxwell_force(BIAS, BIAS, x) - 1.0
    assert amb.linearity_deviation(TABLE_4_2, BIAS, 0.0, x) == pytest.approx(expected, rel=1e-10)
    deviation, linear = amb.linearity_map(TABLE_4_2, BIAS, np.linspace(-100e-6, 100e-6, 21),
                                          np.linspace(-1, 1, 11))
    assert deviation.shape == (11, 21) and linear.dtype == bool
    assert linear[5, 10]                      # origin is linear
    assert not linear.all()                   # the corners of +-1 A, +-100 um are not


def test_amplifier_step_response_time_constant():
    bandwidth = 2000.0  # Hz, seed Table 2.1
    tau = 1.0 / (2 * math.pi * bandwidth)
    assert amb.amplifier_time_constant(bandwidth) == pytest.approx(tau, rel=1e-15)
    sol = solve_ivp(lambda t, i: [amb.amplifier_rate(i[0], 1.0, bandwidth)], (0, 10 * tau), [0.0],
                    rtol=1e-11, atol=1e-13, dense_output=True)
    times = np.linspace(0, 5 * tau, 2001)
    response = sol.sol(times)[0]
    # 63.2 % point: linear interpolation on a grid of tau/400 -> error below 1e-4 tau
    t63 = np.interp(1 - math.exp(-1), response, times)
    assert t63 == pytest.approx(tau, rel=1e-3)
    assert np.max(np.abs(response - (1 - np.exp(-times / tau)))) < 1e-8


def test_coil_saturation_hard_and_smooth():
    upper, lower = amb.coil_currents(1.0, 2.5, 0.0, 3.0)
    assert (float(upper), float(lower)) == (0.0, 3.0)
    upper, lower = amb.coil_currents(1.0, 0.5, 0.0, 3.0)
    assert (float(upper), float(lower)) == (0.5, 1.5)
    width = 1e-3
    values = np.linspace(-2, 5, 701)
    smooth = amb.smooth_clip(values, 0.0, 3.0, width)
    hard = np.clip(values, 0.0, 3.0)
    assert np.max(np.abs(smooth - hard)) <= width * math.log(2) * 1.000001  # bound of softplus
    v = casadi.SX.sym("v")
    d = casadi.Function("d", [v], [casadi.jacobian(amb.smooth_clip(v, 0.0, 3.0, width), v)])
    assert float(d(1.5)) == pytest.approx(1.0, abs=1e-12)
    assert float(d(-1.0)) == pytest.approx(0.0, abs=1e-12)
    assert 0.0 < float(d(0.0)) < 1.0           # continuous slope across the corner
    assert float(d(0.0)) == pytest.approx(0.5, rel=1e-12)


def test_shutdown_factor():
    assert amb.shutdown_factor(0.5, 1.0) == 1.0
    assert amb.shutdown_factor(1.5, 1.0) == 0.0
    assert amb.shutdown_factor(1.0 + 0.01, 1.0, 0.01) == pytest.approx(math.exp(-1), rel=1e-12)
    t, t_off, tau = casadi.SX.sym("t"), casadi.SX.sym("t_off"), casadi.SX.sym("tau")
    f = casadi.Function("f", [t, t_off, tau], [amb.shutdown_factor(t, t_off, tau)])
    assert float(f(0.9, 1.0, 0.02)) == 1.0
    assert float(f(1.04, 1.0, 0.02)) == pytest.approx(math.exp(-2), rel=1e-12)
    g = casadi.Function("g", [t, t_off], [amb.shutdown_factor(t, t_off)])
    assert float(g(2.0, 1.0)) == 0.0 and float(g(0.0, 1.0)) == 1.0


@pytest.mark.parametrize("order", [1, 2, 3, 4])
def test_pade_delay_matches_python_control(order):
    delay = 1e-4
    num, den = amb.pade_coefficients(delay, order)
    ref_num, ref_den = control.pade(delay, order)
    scale = ref_den[0]
    np.testing.assert_allclose(num, np.asarray(ref_num) / scale, rtol=1e-10)
    np.testing.assert_allclose(den, np.asarray(ref_den) / scale, rtol=1e-10)
    ss = amb.pade_state_space(delay, order)
    omega = np.array([100.0, 1000.0, 3000.0])
    response = ss.frequency_response(omega)
    np.testing.assert_allclose(np.abs(response), 1.0, rtol=1e-10)   # all-pass
    # phase error of the [n/n] approximant is O((w T)^(2n+1)); at w T = 0.01 < 1e-6 rad
    assert abs(np.angle(response[0]) + omega[0] * delay) < 1e-6


def test_pade_delay_symbolic():
    delay = casadi.SX.sym("T")
    ss = amb.pade_state_space(delay, 2)
    f = casadi.Function("f", [delay], [ss.A, ss.B, ss.C, ss.D])
    numeric = amb.pade_state_space(2e-4, 2)
    for got, want in zip(f(2e-4), (numeric.A, numeric.B, numeric.C, numeric.D)):
        np.testing.assert_allclose(np.asarray(got), np.asarray(want), rtol=1e-12, atol=1e-12)


def test_uncontrolled_rotor_diverges_at_the_rate_set_by_k_x():
    """A mass m on one action line, bias current on, no control: m x'' = f_nl(0, x). In the
    linear range x = x0 cosh(lambda t), lambda = sqrt(k_x / m). The slope of log x after the
    decaying exponential has died out (t > 5 / lambda) gives lambda; 2 % is the issue's
    tolerance, the measured error is set by the nonlinearity at the end amplitude (5 um of a
    432 um gap: ~(x / g0)^2 ~ 1e-4) and the integration tolerance (1e-10)."""
    mass = 3.25
    rate = math.sqrt(amb.negative_stiffness(TABLE_4_2, BIAS) / mass)
    sol = solve_ivp(lambda t, y: [y[1], amb.nonlinear_force(TABLE_4_2, BIAS, 0.0, y[0]) / mass],
                    (0.0, 12.0 / rate), [1e-9, 0.0], rtol=1e-10, atol=1e-16, dense_output=True)
    times = np.linspace(6.0 / rate, 12.0 / rate, 200)
    slope = np.polyfit(times, np.log(sol.sol(times)[0]), 1)[0]
    assert slope == pytest.approx(rate, rel=2e-2)
    assert slope == pytest.approx(rate, rel=1e-3)   # what this model actually achieves
    assert sol.sol(times[-1])[0] > 0                 # it runs away towards the +e magnet
