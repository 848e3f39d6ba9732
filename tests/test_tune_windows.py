"""Scoring windows of the optimisation's load cases: peaks, RMS and impulses taken over the
declared windows only (a start-up spike before them never counts), the window forms of the
problem file, and the settled start on the academic rig."""

import math

import numpy as np
import pytest
from tune_problems import shock_problem_file

from onboard.errors import InputError
from onboard.design.optimise.objectives import true_value, window_samples
from onboard.design.optimise.problem import Objective, load_problem

COORDS = {"contact_force_normal": {"tdb": ["DE", "NDE"]}}


def _series(t, force, windows):
    keep, segments = window_samples(t, windows)
    return {"coords": COORDS, "time": t[keep], "segments": segments,
            "contact_force_normal": force[keep]}


def _signal():
    """0.1 ms samples over 0 - 1 s: a 500 N start-up spike at 5 ms (DE), a 40 N half sine
    of 20 ms from 0.6 s (DE) and a 10 N half sine of 20 ms from 0.8 s (DE)."""
    t = np.arange(0.0, 1.0 + 0.5e-4, 1e-4)
    de = np.zeros_like(t)
    de[50] = 500.0
    for start, amplitude in ((0.6, 40.0), (0.8, 10.0)):
        inside = (t >= start) & (t <= start + 0.02)
        de[inside] = amplitude * np.sin(np.pi * (t[inside] - start) / 0.02)
    return t, np.stack([de, np.zeros_like(t)], axis=1)


def test_windowed_peak_ignores_a_start_up_spike():
    """The peak over [0.5, 0.7] s is the half sine's 40 N, not the 500 N spike at 5 ms
    (which a window from 0 would report); exact, the samples are the signal's own."""
    t, force = _signal()
    peak = Objective("peak_contact_load", "c", "DE", 1.0, 100.0)
    assert true_value(peak, _series(t, force, [(0.0, 1.0)])) == 500.0
    assert true_value(peak, _series(t, force, [(0.5, 0.7)])) == pytest.approx(40.0, rel=1e-12)
    assert true_value(peak, _series(t, force, [(0.5, 0.7), (0.75, 0.9)])) == pytest.approx(40.0)
    assert true_value(peak, _series(t, force, [(0.75, 0.9)])) == pytest.approx(10.0, rel=1e-12)


def test_rms_and_impulse_against_closed_form():
    """Half sine A sin(pi tau / T) over T: impulse 2 A T / pi, sum of squares A^2 T / 2.
    Impulse over both windows (trapezoidal rule on 200 samples per pulse: relative error
    pi^2 / (12 N^2) = 2e-5, tolerance 1e-4); the spike before them adds nothing. RMS over
    one window of length L: sqrt(A^2 T / (2 L)) with the samples' mean (1 / (N + 1) relative
    error from the sample count, tolerance 1e-3)."""
    t, force = _signal()
    impulse = Objective("contact_impulse", "c", "DE", 1.0, 1.0)
    rms = Objective("rms_contact_load", "c", "DE", 1.0, 10.0)
    both = _series(t, force, [(0.5, 0.7), (0.75, 0.9)])
    expected = 2 * 40.0 * 0.02 / math.pi + 2 * 10.0 * 0.02 / math.pi
    assert true_value(impulse, both) == pytest.approx(expected, rel=1e-4)
    one = _series(t, force, [(0.5, 0.7)])
    assert true_value(rms, one) == pytest.approx(math.sqrt(40.0 ** 2 * 0.02 / (2 * 0.2)), rel=1e-3)


def test_window_samples_segments():
    t = np.arange(0.0, 1.0001, 0.1)
    keep, segments = window_samples(t, [(0.1, 0.3), (0.6, 0.7)])
    assert list(np.round(t[keep], 12)) == [0.1, 0.2, 0.3, 0.6, 0.7]
    assert segments == [(0, 3), (3, 5)]


_problem = shock_problem_file


def _flat(windows):
    return [t for window in windows for t in window]


def test_window_forms(tmp_path):
    """windows (sorted), shock_windows from the scenario's train (ten 20 ms shocks from 1 s,
    1 s apart: those before end), settle (start = first window - settle)."""
    case = load_problem(_problem(tmp_path, 'end = "3.1 s"\nshock_windows = "80 ms"\n'
                                 'settle = "0.3 s"\n')).load_cases[0]
    assert _flat(case.windows) == pytest.approx([1.0, 1.08, 2.0, 2.08, 3.0, 3.08])
    assert case.start == pytest.approx(0.7) and case.window == pytest.approx((1.0, 3.08))
    case = load_problem(_problem(tmp_path, 'end = "2.2 s"\n'
                                 'windows = [["1.99 s", "2.1 s"], ["0.99 s", "1.1 s"]]\n')).load_cases[0]
    assert _flat(case.windows) == pytest.approx([0.99, 1.1, 1.99, 2.1]) and case.start == 0.0
    case = load_problem(_problem(tmp_path, 'end = "1.5 s"\nsettle = "0.2 s"\n')).load_cases[0]
    assert _flat(case.windows) == pytest.approx([0.2, 1.5]) and case.start == 0.0


@pytest.mark.parametrize("case,field", [
    ('end = "2.2 s"\nwindows = [["0.99 s", "1.5 s"], ["1.2 s", "2.1 s"]]\n', "load_cases.0.windows"),
    ('end = "2.2 s"\nwindow = ["1 s", "2 s"]\nwindows = [["1 s", "2 s"]]\n', "load_cases.0.windows"),
    ('end = "2.2 s"\nwindows = []\n', "load_cases.0.windows"),
    ('end = "0.9 s"\nshock_windows = "80 ms"\n', "load_cases.0.shock_windows"),
    ('end = "2.2 s"\nshock_windows = "-1 ms"\n', "load_cases.0.shock_windows"),
    ('end = "2.2 s"\nwindow = ["0.5 s", "2 s"]\nsettle = "0.6 s"\n', "load_cases.0.window"),
])
def test_bad_windows_are_one_line(tmp_path, case, field):
    with pytest.raises(InputError) as info:
        load_problem(_problem(tmp_path, case))
    assert info.value.field == field and "\n" not in str(info.value)


def test_settled_start_has_no_start_up_contact(tmp_path):
    """Rig, 3.1 G shock scenario at 9500 rpm, 0 - 50 ms (before any shock): from the
    undeflected rotor (the former CaseRun start) the rotor falls onto its TDBs (measured
    39.8 N at the NDE within 50 ms), from the evaluator's settled start (levitated
    equilibrium) nothing touches (0 N exactly: the contact law is zero out of clearance)."""
    from onboard.design.optimise.evaluate import Evaluator

    ev = Evaluator(load_problem(_problem(tmp_path, 'end = "0.05 s"\n')), linear=False)
    case = ev.cases["shock"]
    settled = ev.simulate("shock", ev.baseline)
    undeflected = case.simulation.run(ev.case_parameters("shock", ev.baseline),
                                      x0=case.system.state_initial.copy(), t=case.times,
                                      progress=False)
    assert settled.status == undeflected.status == "completed"
    settled_peak = float(np.max(settled.dataset["contact_force_normal"].values))
    undeflected_peak = float(np.max(undeflected.dataset["contact_force_normal"].values))
    assert settled_peak == 0.0
    assert undeflected_peak > 10.0


@pytest.mark.parametrize("profile", [
    dict(profile="constant", initial=994.8),
    dict(profile="ramp", initial=0.0, rate=400.0, maximum=994.8),
    dict(profile="ramp", initial=300.0, rate=250.0, maximum=900.0, start_time=0.4),
    dict(profile="ramp", initial=900.0, rate=-500.0, maximum=100.0, start_time=0.1),
])
def test_spin_angle_is_the_integral_of_the_speed_profile(profile):
    """evaluate.spin_angle (closed form) against scipy's quad of the scenario's own
    SpeedProfile.speed (piecewise linear; quad with the breakpoints: 1e-9 relative)."""
    from scipy.integrate import quad

    from onboard.design.optimise.evaluate import spin_angle
    from onboard.simulate.scenario import SpeedProfile

    speed = SpeedProfile(**profile)
    parameters = speed.engine_parameters()
    for t in (0.05, 0.3, 0.9, 2.5, 4.0):
        points = [p for p in (speed.start_time, speed.ramp_end_time) if 0 < p < t]
        exact, _ = quad(speed.speed, 0.0, t, points=points or None, epsabs=0, epsrel=1e-12)
        assert spin_angle(parameters, t) == pytest.approx(exact, rel=1e-9)


def test_settle_meets_the_shock_at_the_full_runs_phase(tmp_path):
    """Shock 1 (80 ms window) started 0.3 s before it (with the spin angle of the full run)
    against the run from 0: the same peaks within 1 % (measured over shocks 1 - 3: DE 145.6
    against 145.8 N, NDE 155.1 both; the unbalance response is not quite settled after 0.3 s).
    Started with the spin angle 0 instead (the unbalance phase shifted by Omega 0.7 s), the
    shock-1 DE peak is 101.4 N against 145.8 N (measured), far outside."""
    from onboard.design.optimise.evaluate import Evaluator

    def peaks(case):
        ev = Evaluator(load_problem(_problem(tmp_path, case)), linear=False)
        return ev.transient(ev.baseline)[0]
    text = 'end = "1.1 s"\nshock_windows = "80 ms"\n'
    full, settled = peaks(text), peaks(text + 'settle = "0.3 s"\n')
    assert full["peak_contact_load.shock.DE"] > 100.0
    for tdb in ("DE", "NDE"):
        key = f"peak_contact_load.shock.{tdb}"
        assert settled[key] == pytest.approx(full[key], rel=0.01)
