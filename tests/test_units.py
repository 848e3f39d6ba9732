"""codegen.units: strings with units -> SI floats; dimension checks give one-line errors.

Oracles are the unit definitions themselves (SI brochure, exact factors): 1 um = 1e-6 m,
1 rpm = 2 pi / 60 rad/s, 1 G = 9.80665 m/s^2 (CGPM 1901), 1 deg = pi / 180 rad,
1 g mm = 1e-6 kg m, 1 kHz = 1e3 Hz. Tolerance 1e-12 relative: conversions are a few
floating-point multiplications.
"""

import math

import pytest

from onboard.errors import InputError
from onboard.codegen.units import STANDARD_GRAVITY, parse_unit, to_si

CASES = [
    ("100 um", "length", 100e-6),
    ("0.432 mm", "length", 0.432e-3),
    ("9500 rpm", "angular_speed", 9500 * 2 * math.pi / 60),
    ("10 Hz", "angular_speed", 20 * math.pi),          # a speed in Hz = revolutions per second
    ("3 G", "acceleration", 3 * 9.80665),
    ("45 deg", "angle", math.pi / 4),
    ("17 g mm", "mass_radius", 17e-6),
    ("2 kHz", "frequency", 2000.0),
    ("100 rad/s", "frequency", 100 / (2 * math.pi)),  # a frequency in rad/s: divide by 2 pi
    ("600 rpm", "frequency", 10.0),
    ("50 rpm/s", "angular_acceleration", 50 * 2 * math.pi / 60),
    ("210 GPa", "modulus", 210e9),
    ("7850 kg/m^3", "density", 7850.0),
    ("233e-6 m^2", "area", 233e-6),
    ("1e5 A/(m s)", "integral_gain", 1e5),
    ("5 A s/m", "derivative_gain", 5.0),
    ("6850 A/m", "proportional_gain", 6850.0),
    ("-104.8 N/A", "current_stiffness", -104.8),
    ("5 us", "time", 5e-6),
    (0.25, "length", 0.25),                              # plain numbers are SI
    (3, "angular_speed", 3.0),
    ("0.001", "length", 0.001),
]


@pytest.mark.parametrize("text, kind, expected", CASES)
def test_conversion(text, kind, expected):
    assert to_si(text, kind) == pytest.approx(expected, rel=1e-12)


def test_standard_gravity_is_exact():
    assert STANDARD_GRAVITY == 9.80665
    assert parse_unit("G", "acceleration") == 9.80665
    assert parse_unit("mm/s^2", "acceleration") == pytest.approx(1e-3, rel=1e-12)


@pytest.mark.parametrize("value, kind", [
    ("3 kg", "length"), ("3 G", "length"), ("100 um", "mass"), ("2 kHz", "length"),
    ("nonsense unit", "length"), ("nan mm", "length"), ("inf", "mass"), (float("nan"), "mass"),
    (True, "length"), ([1, 2], "length"), (None, "current"), ("1 A", "length"),
])
def test_mismatch_is_one_line_input_error(value, kind):
    with pytest.raises(InputError) as info:
        to_si(value, kind, file="model.toml", field="ambs.DE.air_gap")
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith("model.toml: ambs.DE.air_gap = ")
    assert info.value.file == "model.toml" and info.value.field == "ambs.DE.air_gap"
