"""The feedforward's housing accelerometer ([controllers.NAME.accelerometer],
codegen.accelerometer) against closed forms.

Every response is taken from the *built* system (codegen.rhs.build_system): the sensor
states of one action line obey x_s' = A x_s + B a_e, the feedforward reads
a_m = C x_s + D a_e (+ bias + noise); A, B, C, D are the exact derivatives of the compiled
right-hand side and outputs (CasADi jacobians, the system is affine in them), a_e the housing
acceleration along the line under a sine base motion along z0 (a_e = a0 cos beta at the
crest). The oracles are written here from textbook formulas, not from the module:

* Butterworth in factored form (N = 1..4; e.g. Oppenheim & Schafer, Table of normalised
  Butterworth polynomials): B_1 = s + 1, B_2 = s^2 + sqrt2 s + 1, B_3 = (s + 1)(s^2 + s + 1),
  B_4 = (s^2 + 2 sin(pi/8) s + 1)(s^2 + 2 cos(pi/8) s + 1); |H|^2 = 1 / (1 + (w/w_c)^(2N));
* [n/n] Pade of exp(-x) written out (Baker, Essentials of Pade approximants): [1/1] =
  (1 - x/2)/(1 + x/2), [2/2] = (1 - x/2 + x^2/12)/(1 + x/2 + x^2/12), [3/3] = (1 - x/2 +
  x^2/10 - x^3/120)/(...); error exp(-x) - [n/n] ~ (n!)^2 / ((2n)! (2n+1)!) x^(2n+1);
* the ramp response of the 2nd-order Butterworth, y(t) = r (t - sqrt2/w_c + sqrt2/w_c
  exp(-w_c t/sqrt2) cos(w_c t/sqrt2)) (zeta = 1/sqrt2), delayed by T.
"""

import math
import tomllib
from pathlib import Path

import casadi
import numpy as np
import pytest
from scipy import integrate, signal

from onboard.codegen import amb
from onboard.codegen import accelerometer as acc
from onboard.codegen.base_motion import BaseMotion, Sine
from onboard.codegen.model.load import model_from_dict
from onboard.codegen.rhs import build_system
from onboard.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
MODELS = ROOT / "examples" / "models"
RIG = ROOT / "examples" / "academic_rig" / "model.toml"
DIAMETER, LENGTH, DENSITY = 0.032, 0.645, 7850.0
LINE, ANGLE = "DE.DE_45", math.radians(45.0)   # the first action line of both models


# ---- textbook closed forms ----------------------------------------------------------------

def butterworth(frequency, bandwidth, order):
    """H_B(jw) from the factored normalised polynomials (module docstring)."""
    s = 1j * np.asarray(frequency, float) / bandwidth
    polynomial = {1: s + 1, 2: s**2 + math.sqrt(2) * s + 1, 3: (s + 1) * (s**2 + s + 1),
                  4: (s**2 + 2 * math.sin(math.pi / 8) * s + 1)
                  * (s**2 + 2 * math.cos(math.pi / 8) * s + 1)}[order]
    return 1.0 / polynomial


PADE_DENOMINATOR = {1: [1, 1 / 2], 2: [1, 1 / 2, 1 / 12], 3: [1, 1 / 2, 1 / 10, 1 / 120]}


def pade(frequency, delay, order):
    """[n/n](jw T) = D(-jwT) / D(jwT) with the written-out coefficients (ascending)."""
    x = 1j * 2 * math.pi * np.asarray(frequency, float) * delay
    d = sum(c * x**k for k, c in enumerate(PADE_DENOMINATOR[order]))
    n = sum(c * (-x) ** k for k, c in enumerate(PADE_DENOMINATOR[order]))
    return n / d


# ---- models and the sensor block of the built system ----------------------------------------

def benchmark_data(gain, sensor=None):
    """The rigid symmetric rotor of tests/test_feedforward.py (benchmark AMBs and controller
    on a stiffened uniform shaft, gravity off, linear law), with an accelerometer table."""
    from test_feedforward import rigid_symmetric_data
    data = rigid_symmetric_data(gain)
    if sensor is not None:
        data["controllers"]["augmented_pid"]["accelerometer"] = dict(sensor)
    return data


def build(data, frequency=20.0, **options):
    motion = BaseMotion((Sine("shake", "z0", 1.0, frequency),))
    return build_system(model_from_dict(data), base_motion=motion, **options)


class Linear:
    """Jacobians of the built rhs and outputs at x = 0, t = crest of the unit sine:
    x' = A x + b a0, y = C x + d a0; a_e = (a_x sin beta + a_z cos beta) a0 on a line at beta,
    (a_x, a_z) per unit amplitude from the built 'base_acceleration' output (-1 along z at
    the crest: the sine's amplitude is its acceleration's peak, codegen.base_motion.Sine)."""

    def __init__(self, system, frequency=20.0, parameters=None):
        self.system = system
        self.p = np.asarray(system.parameter_vector(parameters or {}), float)
        n, crest = system.nx, 0.25 / frequency
        x = casadi.SX.sym("x", n)
        amplitude = casadi.SX.sym("a0")
        index = system.parameter_index("shake.amplitude")
        p = casadi.vertcat(*[amplitude if i == index else float(v) for i, v in enumerate(self.p)])
        u = casadi.DM(system.nu, 1)
        rhs = system.rhs(crest, x, u, p)
        out = system.outputs(crest, x, u, p)
        zero = [np.zeros(n), 0.0]
        self.A = self._eval(casadi.jacobian(rhs, x), x, amplitude, zero)
        self.b = self._eval(casadi.jacobian(rhs, amplitude), x, amplitude, zero).ravel()
        self.names = [o.name for o in system.output_layout]
        self._out, self._x, self._a = out, x, amplitude

    @staticmethod
    def _eval(expression, x, amplitude, point):
        return np.array(casadi.Function("f", [x, amplitude], [expression])(*point))

    def output_rows(self, name):
        """(C, d) of output ``name`` (all its entries)."""
        value = self._out[self.names.index(name)]
        zero = [np.zeros(self.system.nx), 0.0]
        return (self._eval(casadi.jacobian(value, self._x), self._x, self._a, zero),
                self._eval(casadi.jacobian(value, self._a), self._x, self._a, zero).ravel())

    def sensor(self, line=LINE, output="measured_acceleration"):
        """(A_s, B_s, C_s, D_s) of the line's sensor, input a_e (m/s^2)."""
        idx = [i for i, n in enumerate(self.system.state_names)
               if n.startswith(f"{line}.accelerometer.")]
        _, axes = self.output_rows("base_acceleration")
        projection = axes[0] * math.sin(ANGLE) + axes[2] * math.cos(ANGLE)
        c, d = self.output_rows(output)
        row = 0   # the first line
        return (self.A[np.ix_(idx, idx)], self.b[idx][:, None] / projection,
                c[row:row + 1, idx], np.array([[d[row] / projection]]))


def frequency_response(block, frequency):
    a, b, c, d = block
    return np.array([(c @ np.linalg.solve(2j * math.pi * f * np.eye(len(a)) - a, b) + d)[0, 0]
                     for f in np.atleast_1d(frequency)])


SENSOR = {"bandwidth": "500 Hz", "filter_order": 2}


def test_low_pass_is_the_butterworth_of_its_order():
    """The built sensor block without delay against the factored Butterworth, N = 1..4.
    Tolerance 1e-9 relative: the same rational function, rounding only."""
    frequencies = np.array([5.0, 120.0, 500.0, 1300.0, 4000.0])
    for order in (1, 2, 3, 4):
        system = build(benchmark_data(-0.02, dict(SENSOR, filter_order=order)))
        block = Linear(system).sensor()
        assert block[0].shape == (order, order)
        response = frequency_response(block, frequencies)
        expected = butterworth(frequencies, 500.0, order)
        print(f"Butterworth N = {order}: max |H/H_closed - 1| {np.abs(response / expected - 1).max():.1e}")
        assert np.abs(response / expected - 1).max() < 1e-9
        # the corner: |H| = 1/sqrt2, phase -N pi/4 (Butterworth)
        corner = frequency_response(block, 500.0)[0]
        assert abs(corner) == pytest.approx(math.sqrt(0.5), rel=1e-9)
        assert np.angle(corner * np.exp(1j * order * math.pi / 4)) == pytest.approx(0, abs=1e-9)


@pytest.mark.parametrize("order", [1, 2, 3])
def test_delay_is_the_pade_approximant(order):
    """Filter x [n/n] Pade of a 2 ms delay: the block equals H_B x the written-out Pade
    (1e-9 relative); |Pade| = 1 and its phase tends to -w T with the error
    (n!)^2 / ((2n)! (2n+1)!) (w T)^(2n+1) at w T = 0.2 (within 5 %: the next term is
    O((w T)^2) relatively)."""
    delay = 2e-3
    system = build(benchmark_data(-0.02, dict(SENSOR, delay="2 ms", delay_pade_order=order)))
    block = Linear(system).sensor()
    assert block[0].shape == (2 + order, 2 + order)
    frequencies = np.array([2.0, 50.0, 300.0, 1000.0])
    response = frequency_response(block, frequencies)
    expected = butterworth(frequencies, 500.0, 2) * pade(frequencies, delay, order)
    print(f"H_B [{order}/{order}]: max |H/H_closed - 1| {np.abs(response / expected - 1).max():.1e}")
    assert np.abs(response / expected - 1).max() < 1e-9
    x = 0.2
    low = x / (2 * math.pi * delay)
    section = frequency_response(block, low)[0] / butterworth(low, 500.0, 2)
    assert abs(section) == pytest.approx(1.0, abs=1e-12)
    error = abs(np.angle(section) + x)
    leading = math.factorial(order) ** 2 / (math.factorial(2 * order)
                                            * math.factorial(2 * order + 1)) * x ** (2 * order + 1)
    print(f"[{order}/{order}] phase error at wT = {x}: {error:.4e} rad, leading term {leading:.4e}")
    assert error == pytest.approx(leading, rel=0.05)


def ramp_response(t, corner):
    """Unit-ramp response of the 2nd-order Butterworth (module docstring), 0 for t < 0."""
    t = np.asarray(t, float)
    tau = np.maximum(t, 0.0)
    k = math.sqrt(2) / corner
    return np.where(t > 0, tau - k + k * np.exp(-tau / k) * np.cos(tau / k), 0.0)


def test_feedforward_current_follows_a_ramp_delayed_within_the_pade_error():
    """Feedforward current i_ff(t) = K_ff a_m(t) (the requested current's sensor part, from
    the built outputs) for a housing-acceleration ramp a_e = r t, integrated exactly
    (scipy lsim: exact for a piecewise-linear input), against the delayed closed form
    K_ff (1 + e) r y(t - T). The difference is the Pade error alone: its bound is the inverse
    Fourier transform's, |err(t)| <= (1/pi) int_0^inf |[2/2](jwT) - exp(-jwT)| |H_B(jw)|
    |K_ff (1 + e)| r / w^2 dw (quadrature). The same response without the delay is off by
    far more than the bound (the delay is there), and the error dies out: the Pade matches
    exp(-sT) to O(s^5), so the ramp's steady lag T + sqrt2/w_c is exact."""
    gain, error, delay, rate = -0.025, 0.1, 1e-3, 50.0   # A s^2/m, 1, s, m/s^3
    system = build(benchmark_data(gain, dict(SENSOR, delay="1 ms", gain_error=error)))
    block = Linear(system).sensor(output="requested_current")
    corner = 2 * math.pi * 500.0
    t = np.linspace(0.0, 0.02, 4001)
    _, current, _ = signal.lsim(signal.StateSpace(*block), rate * t, t)
    scale = gain * (1 + error) * rate
    expected = scale * ramp_response(t - delay, corner)

    def integrand(w):
        gap = abs(pade(w / (2 * math.pi), delay, 2) - np.exp(-1j * w * delay))
        return gap * abs(butterworth(w / (2 * math.pi), 500.0, 2)) / w**2

    bound = abs(scale) / math.pi * integrate.quad(integrand, 0.0, np.inf, limit=400)[0]
    deviation = np.abs(current - expected)
    undelayed = np.abs(current - scale * ramp_response(t, corner)).max()
    print(f"ramp: max |i - i_exact| {deviation.max():.3e} A, Pade bound {bound:.3e} A, "
          f"without the delay {undelayed:.3e} A, after 15 ms {deviation[t > 0.015].max():.2e} A")
    assert deviation.max() <= bound
    assert undelayed > 10 * bound
    assert deviation[t > 0.015].max() < 1e-6 * abs(scale) * 0.02


def test_gain_error_and_bias_set_the_steady_reading():
    """Constant housing acceleration a: the steady reading is (1 + e) a + b (DC gain of the
    filter and the Pade is 1), from the built block's steady state and from its step
    response after 30 ms (lsim). Tolerance 1e-12 (steady state: a linear solve) and 1e-9
    (the step's slowest pole decays as exp(-w_c t / sqrt2) < 1e-30 by then)."""
    error, bias, a = 0.1, 0.02, 3.0
    system = build(benchmark_data(-0.02, dict(SENSOR, delay="1 ms", gain_error=error,
                                              bias="0.02 m/s^2")))
    linear = Linear(system)
    a_s, b_s, c_s, d_s = linear.sensor()
    steady = -np.linalg.solve(a_s, b_s * a)
    offset = float(np.array(system.outputs(0.25 / 20.0, np.zeros(system.nx), casadi.DM(0, 1),
                                           linear.p)[linear.names.index("measured_acceleration")])[0, 0])
    assert offset == pytest.approx(bias, abs=1e-15)   # zero states, zero amplitude: the bias
    reading = (c_s @ steady + d_s * a)[0, 0] + bias
    assert reading == pytest.approx((1 + error) * a + bias, rel=1e-12)
    t = np.linspace(0, 0.03, 3001)
    _, y, _ = signal.lsim(signal.StateSpace(a_s, b_s, c_s, d_s), np.full(t.shape, a), t)
    assert y[-1] + bias == pytest.approx((1 + error) * a + bias, rel=1e-9)


NOISE = dict(SENSOR, noise_rms="0.05 m/s^2", noise_band="1 kHz", noise_seed=7)


def noise_of(system, times):
    """measured_acceleration (all lines) of the built outputs at zero states and zero base
    motion: bias (0) + noise."""
    p = system.parameter_vector({"shake.amplitude": 0.0})
    names = [o.name for o in system.output_layout]
    f = system.outputs.map(len(times))
    out = f(np.asarray(times)[None, :], np.zeros((system.nx, len(times))),
            casadi.DM(0, len(times)), np.repeat(np.asarray(p, float)[:, None], len(times), 1))
    return np.array(out[names.index("measured_acceleration")])


def test_noise_is_band_limited_seeded_and_of_the_declared_rms():
    """The built outputs' noise equals the module's signal (1e-12 relative; same
    sinusoids); over a 40 s window (sampled at 8 kHz) its RMS is noise_rms within 2 %
    (a sum of K = 32 unit sinusoids has mean square K A^2 / 2 exactly in the limit; the cross
    terms average as 1 / (|f_i - f_j| T), measured below 1 %); the Hann-windowed spectrum
    above 1.01 noise_band holds less than 1e-8 of the power; the same seed gives the same
    signal bit for bit from a second build; another line's noise (and another seed's) is
    another signal (correlation below 0.2)."""
    data = benchmark_data(-0.02, NOISE)
    system = build(data)
    times = np.linspace(0.0, 0.1, 501)
    built = noise_of(system, times)
    again = noise_of(build(benchmark_data(-0.02, NOISE)), times)
    assert np.array_equal(built, again)
    sensor = model_from_dict(data).controllers["augmented_pid"].accelerometer
    frequencies, phases = acc.noise_components(sensor, acc.line_key("DE", "DE_45"))
    module = acc.noise_signal(times, 0.05, frequencies, phases)
    assert np.abs(built[0] - module).max() < 1e-12 * 0.05
    assert frequencies.max() <= 1000.0 and frequencies.min() > 0.0
    rate, duration = 8000.0, 40.0
    t = np.arange(int(rate * duration)) / rate
    noise = acc.noise_signal(t, 0.05, frequencies, phases)
    rms = math.sqrt(np.mean(noise**2))
    spectrum = np.abs(np.fft.rfft(noise * np.hanning(len(noise)))) ** 2
    f = np.fft.rfftfreq(len(noise), 1 / rate)
    above = spectrum[f > 1010.0].sum() / spectrum.sum()
    other = acc.noise_signal(t, 0.05, *acc.noise_components(sensor, acc.line_key("DE", "DE_135")))
    reseeded = acc.noise_signal(t, 0.05, *acc.noise_components(
        model_from_dict(benchmark_data(-0.02, dict(NOISE, noise_seed=8)))
        .controllers["augmented_pid"].accelerometer, acc.line_key("DE", "DE_45")))
    correlation = abs(np.corrcoef(noise, other)[0, 1])
    print(f"noise: RMS {rms:.7f} m/s^2 (declared 0.05), power above 1.01 B {above:.2e}, "
          f"correlation with the next line {correlation:.2e}, with seed 8 "
          f"{abs(np.corrcoef(noise, reseeded)[0, 1]):.2e}")
    assert rms == pytest.approx(0.05, rel=0.02)
    assert above < 1e-8
    assert correlation < 0.2 and abs(np.corrcoef(noise, reseeded)[0, 1]) < 0.2
    assert not np.array_equal(built[0], built[1])


def steady_displacement(system, frequency, parameters=None):
    """Complex amplitude of the sensor-plane displacements (the 'displacement' output) of the
    steady harmonic solution (jw I - A) X = b of the built (affine) system."""
    linear = Linear(system, frequency, parameters)
    c, _ = linear.output_rows("displacement")
    phasor = np.linalg.solve(2j * math.pi * frequency * np.eye(system.nx) - linear.A, linear.b)
    return c @ phasor


def test_delayed_sensor_spoils_the_cancellation_as_predicted():
    """Rigid symmetric rotor of tests/test_feedforward.py, K_ff = alpha (m/2) / k_i, sensor
    2nd-order 500 Hz with a 2 ms [2/2] delay and +10 % gain error: every relative
    displacement is scaled by |1 - alpha (1 + e) H_amp H_B H_D(jw)| (closed form; the
    Butterworth and Pade written out). Tolerance 1e-3 relative, that of
    tests/test_feedforward.py (the stiffened shaft is rigid to ~1e-4)."""
    frequency, alpha, error = 20.0, 1.0, 0.1
    model = model_from_dict(benchmark_data(0.0))
    k_i = amb.current_stiffness(model.ambs[0].electromagnet, model.ambs[0].bias_current)
    gain = alpha * 0.5 * DENSITY * math.pi / 4 * DIAMETER**2 * LENGTH / k_i
    sensor = dict(SENSOR, delay="2 ms", gain_error=error)
    system = build(benchmark_data(gain, sensor), frequency)
    off = np.abs(steady_displacement(system, frequency,
                                     {"controllers.augmented_pid.base_acceleration_gain": 0.0}))
    on = np.abs(steady_displacement(system, frequency))
    amplifier = 1 / (1 + 1j * frequency / model.ambs[0].amplifier_bandwidth)
    sensor_response = butterworth(frequency, 500.0, 2) * pade(frequency, 2e-3, 2)
    predicted = abs(1 - alpha * (1 + error) * amplifier * sensor_response)
    ideal = abs(1 - alpha * amplifier)
    significant = off > 1e-3 * off.max()
    ratio = on[significant] / off[significant]
    print(f"rigid rotor, 20 Hz: ratio {ratio.min():.6f}..{ratio.max():.6f}, predicted "
          f"{predicted:.6f} (ideal sensor {ideal:.6f})")
    assert ratio == pytest.approx(np.full(ratio.shape, predicted), rel=1e-3)
    assert predicted > 5 * ideal


def rig_data(gain, sensor=None):
    """examples/academic_rig/model.toml with the feedforward gain (and a sensor), linear
    law and gravity off (the harmonic response about x = 0 is then exact)."""
    data = tomllib.loads(RIG.read_text())
    data["gravity"] = False
    for name in ("DE", "NDE"):
        data["ambs"][name]["force_law"] = "linear"
    controller = data["controllers"]["augmented_pid"]
    controller["base_acceleration_gain"] = gain
    if sensor is not None:
        controller["accelerometer"] = dict(sensor)
    return data


def test_rig_ideal_sensor_unchanged_and_delay_enters_as_predicted():
    """The academic rig (flexible, asymmetric; one gain for the four lines) at 20 Hz:

    * without the table the system is today's: no accelerometer state, output or p entry;
      with the sensor and K_ff = 0 the rotor's response equals the table-less one
      (1e-12 relative: the sensor feeds only the feedforward);
    * the ideal sensor's ratio x_ideal / x_0 = 1 - alpha H_amp(jw) defines the rig's own
      (complex, per sensor coordinate) cancellation alpha; with a 2 ms delay, 500 Hz
      2nd-order filter and +10 % gain error the ratio is |1 - alpha H_amp H_s(jw)|,
      H_s = (1 + e) H_B H_D in closed form, by superposition (exact for the linear system:
      1e-6 relative; on the rigid symmetric rotor above alpha is the real design value)."""
    frequency = 20.0
    ideal_model = model_from_dict(rig_data(-0.03))
    sensor = dict(SENSOR, delay="2 ms", gain_error=0.1)
    ideal = build(rig_data(-0.03), frequency, tdbs=())
    assert not any("accelerometer" in n for n in ideal.state_names + ideal.parameter_names)
    assert "measured_acceleration" not in [o.name for o in ideal.output_layout]
    with_sensor = build(rig_data(-0.03, sensor), frequency, tdbs=())
    zero = {"controllers.augmented_pid.base_acceleration_gain": 0.0}
    x0_ideal = steady_displacement(ideal, frequency, zero)
    x0 = steady_displacement(with_sensor, frequency, zero)
    assert np.abs(x0 - x0_ideal).max() <= 1e-12 * np.abs(x0).max()
    x_ideal = steady_displacement(ideal, frequency)
    x_sensor = steady_displacement(with_sensor, frequency)
    amplifier = 1 / (1 + 1j * frequency / ideal_model.ambs[0].amplifier_bandwidth)
    h_sensor = 1.1 * butterworth(frequency, 500.0, 2) * pade(frequency, 2e-3, 2)
    significant = np.abs(x0) > 1e-3 * np.abs(x0).max()
    alpha = (1 - x_ideal[significant] / x0[significant]) / amplifier
    predicted = np.abs(1 - alpha * amplifier * h_sensor)
    ratio = np.abs(x_sensor[significant] / x0[significant])
    print(f"rig 20 Hz: ideal ratio {np.abs(x_ideal[significant] / x0[significant]).round(5)}, "
          f"2 ms sensor {ratio.round(5)}, predicted {predicted.round(5)}, alpha {alpha.round(4)}")
    assert ratio == pytest.approx(predicted, rel=1e-6)


def test_p_names_units_and_tolerances():
    """The contract with the robust design: p entries controllers.NAME.accelerometer.FIELD
    (bandwidth, delay, gain_error, bias, noise_rms), each read by the right-hand side or the
    outputs; the delay only with its Pade section, noise_rms only when given; the sensor
    states in m/s^2 with their own absolute tolerance (simulate.run.state_tolerances)."""
    from onboard.simulate.run import state_tolerances

    prefix = "controllers.augmented_pid.accelerometer."
    full = build(benchmark_data(-0.02, dict(NOISE, delay="1 ms", gain_error=0.1, bias=0.02)))
    names = {n[len(prefix):] for n in full.parameter_names if n.startswith(prefix)}
    assert names == {"bandwidth", "delay", "gain_error", "bias", "noise_rms"}
    read = full.parameters_read()
    assert all(prefix + n in read for n in names)
    bare = build(benchmark_data(-0.02, SENSOR))
    assert {n[len(prefix):] for n in bare.parameter_names if n.startswith(prefix)} == {
        "bandwidth", "gain_error", "bias"}
    sensor_states = [i for i, n in enumerate(full.state_names) if ".accelerometer." in n]
    assert len(sensor_states) == 4 * (2 + 2)   # four lines, order 2 filter + [2/2] delay
    assert {full.state_units[i] for i in sensor_states} == {"m/s^2"}
    atol = state_tolerances(full, acceleration=3e-4)
    assert set(atol[sensor_states]) == {3e-4}
    model = model_from_dict(benchmark_data(-0.02, dict(SENSOR, delay="1 ms")))
    assert model.parameters()[prefix + "delay"] == pytest.approx(1e-3)
    from onboard.codegen.fields import check_override
    with pytest.raises(InputError, match="positive"):
        check_override(model, prefix + "delay", 0.0)


@pytest.mark.parametrize("fields, field, words", [
    ({"delay": "-1 ms"}, "accelerometer.delay", "non-negative"),
    ({"filter_order": 5}, "accelerometer.filter_order", "1..4"),
    ({"filter_order": 0}, "accelerometer.filter_order", "1..4"),
    ({"delay": "1 ms", "delay_pade_order": 0}, "delay_pade_order", "order >= 1"),
    ({"delay_pade_order": 2}, "delay_pade_order", "without a delay"),
    ({"delay": "1 ms", "delay_pade_order": 7}, "delay_pade_order", "0..6"),
    ({"noise_rms": "0.1 m/s^2", "noise_band": "0 Hz"}, "noise_band", "positive"),
    ({"noise_rms": "0.1 m/s^2"}, "noise_band", "noise band"),
    ({"noise_band": "1 kHz"}, "noise_rms", "noise RMS"),
    ({"noise_rms": "-0.1 m/s^2", "noise_band": "1 kHz"}, "noise_rms", "non-negative"),
    ({"gain_error": -1.0}, "gain_error", "above -1"),
    ({"bandwidth": "0 Hz"}, "bandwidth", "positive"),
    ({"bias": "3 A"}, "bias", "acceleration"),
    ({"latency": "1 ms"}, "latency", "known key"),
])
def test_bad_values_are_one_line_errors(fields, field, words):
    with pytest.raises(InputError, match=words) as info:
        model_from_dict(benchmark_data(-0.02, dict(SENSOR, **fields)))
    assert field in str(info.value) and "\n" not in str(info.value)


def test_a_sensor_needs_the_feedforward_gain():
    data = benchmark_data(-0.02, SENSOR)
    del data["controllers"]["augmented_pid"]["base_acceleration_gain"]
    with pytest.raises(InputError, match="feedforward gain"):
        model_from_dict(data)
