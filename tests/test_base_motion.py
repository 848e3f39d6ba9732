"""codegen.base_motion: sine, shock pulses, constant rates and accelerograms.

Oracles: closed forms of sin/cos derivatives, pulse areas (half-sine 2 P T / pi, haversine
P T / 2) by independent quadrature (scipy.integrate.quad), finite differences for the
ramped sine, and the closed-form velocity/displacement of a sampled cosine acceleration.
"""

import math

import casadi
import numpy as np
import pytest
from scipy.integrate import quad

from onboard.codegen.base_motion import (BaseMotion, Constant, ShockTrain, Sine, baseline_correct,
                                 integrate_piecewise_linear, motion_from_table, read_accelerogram)
from onboard.errors import InputError

G = 9.80665


def test_sine_closed_form_without_ramp():
    f, peak, phase = 20.0, 0.5 * G, 0.3
    w = 2 * math.pi * f
    sine = Sine("s", "z0", peak, f, amplitude_order=2, phase=phase)
    t = np.linspace(0.0, 0.2, 401)
    x, v, a = sine.contributions(t)["z0"]
    d = peak / w**2
    np.testing.assert_allclose(x, d * np.sin(w * t + phase), rtol=0, atol=1e-15)
    np.testing.assert_allclose(v, d * w * np.cos(w * t + phase), rtol=0, atol=1e-13)
    np.testing.assert_allclose(a, -peak * np.sin(w * t + phase), rtol=0, atol=1e-11)
    # a displacement amplitude of the same motion gives the same acceleration
    by_displacement = Sine("s", "z0", d, f, amplitude_order=0, phase=phase)
    np.testing.assert_allclose(by_displacement.contributions(t)["z0"][2], a, rtol=0, atol=1e-11)


def test_ramped_sine_derivatives_are_consistent():
    sine = Sine("s", "z0", 1.1 * G, 20.0, ramp_time=0.5, start_time=0.1)
    t = np.linspace(0.0, 1.0, 20001)
    x, v, a = sine.contributions(t)["z0"]
    h = t[1] - t[0]
    # central differences: truncation (h^2/6) |x'''| ~ (w h)^2 / 6 = 1.3e-4 relative to v
    np.testing.assert_allclose(np.gradient(x, h)[1:-1], v[1:-1], rtol=0, atol=2e-4 * np.max(np.abs(v)))
    np.testing.assert_allclose(np.gradient(v, h)[1:-1], a[1:-1], rtol=0, atol=2e-4 * np.max(np.abs(a)))
    assert np.all(x[t < 0.1] == 0.0)
    after = t > 0.6 + 1e-9       # ramp over: full amplitude (peak acceleration 1.1 G)
    assert np.max(np.abs(a[after])) == pytest.approx(1.1 * G, rel=1e-3)


@pytest.mark.parametrize("shape, area_factor", [("half_sine", 2 / math.pi), ("haversine", 0.5)])
def test_pulse_area_and_integrals(shape, area_factor):
    peak, duration = 3 * G, 0.02
    train = ShockTrain("k", "z0", shape, peak, duration)
    accel = lambda s: float(train.contributions(np.array(s))["z0"][2])  # noqa: E731
    area, _ = quad(accel, -0.01, 0.05, points=[0.0, duration], epsabs=1e-12)
    assert area == pytest.approx(peak * duration * area_factor, rel=1e-9)  # quadrature accuracy
    x, v, a = train.contributions(np.array([0.5]))["z0"]
    assert v[0] == pytest.approx(peak * duration * area_factor, rel=1e-12)  # velocity keeps the area
    # displacement integrates the velocity: quadrature of v from 0 to 0.5 s
    vel = lambda s: float(train.contributions(np.array(s))["z0"][1])  # noqa: E731
    disp, _ = quad(vel, 0.0, 0.5, points=[duration], epsabs=1e-14)
    assert x[0] == pytest.approx(disp, rel=1e-9)


def test_shock_train_of_ten():
    peak, duration, period = 3 * G, 0.02, 1.0
    train = ShockTrain("k", "z0", "half_sine", peak, duration, count=10, period=period, start_time=1.0)
    t = np.array([0.99, 1.01, 5.01, 10.01, 10.5, 12.0])
    x, v, a = train.contributions(t)["z0"]
    np.testing.assert_allclose(a, [0, peak, peak, peak, 0, 0], atol=1e-9)
    area = 2 * peak * duration / math.pi
    assert v[-1] == pytest.approx(10 * area, rel=1e-12)


def test_constant_rates():
    motion = BaseMotion((Constant("a", "z0", -2.0, start_time=1.0), Constant("r", "omega_y", 5.0)))
    c = motion.components(np.array([0.5, 3.0]))
    np.testing.assert_allclose(c["z0"][0], [0.0, -4.0])       # a tau^2 / 2
    np.testing.assert_allclose(c["z0"][1], [0.0, -4.0])       # a tau
    np.testing.assert_allclose(c["omega_y"][1], [5.0, 5.0])
    k = motion.kinematics(3.0)
    assert float(k.acceleration[2]) == -2.0 and float(k.angular_velocity[1]) == 5.0


def test_parameters_can_be_symbols():
    sine = Sine("s", "z0", G, 20.0)
    shock = ShockTrain("k", "x0", "haversine", G, 0.02, count=3, period=0.5)
    motion = BaseMotion((sine, shock))
    names = [p.name for p in motion.parameters()]
    assert "s.amplitude" in names and "k.peak" in names and "k.period" in names
    t = casadi.SX.sym("t")
    symbols = {n: casadi.SX.sym(n.replace(".", "_")) for n in names}
    k = motion.kinematics(t, symbols)
    f = casadi.Function("f", [t] + list(symbols.values()),
                        [casadi.vertcat(*k.translation, *k.velocity, *k.acceleration)])
    values = {"s.amplitude": 2.0, "s.frequency": 13.0, "s.phase": 0.1, "s.ramp_time": 0.2,
              "s.start_time": 0.0, "k.peak": 5.0, "k.duration": 0.03, "k.period": 0.4,
              "k.start_time": 0.1}
    numeric = motion.kinematics(0.57, values)
    got = np.asarray(f(0.57, *[values[n] for n in names])).ravel()
    expected = np.array([float(np.asarray(q)) for q in (*numeric.translation, *numeric.velocity,
                                                        *numeric.acceleration)])
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-15)


def write_csv(tmp_path, text, name="record.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def cosine_record(tmp_path, amplitude_g=0.5, f=5.0, rate=2000.0, duration=2.0, offset_g=0.0):
    t = np.arange(0.0, duration + 0.5 / rate, 1.0 / rate)
    a = amplitude_g * np.cos(2 * math.pi * f * t) + offset_g
    lines = ["time [s], z0_ddot [G]"] + [f"{ti:.9f}, {ai:.15e}" for ti, ai in zip(t, a)]
    return write_csv(tmp_path, "\n".join(lines) + "\n")


def test_accelerogram_of_a_sampled_cosine_integrates_back(tmp_path):
    amplitude, f = 0.5 * G, 5.0
    w = 2 * math.pi * f
    record = read_accelerogram(cosine_record(tmp_path), name="rec")
    t = np.linspace(0.0, 2.0, 3001)
    x, v, a = record.contributions(t)["z0"]
    # a = A cos(w t), v = A sin(w t) / w, x = A (1 - cos(w t)) / w^2 (zero initial conditions)
    # piecewise-linear sampling at 400 samples per period: errors ~ (w h)^2 / 12 = 2e-5 relative
    np.testing.assert_allclose(a, amplitude * np.cos(w * t), atol=1e-4 * amplitude)
    np.testing.assert_allclose(v, amplitude * np.sin(w * t) / w, atol=1e-4 * amplitude / w)
    np.testing.assert_allclose(x, amplitude * (1 - np.cos(w * t)) / w**2, atol=1e-4 * amplitude / w**2)
    # symbolic evaluation gives the same numbers
    ts = casadi.SX.sym("t")
    parts = record.contributions(ts)["z0"]
    fun = casadi.Function("f", [ts], list(parts))
    for time in (0.0, 0.0123, 1.37, 2.5):
        numeric = [float(np.asarray(q)) for q in record.contributions(np.array(time))["z0"]]
        np.testing.assert_allclose([float(q) for q in fun(time)], numeric, rtol=1e-12, atol=1e-16)
    # after the record the signal is zero and the velocity is held
    xe, ve, ae = record.contributions(np.array([3.0]))["z0"]
    assert ae[0] == 0.0
    assert ve[0] == pytest.approx(record.contributions(np.array([2.0]))["z0"][1][0], abs=1e-12)


def test_piecewise_linear_integrals_are_exact_for_a_quadratic():
    # samples of a linear signal g = 1 + 2 t: exact integrals t + t^2 and t^2/2 + t^3/3
    h = 0.1
    t = h * np.arange(11)
    first, second = integrate_piecewise_linear(1 + 2 * t, h)
    np.testing.assert_allclose(first, t + t**2, rtol=1e-13)
    np.testing.assert_allclose(second, t**2 / 2 + t**3 / 3, rtol=1e-13, atol=1e-15)


def test_baseline_correction_removes_an_accelerometer_offset(tmp_path):
    amplitude, f, duration = 0.5 * G, 5.0, 20.0
    path = cosine_record(tmp_path, f=f, rate=1000.0, duration=duration, offset_g=0.02)
    raw = read_accelerogram(path)
    corrected = read_accelerogram(path, baseline_order=0)
    v_raw = raw.contributions(np.array([duration]))["z0"][1][0]
    v_fix = corrected.contributions(np.array([duration]))["z0"][1][0]
    assert abs(v_raw) == pytest.approx(0.02 * G * duration, rel=1e-3)   # the drift
    # the least-squares fit of c tau to the true velocity A sin(w tau)/w leaves a slope
    # error 3 A / (w^2 T^2) (integer periods): end-velocity error 3 A / (w^2 T) = 1.5e-3 A/w
    assert abs(v_fix) < 2e-3 * amplitude
    np.testing.assert_allclose(baseline_correct(np.full(100, 3.0), 0.01, 0), 0.0, atol=1e-12)


@pytest.mark.parametrize("text, field, value", [
    ("", "header", "<empty>"),
    ("time [s], z0_ddot [G]\n", "rows", "0"),
    ("time [s], z0_ddot [G]\n0, 1\n0.001, 2\n0.001, 3\n", "row 4, column 1 (time)", "0.001"),
    ("time [s], z0_ddot [G]\n0, 1\n0.002, 2\n0.001, 3\n", "row 4, column 1 (time)", "0.001"),
    ("time [s], z0_ddot [G]\n0, 1\n0.001, nan\n", "row 3, column 2 (z0_ddot)", "nan"),
    ("time [s], z0_ddot [G]\n0, 1\n0.001, abc\n", "row 3, column 2 (z0_ddot)", "abc"),
    ("time [s], w0_ddot [G]\n0, 1\n0.001, 2\n", "column 2", "w0_ddot"),
    ("time [s], z0_ddot\n0, 1\n0.001, 2\n", "column 2", "z0_ddot"),
    ("time [s], z0_ddot [mm]\n0, 1\n0.001, 2\n", "column 2 (z0_ddot) unit", "1 mm"),
    ("time [s], z0_ddot [G]\n0, 1\n0.001, 2\n0.0025, 2\n", "row 4, column 1 (time)", "0.0025"),
    ("time [s], z0_ddot [G]\n0, 1\n0.001\n", "row 3", "0.001"),
])
def test_bad_accelerograms_give_one_line(tmp_path, text, field, value):
    path = write_csv(tmp_path, text, "bad.csv")
    with pytest.raises(InputError) as info:
        read_accelerogram(path)
    message = str(info.value)
    assert "\n" not in message and str(path) in message
    assert info.value.field == field, message
    assert value in message, message


def test_motion_from_scenario_tables(tmp_path):
    sine = motion_from_table({"type": "sine", "component": "z0", "acceleration": "0.5 G",
                              "frequency": "20 Hz", "ramp_time": "30 s"}, index=0)
    assert isinstance(sine, Sine) and sine.amplitude == pytest.approx(0.5 * G)
    assert sine.ramp_time == 30.0 and sine.name == "base0"
    shock = motion_from_table({"type": "shock", "name": "shocks", "component": "z0", "peak": "3 G",
                               "duration": "20 ms", "count": 10, "period": "1 s"})
    assert shock.count == 10 and shock.duration == pytest.approx(0.02)
    path = cosine_record(tmp_path)
    record = motion_from_table({"type": "accelerogram", "file": path.name, "scale": 2.0},
                               base_dir=tmp_path)
    assert record.scale == 2.0
    with pytest.raises(InputError, match="exactly one amplitude"):
        motion_from_table({"type": "sine", "component": "z0", "frequency": "20 Hz"}, file="s.toml")
    with pytest.raises(InputError, match=r"base_motion\[0\].peak = 3 mm"):
        motion_from_table({"type": "shock", "component": "z0", "peak": "3 mm", "duration": "1 ms"},
                          file="s.toml")
    with pytest.raises(InputError, match="component = q0"):
        motion_from_table({"type": "constant", "component": "q0", "value": 1.0}, file="s.toml")


def test_structure_key_ignores_values_but_not_structure(tmp_path):
    a = BaseMotion((Sine("s", "z0", G, 20.0), ShockTrain("k", "z0", "half_sine", G, 0.02, 3, 1.0)))
    b = BaseMotion((Sine("s", "z0", 2 * G, 25.0), ShockTrain("k", "z0", "half_sine", 3 * G, 0.01, 3, 0.5)))
    c = BaseMotion((Sine("s", "z0", G, 20.0), ShockTrain("k", "z0", "half_sine", G, 0.02, 4, 1.0)))
    d = BaseMotion((Sine("s", "z0", G, 20.0, ramp_time=1.0), ShockTrain("k", "z0", "half_sine", G, 0.02, 3, 1.0)))
    assert a.structure_key() == b.structure_key()
    assert a.structure_key() != c.structure_key() != d.structure_key()
    first = read_accelerogram(cosine_record(tmp_path, amplitude_g=0.5), name="r")
    second = read_accelerogram(cosine_record(tmp_path, amplitude_g=0.6), name="r")
    assert first.structure_key() != second.structure_key()   # samples are compiled constants


def test_symbolic_sine_is_finite_at_the_start():
    t = casadi.SX.sym("t")
    for sine in (Sine("s", "z0", G, 20.0), Sine("s", "z0", G, 20.0, ramp_time=0.5)):
        symbols = {p.name: casadi.SX.sym(p.name.replace(".", "_")) for p in sine.parameters()}
        parts = sine.contributions(t, symbols)["z0"]
        f = casadi.Function("f", [t] + list(symbols.values()), list(parts))
        defaults = [p.default for p in sine.parameters()]
        for time in (-1.0, 0.0, 1e-9, 0.3):
            assert all(np.isfinite(float(v)) for v in f(time, *defaults))


def test_parameters_are_parameter_objects_in_one_form():
    # one form for force elements and base motion: codegen.forces.Parameter (.name, .default,
    # .unit)
    from onboard.codegen.forces import Parameter
    motion = BaseMotion((Sine("s", "z0", G, 20.0, ramp_time=0.5),
                         ShockTrain("k", "z0", "half_sine", 3 * G, 0.02, 2, 0.5)))
    params = motion.parameters()
    assert all(isinstance(p, Parameter) for p in params)
    by_name = {p.name: p for p in params}
    assert by_name["s.amplitude"].default == G and by_name["s.amplitude"].unit == "m/s**2"
    assert by_name["k.duration"].default == 0.02 and by_name["k.duration"].unit == "s"
    assert all(type(p) is Parameter for p in params)
    assert motion.structure_key().startswith("BaseMotion[")


def test_ramp_time_zero_in_p_is_a_step_not_a_division_by_zero():
    # oracle: with ramp_time -> 0 the quintic ramp tends to the unit step at tau = 0, so a
    # ramped sine whose ramp_time parameter is set to 0 must equal the unramped sine exactly
    # (same expression after the guard) and stay finite (no 0/0 in the unselected branch)
    import casadi
    from onboard.codegen.base_motion import ramp_envelope
    t = casadi.SX.sym("t")
    T = casadi.SX.sym("T")
    r, dr, ddr = ramp_envelope(t - 0.1, T)
    f = casadi.Function("f", [t, T], [r, dr, ddr])
    for time in (0.0, 0.1, 0.2, 1.0):
        values = [float(v) for v in f(time, 0.0)]
        assert all(math.isfinite(v) for v in values)
        assert values == [1.0 if time >= 0.1 else 0.0, 0.0, 0.0]
    # and for a positive ramp time it is still the quintic s^3 (10 - 15 s + 6 s^2)
    s = 0.3
    assert float(f(0.1 + s * 0.5, 0.5)[0]) == pytest.approx(s**3 * (10 - 15 * s + 6 * s**2),
                                                            rel=1e-14)
    ramped = Sine("s", "z0", G, 20.0, ramp_time=0.5)
    plain = Sine("s", "z0", G, 20.0)
    times = np.linspace(0.0, 0.3, 31)
    a = ramped.contributions(times, {"s.ramp_time": 0.0})["z0"]
    b = plain.contributions(times)["z0"]
    for u, v in zip(a, b):
        np.testing.assert_allclose(u, v, rtol=0, atol=1e-12)


@pytest.mark.parametrize("build, table, field, expected", [
    (lambda: Sine("s", "z0", G, -20.0), {"type": "sine", "name": "s", "component": "z0",
                                         "acceleration": "1 G", "frequency": "-20 Hz"},
     "frequency", "a positive value (a frequency)"),
    (lambda: Sine("s", "z0", G, 20.0, ramp_time=-1.0), {"type": "sine", "name": "s", "component": "z0",
                                                        "acceleration": "1 G", "frequency": "20 Hz",
                                                        "ramp_time": "-1 s"},
     "ramp_time", "a non-negative value (a time)"),
    (lambda: ShockTrain("s", "z0", "square", G, 0.02), {"type": "shock", "name": "s", "component": "z0",
                                                        "shape": "square", "peak": "1 G",
                                                        "duration": "20 ms"},
     "shape", "one of: half_sine, haversine"),
    (lambda: ShockTrain("s", "z0", "half_sine", G, 0.02, count=0), {
        "type": "shock", "name": "s", "component": "z0", "peak": "1 G", "duration": "20 ms",
        "count": 0}, "count", "an integer >= 1"),
    (lambda: ShockTrain("s", "z0", "half_sine", G, 0.5, count=2, period=0.1), {
        "type": "shock", "name": "s", "component": "z0", "peak": "1 G", "duration": "0.5 s",
        "count": 2, "period": "0.1 s"}, "period", "a period >= the pulse duration 0.5 s"),
    (lambda: Constant("s", "q0", 1.0), {"type": "constant", "name": "s", "component": "q0", "value": 1.0},
     "component", "one of: x0, y0, z0"),
])
def test_items_built_in_python_and_read_from_a_file_check_the_same_declarations(
        build, table, field, expected):
    """One declaration per field: a Python-built item names ITEM.FIELD, a file table
    base_motion[0].FIELD, with the same expectation."""
    with pytest.raises(InputError) as built:
        build()
    assert built.value.field == f"s.{field}" and expected in built.value.expected
    with pytest.raises(InputError) as read:
        motion_from_table(table, file="s.toml")
    assert read.value.field == f"base_motion[0].{field}" and expected in read.value.expected
