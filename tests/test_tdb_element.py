"""The TDB force element inside the compiled engine (codegen.rhs + simulate.run).

A steel shaft (25 mm x 300 mm, 1.156 kg, 4 beam elements, gravity on, no other support)
resting on two TDBs at y = 0 (DE) and y = 200 mm (NDE) with the seed's contact law.
Oracles: the static reactions of a beam on two supports (lever rule), the series-stiffness
sag, and the spin-up limit (rotor surface speed).
"""

import math

import numpy as np
import pytest
from conftest import SEED_TDB, steel_shaft

from onboard.codegen.model.load import load_model
from onboard.codegen.rhs import build_system
from onboard.codegen.tdb import normal_laws as nl
from onboard.simulate.integrate import SolverSettings
from onboard.codegen.compile import compile_system
from onboard.simulate.run import run_system

G = 9.80665
MODEL = """
name = "shaft_on_tdbs"
gravity = true
""" + steel_shaft("25 mm", "300 mm", 4) + """
[tdb.DE]
position = "0 mm"
{common}

[tdb.NDE]
position = "200 mm"
{common}
"""
COMMON = """
clearance = "100 um"
rotor_radius = "12.5 mm"
""" + SEED_TDB


@pytest.fixture(scope="module")
def system(tmp_path_factory):
    path = tmp_path_factory.mktemp("tdb") / "shaft_on_tdbs.toml"
    path.write_text(MODEL.format(common=COMMON))
    model = load_model(path)
    # 8 modes: the 4 rigid-body modes and the first bending pairs (the 5.8 kHz+ modes of the
    # 4-element mesh only shorten the explicit step)
    system = build_system(model, n_modes=8)
    return model, system, compile_system(system.rhs, system.outputs, system.structure_key)


def _run(system, t_end, n, **parameters):
    model, sys_, compiled = system
    return run_system(sys_, np.linspace(0.0, t_end, n), parameters=parameters,
                      compiled=compiled, settings=SolverSettings(rtol=1e-7, atol=1e-10))


def test_drop_at_rest_static_loads_and_sag(system):
    """After the drop the loads are the lever-rule reactions of the shaft's weight on
    supports at 0 and 200 mm (centre of mass at 150 mm): DE W/4, NDE 3W/4 (1 %), and each
    TDB station sits at -(clearance + R/k_eq) (1 %: smoothing and the shaft's bending at
    the supports are below 0.1 %)."""
    run = _run(system, 0.5, 1001)
    assert run.status == "completed"
    ds = run.dataset
    weight = 7850 * math.pi / 4 * 0.025**2 * 0.3 * G
    tail = ds.time > 0.45
    loads = ds.contact_force_normal.where(tail, drop=True).mean("time")
    assert float(loads.sel(tdb="DE")) == pytest.approx(weight / 4, rel=0.01)
    assert float(loads.sel(tdb="NDE")) == pytest.approx(3 * weight / 4, rel=0.01)
    k_eq = nl.series_stiffness(3e6, 6.1e7)
    z = ds.displacement.sel(axis="z").where(tail, drop=True).mean("time")
    for name, share in (("DE", 0.25), ("NDE", 0.75)):
        assert float(z.sel(station=f"tdb.{name}")) == pytest.approx(
            -(100e-6 + share * weight / k_eq), rel=0.01)
    assert float(ds.contact_force_normal.min()) >= 0.0
    print(f"drop at rest: wall {run.wall_time:.3f} s for 0.5 s simulated, {run.n_steps} steps")


def test_drop_at_speed_spins_the_tdbs_up(system):
    """Rotor at 600 rad/s dropped at t = 0: friction drives both TDBs towards the rotor
    surface speed Omega R_r / R_ir (no overshoot beyond it: friction reverses), the friction
    coefficient stays within the Stribeck bounds |mu| <= 0.3 and the normal force >= 0."""
    run = _run(system, 0.3, 601, speed=600.0, speed_final=600.0)
    assert run.status == "completed"
    ds = run.dataset
    sync_rpm = 600.0 * 12.5 / (12.5 + 0.1) * 30 / math.pi
    speed = ds.tdb_speed
    assert float(speed.isel(time=-1).min()) > 0.2 * sync_rpm
    assert float(speed.max()) < sync_rpm * 1.001
    assert float(abs(ds.friction_coefficient).max()) <= 0.3 + 1e-9
    assert float(ds.contact_force_normal.min()) >= 0.0


FOUR_DOF = """
law = "four_dof"
clearance = "100 um"
rotor_radius = "12.5 mm"
inertia = "1.4e-5 kg m^2"
contact_stiffness = 1e10
restitution = 0.5
impact_velocity = "50 mm/s"
inner_race_mass = "30 g"
outer_race_mass = "50 g"
bearing_stiffness = "6.1e7 N/m"
ribbon_model = "dahl"
ribbon_stiffness = "3e6 N/m"
ribbon_damping = "1e3 N s/m"
ribbon_crushing = "20 um"
dahl_slip_threshold = "5 N"
dahl_slip_stiffness = "3e6 N/m"
"""


def test_four_dof_dahl_element_in_the_engine(tmp_path):
    """Four-DOF TDBs with the Dahl ribbon in the compiled engine: after the drop the loads
    are the lever-rule reactions (1 %), never negative; the race states settle."""
    path = tmp_path / "four_dof.toml"
    path.write_text(MODEL.format(common=FOUR_DOF))
    model = load_model(path)
    sys_ = build_system(model, n_modes=8)
    run = _run((model, sys_, compile_system(sys_.rhs, sys_.outputs, sys_.structure_key)), 0.5, 1001)
    assert run.status == "completed"
    ds = run.dataset
    weight = 7850 * math.pi / 4 * 0.025**2 * 0.3 * G
    loads = ds.contact_force_normal.where(ds.time > 0.45, drop=True).mean("time")
    assert float(loads.sel(tdb="DE")) == pytest.approx(weight / 4, rel=0.01)
    assert float(loads.sel(tdb="NDE")) == pytest.approx(3 * weight / 4, rel=0.01)
    assert float(ds.contact_force_normal.min()) >= 0.0
    names = list(ds.state_name.values)
    assert "tdb.DE.ribbon_force_z" in names
    ribbon = ds.state.sel(state_name="tdb.NDE.ribbon_force_z").where(ds.time > 0.45, drop=True)
    # the ribbon carries the rotor share plus both races' weight (upward force -f_rd)
    assert -float(ribbon.mean()) == pytest.approx(3 * weight / 4 + 0.08 * G, rel=0.01)


@pytest.mark.parametrize("speed", [600.0, -600.0])
def test_spinning_drop_on_non_rotating_tdbs_whirls_backward(system, speed):
    """Issue 4: a rotor spinning at +-600 rad/s dropped onto TDBs that cannot turn (J_eq
    raised to 1e3 kg m^2 through p, no rebuild), Stribeck 0.3/0.2. At the bottom of the
    clearance the spin moves the rotor surface along t = (-1, 0) for Omega > 0, so friction
    throws the centre towards +x, i.e. round the clearance against the spin (backward whirl;
    here it rocks back under gravity, mu is too low for a sustained dry whip). Checked at both
    TDBs: the first lateral excursion and the load-weighted mean x have the sign of Omega
    (measured: first excursions +57 / +63 um for +600 rad/s, mirrored for -600)."""
    run = _run(system, 0.1, 2001, speed=speed, speed_final=speed,
               **{"tdb.DE.inertia": 1e3, "tdb.NDE.inertia": 1e3})
    assert run.status == "completed"
    ds = run.dataset
    assert float(abs(ds.tdb_speed).max()) < 1.0       # the races did not turn
    for name in ("DE", "NDE"):
        x = ds.displacement.sel(station=f"tdb.{name}", axis="x").values
        load = ds.contact_force_normal.sel(tdb=name).values
        first = x[np.argmax(np.abs(x) > 20e-6)]
        assert np.sign(first) == np.sign(speed)
        assert np.sign(np.sum(load * x)) == np.sign(speed)


def test_four_dof_races_take_gravity_from_the_context():
    """The races' apparent acceleration is ctx.gravity - base acceleration (in R), not a
    p entry of their own: out of contact, with the races at the housing centre (no ribbon,
    bearing or contact force), d(inner_z_dot)/dt = g_z - a_z and d(inner_x_dot)/dt =
    g_x - a_x exactly (a base turned so that gravity has an x part, and a base accelerating)."""
    import casadi

    from onboard.codegen.forces import BaseKinematics, Context, StationMotion
    from onboard.codegen.tdb.config import parse_tdb
    from onboard.codegen.tdb.element import TdbElement
    table = {"position": 0.0, **{k.strip(): v.strip().strip('"') for k, v in
                                 (line.split("=", 1) for line in FOUR_DOF.strip().splitlines())}}
    for key in ("contact_stiffness", "restitution"):
        table[key] = float(table[key])
    element = TdbElement(parse_tdb("DE", table))
    assert "gravity" not in [p.name for p in element.parameters()]
    states = [s.initial for s in element.states()]
    params = {p.name: p.default for p in element.parameters()}
    gravity = (1.5, 0.0, -9.7)
    base = BaseKinematics(acceleration=(0.25, 0.0, 2.0))
    ctx = Context(t=0.0, speed=0.0, speed_rate=0.0, spin_angle=0.0, base=base,
                  stations={"tdb.DE": StationMotion(0, 0, 0, 0, 0, 0, 0, 0)},
                  states=casadi.DM(states), parameters=params, gravity=gravity)
    rates = [float(r) for r in element.evaluate(ctx).state_derivatives]
    names = [s.name for s in element.states()]
    for axis, g, a in (("x", 1.5, 0.25), ("z", -9.7, 2.0)):
        for race in ("inner", "outer"):
            assert rates[names.index(f"{race}_{axis}_dot")] == pytest.approx(g - a, rel=1e-12)


@pytest.mark.parametrize("law", ["contact_law", "hunt_crossley", "kelvin_voigt", "four_dof"])
def test_jacobian_is_finite_in_and_out_of_contact(law):
    """The compiled Jacobian (CVODES, simulate.linearise) must be finite for every law at the
    centred rotor (no contact: M_1 = z (F/C_s)^y F d_m at F = 0, whose derivative CasADi
    forms as 0 * inf) and in contact (rotor 10 um into the clearance at the bottom); it must
    also match central finite differences of the rhs there (relative 1e-5 of the largest
    entry: the contact law is smooth, the difference step 1e-10 is well inside its 0.1 um
    smoothing)."""
    from onboard.codegen.model.load import load_model as load
    tables = {
        "contact_law": {"law": "contact_law", "ribbon_stiffness": 3e6, "ribbon_damping": 1e3,
                        "ribbon_crushing": 2e-5, "bearing_stiffness": 6.1e7,
                        "static_capacity": 8200.0, "pitch_diameter": 0.0455},
        "hunt_crossley": {"law": "hunt_crossley", "contact_stiffness": 1e10,
                          "restitution": 0.6, "impact_velocity": 0.1,
                          "static_capacity": 8200.0, "pitch_diameter": 0.0455},
        "kelvin_voigt": {"law": "kelvin_voigt", "contact_stiffness": 3e6,
                         "contact_damping": 1e3, "static_capacity": 8200.0,
                         "pitch_diameter": 0.0455},
    }
    import tempfile
    from pathlib import Path
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "m.toml"
        if law == "four_dof":
            path.write_text(MODEL.format(common=FOUR_DOF + 'static_capacity = "8200 N"\n'
                                         'pitch_diameter = "45.5 mm"\n'))
        else:
            table = "\n".join(f"{k} = {v!r}".replace("'", '"') for k, v in tables[law].items())
            common = ('clearance = "100 um"\nrotor_radius = "12.5 mm"\n'
                      'inertia = "1.4e-5 kg m^2"\nfriction_coefficient = 0.2\n' + table)
            path.write_text(MODEL.format(common=common))
        model = load(path)
        sys_ = build_system(model, n_modes=8)
    p = sys_.parameter_vector({"speed": 300.0})
    for depth in (None, 10e-6):
        if depth is None:
            x = sys_.initial_state()
        else:
            z = -(100e-6 + depth)
            x = sys_.initial_state(displacement={"tdb.DE": (0.0, z), "tdb.NDE": (0.0, z)})
        jac = np.array(sys_.jacobian(0.0, x, [], p))
        assert np.all(np.isfinite(jac)), (law, depth)
        if depth is not None:
            f = lambda y: np.array(sys_.rhs(0.0, y, [], p)).ravel()
            h = 1e-10
            columns = list(range(sys_.n_modes))  # the modal displacements
            fd = np.column_stack([(f(x + h * np.eye(sys_.nx)[j]) - f(x - h * np.eye(sys_.nx)[j]))
                                  / (2 * h) for j in columns])
            scale = np.max(np.abs(jac[:, columns]))
            np.testing.assert_allclose(jac[:, columns], fd, rtol=0, atol=1e-5 * scale)


def test_state_tolerances_follow_the_state_units(tmp_path):
    # each state gets the absolute tolerance of its unit: m on positions, m/s on rates
    # (displacement / 1 ms), A on currents, rad/s on race speeds, N on the Dahl forces
    from onboard.simulate.run import state_tolerances
    path = tmp_path / "four_dof.toml"
    path.write_text(MODEL.format(common=FOUR_DOF))
    model = load_model(path)
    sys_ = build_system(model, n_modes=4)
    atol = dict(zip(sys_.state_names, state_tolerances(sys_, 1e-8)))
    assert atol["q.0"] == 1e-8 and atol["q_dot.3"] == pytest.approx(1e-5)
    assert atol["tdb.DE.inner_z"] == 1e-8 and atol["tdb.DE.outer_x_dot"] == pytest.approx(1e-5)
    assert atol["tdb.NDE.race_speed"] == 1e-3 and atol["spin_angle"] == 1e-3
    assert atol["tdb.DE.ribbon_force_z"] == 1e-4
    assert set(atol) == set(sys_.state_names)
