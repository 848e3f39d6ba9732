"""TDB scenarios: the model file owns its TDBs, scenarios are plain data (events, selection).

Drop at rest of the benchmark rotor (examples/models/benchmark_amb_rotor.toml, 40 elements,
two AMBs, 10 modes) on two TDBs with the academic rig's data (seed Tables 4.4 - 4.6), AMBs
shut down at 0.3 s. Oracle: at rest the two normal loads carry the rotor's weight (the
translational mass of the assembled FE model, an independent sum), within 2 %.
"""

from pathlib import Path

import numpy as np
import pytest
from conftest import SEED_TDB

from onboard.codegen.assembly import assemble_model
from onboard.errors import InputError
from onboard.codegen.model.load import load_model
from onboard.simulate import scenario as scenario_module
from onboard.simulate.run import run_scenario

G = 9.80665
ROOT = Path(__file__).resolve().parents[1]
TDBS = """
[tdb.DE]
position = "30 mm"
clearance = "108 um"
misalignment_x = "8 um"
misalignment_z = "20 um"
{common}

[tdb.NDE]
position = "615 mm"
clearance = "98 um"
misalignment_x = "-11 um"
misalignment_z = "21 um"
{common}
"""
COMMON = """rotor_radius = "16 mm"
""" + SEED_TDB


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("tdb_scenarios")
    text = (ROOT / "examples/models/benchmark_amb_rotor.toml").read_text()
    (d / "rig.toml").write_text(text + TDBS.format(common=COMMON))
    return d


def _scenario(d, name, body):
    path = d / f"{name}.toml"
    path.write_text('model = "rig.toml"\noutput_step = "0.1 ms"\n' + body)
    return path


def test_rotor_drop_at_rest_loads_carry_the_weight(files):
    path = _scenario(files, "drop", 'duration = "1 s"\n[amb_shutdown]\ntime = "0.3 s"\n')
    run = run_scenario(path)
    assert run.status == "completed"
    ds = run.dataset
    model = load_model(files / "rig.toml")
    M = assemble_model(model).matrices["M"]
    e = np.zeros(M.shape[0])
    e[0::4] = 1.0                       # unit translation along x of every node
    weight = float(e @ M @ e) * G
    loads = ds.contact_force_normal.sel(time=slice(0.9, None)).mean("time")
    assert float(loads.sum()) == pytest.approx(weight, rel=0.02)
    assert float(ds.contact_force_normal.min()) >= 0.0
    # the rotor starts centred and sags onto the AMBs' stiffness (it may brush the TDBs
    # while the integral action recentres it); just before t_off it levitates
    before = ds.contact_force_normal.sel(time=slice(0.25, 0.3))
    assert float(before.max()) == 0.0, "the AMBs hold the rotor before t_off"
    peak = ds.contact_force_normal.max("time")
    print(f"drop at rest: weight {weight:.1f} N, final loads {loads.values.round(1)} N, "
          f"peaks {peak.values.round(0)} N, wall {run.wall_time:.2f} s for 1 s")


@pytest.mark.parametrize("body, field", [
    ('duration = "1 s"\n[amb_shutdown]\ntime = "2 s"\n', "amb_shutdown.time"),
    ('duration = "1 s"\ntdbs = ["XX"]\n', "tdbs"),
    ('duration = "1 s"\ninitial_state = "on the floor"\n', "initial_state"),
    ('duration = "1 s"\n[overrides]\n"tdb.XX.clearance" = "90 um"\n', "overrides.tdb.XX.clearance"),
    ('duration = "1 s"\n[overrides]\n"tdb.DE.clearance" = "-1 um"\n', "overrides.tdb.DE.clearance"),
])
def test_scenario_errors(files, body, field):
    path = _scenario(files, "bad", body)
    with pytest.raises(InputError) as err:
        scenario_module.load_scenario(path)
    assert err.value.field == field
    assert "\n" not in str(err.value)


def test_selection_of_tdbs_and_initial_state(files):
    """``tdbs`` selects the model's TDBs; the default start is levitated with AMBs on and
    TDBs in the run, undeflected without TDBs; ``initial_state`` overrides the default."""
    from onboard.simulate.prepared import prepare

    body = 'duration = "10 ms"\n'
    both = prepare(_scenario(files, "both", body))
    one = prepare(_scenario(files, "one", 'tdbs = ["NDE"]\n' + body))
    none = prepare(_scenario(files, "none", "tdbs = []\n" + body))
    rest = prepare(_scenario(files, "rest", 'initial_state = "undeflected"\n' + body))
    assert [e.name for e in both.system.elements if e.contact] == ["tdb.DE", "tdb.NDE"]
    assert [e.name for e in one.system.elements if e.contact] == ["tdb.NDE"]
    assert not any(e.contact for e in none.system.elements)
    assert both.starts_levitated and one.starts_levitated and not none.starts_levitated
    assert not rest.starts_levitated
    assert np.array_equal(rest.initial_state(), rest.system.state_initial)
