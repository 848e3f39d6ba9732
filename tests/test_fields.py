"""codegen.fields: one declaration per field, one reader (units, defaults, bounds, unknown
and missing keys), the same checks for files and for dataclasses built in Python."""

from dataclasses import dataclass

import pytest

from onboard.errors import InputError
from onboard.codegen.fields import (NONNEGATIVE, OPTIONAL, POSITIVE, Spec, bound, check_declared,
                                    check_value, choice, integer, quantity, read_table, specs_of)

SPEED = {"profile": Spec("choice", choices=("constant", "ramp")),
         "speed": Spec("angular_speed", bound=NONNEGATIVE, role="parameter"),
         "ramp_rate": Spec("angular_acceleration", default=0.0, role="parameter"),
         "points": Spec("integer", OPTIONAL, minimum=2)}


def test_a_scenario_like_table_reads_in_si():
    values = read_table({"profile": "ramp", "speed": "9500 rpm"}, SPEED, file="s.toml", path="speed")
    assert values == {"profile": "ramp", "speed": pytest.approx(9500 * 2 * 3.141592653589793 / 60),
                      "ramp_rate": 0.0}


@pytest.mark.parametrize("table, field, expected", [
    ({"profile": "ramp"}, "speed.speed", "a non-negative value (a rotational speed)"),
    ({"profile": "ramp", "speed": "-1 rpm"}, "speed.speed", "a non-negative value (a rotational speed)"),
    ({"profile": "ramp", "speed": "1 m"}, "speed.speed", "a rotational speed in rad/s"),
    ({"profile": "sine", "speed": 1.0}, "speed.profile", "one of: constant, ramp"),
    ({"profile": "ramp", "speed": 1.0, "spede": 2}, "speed.spede", "a known key, one of: profile"),
    ({"profile": "ramp", "speed": 1.0, "points": 1}, "speed.points", "an integer >= 2"),
    ({"profile": "ramp", "speed": 1.0, "points": True}, "speed.points", "an integer >= 2"),
])
def test_bad_tables_give_one_line_naming_the_field(table, field, expected):
    with pytest.raises(InputError) as info:
        read_table(table, SPEED, file="s.toml", path="speed")
    message = str(info.value)
    assert info.value.field == field and "\n" not in message
    assert message.startswith(f"s.toml: {field} = ") and expected in message, message


@dataclass(frozen=True)
class Spring:
    name: str
    stiffness: float = quantity("stiffness", positive=True, role="parameter")
    damping_ratio: float = quantity("dimensionless", default=0.0, condition=bound(
        lambda v: 0 <= v < 1, "a damping ratio in [0, 1)"))
    law: str = choice(("linear", "cubic"), default="linear")
    turns: int = integer(default=1)

    def __post_init__(self):
        check_declared(self, path=self.name)


def test_dataclass_declarations_give_file_defaults_and_python_checks():
    specs = specs_of(Spring)
    assert list(specs) == ["stiffness", "damping_ratio", "law", "turns"]
    assert specs["stiffness"].bound is POSITIVE and specs["stiffness"].role == "parameter"
    values = read_table({"stiffness": "2 kN/m"}, specs, path="springs.s")
    assert Spring("s", **values) == Spring("s", 2000.0, 0.0, "linear", 1)
    for kwargs, field in (({"stiffness": -1.0}, "s.stiffness"), ({"stiffness": 1.0, "law": "x"}, "s.law"),
                          ({"stiffness": 1.0, "damping_ratio": 1.0}, "s.damping_ratio"),
                          ({"stiffness": 1.0, "turns": 0}, "s.turns")):
        with pytest.raises(InputError) as info:
            Spring("s", **kwargs)
        assert info.value.field == field
    with pytest.raises(InputError) as info:
        read_table({"stiffness": 1.0, "damping_ratio": 1.0}, specs, file="m.toml", path="springs.s")
    assert str(info.value) == "m.toml: springs.s.damping_ratio = 1.0: expected a damping ratio in [0, 1)"


def test_false_and_literal_values():
    ratio = Spec("number", 0.001, bound(lambda v: 0 <= v < 1, "a damping ratio in [0, 1)"),
                 allow_false=True)
    assert check_value(False, ratio) is False and check_value(0.5, ratio) == 0.5
    with pytest.raises(InputError, match=r"expected a damping ratio in \[0, 1\) or false"):
        check_value(True, ratio)
    switch = Spec("literal", True, choices=(True, "report", False))
    assert check_value("report", switch) == "report" and check_value(False, switch) is False
    with pytest.raises(InputError, match="one of: true, 'report', false"):
        check_value(1, switch)
