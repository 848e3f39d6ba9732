"""A design problem's [accelerometers.NAME] (design/optimise/sensors.py): the same sensor as
the model file's [controllers.NAME.accelerometer] table, read by the same declarations."""

from pathlib import Path

import pytest
import tomlkit

from onboard.errors import InputError
from onboard.design.optimise.problem import load_problem
from tune_problems import RIG_MODEL, objective, rig_problem, shock_case, variable

SENSOR = {"bandwidth": "800 Hz", "delay": "1 ms", "gain_error": 0.1, "noise_rms": "0.05 m/s^2",
          "noise_band": "1 kHz", "noise_seed": 3}


def _problem(tmp_path, sensor_text: str, split: bool = False) -> Path:
    text = rig_problem(variable("controllers.augmented_pid.proportional_gain", "1900 A/m", "2700 A/m"),
                       shock_case(), objective("peak_contact_load", "100 N", tdb="DE"))
    if split:
        text = text.replace("controllers.augmented_pid.", "controllers.augmented_pid_DE.")
        text += '[split_controllers]\naugmented_pid = ["DE", "NDE"]\n'
    f = tmp_path / "problem.toml"
    f.write_text(text + sensor_text)
    return f


def _sensor_text(fields: dict) -> str:
    return "[accelerometers.augmented_pid]\n" + "".join(
        f"{k} = {v!r}\n".replace("'", '"') for k, v in fields.items())


def test_problem_sensor_equals_model_file_sensor(tmp_path):
    """Independent path: the model file edited with the same table (tomlkit), read by
    load_model, gives the same controller (every field of the dataclass)."""
    from onboard.codegen.model.load import load_model
    from onboard.design.optimise.sensors import with_accelerometers
    problem = load_problem(_problem(tmp_path, _sensor_text(SENSOR)))
    ours = with_accelerometers(load_model(RIG_MODEL), problem.accelerometers, {}, problem.file)
    doc = tomlkit.parse(RIG_MODEL.read_text())
    doc["controllers"]["augmented_pid"]["base_acceleration_gain"] = 0.0
    doc["controllers"]["augmented_pid"]["accelerometer"] = dict(SENSOR)
    copy = RIG_MODEL.parent / f".sensor_copy_{tmp_path.name}.toml"
    try:
        copy.write_text(tomlkit.dumps(doc))
        theirs = load_model(copy)
    finally:
        copy.unlink(missing_ok=True)
    assert ours.controllers["augmented_pid"] == theirs.controllers["augmented_pid"]
    assert ours.controllers["augmented_pid"].accelerometer.delay == pytest.approx(1e-3)


def test_split_controller_gets_the_sensor_on_each_copy(tmp_path):
    from onboard.codegen.model.load import load_model
    from onboard.design.optimise.sensors import with_accelerometers
    from onboard.design.optimise.split import split_model
    problem = load_problem(_problem(tmp_path, _sensor_text(SENSOR), split=True))
    model = split_model(load_model(RIG_MODEL), problem.split_controllers, problem.file)
    model = with_accelerometers(model, problem.accelerometers, problem.split_controllers, problem.file)
    for copy in ("augmented_pid_DE", "augmented_pid_NDE"):
        assert model.controllers[copy].accelerometer.gain_error == 0.1
        assert model.controllers[copy].base_acceleration_feedforward


@pytest.mark.parametrize("fields, field", [
    ({"bandwidth": "1 kHz", "delay": "-1 ms"}, "accelerometers.augmented_pid.delay"),
    ({"bandwidth": "1 kHz", "noise_rms": "0.1 m/s^2"}, "accelerometers.augmented_pid.noise_band"),
    ({"bandwidth": "1 kHz", "bandwith": "1 kHz"}, "accelerometers.augmented_pid"),
    ({"delay": "1 ms"}, "accelerometers.augmented_pid.bandwidth"),
])
def test_bad_sensor_fields_are_one_line_errors(tmp_path, fields, field):
    with pytest.raises(InputError, match=field.replace(".", r"\.")) as info:
        load_problem(_problem(tmp_path, _sensor_text(fields)))
    assert "\n" not in str(info.value)


def test_unknown_controller(tmp_path):
    from onboard.codegen.model.load import load_model
    from onboard.design.optimise.sensors import with_accelerometers
    problem = load_problem(_problem(tmp_path, _sensor_text(SENSOR).replace("augmented_pid]", "pid]")))
    with pytest.raises(InputError, match="accelerometers.pid"):
        with_accelerometers(load_model(RIG_MODEL), problem.accelerometers, {}, problem.file)
