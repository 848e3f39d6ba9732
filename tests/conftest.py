"""Pieces shared by several test modules: model-file text and the one-line-error check.

These are plain helpers, imported as ``from conftest import ...`` (pytest's default
``prepend`` import mode puts tests/ on sys.path, as for tests/tune_problems.py, the shared
design problems). They only build input text or check a message; every oracle stays in the
test that uses them.
"""

from __future__ import annotations

import pytest

from onboard.errors import InputError

# the academic rig's touchdown-bearing data (seed Tables 4.4 - 4.6: ribbon damper, bearing,
# Stribeck friction, capacity); each test adds its position, clearance and rotor radius
SEED_TDB = """ribbon_stiffness = "3e6 N/m"
ribbon_damping = "1e3 N s/m"
ribbon_crushing = "20 um"
bearing_stiffness = "6.1e7 N/m"
inertia = "1.4e-5 kg m^2"
friction_law = "stribeck"
friction_dry = 0.3
friction_dynamic = 0.2
static_capacity = "8200 N"
pitch_diameter = "45.5 mm"
"""

# the seed's AMB electromagnet (pole geometry, turns, nominal air gap, iron path), the body
# of an [electromagnets.NAME] or [ambs.NAME.electromagnet] table
RIG_ELECTROMAGNET = """pole_angle = "22.5 deg"
pole_area = "233e-6 m^2"
turns = 138
air_gap = "0.432 mm"
relative_permeability = 5000
iron_path_length = "114 mm"
"""


def steel_shaft(outer_diameter: str, length: str, elements: int, *, material: str = "steel",
                young_modulus: str = "210 GPa") -> str:
    """Model-file text of one steel (7850 kg/m^3, nu = 0.3) and a one-section solid shaft
    of it (the shaft starts at y = 0)."""
    return f'''[materials.{material}]
density = "7850 kg/m^3"
young_modulus = "{young_modulus}"
poisson_ratio = 0.3
[shaft]
[[shaft.sections]]
outer_diameter = "{outer_diameter}"
length = "{length}"
elements = {elements}
material = "{material}"
'''


def one_line_input_error(load, path, field: str, value: str) -> str:
    """``load(path)`` raises onboard.errors.InputError on one line that names the file, the
    field (also as ``error.field``) and the value; returns the message."""
    with pytest.raises(InputError) as info:
        load(path)
    message = str(info.value)
    assert "\n" not in message, message
    assert str(path) in message, message
    assert info.value.field == field, message
    assert value in message, message
    return message


#: a 2 x 2 Floquet map of harmonic base rotation about y at 6000 rpm (stability-map spec),
#: ``.format(model=...)`` with the model file's name next to the spec
FLOQUET_SPEC = """
model = "{model}"
speed = "6000 rpm"
[base_rotation]
axis = "y"
frequency = {{ start = "40 Hz", stop = "80 Hz", points = 2 }}
amplitude = {{ start = "0 rad/s", stop = "5 rad/s", points = 2 }}
"""
