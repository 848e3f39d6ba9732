"""codegen.controller: augmented PID as python-control transfer function, minimal state
space, and the symbolic (CasADi) cascaded realisation.

Oracles: python-control's frequency response of the transfer function (for the symbolic
realisation, 1e-9 relative at random parameters), the controller formula written out in
complex arithmetic in this file (for the transfer function), and a hand-computed PD case for
the equivalent stiffness and damping k = Re(-k_i C) - k_x, c = Im(-k_i C) / w.
"""

import dataclasses
import math
from pathlib import Path

import casadi
import control
import numpy as np
import pytest

from onboard.codegen import amb
from onboard.codegen.controller import (canonical_state_space, controller_parameters,
                                equivalent_stiffness_damping, state_space,
                                symbolic_state_space, transfer_function)
from onboard.codegen.model import load_model
from onboard.codegen.model.schema import Controller, Filter

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "models"
TWO_PI = 2 * math.pi


def all_kinds_controller(rng=None) -> Controller:
    """A controller with one filter of each kind; random values when rng is given."""
    u = (lambda lo, hi: float(np.exp(rng.uniform(np.log(lo), np.log(hi))))) if rng else \
        (lambda lo, hi: math.sqrt(lo * hi))
    return Controller(
        name="c", proportional_gain=u(1e3, 2e4), integral_gain=u(1e3, 1e6),
        derivative_gain=u(0.5, 20.0), derivative_filter_frequency=u(300.0, 3000.0),
        filters=(
            Filter("low_pass", order=1, frequency=u(1e3, 5e3)),
            Filter("low_pass", order=2, frequency=u(1e3, 5e3), damping_ratio=u(0.3, 1.0)),
            Filter("first_order_lag", zero_frequency=u(50.0, 500.0), pole_frequency=u(50.0, 500.0)),
            Filter("lead_lag", zero_frequency=u(100.0, 800.0), pole_frequency=u(100.0, 800.0),
                   zero_damping=u(0.1, 1.0), pole_damping=u(0.1, 1.0)),
            Filter("notch", frequency=u(200.0, 2000.0), damping_ratio=u(0.05, 0.5),
                   depth_damping=u(1e-3, 0.05)),
            Filter("transfer_function", numerator=(1.0 / u(500.0, 5000.0), 1.0),
                   denominator=(1.0 / u(500.0, 5000.0), 1.0)),
        ))


def formula(controller: Controller, s: complex) -> complex:
    """C(s) written directly from the docstrings of schema.Filter and schema.Controller."""
    wd = TWO_PI * controller.derivative_filter_frequency
    value = (controller.proportional_gain + controller.integral_gain / s
             + controller.derivative_gain * s / (1 + s / wd))
    for f in controller.filters:
        if f.kind == "low_pass":
            w = TWO_PI * f.frequency
            value *= 1 / (1 + s / w) if f.order == 1 else w**2 / (s**2 + 2 * f.damping_ratio * w * s + w**2)
        elif f.kind == "first_order_lag":
            value *= (1 + s / (TWO_PI * f.zero_frequency)) / (1 + s / (TWO_PI * f.pole_frequency))
        elif f.kind == "lead_lag":
            wz, wp = TWO_PI * f.zero_frequency, TWO_PI * f.pole_frequency
            value *= ((s**2 / wz**2 + 2 * f.zero_damping * s / wz + 1)
                      / (s**2 / wp**2 + 2 * f.pole_damping * s / wp + 1))
        elif f.kind == "notch":
            w = TWO_PI * f.frequency
            value *= (s**2 + 2 * f.depth_damping * w * s + w**2) / (s**2 + 2 * f.damping_ratio * w * s + w**2)
        else:
            value *= np.polyval(f.numerator, s) / np.polyval(f.denominator, s)
    return value


OMEGA = TWO_PI * np.logspace(-1, 4, 41)   # 0.1 Hz .. 10 kHz


def test_transfer_function_matches_the_written_formula():
    controller = all_kinds_controller()
    response = np.asarray(transfer_function(controller)(1j * OMEGA)).ravel()
    expected = np.array([formula(controller, 1j * w) for w in OMEGA])
    np.testing.assert_allclose(response, expected, rtol=1e-9)


@pytest.mark.parametrize("seed", range(5))
def test_symbolic_realisation_matches_python_control_at_random_parameters(seed):
    rng = np.random.default_rng(seed)
    template = all_kinds_controller()
    names = [name for name, _, _ in controller_parameters(template)]
    symbols = {name: casadi.SX.sym(name.replace(".", "_")) for name in names}
    ss = symbolic_state_space(template, symbols)
    assert ss.order == 2 + 1 + 2 + 1 + 2 + 2 + 1
    matrices = casadi.Function("m", list(symbols.values()), [ss.A, ss.B, ss.C, ss.D])
    drawn = all_kinds_controller(rng)
    values = dict((name, value) for name, value, _ in controller_parameters(drawn))
    a, b, c, d = (np.asarray(m) for m in matrices(*[values[n] for n in names]))
    got = np.array([(c @ np.linalg.solve(1j * w * np.eye(a.shape[0]) - a, b) + d)[0, 0] for w in OMEGA])
    expected = np.asarray(transfer_function(drawn)(1j * OMEGA)).ravel()
    # 1e-9 relative: both are exact realisations; the solve's conditioning costs a few digits
    np.testing.assert_allclose(got, expected, rtol=1e-9)


def test_minimal_state_space_of_the_benchmark_controller():
    model = load_model(EXAMPLES / "benchmark_amb_rotor.toml")
    controller = model.controllers["augmented_pid"]
    a, b, c, d = state_space(controller)
    assert a.shape == (6, 6)            # PID 2 + lead-lag 2 + low-pass 2
    got = np.array([(c @ np.linalg.solve(1j * w * np.eye(6) - a, b) + d)[0, 0] for w in OMEGA])
    np.testing.assert_allclose(got, [formula(controller, 1j * w) for w in OMEGA], rtol=1e-8)
    no_integral = dataclasses.replace(controller, integral_gain=0.0)
    assert state_space(no_integral)[0].shape == (5, 5)   # the integrator cancels


def test_equivalent_stiffness_and_damping_of_a_hand_pd():
    kp, kd, fd = 5000.0, 4.0, 2000.0
    controller = Controller("pd", proportional_gain=kp, integral_gain=0.0, derivative_gain=kd,
                            derivative_filter_frequency=fd)
    k_i, k_x = -104.8, 2.18e5
    omega = TWO_PI * np.array([10.0, 100.0, 1000.0])
    k, c = equivalent_stiffness_damping(controller, k_i, k_x, omega)
    # by hand: K_D j w / (1 + j w / w_d) = K_D (w^2 / w_d + j w) / (1 + (w / w_d)^2)
    wd = TWO_PI * fd
    r = 1 + (omega / wd) ** 2
    np.testing.assert_allclose(k, -k_i * (kp + kd * omega**2 / wd / r) - k_x, rtol=1e-12)
    np.testing.assert_allclose(c, -k_i * kd / r, rtol=1e-12)
    # an ideal amplifier changes nothing far below its bandwidth (phase lag w tau ~ 5e-6)
    k2, c2 = equivalent_stiffness_damping(controller, k_i, k_x, omega[:1], amplifier_bandwidth=2e6)
    assert k2[0] == pytest.approx(k[0], rel=1e-5) and c2[0] == pytest.approx(c[0], rel=1e-4)


def test_canonical_states_are_scaled_to_the_input():
    # a 3 kHz second-order low-pass: unscaled companion states at DC would be u / w^2 = 3e-9 u
    w = TWO_PI * 3000.0
    ss = canonical_state_space([w * w], [1.0, 1.4 * w, w * w])
    a, b = np.asarray(ss.A), np.asarray(ss.B)
    steady = -np.linalg.solve(a, b).ravel()    # states for a unit DC input
    # w0 = max(|a_1|, |a_2|^(1/2)) = 1.4 w here, so the first state is 1.96 u: order one
    assert 0.1 < np.max(np.abs(steady)) < 10.0


def test_benchmark_controller_stabilises_a_rigid_mass_on_one_line():
    """Oracle: eigenvalues of the closed loop of half the rotor mass on one action line
    (m x'' = k_x x + k_i i, amplifier 2 kHz, controller) all in the left half plane, and the
    rigid-mode damping ratio from the equivalent damping is sensible."""
    model = load_model(EXAMPLES / "benchmark_amb_rotor.toml")
    magnet, bias = model.ambs[0].electromagnet, model.ambs[0].bias_current
    k_i, k_x = amb.current_stiffness(magnet, bias), amb.negative_stiffness(magnet, bias)
    controller = model.controllers["augmented_pid"]
    mass = 6.5 / 2
    plant = control.tf([k_i], [mass, 0.0, -k_x])                 # current -> displacement
    amplifier = control.tf([1.0], [1.0 / (TWO_PI * model.ambs[0].amplifier_bandwidth), 1.0])
    # the controller's convention is i = +C x (k_i < 0 makes it restoring): positive feedback
    loop = control.feedback(plant * amplifier, transfer_function(controller), sign=+1)
    poles = loop.poles()
    assert np.all(poles.real < 0), poles
    open_loop_wrong_sign = control.feedback(plant * amplifier, transfer_function(controller), sign=-1)
    assert np.any(open_loop_wrong_sign.poles().real > 0)     # the sign matters


def _closed_loop_line(controller, k_i, k_x, mass, bandwidth):
    """State matrix of one mass on one linear action line: states (x, x_dot, controller
    states, amplifier current), m x'' = k_x x + k_i i + f, i' = 2 pi f_b (i_req - i),
    i_req = C xc + D x (the symbolic realisation evaluated at the model values)."""
    ss = symbolic_state_space(controller)
    a, b, c, d = (np.asarray(casadi.DM(m)) for m in (ss.A, ss.B, ss.C, ss.D))
    n = a.shape[0]
    w_b = TWO_PI * bandwidth
    size = 3 + n
    big = np.zeros((size, size))
    big[0, 1] = 1.0
    big[1, 0] = k_x / mass
    big[1, 2 + n] = k_i / mass
    big[2:2 + n, 0] = b[:, 0]
    big[2:2 + n, 2:2 + n] = a
    big[2 + n, 0] = w_b * d[0, 0]
    big[2 + n, 2:2 + n] = w_b * c[0, :]
    big[2 + n, 2 + n] = -w_b
    force_input = np.zeros(size)
    force_input[1] = 1.0 / mass
    return big, force_input


@pytest.mark.parametrize("frequency", [20.0, 60.0, 150.0])
def test_time_response_matches_equivalent_stiffness_and_damping(frequency):
    """A harmonic force on a mass held by one linear action line with the benchmark's
    augmented PID and 2 kHz amplifier, solved in the time domain from rest: the line and a
    sine generator (s' = w c, c' = -w s) form one autonomous linear system whose exact
    solution is expm(M t) y0 (scipy.linalg.expm). After 40 time constants of the slowest
    closed-loop pole the amplitude, fitted over the last five periods, equals
    F / |k(w) - m w^2 + j w c(w)| with k, c from the transfer function. The issue asks for
    1 %; the tolerance here is 1e-8 because the transient left is exp(-40) = 4e-18 and expm is
    accurate to ~1e-12 (measured: 1e-13), so any mismatch is a sign or realisation error."""
    from scipy.linalg import expm

    model = load_model(EXAMPLES / "benchmark_amb_rotor.toml")
    line_amb = model.ambs[0]
    k_i = amb.current_stiffness(line_amb.electromagnet, line_amb.bias_current)
    k_x = amb.negative_stiffness(line_amb.electromagnet, line_amb.bias_current)
    controller = model.controllers["augmented_pid"]
    mass, force = 3.25, 10.0
    big, force_input = _closed_loop_line(controller, k_i, k_x, mass, line_amb.amplifier_bandwidth)
    eigenvalues = np.linalg.eigvals(big)
    assert np.all(eigenvalues.real < 0)
    slowest = np.min(np.abs(eigenvalues.real))
    w = TWO_PI * frequency
    n = big.shape[0]
    augmented = np.zeros((n + 2, n + 2))
    augmented[:n, :n] = big
    augmented[:n, n] = force_input * force          # forcing F sin(w t), sin is state n
    augmented[n, n + 1] = w
    augmented[n + 1, n] = -w
    start = np.zeros(n + 2)
    start[n + 1] = 1.0                               # sin(0) = 0, cos(0) = 1
    t_end = 40.0 / slowest + 10.0 / frequency
    times = np.linspace(t_end - 5.0 / frequency, t_end, 401)
    state = expm(augmented * times[0]) @ start
    step = expm(augmented * (times[1] - times[0]))
    x = []
    for _ in times:
        x.append(state[0])
        state = step @ state
    basis = np.column_stack([np.sin(w * times), np.cos(w * times)])
    (s_part, c_part), *_ = np.linalg.lstsq(basis, np.array(x), rcond=None)
    simulated = math.hypot(s_part, c_part)
    k, c = equivalent_stiffness_damping(controller, k_i, k_x, np.array([w]),
                                        amplifier_bandwidth=line_amb.amplifier_bandwidth)
    predicted = force / abs(k[0] - mass * w**2 + 1j * w * c[0])
    assert simulated == pytest.approx(predicted, rel=1e-8)
    # the sign matters: with f = -k_x x (the peer's sign error) the prediction is off by > 1 %
    wrong = force / abs(k[0] + 2 * k_x - mass * w**2 + 1j * w * c[0])
    assert abs(simulated / wrong - 1) > 1e-2


def test_symbolic_realisation_accepts_mx_symbols():
    controller = all_kinds_controller()
    names = [name for name, _, _ in controller_parameters(controller)]
    symbols = {name: casadi.MX.sym(name) for name in names}
    ss = symbolic_state_space(controller, symbols)
    f = casadi.Function("f", list(symbols.values()), [ss.A, ss.B, ss.C, ss.D])
    numeric = symbolic_state_space(controller)
    values = [value for _, value, _ in controller_parameters(controller)]
    for got, want in zip(f(*values), (numeric.A, numeric.B, numeric.C, numeric.D)):
        np.testing.assert_allclose(np.asarray(got), np.asarray(want), rtol=1e-13, atol=1e-300)
