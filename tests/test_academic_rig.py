"""The academic rig model file (seed chapter 4) against the seed's tables and closed forms.

Oracles: the seed's rotor mass (4.1.1), Table 4.1 (natural frequencies with 8e5 N/m at the
AMBs), Table 4.3 (k_i, k_x), Tables 4.2 / 4.4 - 4.6 (data carried by the file), an
independent textbook Timoshenko FE (examples/academic_rig/independent_fe.py) for the
project's FE, closed-form cylinder masses for the mass, and a collocated spring-equivalent
controller for the sign conventions of the closed-loop plant.
"""

from __future__ import annotations

import dataclasses
import math
import os
import sys

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
RIG_DIR = os.path.join(os.path.dirname(HERE), "examples", "academic_rig")
MODEL_FILE = os.path.join(RIG_DIR, "model.toml")
sys.path.insert(0, RIG_DIR)

import rig_geometry  # noqa: E402
import rig_modes  # noqa: E402
import rig_plant  # noqa: E402
from reconstruct_geometry import (BearingLaw, centre_of_mass, refitted_layout,  # noqa: E402
                                  standstill_response)

from onboard.codegen import amb as amb_laws  # noqa: E402
from onboard.codegen.assembly import assemble_model  # noqa: E402
from onboard.codegen.model import load_model  # noqa: E402
from onboard.codegen.tdb.config import parse_tdb  # noqa: E402
from onboard.design.modal import BACKWARD, FORWARD, modal_analysis  # noqa: E402

RPM = 2 * math.pi / 60.0


@pytest.fixture(scope="module")
def model():
    return load_model(MODEL_FILE)


@pytest.fixture(scope="module")
def assembled(model):
    stations = [s.position for s in model.sensors] + [a.position for a in model.ambs]
    return assemble_model(model, extra_positions=stations)


@pytest.fixture(scope="module")
def linear(model):
    return rig_plant.linear_rig(model)


# ---- the file ------------------------------------------------------------------------------

def test_model_file_loads_with_the_seed_data(model):
    # seed 4.1.1: 41 Timoshenko elements, 645 mm; 4.1.2: two AMBs, 45/135 deg lines, 1 A bias,
    # [0, 3] A, 2 kHz; Tables 4.4 - 4.6 for the TDBs. Exact: these are the file's inputs.
    assert model.shaft.element_count == 41
    assert model.shaft.length == pytest.approx(0.645, abs=1e-9)
    assert [round(math.degrees(line.angle), 9) for _, line in model.action_lines] == [45, 135, 45, 135]
    for amb in model.ambs:
        assert amb.bias_current == 1.0
        assert (amb.current_min, amb.current_max) == (0.0, 3.0)
        assert amb.amplifier_bandwidth == 2000.0
        assert amb.force_law == "nonlinear"
    assert model.unbalances[0].mass_radius == pytest.approx(32e-6, rel=1e-12)
    assert model.unbalances[0].phase == 0.0
    tdb = {name: parse_tdb(name, table) for name, table in model.tdb_tables.items()}
    table_4_6 = {"DE": (108e-6, 8e-6, 20e-6), "NDE": (98e-6, -11e-6, 21e-6)}
    for name, (clearance, mx, mz) in table_4_6.items():
        assert tdb[name]["clearance"] == pytest.approx(clearance, rel=1e-12)
        assert tdb[name]["misalignment_x"] == pytest.approx(mx, rel=1e-12)
        assert tdb[name]["misalignment_z"] == pytest.approx(mz, rel=1e-12)
        assert tdb[name]["ribbon_stiffness"] == 3e6
        assert tdb[name]["ribbon_damping"] == 1e3
        assert tdb[name]["ribbon_crushing"] == pytest.approx(20e-6, rel=1e-12)
        assert tdb[name]["inertia"] == pytest.approx(1.4e-5, rel=1e-12)
        assert (tdb[name]["friction_dry"], tdb[name]["friction_dynamic"]) == (0.3, 0.2)
        assert tdb[name].friction_law == "stribeck"


def test_model_file_is_the_reconstructed_layout(model):
    # The file was written from reconstruct_geometry.REFITTED (--refit --write): same sections,
    # stations, disc, hub, TDB positions
    # (to the 0.1 um of the printed lengths).
    layout = refitted_layout()
    assert len(model.shaft.sections) == len(layout.sections)
    for got, want in zip(model.shaft.sections, layout.sections):
        assert got.elements == want["elements"]
        assert got.length == pytest.approx(want["length"], abs=1e-7)
        assert got.outer_diameter == pytest.approx(want["outer_diameter"], abs=1e-7)
        assert got.inner_diameter == pytest.approx(want["inner_diameter"], abs=1e-7)
    assert model.sensor("DE").position == pytest.approx(layout.stations["sensor_DE"], abs=1e-7)
    assert model.sensor("NDE").position == pytest.approx(layout.stations["sensor_NDE"], abs=1e-7)
    assert [a.position for a in model.ambs] == pytest.approx(
        [layout.stations["amb_DE"], layout.stations["amb_NDE"]], abs=1e-7)
    assert model.discs[0].position == pytest.approx(layout.stations["disc"], abs=1e-7)
    hub = [d for d in layout.discs if d["name"] == "coupling_hub"][0]
    assert next(d for d in model.discs if d.name == "coupling_hub").mass == pytest.approx(hub["mass"], rel=1e-3)
    from onboard.codegen.units import to_si
    for name in ("DE", "NDE"):
        assert to_si(model.tdb_tables[name]["position"], "length") == pytest.approx(
            layout.stations[f"tdb_{name}"], abs=1e-7)


def test_tdbs_sit_on_journals_that_fit_a_35_mm_bore(model):
    # Oracle: seed 4.1.3 (100 um nominal radial clearance) and the 35 mm bore of the Table 4.4
    # section (d_m 45.5 mm - D 4.7 mm = 40.8 mm raceway, 2.9 mm ring): the shaft under each
    # 10 mm wide TDB is 35 mm - 2 x 100 um = 34.8 mm (exact: file inputs), equal to twice the
    # TDB's rotor_radius, and that journal diameter (or less) runs out to the rotor extremity
    # (a 35 mm bore cannot be slid over a 50 mm part or a lamination stack).
    from onboard.codegen.units import to_si
    y = np.concatenate([[model.shaft.start], model.shaft.start + np.cumsum(
        [s.length for s in model.shaft.sections])])
    outer = [s.outer_diameter for s in model.shaft.sections]

    def diameters(a, b):
        return [d for d, y0, y1 in zip(outer, y[:-1], y[1:]) if y1 > a + 1e-12 and y0 < b - 1e-12]

    for name, (a, b) in {"DE": (0.0, None), "NDE": (None, 0.645)}.items():
        table = model.tdb_tables[name]
        y_tdb = to_si(table["position"], "length")
        width = 0.010
        assert 2 * to_si(table["rotor_radius"], "length") == pytest.approx(0.035 - 2 * 100e-6, abs=1e-9)
        assert diameters(y_tdb - width / 2, y_tdb + width / 2) == pytest.approx([0.0348] * len(
            diameters(y_tdb - width / 2, y_tdb + width / 2)), abs=1e-9)
        outboard = diameters(0.0, y_tdb) if name == "DE" else diameters(y_tdb, 0.645)
        assert max(outboard) <= 0.0348 + 1e-9
    # the NDE nodes of bending 3 and 4 between the NDE sensor and its AMB (seed 4.1.1)
    import reconstruct_geometry
    layout = refitted_layout()
    lo, hi = sorted((layout.stations["amb_NDE"], layout.stations["sensor_NDE"]))
    for k in (4, 5):
        nodes, _ = reconstruct_geometry.mode_nodes(layout, k)
        assert np.any((nodes > lo) & (nodes < hi))


# ---- mass ----------------------------------------------------------------------------------

def test_rotor_mass_within_two_percent_of_the_seed(model, assembled):
    # Oracle 1: seed 4.1.1, 6.5 kg, tolerance 2 % (the acceptance).
    assert abs(assembled.total_mass / 6.5 - 1.0) < 0.02
    # Oracle 2: closed-form sum of tubes and rings from the file's dimensions (rho pi/4
    # (D^2 - d^2) L); the FE total must equal it to round-off.
    rho = model.material("steel").density
    tubes = sum(rho * math.pi / 4 * (s.outer_diameter**2 - s.inner_diameter**2) * s.length
                for s in model.shaft.sections)
    disc = rho * math.pi / 4 * (0.120**2 - 0.025**2) * 0.025
    core = refitted_layout().parameters["lamination_core_diameter"]
    stacks = sum(rho * math.pi / 4 * (0.050**2 - core**2) * (a.end - a.start)
                 for a in model.added_masses)
    hub = next(d for d in model.discs if d.name == "coupling_hub").mass        # DE coupling hub, within the brief's bounds
    assert 0.1 <= hub <= 0.6
    assert assembled.total_mass == pytest.approx(tubes + disc + stacks + hub, rel=1e-12)


def test_resting_loads_by_the_lever_rule_within_ten_percent_of_30_n(model, assembled):
    # Oracle: seed 4.2.2, about 30 N on each TDB at rest; the lever rule of a rigid rotor
    # about its centre of mass (first moment of the FE mass matrix, checked against a
    # closed-form sum of the pieces' moments to 1e-9 m) gives each TDB's share; tolerance
    # 10 % (the acceptance on the drop test's resting loads).
    from onboard.codegen.units import to_si
    m, y_cg = centre_of_mass(assembled)
    rho = model.material("steel").density
    moment, y = 0.0, model.shaft.start
    for sec in model.shaft.sections:
        moment += rho * math.pi / 4 * (sec.outer_diameter**2 - sec.inner_diameter**2) * sec.length * (y + sec.length / 2)
        y += sec.length
    for d in model.discs:
        moment += d.mass * d.position
    for a in model.added_masses:
        moment += a.mass * (a.start + a.end) / 2
    assert y_cg == pytest.approx(moment / m, abs=1e-9)
    a, b = (to_si(model.tdb_tables[n]["position"], "length") for n in ("DE", "NDE"))
    g = 9.80665
    for load in (m * g * (b - y_cg) / (b - a), m * g * (y_cg - a) / (b - a)):
        assert abs(load / 30.0 - 1.0) < 0.10


def test_linear_standstill_response_agrees_with_the_closed_loop(model, linear):
    # Oracle: the refit's cheap estimate (full FE, AMB law f = k_x z + k_i A C z_s at 20 Hz)
    # against tune_pid.harmonic_response (state space of the 16-mode closed loop with the
    # controller's realisation, design.sensitivity.close_loop): two independent routes to
    # the same 0.1 G response; tolerance 2 % (the 16-mode truncation and 0.2 % damping).
    import tune_pid
    layout = refitted_layout()
    rotor = rig_modes.project_rotor(layout)
    de, nde = standstill_response(rotor, layout, BearingLaw(MODEL_FILE))
    ref = tune_pid.harmonic_response(linear, model.controllers["augmented_pid"], 20.0,
                                     0.1 * 9.80665, 0.0, {"DE": model.sensor("DE").position,
                                                           "NDE": model.sensor("NDE").position})
    assert de == pytest.approx(ref["DE"], rel=0.02)
    assert nde == pytest.approx(ref["NDE"], rel=0.02)


# ---- Table 4.1 -----------------------------------------------------------------------------

def _frequencies(model, assembled, spin_speed):
    """Whirl frequencies (Hz) and whirl senses with 8e5 N/m at the AMBs, full FE model."""
    K = assembled.matrices["K_e"] + rig_modes.bearing_stiffness(
        assembled, [a.position for a in model.ambs], 8e5)
    A = rig_modes.state_matrix(assembled.matrices["M"], assembled.matrices["C_g"], K, spin_speed)
    n = assembled.n_dof
    rows = [assembled.interpolation(y) for y in assembled.node_positions]
    x_rows = np.hstack([np.array([r[0] for r in rows]), np.zeros((len(rows), n))])
    z_rows = np.hstack([np.array([r[1] for r in rows]), np.zeros((len(rows), n))])
    modes = modal_analysis(A, x_rows, z_rows)
    keep = modes.frequencies > 1.0
    return modes.frequencies[keep][:12], list(np.asarray(modes.whirl, dtype=object)[keep][:12])


def test_table_4_1_within_three_percent(model, assembled):
    # Oracle: seed Table 4.1 (0 rpm; backward and forward at 15 000 rpm), direct stiffness
    # 8e5 N/m in x and z at the AMB planes; tolerance 3 % (the acceptance).
    f0, _ = _frequencies(model, assembled, 0.0)
    f1, whirl = _frequencies(model, assembled, 15000 * RPM)
    worst = 0.0
    for k, (mode, (seed0, seed_bw, seed_fw)) in enumerate(rig_geometry.TABLE_4_1.items()):
        # at rest the x and z planes give equal pairs (isotropic bearings): to 1e-6
        assert f0[2 * k] == pytest.approx(f0[2 * k + 1], rel=1e-6)
        for got, seed in ((f0[2 * k], seed0), (f1[2 * k], seed_bw), (f1[2 * k + 1], seed_fw)):
            worst = max(worst, abs(got / seed - 1.0))
            assert abs(got / seed - 1.0) < 0.03, (mode, got, seed)
        # the pair's lower member whirls backward, the upper forward (mode shapes, not order)
        assert (whirl[2 * k], whirl[2 * k + 1]) == (BACKWARD, FORWARD), mode
    assert worst < 0.03


def test_project_fe_agrees_with_the_independent_textbook_fe():
    # Oracle: examples/academic_rig/independent_fe.py, a separate implementation of the
    # Timoshenko element (Friswell et al. 2010) with the stacks as distributed mass. The two
    # differ in the stacks (rigid pieces at sub-interval centres in codegen.assembly vs a
    # consistent distributed mass): tolerance 0.5 % (measured 0.195 % on bending 4).
    layout = refitted_layout()
    for speed in (0.0, 15000 * RPM):
        a, fa, _ = rig_modes.project_frequencies(layout, speed)
        b, fb, _ = rig_modes.independent_frequencies(layout, speed, reduced=False)
        assert np.all(np.abs(a / b - 1.0) < 5e-3)
        if speed > 0:
            assert list(fa) == list(fb)


# ---- AMB constants -------------------------------------------------------------------------

def test_magnetic_stiffnesses_match_table_4_3(model):
    # Oracle: seed Table 4.3, k_i = -104.8 N/A and k_x = 2.18e5 N/m; tolerance 0.5 %
    # (the acceptance; the table prints 4 and 3 significant figures).
    for amb in model.ambs:
        k_i = float(amb_laws.current_stiffness(amb.electromagnet, amb.bias_current))
        k_x = float(amb_laws.negative_stiffness(amb.electromagnet, amb.bias_current))
        assert abs(k_i / -104.8 - 1.0) < 5e-3
        assert abs(k_x / 2.18e5 - 1.0) < 5e-3


# ---- closed loop ---------------------------------------------------------------------------

def test_plant_with_collocated_spring_controller_reproduces_the_spring_model(model):
    # Oracle: with sensors moved onto the AMB planes, no amplifier and a proportional law
    # giving -k_i K_P - k_x = 8e5 N/m, the closed loop is the rotor on 8e5 N/m springs: its
    # frequencies are those of the FE model with springs (test above). Tolerance 0.1 %: the
    # plant keeps 16 modes (measured difference 0.02 % up to bending 4).
    moved = dataclasses.replace(model, sensors=tuple(
        dataclasses.replace(s, position=a.position) for s, a in zip(model.sensors, model.ambs)))
    rig = rig_plant.linear_rig(moved)
    rig.damping_ratio = 0.0
    kp = (8e5 + rig.negative_stiffness) / (-rig.current_stiffness)
    Ap, Bp, Cp = rig_plant.plant_matrices(rig, 15000 * RPM)
    lam = np.linalg.eigvals(Ap + Bp @ (kp * np.eye(4)) @ Cp)
    closed = np.sort(lam.imag[lam.imag > 1.0])[:12] / (2 * np.pi)
    layout = refitted_layout()
    springs, _, _ = rig_modes.project_frequencies(layout, 15000 * RPM)
    assert np.all(np.abs(closed / springs - 1.0) < 1e-3)


@pytest.mark.parametrize("rpm", [0.0, 9500.0])
def test_closed_loop_with_the_file_controller_is_stable(model, linear, rpm):
    # The file's controller on the four lines, 2 kHz amplifiers, non-collocated sensors:
    # every closed-loop pole in the left half plane (spectral abscissa < 0), and the
    # rigid-body whirls damped (zeta > 0.1 below 150 Hz, the design requirement).
    controller = model.controllers["augmented_pid"]
    a, _, _ = rig_plant.closed_loop(linear, controller, rpm * RPM)
    lam = np.linalg.eigvals(a)
    assert lam.real.max() < 0.0
    osc = lam[(lam.imag > 2 * np.pi) & (lam.imag < 2 * np.pi * 150.0)]
    assert osc.size >= 4
    assert np.all(-osc.real / np.abs(osc) > 0.1)


def test_file_controller_stiffness_and_sensitivity(model, linear):
    # Design requirements of the PID redesign study (tune_pid.py), from design.sensitivity:
    # - |H(20 Hz)| in 2e5 - 3e5 N/m: the dip the seed's Table 4.8 implies (academic_rig.md);
    # - Re H within 25 % of 8e5 N/m over 60 - 160 Hz (the stiffness of Table 4.1);
    # - ISO 14839-3 zone A at rest: peak |S| < 3 on every line, evaluated on a log grid plus
    #   the damped frequencies of the closed-loop poles (where narrow peaks sit).
    from onboard.design.sensitivity import closed_loop_transfer, equivalent_stiffness_damping
    controller = model.controllers["augmented_pid"]
    tf = rig_plant.controller_transfer(controller)
    amp = rig_plant.amplifier_transfer(linear)
    dip = equivalent_stiffness_damping([20.0], tf, linear.current_stiffness,
                                       linear.negative_stiffness, amp)
    assert 2e5 <= float(dip["magnitude"].values[0]) <= 3e5
    band = equivalent_stiffness_damping(np.geomspace(60.0, 160.0, 9), tf,
                                        linear.current_stiffness, linear.negative_stiffness, amp)
    assert np.all(np.abs(band["stiffness"].values / 8e5 - 1.0) < 0.25)
    a, b, c = rig_plant.closed_loop(linear, controller, 0.0)
    lam = np.linalg.eigvals(a)
    f = np.concatenate([np.geomspace(1.0, 5000.0, 300), lam.imag[lam.imag > 0] / (2 * np.pi)])
    f = np.sort(f[(f >= 1.0) & (f <= 5000.0)])
    s = closed_loop_transfer(2j * np.pi * f, a, b, c)
    assert np.abs(np.einsum("kii->ki", s)).max() < 3.0


# ---- the engine ----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def engine_systems(model):
    """Compiled-model systems (codegen.rhs) of the file, without and with gravity, on the
    same reduction basis as rig_plant (8e5 N/m per AMB)."""
    from onboard.codegen.rhs import build_system
    basis = {a.name: rig_plant.BASIS_STIFFNESS for a in model.ambs}
    return {gravity: build_system(dataclasses.replace(model, gravity=gravity),
                                  amb_reduction_stiffness=basis, tdbs=())
            for gravity in (False, True)}


def test_engine_linearisation_equals_the_design_plant(model, linear, engine_systems):
    # Oracle: rig_plant assembles the closed loop by hand (python-control realisation,
    # eq. 2.18 with Table 4.3 constants); simulate.linearise differentiates the engine's
    # CasADi right-hand side (nonlinear eq. 2.17, symbolic controller realisation). Without
    # gravity the equilibrium is centred with I_W = 0, so both are the same linear system:
    # equal eigenvalues (realisation-invariant) to 1e-6 relative.
    from onboard.simulate.linearise import linearise
    speed = 9500 * RPM
    lin = linearise(engine_systems[False], speed=speed)
    engine = np.linalg.eigvals(lin.state_matrix)
    a, _, _ = rig_plant.closed_loop(linear, model.controllers["augmented_pid"], speed)
    plant = np.linalg.eigvals(a)
    assert len(engine) == len(plant)
    for lam in plant:
        assert np.min(np.abs(engine - lam)) < 1e-6 * max(abs(lam), 1.0)


@pytest.mark.parametrize("rpm", [0.0, 9500.0])
def test_engine_closed_loop_under_gravity_is_stable(engine_systems, rpm):
    # The compiled model with gravity, linearised at its levitated equilibrium (static
    # currents I_W carry the weight, k_x grows by (I0^2 + I_W^2)/I0^2): stable, and the
    # static currents stay inside the [0, 3] A coil range around the 1 A bias (|I_W| < 1 A).
    # Oracle for the currents: a rigid rotor's weight shared by two bearings on 45/135 deg
    # lines, |I_W| = m g / 2 cos(45 deg) / |k_i| = 0.21 A on average (6.45 kg), within 30 %
    # at each bearing (the centre of mass is not mid-span).
    from onboard.simulate.linearise import linearise
    lin = linearise(engine_systems[True], speed=rpm * RPM)
    assert np.linalg.eigvals(lin.state_matrix).real.max() < 0.0
    expected = 6.453 * 9.80665 / 2 * math.cos(math.pi / 4) / 104.8
    for line, current in lin.static_currents.items():
        assert abs(abs(current) / expected - 1.0) < 0.3, (line, current)
