"""Wiring of each normal law in TdbElement.evaluate (numbers, no engine): the force on the
rotor is -f_n n + f_t t about the misaligned TDB centre, the outputs carry the law's value,
the TDB speed is reported in rpm. Oracles: the pure laws and the geometry of the offset."""

import math

import casadi as ca
import numpy as np
import pytest

from onboard.codegen.forces import BaseKinematics, Context, StationMotion, check_element_result
from onboard.codegen.tdb import normal_laws as nl
from onboard.codegen.tdb.config import parse_tdb
from onboard.codegen.tdb.element import TdbElement

BASE = {"position": "40 mm", "clearance": "100 um", "misalignment_x": "8 um",
        "misalignment_z": "20 um", "rotor_radius": "12.5 mm", "inertia": "1.4e-5 kg m^2",
        "friction_coefficient": 0.2, "friction_reference_velocity": "1 mm/s"}
LAWS = {
    "contact_law": dict(ribbon_stiffness=3e6, ribbon_damping=1e3, ribbon_crushing=2e-5,
                        bearing_stiffness=6.1e7),
    "hunt_crossley": dict(law="hunt_crossley", contact_stiffness=1e10, restitution=0.6,
                          impact_velocity=0.1),
    "kelvin_voigt": dict(law="kelvin_voigt", contact_stiffness=3e6, contact_damping=1e3),
}


def _expected_normal(law, p, delta, rate):
    if law == "contact_law":
        return nl.ribbon_bearing_contact(delta, rate, p["ribbon_stiffness"], p["ribbon_damping"],
                                         p["bearing_stiffness"], p["bearing_damping"],
                                         p["ribbon_crushing"], p["crush_smoothing"],
                                         p["entry_smoothing"])
    if law == "hunt_crossley":
        return nl.hunt_crossley(delta, rate, p["contact_stiffness"],
                                p["contact_damping_factor"])
    return nl.kelvin_voigt(delta, rate, p["contact_stiffness"], p["contact_damping"],
                           p["entry_smoothing"])


@pytest.mark.parametrize("law", list(LAWS))
def test_element_force_about_misaligned_centre(law):
    element = TdbElement(parse_tdb("DE", dict(BASE, **LAWS[law])))
    p = {prm.name: prm.default for prm in element.parameters()}
    # rotor 112 um from the TDB centre along a direction at 30 deg below +x, moving outwards
    angle = math.radians(-30.0)
    n = np.array([math.cos(angle), math.sin(angle)])
    r, v_out = 112e-6, 0.01
    x, z = np.array([8e-6, 20e-6]) + r * n
    motion = StationMotion(x, z, 0.0, 0.0, v_out * n[0], v_out * n[1], 0.0, 0.0)
    race_speed = 100.0
    ctx = Context(t=0.0, speed=500.0, speed_rate=0.0, spin_angle=0.0, base=BaseKinematics(),
                  stations={element.name: motion}, states=[race_speed], parameters=p)
    result = element.evaluate(ctx)
    check_element_result(element, result)
    local = {k.split(".", 2)[2]: v for k, v in p.items()}
    f_n = float(_expected_normal(law, local, r - 100e-6, v_out))
    assert float(result.outputs["contact_force_normal"][0]) == pytest.approx(f_n, rel=1e-9)
    assert float(result.outputs["penetration"][0]) == pytest.approx(12e-6, rel=1e-6)
    t = np.array([n[1], -n[0]])
    f_t = float(result.outputs["contact_force_tangential"][0])
    force = np.array([float(result.forces[element.name].fx), float(result.forces[element.name].fz)])
    np.testing.assert_allclose(force, -f_n * n + f_t * t, rtol=1e-9)
    # sliding 500 x 12.5 mm - 100 x 12.6 mm > 0: friction along -t, |mu| = 0.2 (v >> v_ref)
    assert f_t == pytest.approx(-0.2 * f_n, rel=1e-3)
    assert float(result.outputs["tdb_speed"][0]) == pytest.approx(100.0 * 30 / math.pi)
    assert float(result.outputs["friction_coefficient"][0]) == pytest.approx(0.2, rel=1e-3)
    # the race is driven forward: d Omega_tdb / dt has the sign of -f_t R_ir - Phi Omega
    assert float(result.state_derivatives[0]) > 0.0


def test_element_symbolic_and_structure():
    """Works on SX symbols; the structure key names the law, not the parameter values."""
    a = TdbElement(parse_tdb("DE", dict(BASE, **LAWS["contact_law"])))
    b = TdbElement(parse_tdb("DE", dict(BASE, **dict(LAWS["contact_law"], ribbon_stiffness=4e6))))
    c = TdbElement(parse_tdb("DE", dict(BASE, **LAWS["kelvin_voigt"])))
    assert a.structure_key() == b.structure_key() != c.structure_key()
    P = {prm.name: ca.SX.sym(prm.name) for prm in a.parameters()}
    m = StationMotion(*[ca.SX.sym(s) for s in ("x", "z", "th", "ph", "xd", "zd", "thd", "phd")])
    ctx = Context(t=ca.SX.sym("t"), speed=ca.SX.sym("W"), speed_rate=0.0, spin_angle=0.0,
                  base=BaseKinematics(), stations={a.name: m}, states=ca.SX.sym("s", 1),
                  parameters=P)
    result = a.evaluate(ctx)
    assert isinstance(result.forces[a.name].fx, ca.SX)
