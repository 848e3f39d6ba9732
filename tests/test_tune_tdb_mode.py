"""Damping section for the first coupled rotor-TDB mode (design/optimise/tdb_mode.py).

Section polynomials against their closed-form values; the realisation through the
controller's filter chain against the product C(s) F(s); on the academic rig, the
closed-loop damping ratio of the coupled mode (simulate.linearise with the TDB contact
stiffness k_eq) with and without the section, and zone A / stability without contact.
"""

import math
from pathlib import Path

import numpy as np
import pytest

from onboard.codegen import controller as controller_module
from onboard.codegen.model.load import load_model
from onboard.codegen.rhs import build_system
from onboard.codegen.stations import Station
from onboard.codegen.tdb.config import parse_tdbs
from onboard.simulate.linearise import Linearizer
from onboard.design.optimise import constraints as cons
from onboard.design.optimise import tdb_mode

ROOT = Path(__file__).resolve().parents[1]
RIG = ROOT / "examples" / "academic_rig" / "model.toml"
RPM = 2 * math.pi / 60


@pytest.mark.parametrize("frequency, width, gain, phase",
                         [(250.0, 0.2, 1.3, 0.2), (100.0, 0.05, 0.8, -0.5), (40.0, 0.7, 2.0, 1.2)])
def test_section_closed_form_values(frequency, width, gain, phase):
    """F(0) = 1, F(j w0) = G e^(j phi), F(inf) = 1 + 2 zeta G sin(phi), and F = 1 + BP(s)
    (G cos phi - 1 + G sin phi s/w0) at other frequencies; rounding-level tolerances
    (1e-12 relative, 1e-9 at 1e9 Hz where the next term is ~ w0/w ~ 1e-7 of F)."""
    f = tdb_mode.section_response
    assert f(frequency, width, gain, phase, 0.0) == pytest.approx(1.0, rel=1e-12)
    assert f(frequency, width, gain, phase, frequency) == pytest.approx(
        gain * np.exp(1j * phase), rel=1e-12)
    assert abs(f(frequency, width, gain, phase, 1e9) - (1 + 2 * width * gain * math.sin(phase))) < 1e-5
    w0 = 2 * math.pi * frequency
    for fr in (0.3 * frequency, 1.7 * frequency):
        s = 2j * math.pi * fr
        band = 2 * width * w0 * s / (s * s + 2 * width * w0 * s + w0 * w0)
        expected = 1 + band * (gain * math.cos(phase) - 1 + gain * math.sin(phase) * s / w0)
        assert f(frequency, width, gain, phase, fr) == pytest.approx(expected, rel=1e-12)
    neutral = f(frequency, tdb_mode.NEUTRAL["width"], 1.0, 0.0, np.geomspace(1, 1e4, 50))
    assert np.allclose(neutral, 1.0, rtol=0, atol=1e-12)


@pytest.fixture(scope="module")
def rig():
    model = load_model(RIG)
    tdbs = parse_tdbs(model.tdb_tables, model.file)
    stations = [Station(f"tdb.{t.name}", t.position) for t in tdbs]
    contact = tdb_mode.contact_stiffness(tdbs)
    baseline = Linearizer(build_system(model, extra_stations=stations, tdbs=()))
    mode = tdb_mode.coupled_mode(baseline, contact, speed=9500 * RPM)
    extended, index = tdb_mode.with_section(model, "augmented_pid", mode.frequency)
    linearizer = Linearizer(build_system(extended, extra_stations=stations, tdbs=()))
    return dict(model=model, extended=extended, index=index, contact=contact, mode=mode,
                baseline=baseline, linearizer=linearizer)


def test_contact_stiffness_is_the_series_ribbon_bearing_value(rig):
    """k_eq = k_rd k_brg / (k_rd + k_brg) (docs/tdb.md: 2.86e6 N/m for the rig)."""
    for t in parse_tdbs(rig["model"].tdb_tables, rig["model"].file):
        k_rd, k_brg = t["ribbon_stiffness"], t["bearing_stiffness"]
        assert rig["contact"][f"tdb.{t.name}"] == pytest.approx(k_rd * k_brg / (k_rd + k_brg),
                                                               rel=1e-12)


def test_section_realisation_in_the_controller(rig):
    """The appended transfer_function filter with the section's coefficients in p realises
    C(s) F(s): python-control's C of the extended model at neutral coefficients equals the
    baseline C (1e-10), and the symbolic realisation with the design's coefficients equals
    C F at 10 frequencies (1e-9 relative: double-precision state-space solve)."""
    base = rig["model"].controllers["augmented_pid"]
    extended = rig["extended"].controllers["augmented_pid"]
    omega = 2 * math.pi * np.geomspace(5, 2000, 10)
    c_base = np.asarray(controller_module.transfer_function(base)(1j * omega))
    c_neutral = np.asarray(controller_module.transfer_function(extended)(1j * omega))
    assert np.allclose(c_neutral, c_base, rtol=1e-10)
    design = dict(frequency=rig["mode"].frequency, width=0.2, gain=1.3, phase=0.2)
    overrides = tdb_mode.section_overrides("augmented_pid", rig["index"], design)
    values = {name.removeprefix("controllers.augmented_pid."): v for name, v in overrides.items()}
    realised = controller_module.symbolic_state_space(extended, values).frequency_response(omega)
    expected = c_base * tdb_mode.section_response(**design, f=omega / (2 * math.pi))
    assert np.allclose(realised, expected, rtol=1e-9)


def test_coupled_mode_is_contact_dominated(rig):
    """The mode found stores >= half of its strain energy in the contacts (2 dlnf/dlnk
    >= 0.5) and is absent without contact: no closed-loop mode of the levitated rotor lies
    within 5 % of its frequency."""
    mode = rig["mode"]
    print(f"coupled rotor-TDB mode {mode.frequency:.1f} Hz, zeta {mode.damping_ratio:.4f}, "
          f"contact share {mode.contact_share:.3f}")
    assert mode.contact_share >= 0.5
    free = rig["baseline"].linearise({}, speed=9500 * RPM).state_matrix
    ev = np.linalg.eigvals(free)
    f = ev.imag[ev.imag > 0] / (2 * math.pi)
    assert np.min(np.abs(f / mode.frequency - 1)) > 0.05


def test_contact_share_equals_a_central_difference_of_every_mode(rig):
    """Oracle for the share s = 2 dlnf/dlnk of every mode below 2 kHz (the eigenvector
    sensitivity of contact_modes): an independent central difference of the eigenvalues at
    k (1 +- 1e-5), each matched to the unperturbed one by nearest eigenvalue (the step moves
    them by ~1e-5 of their frequency, far below the 2.6 Hz between the closest pair, 239.9 /
    242.5 Hz, so the matching is unambiguous). Tolerance 1e-4 absolute: the truncation error
    of the difference is O(1e-10), the rest rounding of eigenvalues of a 100-state matrix.
    The former +10 % step with nearest-frequency matching gave -0.62 for the 375 Hz mode."""
    lin, contact, speed = rig["baseline"], rig["contact"], 9500 * RPM
    modes = tdb_mode.contact_modes(lin, contact, speed=speed)
    h = 1e-5

    def eigenvalues(scale):
        a = lin.linearise(None, speed=speed,
                          contact_stiffness={k: scale * v for k, v in contact.items()}).state_matrix
        return np.linalg.eigvals(a)

    up, down = eigenvalues(1 + h), eigenvalues(1 - h)
    base = eigenvalues(1.0)
    assert len(modes) >= 10
    for m in modes:
        lam = base[np.argmin(np.abs(base.imag - 2 * math.pi * m.frequency))]
        lam_up = up[np.argmin(np.abs(up - lam))]
        lam_down = down[np.argmin(np.abs(down - lam))]
        share = 2 * math.log(lam_up.imag / lam_down.imag) / math.log((1 + h) / (1 - h))
        assert m.contact_share == pytest.approx(share, abs=1e-4), m
        assert -1e-3 <= m.contact_share <= 1.0 + 1e-3, m


def test_section_raises_coupled_mode_damping(rig):
    """With the section at the coupled mode (zeta_s 0.2, G 1.3, phi 0.2 rad: a design found
    by a grid over width, gain and phase) the coupled mode's damping ratio rises by more
    than 50 % over the baseline (neutral section); without contact the closed loop stays
    stable at 0, 4750 and 9500 rpm, and its least damping ratio stays above the problem's
    0.001. Zone A is NOT kept (the former claim): the peak |S| with the lightly damped modes
    refined (constraints.ModalSensitivity.peaks) is above the 400-point grid's, 3.35 at
    570.7 Hz at 0 rpm (design.sensitivity's solve-based value 3.3496), zone B."""
    lin = rig["linearizer"]
    mode = rig["mode"]
    neutral = tdb_mode.section_overrides("augmented_pid", rig["index"],
                                         dict(frequency=mode.frequency, **tdb_mode.NEUTRAL))
    design = tdb_mode.section_overrides("augmented_pid", rig["index"],
                                        dict(frequency=mode.frequency, width=0.2, gain=1.3,
                                             phase=0.2))
    off = tdb_mode.coupled_mode(lin, rig["contact"], neutral, 9500 * RPM, near=mode.frequency)
    on = tdb_mode.coupled_mode(lin, rig["contact"], design, 9500 * RPM, near=mode.frequency)
    assert off.damping_ratio == pytest.approx(mode.damping_ratio, rel=1e-8)
    frequencies = np.geomspace(1.0, 3000.0, 400)
    peaks, least = {}, {}
    for rpm in (0.0, 4750.0, 9500.0):
        for label, overrides in (("off", neutral), ("on", design)):
            a = lin.linearise(overrides, speed=rpm * RPM)
            ev = np.linalg.eigvals(a.state_matrix)
            assert np.max(ev.real) < 0.0
            osc = ev[ev.imag > 1.0]
            least[label, rpm] = float(np.min(-osc.real / np.abs(osc)))
            peaks[label, rpm] = cons.sensitivity_peak(a.state_matrix, a.disturbance_inputs,
                                                      a.measured_rows, frequencies)[0]
    print(f"coupled mode: off {off.frequency:.1f} Hz zeta {off.damping_ratio:.4f}; "
          f"on {on.frequency:.1f} Hz zeta {on.damping_ratio:.4f}; peaks {peaks}; least {least}")
    assert on.damping_ratio > 1.5 * off.damping_ratio
    assert min(least["on", rpm] for rpm in (0.0, 4750.0, 9500.0)) > 0.001
    a = lin.linearise(design, speed=0.0)
    refined = max(p for p, _ in cons.ModalSensitivity(
        a.state_matrix, a.disturbance_inputs, a.measured_rows).peaks(frequencies))
    assert refined >= peaks["on", 0.0] - 1e-9      # a max over a superset of the grid
    assert refined > 3.0                           # zone B: the refined peak at 570.7 Hz


def _problem_text(extra_variables: str, section: str) -> str:
    text = (ROOT / "examples" / "optimisation" / "pid_feedforward_section.toml").read_text()
    start = text.index("[tdb_mode_damping]")
    end = text.index("# The shocks are 1 s apart")
    text = text[:start] + section + extra_variables + text[end:]
    examples = ROOT / "examples"
    return text.replace('"../academic_rig/', f'"{examples}/academic_rig/').replace(
        'scenario = "harmonic', f'scenario = "{examples}/optimisation/harmonic')


def test_problem_section_switch_and_errors(tmp_path):
    """[tdb_mode_damping] parses with its fixed values; a section variable without the
    table, an unknown section field and an unknown key are one-line InputErrors."""
    from onboard.errors import InputError
    from onboard.design.optimise.problem import load_problem

    def write(text):
        path = tmp_path / "problem.toml"
        path.write_text(text)
        return path

    variable = '[[variables]]\nname = "tdb_mode_damping.phase"\nlower = 0.0\nupper = 0.6\n\n'
    path = write(_problem_text(variable, '[tdb_mode_damping]\ncontroller = "augmented_pid"\n'
                                         'width = 0.25\nfrequency = "240 Hz"\nphase = "5 deg"\n\n'))
    problem = load_problem(path)
    switch = problem.tdb_mode_damping
    assert (switch.controller, switch.width, switch.frequency) == ("augmented_pid", 0.25, 240.0)
    assert switch.phase == pytest.approx(math.radians(5.0), rel=1e-12)
    assert "tdb_mode_damping.phase" in [v.name for v in problem.variables]
    for bad_section, bad_variable, field in (
            ("", variable, "variables.7.name"),
            ('[tdb_mode_damping]\ncontroller = "augmented_pid"\n\n',
             variable.replace(".phase", ".colour"), "variables.7.name"),
            ('[tdb_mode_damping]\ncontroller = "augmented_pid"\nspeed = 3\n\n', "",
             "tdb_mode_damping.speed")):
        path.write_text(_problem_text(bad_variable, bad_section))
        with pytest.raises(InputError) as error:
            load_problem(path)
        assert error.value.field == field, str(error.value)
        assert "\n" not in str(error.value)


def test_tuned_model_file_carries_the_section(tmp_path, rig):
    """write_tuned_model appends the section table; the written file loads and its
    controller is C(s) F(s) of the design (1e-10 relative)."""
    from onboard.design.optimise.model_writer import write_tuned_model
    design = dict(frequency=rig["mode"].frequency, width=0.2, gain=1.3, phase=0.2)
    out = write_tuned_model(RIG, {"controllers.augmented_pid.base_acceleration_gain": -0.03},
                            {"controllers.augmented_pid.base_acceleration_gain": "A*s^2/m"},
                            tmp_path / "model_tuned.toml",
                            append_filters={"augmented_pid": [tdb_mode.section_table(design)]})
    # the written file refers to no other file; load it where it is
    tuned = load_model(out)
    c = tuned.controllers["augmented_pid"]
    assert c.base_acceleration_gain == pytest.approx(-0.03, rel=1e-12)
    omega = 2 * math.pi * np.geomspace(5, 2000, 10)
    base = rig["model"].controllers["augmented_pid"]
    expected = np.asarray(controller_module.transfer_function(base)(1j * omega)) * \
        tdb_mode.section_response(**design, f=omega / (2 * math.pi))
    assert np.allclose(np.asarray(controller_module.transfer_function(c)(1j * omega)), expected,
                       rtol=1e-10)
