"""The two readings of eq. 3.5's c_eq (``series_damping = "impedance" | "dashpots"``).

Oracles: (1) sympy: the series impedance Z1 Z2/(Z1 + Z2) of two Kelvin-Voigt elements
Z = k + s c, expanded in s (impedance reading: its first-order term) and with the springs left
out / its high-frequency limit Z/s (dashpot reading); (2) the same impedance evaluated with
complex numbers at a low and a high frequency (independent of sympy and of the module);
(3) the law's force: switching the reading changes it by (c_dash - c_imp) x rate x the
smoothing gates, computed here with math.atan; (4) an engine drop of a rigid symmetric
rotor against a scipy integration of the half mass on the dashpot law.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
import sympy as sp
from conftest import steel_shaft
from scipy.integrate import solve_ivp

from onboard.errors import InputError
from onboard.codegen.tdb import normal_laws as nl
from onboard.codegen.tdb.config import parse_tdb
from onboard.codegen.tdb.element import TdbElement

# the academic rig's TDB (seed Tables 4.4 - 4.5; k_brg of the ball-bearing geometry at 31.9 N,
# c_brg = 1e-5 s x k_brg, eq. 2.52)
K_RD, C_RD, D_RD = 3e6, 1e3, 20e-6
K_BRG = 6.1118e7
C_BRG = 1e-5 * K_BRG
G = 9.80665


def _impedance():
    s, k1, k2, c1, c2 = sp.symbols("s k1 k2 c1 c2", positive=True)
    z1, z2 = k1 + s * c1, k2 + s * c2
    return (s, k1, k2, c1, c2), z1 * z2 / (z1 + z2)


def test_impedance_reading_is_the_first_order_term_of_the_series_impedance():
    # exact symbolic identity (simplify to 0)
    (s, k1, k2, c1, c2), z = _impedance()
    expansion = sp.series(z, s, 0, 2).removeO()
    assert sp.simplify(expansion.coeff(s, 0) - nl.series_stiffness(k1, k2)) == 0
    assert sp.simplify(expansion.coeff(s, 1) - nl.series_damping(k1, c1, k2, c2)) == 0


def test_dashpot_reading_is_the_series_impedance_without_springs():
    # Z with k1 = k2 = 0 is s c1 c2/(c1 + c2) exactly, and lim Z/s (s -> oo) is the same:
    # the dashpot reading is the high-frequency limit (springs negligible). The module's
    # form (floored denominator) is compared numerically on the rig and two other pairs (1e-14).
    (s, k1, k2, c1, c2), z = _impedance()
    no_springs = sp.simplify(z.subs({k1: 0, k2: 0}) / s)
    assert sp.simplify(no_springs - c1 * c2 / (c1 + c2)) == 0
    assert sp.simplify(sp.limit(z / s, s, sp.oo) - no_springs) == 0
    for a, b in ((C_RD, C_BRG), (1.0, 1.0), (2.5e3, 7.0)):
        exact = float(no_springs.subs({c1: a, c2: b}))
        assert float(nl.series_dashpots(a, b)) == pytest.approx(exact, rel=1e-14)
    assert float(nl.series_dashpots(0.0, 0.0)) == 0.0        # no NaN without dampers


def test_both_readings_against_the_complex_impedance_on_the_rig():
    # Im Z(i w)/w at w = 0.01 rad/s is c_imp to O((w/w_c)^2) = 2e-13 (w_c = 2.2e4 rad/s), at
    # w = 1e12 rad/s it is c_dash to O(k/(c w)) = 1e-7: tolerances 1e-9 and 1e-6.
    def damping_at(w):
        z1, z2 = K_RD + 1j * w * C_RD, K_BRG + 1j * w * C_BRG
        return (z1 * z2 / (z1 + z2)).imag / w

    c_imp = nl.equivalent_damping(K_RD, C_RD, K_BRG, C_BRG, "impedance")
    c_dash = nl.equivalent_damping(K_RD, C_RD, K_BRG, C_BRG, "dashpots")
    assert c_imp == pytest.approx(damping_at(1e-2), rel=1e-9)
    assert float(c_dash) == pytest.approx(damping_at(1e12), rel=1e-6)
    # the figures docs/tdb.md and drop_investigation.md quote (rounded to 1 N s/m)
    assert round(c_imp) == 910 and round(float(c_dash)) == 379
    with pytest.raises(ValueError):
        nl.equivalent_damping(K_RD, C_RD, K_BRG, C_BRG, "parallel")


def _law(series=None):
    pen, rate = ca.SX.sym("pen"), ca.SX.sym("rate")
    extra = {} if series is None else {"series": series}
    return ca.Function("law", [pen, rate], [nl.ribbon_bearing_contact(
        pen, rate, K_RD, C_RD, K_BRG, C_BRG, D_RD, D_RD / 1e4, 1e-7, **extra)])


def test_default_reading_is_the_impedance_and_unchanged():
    # the default (no argument) and "impedance" build the same expression: equal to the bit
    # on a grid through contact, both phases and both signs of the rate
    default, impedance = _law(), _law("impedance")
    for delta in np.linspace(-5e-6, 45e-6, 51):
        for rate in (-0.05, 0.0, 0.02, 0.3):
            assert float(default(delta, rate)) == float(impedance(delta, rate))


@pytest.mark.parametrize("delta", [2e-6, 10e-6, 18e-6])
@pytest.mark.parametrize("rate", [0.05, -0.002])
def test_reading_changes_the_force_by_the_damping_difference_in_the_ribbon_phase(delta, rate):
    # f_dash - f_imp = (c_dash - c_imp) rate (1 - s_rd(delta)) s_0(delta), with the gates
    # s_0 = (2/pi) atan(delta/w_0) (entry, w_0 = 0.1 um) and s_rd = 1/2 + atan((delta -
    # delta_rd)/w_rd)/pi (crushing, w_rd = 2 nm) written out here; 1e-9 relative (round-off
    # of two forces of 2 - 80 N). No clipping: every force here is positive.
    c_imp = nl.series_damping(K_RD, C_RD, K_BRG, C_BRG)
    c_dash = C_RD * C_BRG / (C_RD + C_BRG)
    f_imp = float(_law("impedance")(delta, rate))
    f_dash = float(_law("dashpots")(delta, rate))
    assert f_imp > 0 and f_dash > 0
    entry = 2 / math.pi * math.atan(delta / 1e-7)
    crushed = 0.5 + math.atan((delta - D_RD) / (D_RD / 1e4)) / math.pi
    expected = (c_dash - c_imp) * rate * (1 - crushed) * entry
    assert f_dash - f_imp == pytest.approx(expected, rel=1e-9)
    # deep in the ribbon phase the gates are within 0.7 % of 1 (entry step at 20 x w_0)
    if delta >= 10e-6:
        assert f_dash - f_imp == pytest.approx((c_dash - c_imp) * rate, rel=7e-3)


def test_reading_does_not_change_the_crushed_phase():
    # beyond delta_rd the law is k_brg (delta - delta_rd) + c_brg rate + k_eq delta_rd in both
    # readings: the difference is (c_dash - c_imp) rate (1 - s_rd), with 1 - s_rd < 1.3e-4 at
    # 5 um past the crushing capacity
    c_imp = nl.series_damping(K_RD, C_RD, K_BRG, C_BRG)
    c_dash = C_RD * C_BRG / (C_RD + C_BRG)
    for delta in (25e-6, 40e-6):
        for rate in (0.05, -0.01):
            diff = float(_law("dashpots")(delta, rate)) - float(_law("impedance")(delta, rate))
            assert abs(diff) < 1.3e-4 * abs((c_dash - c_imp) * rate)


BASE = {"position": "40 mm", "clearance": "100 um", "rotor_radius": "12.5 mm",
        "inertia": "1.4e-5 kg m^2", "ribbon_stiffness": "3e6 N/m", "ribbon_damping": "1e3 N s/m",
        "ribbon_crushing": "20 um", "bearing_stiffness": "6.1118e7 N/m"}


def test_option_is_structure_and_reaches_the_element():
    # structure switch like law / ribbon_model: a different structure key, the same p
    # (c_rd, c_brg, k_rd, k_brg stay parameters under both readings, so a sweep of c_rd
    # keeps working); the element's normal force is the law in the table's reading
    from onboard.codegen.forces import BaseKinematics, Context, StationMotion

    default = TdbElement(parse_tdb("DE", BASE))
    explicit = TdbElement(parse_tdb("DE", dict(BASE, series_damping="impedance")))
    dashpots = TdbElement(parse_tdb("DE", dict(BASE, series_damping="dashpots")))
    assert default.config.series_damping == "impedance"
    assert default.structure_key() == explicit.structure_key() != dashpots.structure_key()
    assert [(q.name, q.default) for q in default.parameters()] == \
        [(q.name, q.default) for q in dashpots.parameters()]
    for element, reading in ((default, "impedance"), (dashpots, "dashpots")):
        p = {q.name: q.default for q in element.parameters()}
        # rotor 110 um below the centre (10 um into the ribbon), moving down at 0.05 m/s
        motion = StationMotion(0.0, -110e-6, 0.0, 0.0, 0.0, -0.05, 0.0, 0.0)
        ctx = Context(t=0.0, speed=0.0, speed_rate=0.0, spin_angle=0.0, base=BaseKinematics(),
                      stations={element.name: motion}, states=[0.0], parameters=p)
        f_n = float(element.evaluate(ctx).outputs["contact_force_normal"][0])
        local = {k.split(".", 2)[2]: v for k, v in p.items()}
        expected = float(nl.ribbon_bearing_contact(
            10e-6, 0.05, local["ribbon_stiffness"], local["ribbon_damping"],
            local["bearing_stiffness"], local["bearing_damping"], local["ribbon_crushing"],
            local["crush_smoothing"], local["entry_smoothing"], series=reading))
        assert f_n == pytest.approx(expected, rel=1e-6)   # penetration from sqrt(x^2+z^2+eps^2)


@pytest.mark.parametrize("value", ["parallel", "Dashpots", 1, True, ["dashpots"]])
def test_bad_reading_refused_in_one_line(value):
    with pytest.raises(InputError) as err:
        parse_tdb("DE", dict(BASE, series_damping=value), "rig.toml")
    message = str(err.value)
    assert "\n" not in message and message.startswith("rig.toml: ")
    assert err.value.field == "tdb.DE.series_damping"
    assert "impedance" in message and "dashpots" in message


def test_reading_only_on_the_contact_law():
    table = {k: BASE[k] for k in ("position", "clearance", "rotor_radius", "inertia")}
    with pytest.raises(InputError) as err:
        parse_tdb("DE", dict(table, law="kelvin_voigt", contact_stiffness="3e6 N/m",
                             contact_damping="1e3 N s/m", series_damping="dashpots"))
    assert err.value.field == "tdb.DE.series_damping"


MODEL = """
name = "rigid_drop"
gravity = true
[reduction]
modes = 4
damping_ratio = 0.0
""" + steel_shaft("50 mm", "200 mm", 4)
TDB = """
[tdb.{name}]
position = "{position}"
law = "contact_law"
clearance = "80 um"
rotor_radius = "25 mm"
ribbon_stiffness = "3e6 N/m"
ribbon_damping = "1e3 N s/m"
ribbon_crushing = "20 um"
bearing_stiffness = "6.1118e7 N/m"
bearing_damping = "611.18 N s/m"
series_damping = "{series}"
friction_coefficient = 0.0
inertia = "1.4e-5 kg m^2"
"""
MASS = 7850 * math.pi / 4 * 0.05**2 * 0.2    # kg, the 50 mm x 200 mm cylinder


def _scipy_peak(mass, height, series):
    """First peak of a mass falling from rest through ``height`` onto the law (scipy)."""
    law = _law(series)

    def rhs(t, y):   # y = (z, z'), z up, contact when -z > h
        return [y[1], -G + float(law(-y[0] - height, -y[1])) / mass]

    hit = math.sqrt(2 * height / G)
    sol = solve_ivp(rhs, (0.0, hit + 0.004), [0.0, 0.0], max_step=1e-6, rtol=1e-10,
                    atol=1e-13, dense_output=True, first_step=1e-6)
    t = np.linspace(hit, hit + 0.004, 8001)
    z, v = sol.sol(t)
    return max(float(law(-zi - height, -vi)) for zi, vi in zip(z, v))


def test_engine_drop_in_the_dashpot_reading_equals_an_independent_integration(tmp_path):
    # A 50 mm x 200 mm steel cylinder kept rigid (4 modes) released from the centre of two
    # identical TDBs at its ends (damped, dashpot reading): translation only, each TDB
    # carries m/2, so its first peak is that of m/2 falling 80 um onto the law, integrated
    # here with scipy. 0.5 %: output grids of 2 us (engine) and 0.5 us (here) each miss
    # < 0.1 % of the peak. The impedance reading gives a lower peak (more damping).
    from onboard.codegen.compile import compile_system
    from onboard.codegen.model import load_model
    from onboard.codegen.rhs import build_system
    from onboard.simulate.run import run_system

    peaks = {}
    for series in ("dashpots", "impedance"):
        path = tmp_path / f"drop_{series}.toml"
        path.write_text(MODEL + TDB.format(name="left", position="0 mm", series=series)
                        + TDB.format(name="right", position="200 mm", series=series))
        model = load_model(path)
        system = build_system(model)
        compiled = compile_system(system.rhs, system.outputs, system.structure_key)
        hit = math.sqrt(2 * 80e-6 / G)
        t = np.arange(0.0, hit + 3e-3, 2e-6)
        result = run_system(system, t, compiled=compiled, include_states=False)
        peaks[series] = result.dataset["contact_force_normal"].values.max(axis=0)
    expected = _scipy_peak(MASS / 2, 80e-6, "dashpots")
    assert peaks["dashpots"] == pytest.approx([expected, expected], rel=5e-3)
    assert np.all(peaks["impedance"] < 0.99 * peaks["dashpots"])
