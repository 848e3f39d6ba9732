"""Constraints against independent cases: closed-form damping of a 2-state oscillator,
an unstable rig controller flagged, the zone-A peak against design.study.sensitivity's
(solve-based) peak, AMB capacity against the seed's k_i, current headroom by hand."""

import math
from pathlib import Path

import numpy as np
import pytest

from onboard.design.optimise import constraints as cons

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "examples/academic_rig/model.toml"


def oscillator(frequency_hz, zeta):
    w = 2 * math.pi * frequency_hz
    return np.array([[0.0, 1.0], [-w * w, -2 * zeta * w]])


def test_damping_of_an_oscillator_closed_form():
    """x'' + 2 zeta w x' + w^2 x = 0 has eigenvalues with -Re/|lambda| = zeta exactly."""
    summary = cons.spectral_summary(oscillator(50.0, 0.03))
    assert summary["min_damping_ratio"] == pytest.approx(0.03, rel=1e-10)
    assert summary["min_damping_frequency_hz"] == pytest.approx(50.0 * math.sqrt(1 - 0.03**2), rel=1e-10)
    assert summary["spectral_abscissa"] == pytest.approx(-0.03 * 2 * math.pi * 50.0, rel=1e-10)
    assert cons.damping_constraint([summary], 0.01) == pytest.approx(0.01 - 0.03, rel=1e-9)
    # negative damping: unstable, zeta < 0, the constraint is violated
    unstable = cons.spectral_summary(oscillator(50.0, -0.01))
    assert unstable["spectral_abscissa"] > 0
    assert cons.damping_constraint([unstable], 0.0) > 0
    # the smooth (log-sum-exp) soft min is a lower bound: the smooth constraint is >= exact
    two = cons.spectral_summary(np.block([[oscillator(50.0, 0.03), np.zeros((2, 2))],
                                          [np.zeros((2, 2)), oscillator(80.0, 0.05)]]))
    assert cons.damping_constraint([two], 0.01, smooth=50.0) >= cons.damping_constraint([two], 0.01)


def test_sensitivity_of_a_scalar_loop_closed_form():
    """Plant 1/s, loop broken at the input: A = -k (closed), b = 1, c = -k gives
    S = 1 + c/(s - A) = s/(s + k); |S| -> 1 from below, peak 1 at high frequency."""
    k = 2 * math.pi * 10.0
    f = np.array([1.0, 10.0, 100.0])
    mag = cons.sensitivity_functions(np.array([[-k]]), np.array([[1.0]]), np.array([[-k]]), f)
    s = 2j * math.pi * f
    assert mag[:, 0] == pytest.approx(np.abs(s / (s + k)), rel=1e-12)


@pytest.fixture(scope="module")
def rig():
    from onboard.design import study
    model, system, linearizer = study.load(MODEL)
    return model, system, linearizer


def test_unstable_controller_is_flagged(rig):
    """Below the negative stiffness (K_P |k_i| < k_x: 200 A/m x 104.8 N/A = 2.1e4 N/m against
    k_x = 2.2e5 N/m) the levitated rotor is statically unstable: a positive real eigenvalue."""
    _, system, linearizer = rig
    lin = linearizer.linearise({"controllers.augmented_pid.proportional_gain": 200.0}, speed=0.0)
    summary = cons.spectral_summary(lin.state_matrix)
    assert summary["spectral_abscissa"] > 0
    good = cons.spectral_summary(linearizer.linearise({}, speed=0.0).state_matrix)
    assert good["spectral_abscissa"] < 0


def test_zone_a_peak_against_design_sensitivity(rig):
    """Eigen-decomposition S_j (this module) against design.study.sensitivity (a linear
    solve per frequency) at 9500 rpm: |S| on the grid to 1e-9 relative (two exact
    evaluations of one rational function: only rounding, amplified by cond(V) ~ 1e6,
    differs) and the refined peaks to 1e-7 (both refine between grid points to 1e-10 in
    log f)."""
    from onboard.design import study
    _, system, linearizer = rig
    f = np.geomspace(1.0, 5000.0, 600)
    _, report, summary = study.sensitivity(MODEL, 9500.0, frequencies=f)
    lin = linearizer.linearise({}, speed=9500 * 2 * math.pi / 60)
    mag = cons.sensitivity_functions(lin.state_matrix, lin.disturbance_inputs, lin.measured_rows, f)
    assert mag == pytest.approx(report["magnitude"].values, rel=1e-9)
    modal = cons.ModalSensitivity(lin.state_matrix, lin.disturbance_inputs, lin.measured_rows)
    for (peak, at), line in zip(modal.peaks(f), lin.lines):
        assert peak == pytest.approx(summary["lines"][line]["peak"], rel=1e-7)
        assert at == pytest.approx(summary["lines"][line]["peak_frequency_hz"], rel=1e-4)
    peak, _, _ = cons.sensitivity_peak(lin.state_matrix, lin.disturbance_inputs, lin.measured_rows, f)
    assert cons.sensitivity_constraint([peak], 3.0) == pytest.approx(peak / 3.0 - 1.0)
    assert peak < 3.0    # the committed rig controller is zone A (docs/academic_rig_reconstruction.md)


def test_amb_capacity_against_the_seed_current_stiffness(rig):
    """Eq. 2.17 at the centre, one coil at i_max, the other at 0: F = fc i_max^2 / l^2, and
    eq. 2.19 gives k_i = -4 fc I0 / l^2, so F = |k_i| i_max^2 / (4 I0). Seed Table 4.2:
    k_i = 104.8 N/A at I0 = 1 A (printed to 4 digits: 0.05 % tolerance)."""
    model = rig[0]
    capacity = cons.amb_capacity(model.ambs[0].electromagnet, 0.0, 3.0)
    assert capacity == pytest.approx(104.8 * 9.0 / 4.0, rel=5e-4)


def test_current_headroom_and_transient_constraints_by_hand():
    # bias 1 A in [0, 3] A: the upper coil I0 - i_c reaches 0 A at i_c = 1 A
    assert cons.current_headroom(1.0, 0.0, 3.0) == 1.0
    assert cons.current_headroom(2.0, 0.0, 3.0) == 1.0
    assert cons.saturation_constraint(np.array([0.2, -1.3, 0.5]), 1.0) == pytest.approx(0.3)
    assert cons.amb_capacity_constraint(np.array([-50.0, 100.0]), 200.0) == pytest.approx(-0.5)
    assert cons.tdb_capacity_constraint(np.array([0.0, 410.0]), 8200.0) == pytest.approx(-0.95)


def test_current_headroom_ranges():
    """Bias 1 A in [0, 3] A: no coil clipped for |i_c| <= 1 A; the driven coil reaches the
    amplifier's 3 A at |i_c| = 2 A (the other coil already cut off at 0 A)."""
    from onboard.design.optimise.constraints import current_headroom
    assert current_headroom(1.0, 0.0, 3.0) == 1.0
    assert current_headroom(1.0, 0.0, 3.0, "amplifier_maximum") == 2.0
    assert current_headroom(2.5, 0.0, 3.0, "both_coils") == 0.5


def test_current_range_field(tmp_path):
    from onboard.errors import InputError
    from onboard.design.optimise.problem import load_problem
    from tune_problems import rig_problem, variable, shock_case, objective
    text = rig_problem(variable("controllers.augmented_pid.proportional_gain", "1900 A/m", "2700 A/m"),
                       shock_case(), objective("peak_contact_load", "100 N", tdb="DE"))
    for value, expected in (('"amplifier_maximum"', "amplifier_maximum"), (None, "both_coils")):
        f = tmp_path / "p.toml"
        f.write_text(text + "[constraints]\n" + (f"current_range = {value}\n" if value else ""))
        assert load_problem(f).constraints.current_range == expected
    f.write_text(text + '[constraints]\ncurrent_range = "upper"\n')
    with pytest.raises(InputError, match="current_range"):
        load_problem(f)
