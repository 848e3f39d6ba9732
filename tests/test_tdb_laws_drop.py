"""The drop hand calculation of eq. 3.5 (codegen.tdb.normal_laws.drop_peak_force) and the
engine's drop onto two TDBs against it (issue 5: the contact-load investigation).

Oracles: (1) direct numerical integration of a mass falling on the smoothed law (scipy,
independent of the closed form); (2) the energy balance m g (h + d) = U(d), checked on the
result; (3) for the engine, a symmetric rigid rotor (each TDB carries half the mass, pure
translation) dropped from the centre of two TDBs: its first peak is the closed form with m/2.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import steel_shaft
from scipy.integrate import solve_ivp

from onboard.codegen.tdb import normal_laws as nl

G = 9.80665
K_RD, D_RD = 3e6, 20e-6          # seed Table 4.5
K_BRG = 6.1118e7                 # the academic rig's k_brg at 31.9 N (config from geometry)


def _integrated_peak(mass, height, damping=0.0, bearing_damping=0.0):
    import casadi as ca

    pen, rate = ca.SX.sym("pen"), ca.SX.sym("rate")
    law = ca.Function("law", [pen, rate], [nl.ribbon_bearing_contact(
        pen, rate, K_RD, damping, K_BRG, bearing_damping, D_RD, 2e-9, 1e-7)])
    batch = law.map(2001)

    def rhs(t, y):   # y = (z, z'), z up, contact when -z > h
        return [y[1], -G + float(law(-y[0] - height, -y[1])) / mass]

    hit = math.sqrt(2 * height / G)
    sol = solve_ivp(rhs, (0.0, hit + 0.006), [0.0, 0.0], max_step=1e-6, rtol=1e-10,
                    atol=1e-13, dense_output=True, first_step=1e-6)
    t = np.linspace(hit - 1e-4, hit + 0.006, 2001)
    z, v = sol.sol(t)
    coarse = np.asarray(batch(-z - height, -v)).ravel()
    k = int(np.argmax(coarse))        # refine around the coarse maximum (3 us grid)
    fine = np.linspace(t[max(k - 1, 0)], t[min(k + 1, t.size - 1)], 2001)
    z, v = sol.sol(fine)
    return float(np.max(np.asarray(batch(-z - height, -v))))


@pytest.mark.parametrize("mass, height", [(2.99, 91.6e-6), (3.46, 75.2e-6), (0.5, 5e-6)])
def test_closed_form_equals_integration_of_the_undamped_law(mass, height):
    # (1): the two crushed-ribbon cases of the academic rig's drop (lever-rule masses and
    # misaligned drop heights) and one that stays in the ribbon (0.5 kg, 5 um: 14.6 um deep).
    # Tolerance 0.3 %: the arctangent smoothing (w = 2 nm) moves the force by
    # (k_brg - k_eq) w ln2/pi = 0.03 %, the 1e-6 s output grid by < 0.1 %.
    closed = nl.drop_peak_force(mass, height, K_RD, K_BRG, D_RD, G)
    assert _integrated_peak(mass, height) == pytest.approx(closed, rel=3e-3)


def test_closed_form_satisfies_the_energy_balance():
    # (2): deepest penetration d from the force, then m g (h + d) = U(d) to round-off.
    m, h = 2.99, 91.6e-6
    f = nl.drop_peak_force(m, h, K_RD, K_BRG, D_RD, G)
    k_eq = nl.series_stiffness(K_RD, K_BRG)
    d = D_RD + (f - k_eq * D_RD) / K_BRG
    energy = 0.5 * k_eq * D_RD**2 + k_eq * D_RD * (d - D_RD) + 0.5 * K_BRG * (d - D_RD) ** 2
    assert m * G * (h + d) == pytest.approx(energy, rel=1e-10)
    assert d > D_RD          # the ribbon is crushed: the ball bearing takes the peak


def test_damping_of_the_ribbon_lowers_the_peak():
    # The seed's c_rd = 1e3 N s/m (zeta about 0.16 with the lever-rule mass): the damped
    # peak must lie below the undamped closed form, and above the crushing force k_eq d_rd
    # (the ribbon is still crushed at this drop height).
    m, h = 2.99, 91.6e-6
    undamped = nl.drop_peak_force(m, h, K_RD, K_BRG, D_RD, G)
    damped = _integrated_peak(m, h, damping=1e3, bearing_damping=1e-5 * K_BRG)
    assert nl.series_stiffness(K_RD, K_BRG) * D_RD < damped < 0.95 * undamped


MODEL = """
name = "rigid_drop"
gravity = true
[reduction]
modes = 8
damping_ratio = 0.0
""" + steel_shaft("50 mm", "200 mm", 4)
TDB = """
[tdb.{name}]
position = "{position}"
law = "contact_law"
clearance = "{clearance} um"
rotor_radius = "25 mm"
ribbon_stiffness = "3e6 N/m"
ribbon_damping = "0 N s/m"
ribbon_crushing = "20 um"
bearing_stiffness = "6.1118e7 N/m"
bearing_damping = "0 N s/m"
friction_coefficient = 0.0
inertia = "1.4e-5 kg m^2"
"""


def _engine_drop_peaks(tmp_path, modes, clearance=80.0):
    from onboard.codegen.compile import compile_system
    from onboard.codegen.model import load_model
    from onboard.codegen.rhs import build_system
    from onboard.simulate.run import run_system

    text = MODEL.replace("modes = 8", f"modes = {modes}") \
        + TDB.format(name="left", position="0 mm", clearance=clearance) \
        + TDB.format(name="right", position="200 mm", clearance=clearance)
    path = tmp_path / f"rigid_drop_{modes}.toml"
    path.write_text(text)
    model = load_model(path)
    system = build_system(model)
    compiled = compile_system(system.rhs, system.outputs, system.structure_key)
    hit = math.sqrt(2 * clearance * 1e-6 / G)
    t = np.arange(0.0, hit + 4e-3, 2e-6)
    result = run_system(system, t, compiled=compiled, include_states=False)
    return result.dataset["contact_force_normal"].values.max(axis=0)


MASS = 7850 * math.pi / 4 * 0.05**2 * 0.2    # kg, the 50 mm x 200 mm cylinder


def test_engine_drop_of_a_symmetric_rigid_rotor_equals_the_hand_calculation(tmp_path):
    # (3): a 50 mm x 200 mm steel cylinder (3.08 kg) kept rigid (4 modes: the rigid-body
    # translations and tilts) released at rest from the centre of two identical undamped
    # TDBs at its ends: translation only, each TDB carries m/2 and the first peak is
    # drop_peak_force(m/2, clearance). Tolerance 0.5 %: the output grid of 2 us misses < 0.1 %
    # of the peak, the smoothing 0.03 % (measured: 356.43 N against 356.61 N).
    peaks = _engine_drop_peaks(tmp_path, 4)
    expected = nl.drop_peak_force(MASS / 2, 80e-6, K_RD, K_BRG, D_RD, G)
    assert peaks == pytest.approx([expected, expected], rel=5e-3)


@pytest.mark.slow
def test_engine_drop_with_bending_modes_is_converged_and_below_the_rigid_peak(tmp_path):
    # Flexibility: with the free-free bending modes kept (first near 5.8 kHz) the ends move
    # against the middle during the 1 kHz contact and carry less than the rigid rotor's
    # peak (measured 340.7 N with 8 modes, 339.9 N with 16: -4.5 %). Oracle: convergence in
    # the number of modes (8 vs 16 within 1 %) and the rigid closed form as an upper bound.
    rigid = nl.drop_peak_force(MASS / 2, 80e-6, K_RD, K_BRG, D_RD, G)
    eight, sixteen = _engine_drop_peaks(tmp_path, 8), _engine_drop_peaks(tmp_path, 16)
    assert sixteen == pytest.approx(eight, rel=1e-2)
    assert np.all(sixteen < rigid)
