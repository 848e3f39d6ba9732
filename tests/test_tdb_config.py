"""Validation of [tdb.NAME] tables: each wrong field gives a one-line InputError naming it."""

import pytest

from onboard.errors import InputError
from onboard.codegen.tdb.config import parse_tdb
from onboard.codegen.tdb import ball_bearing as bb

GOOD = {
    "position": "40 mm", "clearance": "108 um", "misalignment_x": "8 um",
    "misalignment_z": "20 um", "rotor_radius": "12.5 mm", "ribbon_stiffness": "3e6 N/m",
    "ribbon_damping": "1e3 N s/m", "ribbon_crushing": "20 um", "bearing_stiffness": "6.1e7 N/m",
    "friction_law": "stribeck", "friction_dry": 0.3, "friction_dynamic": 0.2,
    "inertia": "1.4e-5 kg m^2", "static_capacity": "8200 N", "pitch_diameter": "45.5 mm",
}


def test_good_table_in_si():
    c = parse_tdb("DE", GOOD, "rig.toml")
    assert c.law == "contact_law" and c.friction_law == "stribeck"
    assert c.series_damping == "impedance"     # c_eq of eq. 3.5: first-order impedance
    assert c["clearance"] == pytest.approx(108e-6)
    assert c["misalignment_z"] == pytest.approx(20e-6)
    assert c["inner_race_radius"] == pytest.approx(12.5e-3 + 108e-6)
    assert c["bearing_damping"] == pytest.approx(1e-5 * 6.1e7)   # eq. 2.52 mid-range default
    assert c["crush_smoothing"] == pytest.approx(20e-6 / 1e4)
    assert c.position == pytest.approx(0.04)


def test_bearing_from_geometry_table():
    """k_brg from [tdb.DE.ball_bearing] equals BallBearing.linearised_stiffness."""
    table = {k: v for k, v in GOOD.items() if k != "bearing_stiffness"}
    table["ball_bearing"] = {"ball_diameter": "4.7 mm", "pitch_diameter": "45.5 mm",
                             "balls": 23, "race_modulus": "210 GPa", "race_poisson": 0.3,
                             "ball_modulus": "310 GPa", "ball_poisson": 0.27,
                             "operating_load": "31.9 N", "damping_ratio": 2e-5}
    c = parse_tdb("DE", table)
    k = bb.ACADEMIC_RIG_TDB.linearised_stiffness(31.9)
    assert c["bearing_stiffness"] == pytest.approx(k, rel=1e-12)
    assert c["bearing_damping"] == pytest.approx(2e-5 * k, rel=1e-12)


BAD = [
    ({"clerance": "1 mm"}, "tdb.DE.clerance"),
    ({"clearance": "-1 um"}, "tdb.DE.clearance"),
    ({"clearance": "1 kg"}, "tdb.DE.clearance"),
    ({"law": "lagrange"}, "tdb.DE.law"),
    ({"friction_law": "viscous"}, "tdb.DE.friction_law"),
    ({"friction_dynamic": 0.5}, "tdb.DE.friction_dynamic"),
    ({"ribbon_crushing": None}, "tdb.DE.ribbon_crushing"),
    ({"ribbon_stiffness": "3e6 N"}, "tdb.DE.ribbon_stiffness"),
    ({"inertia": None}, "tdb.DE.inertia"),
    ({"series_damping": "series"}, "tdb.DE.series_damping"),
]


@pytest.mark.parametrize("change, field", BAD)
def test_bad_field_one_line_error(change, field):
    table = dict(GOOD)
    for key, value in change.items():
        if value is None:
            table.pop(key, None)
        else:
            table[key] = value
    with pytest.raises(InputError) as err:
        parse_tdb("DE", table, "rig.toml")
    message = str(err.value)
    assert "\n" not in message
    assert message.startswith("rig.toml: ")
    assert err.value.field == field


@pytest.mark.parametrize("law, extra, field", [
    ("hunt_crossley", {"contact_stiffness": 1e10, "impact_velocity": 0.1, "restitution": 1.2},
     "tdb.DE.restitution"),
    ("hunt_crossley", {"contact_stiffness": "1e10 N/m", "impact_velocity": 0.1,
                       "restitution": 0.5}, "tdb.DE.contact_stiffness"),
    ("four_dof", {"contact_stiffness": 1e10, "impact_velocity": 0.1, "restitution": 0.5,
                  "inner_race_mass": "30 g", "outer_race_mass": "50 g",
                  "ribbon_stiffness": 3e6, "ribbon_crushing": 2e-5, "bearing_stiffness": 6e7,
                  "ribbon_model": "maxwell"}, "tdb.DE.ribbon_model"),
    ("four_dof", {"contact_stiffness": 1e10, "impact_velocity": 0.1, "restitution": 0.5,
                  "outer_race_mass": "50 g", "ribbon_stiffness": 3e6,
                  "ribbon_crushing": 2e-5, "bearing_stiffness": 6e7}, "tdb.DE.inner_race_mass"),
])
def test_law_specific_fields(law, extra, field):
    base = {k: GOOD[k] for k in ("position", "clearance", "rotor_radius", "inertia")}
    with pytest.raises(InputError) as err:
        parse_tdb("DE", dict(base, law=law, **extra))
    assert err.value.field == field
    assert "\n" not in str(err.value)


def test_ball_bearing_table_errors():
    table = {k: v for k, v in GOOD.items() if k != "bearing_stiffness"}
    table["ball_bearing"] = {"ball_diameter": "4.7 mm", "pitch_diameter": "45.5 mm",
                             "balls": 23.5, "race_modulus": "210 GPa", "race_poisson": 0.3,
                             "ball_modulus": "310 GPa", "ball_poisson": 0.27,
                             "operating_load": "31.9 N"}
    with pytest.raises(InputError) as err:
        parse_tdb("DE", table)
    assert err.value.field == "tdb.DE.ball_bearing.balls"
    table["ball_bearing"] = dict(table["ball_bearing"], balls=23, damping_ratio=1e-3)
    with pytest.raises(InputError) as err:
        parse_tdb("DE", table)
    assert err.value.field == "tdb.DE.ball_bearing.damping_ratio"


def test_inertia_from_bearing_geometry():
    """Without `inertia`, J_eq comes from eq. 2.62 with the ring and ball masses; check it
    against the kinetic energy of the rolling kinematics written out here:
    J_ir + Z m_b ((1-g)/2)^2 (d_m/2)^2 + Z (2/5) m_b (D/2)^2 ((d_m/2D)(1-g))^2."""
    import math
    table = {k: v for k, v in GOOD.items() if k not in ("bearing_stiffness", "inertia")}
    table["ball_bearing"] = {"ball_diameter": "4.7 mm", "pitch_diameter": "45.5 mm",
                             "balls": 23, "race_modulus": "210 GPa", "race_poisson": 0.3,
                             "ball_modulus": "310 GPa", "ball_poisson": 0.27,
                             "operating_load": "31.9 N", "inner_race_mass": "30 g",
                             "inner_race_diameter": "40.8 mm", "ball_density": "3200 kg/m^3"}
    c = parse_tdb("DE", table)
    D, dm, Z, g = 4.7e-3, 45.5e-3, 23, 4.7 / 45.5
    mb = 3200 * math.pi / 6 * D**3
    r_ir = 12.5e-3 + 108e-6
    expected = (0.5 * 0.03 * ((40.8e-3 / 2) ** 2 + r_ir**2)
                + Z * mb * ((1 - g) / 2) ** 2 * (dm / 2) ** 2
                + Z * 0.4 * mb * (D / 2) ** 2 * (dm / (2 * D) * (1 - g)) ** 2)
    assert c["inertia"] == pytest.approx(expected, rel=1e-12)
