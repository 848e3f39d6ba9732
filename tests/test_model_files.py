"""Model files: the examples load into SI dataclasses; wrong files give ONE line naming the
file, the field and the value.

Oracles: unit definitions, closed-form masses and inertias of tubes (hand formulas in the
tests, independent of the loader), Cowper's shear coefficient for a solid circular section
(6 (1 + nu) / (7 + 6 nu) = 0.88636 for nu = 0.3, Cowper 1966 Table 1) and sha256 of the
file bytes.
"""

import hashlib
import math
from pathlib import Path

import pytest
from conftest import RIG_ELECTROMAGNET, one_line_input_error, steel_shaft

from onboard.errors import InputError
from onboard.codegen.model import load_model

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "models"

BASE = '''
name = "t"
''' + steel_shaft("30 mm", "500 mm", 10) + '''[discs.d]
position = "250 mm"
mass = "2 kg"
diametral_inertia = "0.01 kg m^2"
polar_inertia = "0.02 kg m^2"
[unbalances.u]
position = "250 mm"
mass_radius = "17 g mm"
phase = "0 deg"
[sensors.S1]
position = "60 mm"
[ambs.A]
position = "50 mm"
sensor = "S1"
bias_current = "1 A"
current_limits = ["0 A", "3 A"]
amplifier_bandwidth = "2 kHz"
force_law = "nonlinear"
[ambs.A.electromagnet]
''' + RIG_ELECTROMAGNET + '''[[ambs.A.action_lines]]
name = "A_45"
angle = "45 deg"
controller = "pid"
[controllers.pid]
proportional_gain = "6850 A/m"
integral_gain = "1e5 A/(m s)"
derivative_gain = "5 A s/m"
derivative_filter_frequency = "1.5 kHz"
[[controllers.pid.filters]]
kind = "low_pass"
order = 2
frequency = "3 kHz"
damping_ratio = 0.7
[linear_bearings.B]
position = "450 mm"
stiffness = "1e6 N/m"
[reduction]
modes = 6
damping_ratio = 0.01
'''


def write(tmp_path, text, name="model.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_base_file_loads_in_si(tmp_path):
    model = load_model(write(tmp_path, BASE))
    assert model.shaft.length == pytest.approx(0.5, rel=1e-12)
    amb = model.ambs[0]
    assert amb.electromagnet.air_gap == pytest.approx(0.432e-3, rel=1e-12)
    assert amb.electromagnet.pole_angle == pytest.approx(math.pi / 8, rel=1e-12)
    assert amb.action_lines[0].angle == pytest.approx(math.pi / 4, rel=1e-12)
    assert amb.amplifier_bandwidth == 2000.0
    assert (amb.current_min, amb.current_max) == (0.0, 3.0)
    assert model.unbalances[0].mass_radius == pytest.approx(17e-6, rel=1e-12)
    assert model.controllers["pid"].integral_gain == 1e5
    assert model.materials["steel"].shear_modulus == pytest.approx(210e9 / 2.6, rel=1e-12)
    # Cowper (1966), solid circle, nu = 0.3
    assert model.shaft.sections[0].shear_coefficient == pytest.approx(7.8 / 8.8, rel=1e-12)
    assert model.reduction.modes == 6
    assert model.linear_bearings[0].stiffness_z == 1e6


def test_examples_load_and_hash(tmp_path):
    files = sorted(EXAMPLES.glob("*.toml"))
    assert len(files) >= 4
    for path in files:
        model = load_model(path)
        assert model.file_hash == hashlib.sha256(path.read_bytes()).hexdigest()
        assert len(model.structure_hash()) == 64


def test_benchmark_rotor_contents():
    model = load_model(EXAMPLES / "benchmark_amb_rotor.toml")
    assert model.shaft.element_count == 40
    assert model.reduction.modes == 10
    assert len(model.action_lines) == 4
    assert {round(math.degrees(line.angle)) for _, line in model.action_lines} == {45, 135}
    for amb in model.ambs:      # non-collocated sensors
        assert abs(model.sensor(amb.sensor).position - amb.position) > 0.01
    kinds = [f.kind for f in model.controllers["augmented_pid"].filters]
    assert kinds == ["lead_lag", "low_pass"]
    # disc from geometry: hand formula of a tube 120 x 25 mm bore, 25 mm thick
    disc = model.discs[0]
    mass = 7850 * math.pi / 4 * (0.120**2 - 0.025**2) * 0.025
    assert disc.mass == pytest.approx(mass, rel=1e-12)
    assert disc.polar_inertia == pytest.approx(mass * (0.120**2 + 0.025**2) / 8, rel=1e-12)
    assert disc.diametral_inertia == pytest.approx(
        mass * (3 * (0.060**2 + 0.0125**2) + 0.025**2) / 12, rel=1e-12)
    # total mass close to the seed's 6.5 kg (4.1.1); 2 % is the reconstruction's looseness
    shaft_mass = sum(7850 * math.pi / 4 * (s.outer_diameter**2 - s.inner_diameter**2) * s.length
                     for s in model.shaft.sections)
    total = shaft_mass + disc.mass + sum(a.mass for a in model.added_masses)
    assert total == pytest.approx(6.5, rel=0.02)


def test_structure_hash_ignores_parameters_but_not_structure(tmp_path):
    base = load_model(write(tmp_path, BASE))
    gains = load_model(write(tmp_path, BASE.replace('"6850 A/m"', '"7000 A/m"')
                             .replace('"17 g mm"', '"32 g mm"'), "b.toml"))
    mesh = load_model(write(tmp_path, BASE.replace("elements = 10", "elements = 12"), "c.toml"))
    law = load_model(write(tmp_path, BASE.replace('"nonlinear"', '"linear"'), "d.toml"))
    assert base.structure_hash() == gains.structure_hash()
    assert base.file_hash != gains.file_hash
    assert base.structure_hash() != mesh.structure_hash()
    assert base.structure_hash() != law.structure_hash()
    changed = base.with_parameters({"controllers.pid.proportional_gain": 7000.0,
                                    "controllers.pid.filters.0.frequency": 2500.0})
    assert changed.controllers["pid"].proportional_gain == 7000.0
    assert changed.controllers["pid"].filters[0].frequency == 2500.0
    assert changed.structure_hash() == base.structure_hash()
    assert base.controllers["pid"].proportional_gain == 6850.0      # frozen original intact


# (description, text to replace, replacement, field expected in the message, value expected)
WRONG = [
    ("missing name", 'name = "t"\n', "", "name", "<missing>"),
    ("missing shaft length", 'length = "500 mm"\n', "", "shaft.sections[0].length", "<missing>"),
    ("wrong type of elements", "elements = 10", 'elements = "ten"', "shaft.sections[0].elements", "ten"),
    ("zero elements", "elements = 10", "elements = 0", "shaft.sections[0].elements", "0"),
    ("wrong unit of a length", 'length = "500 mm"', 'length = "500 kg"', "shaft.sections[0].length", "500 kg"),
    ("negative length", 'length = "500 mm"', 'length = "-500 mm"', "shaft.sections[0].length", "-500 mm"),
    ("zero length", 'length = "500 mm"', 'length = 0', "shaft.sections[0].length", "0"),
    ("inner >= outer", 'outer_diameter = "30 mm"', 'outer_diameter = "30 mm"\ninner_diameter = "31 mm"',
     "shaft.sections[0].inner_diameter", "31 mm"),
    ("negative mass", 'mass = "2 kg"', 'mass = "-2 kg"', "discs.d.mass", "-2 kg"),
    ("zero mass", 'mass = "2 kg"', 'mass = 0.0', "discs.d.mass", "0.0"),
    ("zero air gap", 'air_gap = "0.432 mm"', 'air_gap = "0 mm"', "ambs.A.electromagnet.air_gap", "0 mm"),
    ("negative air gap", 'air_gap = "0.432 mm"', 'air_gap = "-0.4 mm"', "ambs.A.electromagnet.air_gap", "-0.4 mm"),
    ("sensor outside the shaft", 'position = "60 mm"', 'position = "600 mm"', "sensors.S1.position", "600 mm"),
    ("sensor before the shaft", 'position = "60 mm"', 'position = "-1 mm"', "sensors.S1.position", "-1 mm"),
    ("NaN", 'mass = "2 kg"', "mass = nan", "discs.d.mass", "nan"),
    ("inf", 'density = "7850 kg/m^3"', "density = inf", "materials.steel.density", "inf"),
    ("unknown key", 'turns = 138', 'turns = 138\nturn_count = 3', "ambs.A.electromagnet.turn_count", "3"),
    ("feedforward gain in the units of a derivative gain", 'derivative_gain = "5 A s/m"',
     'derivative_gain = "5 A s/m"\nbase_acceleration_gain = "-0.02 A s/m"',
     "controllers.pid.base_acceleration_gain", "-0.02 A s/m"),
    ("unknown top-level key", 'name = "t"', 'name = "t"\ngravitty = false', "gravitty", "False"),
    ("unknown force law", '"nonlinear"', '"quadratic"', "ambs.A.force_law", "quadratic"),
    ("unknown sensor", 'sensor = "S1"', 'sensor = "S9"', "ambs.A.sensor", "S9"),
    ("unknown controller", 'controller = "pid"', 'controller = "pd"', "ambs.A.action_lines[0].controller", "pd"),
    ("unknown material", 'material = "steel"', 'material = "brass"', "shaft.sections[0].material", "brass"),
    ("bias outside limits", 'bias_current = "1 A"', 'bias_current = "4 A"', "ambs.A.current_limits", "3 A"),
    ("limits not a pair", '["0 A", "3 A"]', '["3 A"]', "ambs.A.current_limits", "3 A"),
    ("bad gain unit", '"6850 A/m"', '"6850 N/m"', "controllers.pid.proportional_gain", "6850 N/m"),
    ("unknown filter kind", 'kind = "low_pass"', 'kind = "high_pass"', "controllers.pid.filters[0].kind", "high_pass"),
    ("filter key of another kind", 'order = 2', 'order = 2\nzero_damping = 0.3',
     "controllers.pid.filters[0].zero_damping", "0.3"),
    ("too many modes", "modes = 6", "modes = 1000", "reduction.modes", "1000"),
    ("boolean as number", 'turns = 138', 'turns = true', "ambs.A.electromagnet.turns", "True"),
    ("gravity not a boolean", 'name = "t"', 'name = "t"\ngravity = "yes"', "gravity", "yes"),
    ("wrong poisson ratio", "poisson_ratio = 0.3", "poisson_ratio = 0.7", "materials.steel.poisson_ratio", "0.7"),
    ("angle with a length unit", 'angle = "45 deg"', 'angle = "45 mm"', "ambs.A.action_lines[0].angle", "45 mm"),
    ("negative stiffness", 'stiffness = "1e6 N/m"', 'stiffness = "-1e6 N/m"', "linear_bearings.B.stiffness", "-1e6 N/m"),
]


@pytest.mark.parametrize("description, old, new, field, value", WRONG, ids=[w[0] for w in WRONG])
def test_wrong_model_file_gives_one_line(tmp_path, description, old, new, field, value):
    assert old in BASE, description
    path = write(tmp_path, BASE.replace(old, new, 1), "wrong_model.toml")
    message = one_line_input_error(load_model, path, field, value)
    assert f": {field} = " in message, message


def test_unknown_key_lists_the_allowed_ones(tmp_path):
    path = write(tmp_path, BASE.replace("turns = 138", "turns = 138\nturn_count = 3"))
    with pytest.raises(InputError, match="one of: pole_angle, pole_area, turns"):
        load_model(path)


def test_unreadable_and_invalid_toml(tmp_path):
    with pytest.raises(InputError, match="readable"):
        load_model(tmp_path / "absent.toml")
    with pytest.raises(InputError, match="valid TOML") as info:
        load_model(write(tmp_path, "name = \n[[["))
    assert "\n" not in str(info.value)


def test_parameters_are_the_controller_realisation_parameters():
    """Model.parameters() lists, for each controller, exactly the names the controller's
    realisation reads (codegen.controller.controller_parameters), so that every override of
    a controller parameter does something."""
    from onboard.codegen.controller import controller_parameters

    model = load_model(EXAMPLES / "benchmark_amb_rotor.toml")
    listed = {k for k in model.parameters() if k.startswith("controllers.augmented_pid.")}
    read = {f"controllers.augmented_pid.{name}"
            for name, _, _ in controller_parameters(model.controllers["augmented_pid"])}
    assert listed == read


def test_models_compare_and_hash_by_content():
    a = load_model(EXAMPLES / "benchmark_amb_rotor.toml")
    b = load_model(EXAMPLES / "benchmark_amb_rotor.toml")
    assert a == b and hash(a) == hash(b)
    changed = a.with_parameters({"unbalances.disc.phase": 1.0})
    assert changed != a and {a: 1}[b] == 1


def test_simply_supported_example_is_slender_enough_for_the_euler_bernoulli_test():
    """The example claims that shear and rotary inertia move its first three frequencies by
    ~0.1 %, well inside the engine test's 0.5 %. Oracle: the exact Timoshenko frequencies of
    a simply supported beam, k = n pi / L, lower root of
    (rho I rho / (kS G)) w^4 - (rho A + rho I k^2 (1 + E / (kS G))) w^2 + E I k^4 = 0."""
    model = load_model(EXAMPLES / "simply_supported_shaft.toml")
    (section,) = model.shaft.sections
    material = model.materials[section.material]
    rho, e, g, ks = material.density, material.young_modulus, material.shear_modulus, section.shear_coefficient
    d, length = section.outer_diameter, section.length
    area, inertia = math.pi * d**2 / 4, math.pi * d**4 / 64
    for n in (1, 2, 3):
        k = n * math.pi / length
        euler = k**2 * math.sqrt(e * inertia / (rho * area))
        a = rho * inertia * rho / (ks * g)
        b = -(rho * area + rho * inertia * k**2 * (1 + e / (ks * g)))
        c = e * inertia * k**4
        timoshenko = math.sqrt((-b - math.sqrt(b * b - 4 * a * c)) / (2 * a))
        assert 0 < 1 - timoshenko / euler < 1.5e-3
    # the 1e10 N/m supports are at least 1e5 times stiffer than the beam at mid-span
    assert all(b.stiffness_z > 1e5 * 48 * e * inertia / length**3 for b in model.linear_bearings)


MODEL_FILES = sorted(EXAMPLES.glob("*.toml")) + [EXAMPLES.parents[0] / "academic_rig" / "model.toml"]


@pytest.mark.parametrize("path", MODEL_FILES, ids=[p.stem for p in MODEL_FILES])
def test_every_parameter_has_a_declared_unit_kind(path):
    """Model.parameter_kinds() (from the field declarations) names exactly the parameters,
    each with a codegen.units kind, so scenario overrides need no table of their own."""
    from onboard.codegen.units import KINDS

    model = load_model(path)
    kinds = model.parameter_kinds()
    assert list(kinds) == list(model.parameters())
    assert set(kinds.values()) <= set(KINDS)
    for name, kind in kinds.items():
        last = name.split(".")[-1]
        expected = {"proportional_gain": "proportional_gain", "bias_current": "current",
                    "amplifier_bandwidth": "frequency", "mass_radius": "mass_radius",
                    "phase": "angle", "stiffness_x": "stiffness", "damping_z": "damping",
                    "base_acceleration_gain": "feedforward_gain"}.get(last)
        assert expected is None or kind == expected, (name, kind)


def test_check_override_converts_and_checks_like_the_file(tmp_path):
    from onboard.codegen.model import check_override

    model = load_model(write(tmp_path, BASE))
    assert check_override(model, "ambs.A.amplifier_bandwidth", "18000 rpm") == pytest.approx(300.0)
    assert check_override(model, "controllers.pid.proportional_gain", "7 kA/m") == pytest.approx(7000.0)
    assert check_override(model, "controllers.pid.filters.0.damping_ratio", 0.5) == 0.5
    for name, value, field in (("unbalances.u.mass_radius", "17 kg", "overrides.u"),
                               ("ambs.A.bias_current", "-1 A", "overrides.bias"),
                               ("controllers.pid.filters.0.frequency", 0.0, "overrides.f"),
                               ("controllers.pid.proportional_gian", 1.0, "overrides.typo")):
        with pytest.raises(InputError) as info:
            check_override(model, name, value, file="s.toml", field=field)
        assert info.value.field == field and "\n" not in str(info.value)
        assert str(info.value).startswith(f"s.toml: {field} = ")
