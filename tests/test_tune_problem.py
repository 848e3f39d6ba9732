"""Design problem files: a valid file loads with SI values; every bad input is a one-line
InputError naming the file and the field."""

import pytest
from tune_problems import (
    RIG_MODEL,
    RIG_SHOCK,
    objective,
    rig_problem,
    shock_case,
    variable,
)

from onboard.errors import InputError
from onboard.design.optimise.problem import CLEARANCE_RATIO, Variable, load_problem

MODEL = RIG_MODEL
SHOCK = RIG_SHOCK

GOOD = rig_problem(
    variable("controllers.augmented_pid.proportional_gain", "1.5 kA/m", "6000 A/m", "log"),
    variable(CLEARANCE_RATIO, 0.25, 0.5),
    shock_case(end="1.1 s", window=("990 ms", "1.1 s")),
    objective("peak_contact_load", "0.1 kN", tdb="DE"),
    """[constraints]
speeds = ["0 rpm", "9500 rpm"]
speed_points = 3
current_saturation = "report"
""")


def write(tmp_path, text):
    path = tmp_path / "problem.toml"
    path.write_text(text)
    return path


def test_good_file_in_si(tmp_path):
    problem = load_problem(write(tmp_path, GOOD))
    gain = problem.variables[0]
    assert (gain.lower, gain.upper, gain.scale) == (1500.0, 6000.0, "log")
    assert problem.load_cases[0].window == pytest.approx((0.99, 1.1), rel=1e-12)
    assert problem.objectives[0].reference == pytest.approx(100.0)
    # 9500 rpm = 9500 * 2 pi / 60 rad/s, three equally spaced speeds
    assert problem.constraints.speeds == pytest.approx((0.0, 497.418836818, 994.837673637))
    assert not problem.constraints.enforced("current_saturation.shock")
    assert problem.constraints.enforced("sensitivity_peak")


def test_log_scale_round_trip_and_geometric_midpoint():
    v = Variable("k", 100.0, 10000.0, "log")
    assert v.from_unit(0.5) == pytest.approx(1000.0, rel=1e-12)   # geometric mean
    assert v.to_unit(v.from_unit(0.3)) == pytest.approx(0.3, abs=1e-12)
    w = Variable("r", 0.25, 0.5, "linear")
    assert w.from_unit(0.5) == pytest.approx(0.375)


BAD = [
    ('scale = "log"', 'scale = "cubic"', "variables.0.scale"),
    ('lower = "1.5 kA/m"', 'lower = "7000 A/m"', "variables.0.upper"),
    ('tdb = "DE"', 'station = "x"', "objectives.0.tdb"),
    ('kind = "peak_contact_load"', 'kind = "peak_noise"', "objectives.0.kind"),
    ('load_case = "shock"', 'load_case = "quake"', "objectives.0.load_case"),
    ('window = ["990 ms", "1.1 s"]', 'window = ["990 ms", "2 s"]', "load_cases.0.window"),
    ('end = "1.1 s"', 'end = "1.1 kg"', "load_cases.0.end"),
    ('speed_points = 3', 'speed_points = 0', "constraints.speed_points"),
    ('current_saturation = "report"', 'current_saturation = "maybe"', "constraints.current_saturation"),
    ('upper = 0.5', 'upper = 1.5', "variables.1.lower"),
    (f'scenario = "{SHOCK}"', 'scenario = "missing.toml"', "load_cases.0.scenario"),
    ('[constraints]', '[constraints]\nmax_sensitivity = 0.5', "constraints.max_sensitivity"),
    ('[constraints]', '[gradient]\nsurrogate = "softmax"\n[constraints]', "gradient.surrogate"),
]


@pytest.mark.parametrize("old,new,field", BAD)
def test_bad_input_is_one_line(tmp_path, old, new, field):
    assert old in GOOD
    path = write(tmp_path, GOOD.replace(old, new, 1))
    with pytest.raises(InputError) as info:
        load_problem(path)
    message = str(info.value)
    assert "\n" not in message
    assert info.value.field == field
    assert str(path) in message


def test_unknown_key_and_missing_model(tmp_path):
    with pytest.raises(InputError) as info:
        load_problem(write(tmp_path, "colour = 'red'\n" + GOOD))
    assert info.value.field == "colour"
    with pytest.raises(InputError) as info:
        load_problem(write(tmp_path, GOOD.replace(f'model = "{MODEL}"', "")))
    assert info.value.field == "model"
    with pytest.raises(InputError):
        load_problem(tmp_path / "absent.toml")


def test_parameter_unknown_to_the_system(tmp_path):
    """A variable that is no parameter of the built system fails when the problem is set
    up for evaluation, with the problem file and the variable's field."""
    from onboard.design.optimise.evaluate import Evaluator
    text = GOOD.replace("controllers.augmented_pid.proportional_gain",
                        "controllers.augmented_pid.proportional_gian")
    with pytest.raises(InputError) as info:
        Evaluator(load_problem(write(tmp_path, text)), linear=False)
    assert info.value.field == "variables.0.name"
    assert "\n" not in str(info.value)
