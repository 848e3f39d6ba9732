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


def _evaluator(tmp_path, text):
    from onboard.design.optimise.evaluate import Evaluator
    return Evaluator(load_problem(write(tmp_path, text)), linear=False)


def _case(end="1.03 s", window=("0.995 s", "1.03 s")):
    from tune_problems import shock_case
    return shock_case(end=end, window=window)


def test_clearance_ratio_per_tdb_baseline_is_the_files(tmp_path):
    """tdb_clearance_ratio.DE / .NDE start at the file's own ratios (108 um and 98 um over
    the 0.432 mm air gap of the nearest AMB: 0.25 and 0.22685) and set only their TDB."""
    text = rig_problem(variable(f"{CLEARANCE_RATIO}.DE", 0.2, 0.5),
                       variable(f"{CLEARANCE_RATIO}.NDE", 0.2, 0.5), _case(),
                       objective("peak_contact_load", "100 N", tdb="DE"))
    ev = _evaluator(tmp_path, text)
    assert ev.baseline[f"{CLEARANCE_RATIO}.DE"] == pytest.approx(108e-6 / 0.432e-3, rel=1e-12)
    assert ev.baseline[f"{CLEARANCE_RATIO}.NDE"] == pytest.approx(98e-6 / 0.432e-3, rel=1e-12)
    overrides = ev.overrides({f"{CLEARANCE_RATIO}.DE": 0.3, f"{CLEARANCE_RATIO}.NDE": 0.4})
    assert overrides == pytest.approx({"tdb.DE.clearance": 0.3 * 0.432e-3,
                                       "tdb.NDE.clearance": 0.4 * 0.432e-3}, rel=1e-12)


def test_baseline_outside_bounds_is_one_line(tmp_path):
    """The all-TDB ratio starts at the mean of the file's ratios, 0.238, outside [0.25, 0.5]:
    one line naming the variable, the baseline and the bounds; an [initial] inside them
    is accepted."""
    text = rig_problem(variable(CLEARANCE_RATIO, 0.25, 0.5), _case(),
                       objective("peak_contact_load", "100 N", tdb="DE"))
    with pytest.raises(InputError) as info:
        _evaluator(tmp_path, text)
    message = str(info.value)
    assert "\n" not in message and CLEARANCE_RATIO in message
    assert "0.238426" in message and "[0.25, 0.5]" in message
    ev = _evaluator(tmp_path, text + f"[initial]\n{CLEARANCE_RATIO} = 0.3\n")
    assert ev.baseline == {CLEARANCE_RATIO: 0.3}


@pytest.mark.parametrize("names,field,where", [
    ((CLEARANCE_RATIO, f"{CLEARANCE_RATIO}.DE"), "variables.1.name", "load"),
    ((f"{CLEARANCE_RATIO}.XDE",), "variables.0.name", "evaluator"),
])
def test_bad_clearance_ratio_names(tmp_path, names, field, where):
    text = rig_problem(*(variable(n, 0.2, 0.5) for n in names), _case(),
                       objective("peak_contact_load", "100 N", tdb="DE"))
    with pytest.raises(InputError) as info:
        if where == "load":
            load_problem(write(tmp_path, text))
        else:
            _evaluator(tmp_path, text)
    assert info.value.field == field and "\n" not in str(info.value)


SPLIT = "[split_controllers]\naugmented_pid = [\"DE\", \"NDE\"]\n"


def test_split_controllers_one_copy_per_amb(tmp_path):
    """Each AMB's lines use its copy; the copies start at the original's values (every
    PID field and filter corner), so the split baseline's shock window gives the unsplit
    peak (same equations, same p values; two compiled libraries whose adaptive dopri5 steps
    differ by rounding, rtol 1e-7, and the contact peak amplifies the state error by about
    clearance / penetration: measured 7.2e-6 relative, 1e-4 allowed; a copy with one wrong
    field moves it by far more: K_P 1 % up gives 141.33 N against 145.80 N, -3.1 %)."""
    gain = "controllers.augmented_pid_DE.proportional_gain"
    corner = "controllers.augmented_pid_NDE.filters.0.zero_frequency"
    text = rig_problem(variable(gain, "1500 A/m", "2700 A/m", "log"),
                       variable(corner, "15 Hz", "30 Hz", "log"), SPLIT, _case(),
                       objective("peak_contact_load", "100 N", tdb="DE"))
    ev = _evaluator(tmp_path, text)
    assert sorted(ev.model.controllers) == ["augmented_pid_DE", "augmented_pid_NDE"]
    for amb in ev.model.ambs:
        assert {line.controller for line in amb.action_lines} == {f"augmented_pid_{amb.name}"}
    assert ev.baseline == {gain: 1950.0, corner: pytest.approx(20.2)}
    names = ev.cases["shock"].system.parameter_names
    assert "controllers.augmented_pid.proportional_gain" not in names
    assert "controllers.augmented_pid_NDE.derivative_filter_frequency" in names
    plain = _evaluator(tmp_path, rig_problem(
        variable("controllers.augmented_pid.proportional_gain", "1500 A/m", "2700 A/m", "log"),
        _case(), objective("peak_contact_load", "100 N", tdb="DE")))
    split_peak = ev.transient(ev.baseline)[0]["peak_contact_load.shock.DE"]
    plain_peak = plain.transient(plain.baseline)[0]["peak_contact_load.shock.DE"]
    assert plain_peak > 10.0
    assert split_peak == pytest.approx(plain_peak, rel=1e-4)


@pytest.mark.parametrize("table,value", [
    ('[split_controllers]\npid = ["DE"]\n', "pid"),
    ('[split_controllers]\naugmented_pid = ["MID"]\n', "MID"),
    ('[split_controllers]\naugmented_pid = "DE"\n', "DE"),
])
def test_bad_split_is_one_line(tmp_path, table, value):
    text = rig_problem(variable("controllers.augmented_pid.proportional_gain", "1500 A/m",
                                "2700 A/m", "log"), table, _case(),
                       objective("peak_contact_load", "100 N", tdb="DE"))
    with pytest.raises(InputError) as info:
        _evaluator(tmp_path, text)
    assert info.value.field.startswith("split_controllers.") and "\n" not in str(info.value)
    assert value in str(info.value)
