"""simulate.scenario: scenario TOML files -> validated Scenario (plain data: events, TDB
selection, initial state).

Oracles: unit definitions (rpm, rpm/s, G, ms), the ramp's closed form
Omega(t) = min(Omega_0 + a t, Omega_max), and one-line error messages naming file, field and
value.
"""

import math
from pathlib import Path

import numpy as np
import pytest
from conftest import one_line_input_error

from onboard.codegen.base_motion import Accelerogram, ShockTrain
from onboard.errors import InputError
from onboard.simulate import scenario as sc

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "examples" / "models" / "benchmark_amb_rotor.toml"
RPM = 2 * math.pi / 60


def write(tmp_path, text, name="scenario.toml"):
    path = tmp_path / name
    path.write_text(text.replace("@MODEL@", str(MODEL)))
    return path


BASE = '''
model = "@MODEL@"
duration = "2 s"
output_step = "1 ms"
[solver]
method = "rk4"
step = "5 us"
[speed]
profile = "constant"
speed = "9500 rpm"
[[base_motion]]
type = "shock"
name = "shocks"
component = "z0"
peak = "3 G"
duration = "20 ms"
count = 2
period = "0.5 s"
[overrides]
"controllers.augmented_pid.proportional_gain" = "7000 A/m"
"unbalances.disc.mass_radius" = "17 g mm"
"shocks.peak" = "2 G"
'''


def test_examples_load():
    for path in sorted((ROOT / "examples" / "scenarios").glob("*.toml")):
        scenario = sc.load_scenario(path)
        assert scenario.model.name.startswith("benchmark_amb_rotor")
        assert scenario.duration > 0 and scenario.output_times[-1] == pytest.approx(scenario.duration)
    shock = sc.load_scenario(ROOT / "examples" / "scenarios" / "shock_train_3g.toml")
    train = shock.base_motion.items[0]
    assert isinstance(train, ShockTrain) and train.count == 10
    assert train.peak == pytest.approx(3 * 9.80665, rel=1e-12)
    assert shock.speed.speed(5.0) == pytest.approx(9500 * RPM, rel=1e-12)


def test_base_scenario_values(tmp_path):
    s = sc.load_scenario(write(tmp_path, BASE))
    assert s.solver.method == "rk4" and s.solver.step == pytest.approx(5e-6)
    assert s.solver.settings().method == "rk4"
    assert s.overrides["unbalances.disc.mass_radius"] == pytest.approx(17e-6, rel=1e-12)
    assert s.overrides["shocks.peak"] == pytest.approx(2 * 9.80665, rel=1e-12)
    model = s.model_with_overrides()
    assert model.controllers["augmented_pid"].proportional_gain == 7000.0
    assert model.structure_hash() == s.model.structure_hash()
    assert len(s.output_times) == 2001
    assert s.attributes()["model_hash"] == s.model.file_hash


def test_run_up_ramp_closed_form(tmp_path):
    text = BASE.replace(
        'profile = "constant"\nspeed = "9500 rpm"',
        'profile = "ramp"\ninitial = "100 rpm"\nrate = "50 rpm/s"\nmax = "9500 rpm"')
    s = sc.load_scenario(write(tmp_path, text))
    for t in (0.0, 1.0, 50.0, 188.0, 300.0):
        expected = min(100 + 50 * t, 9500) * RPM
        assert s.speed.speed(t) == pytest.approx(expected, rel=1e-12)
    assert s.speed.ramp_end_time == pytest.approx(9400 / 50, rel=1e-12)
    late = sc.load_scenario(write(tmp_path, text.replace('max = "9500 rpm"', 'max = "9500 rpm"\nstart_time = "1 s"'),
                                  "late.toml"))
    assert late.speed.speed(11.0) == pytest.approx((100 + 500) * RPM, rel=1e-12)
    assert late.parameter_values()["speed_ramp_start"] == 1.0
    values = s.parameter_values()
    assert values["speed"] == pytest.approx(100 * RPM) and values["speed_final"] == pytest.approx(9500 * RPM)
    assert values["speed_ramp_rate"] == pytest.approx(50 * RPM, rel=1e-12)


def test_amb_shutdown_event(tmp_path):
    text = BASE + '[amb_shutdown]\ntime = "1 s"\ndecay_time = "5 ms"\nambs = ["DE"]\n'
    s = sc.load_scenario(write(tmp_path, text))
    assert s.amb_shutdown == sc.AMBShutdown(1.0, 0.005, ("DE",))
    values = s.parameter_values()
    assert values["ambs.DE.shutdown_time"] == 1.0 and values["ambs.DE.shutdown_decay"] == 0.005
    assert "ambs.NDE.shutdown_time" not in values
    assert values["speed_ramp_rate"] == 0.0 and values["speed"] == pytest.approx(9500 * RPM)
    assert s.amb_on_at_start()
    late = BASE + '[amb_shutdown]\ntime = "3 s"\n'
    with pytest.raises(InputError, match=r"amb_shutdown.time = 3"):
        sc.load_scenario(write(tmp_path, late, "b.toml"))


def test_accelerogram_path_is_relative_to_the_scenario(tmp_path):
    rate = 1000.0
    t = np.arange(0, 0.1 + 0.5 / rate, 1 / rate)
    (tmp_path / "records").mkdir()
    (tmp_path / "records" / "quake.csv").write_text(
        "time [s], z0_ddot [G], x0_ddot [m/s^2]\n"
        + "\n".join(f"{ti:.6f}, {math.sin(60 * ti):.9f}, 0.0" for ti in t) + "\n")
    text = BASE.split("[[base_motion]]")[0] + \
        '[[base_motion]]\ntype = "accelerogram"\nname = "quake"\nfile = "records/quake.csv"\nscale = 0.5\n'
    s = sc.load_scenario(write(tmp_path, text))
    record = s.base_motion.items[0]
    assert isinstance(record, Accelerogram) and record.scale == 0.5
    assert [c.name for c in record.channels] == ["z0_ddot", "x0_ddot"]


def test_accelerogram_without_file_names_the_field(tmp_path):
    """A record table without ``file`` is one line naming ``base_motion[0].file`` in the
    scenario file (it used to look for a CSV called '<missing>')."""
    text = BASE.split("[[base_motion]]")[0] + \
        '[[base_motion]]\ntype = "accelerogram"\nname = "quake"\nscale = 0.5\n'
    path = write(tmp_path, text)
    with pytest.raises(InputError) as info:
        sc.load_scenario(path)
    message = str(info.value)
    assert "base_motion[0].file = <missing>" in message and str(path) in message
    assert "\n" not in message


TDB_MODEL = ROOT / "examples" / "models" / "benchmark_amb_rotor_tdb.toml"


def test_tdb_selection_and_initial_state(tmp_path):
    """The model owns its TDBs: a scenario selects some (``tdbs``), none (``[]``) or, by
    default, all; ``initial_state`` is kept as written (None: the default rule)."""
    text = BASE.replace("@MODEL@", str(TDB_MODEL))
    s = sc.load_scenario(write(tmp_path, text))
    assert s.tdbs is None and s.initial_state is None
    s = sc.load_scenario(write(tmp_path, 'tdbs = ["DE"]\ninitial_state = "undeflected"\n' + text))
    assert s.tdbs == ("DE",) and s.initial_state == "undeflected"
    assert sc.load_scenario(write(tmp_path, "tdbs = []\n" + text)).tdbs == ()
    one_line_input_error(sc.load_scenario, write(tmp_path, 'tdbs = ["XX"]\n' + text), "tdbs",
                         "['XX']")
    one_line_input_error(sc.load_scenario, write(tmp_path, 'initial_state = "resting"\n' + text),
                         "initial_state", "resting")


def test_a_scenario_kind_is_no_longer_a_key(tmp_path):
    """Scenarios are plain data: a ``kind`` key is refused like any unknown key (one line)."""
    one_line_input_error(sc.load_scenario, write(tmp_path, 'kind = "rotor_drop"\n' + BASE), "kind",
                         "rotor_drop")


def test_tdb_overrides_are_unit_checked(tmp_path):
    text = BASE.replace("@MODEL@", str(TDB_MODEL)) + '"tdb.DE.clearance" = "100 um"\n'
    s = sc.load_scenario(write(tmp_path, text))
    assert s.overrides["tdb.DE.clearance"] == pytest.approx(1e-4, rel=1e-12)
    one_line_input_error(sc.load_scenario, write(tmp_path, BASE + '"tdb.DE.clearance" = "100 um"\n'),
                         "overrides.tdb.DE.clearance", "100 um")


WRONG = [
    ("missing model file", 'model = "@MODEL@"', 'model = "nowhere.toml"', "model", "nowhere.toml"),
    ("negative duration", 'duration = "2 s"', 'duration = "-2 s"', "duration", "-2 s"),
    ("duration in metres", 'duration = "2 s"', 'duration = "2 m"', "duration", "2 m"),
    ("unknown key", 'duration = "2 s"', 'duration = "2 s"\nlength = 3', "length", "3"),
    ("unknown solver", 'method = "rk4"', 'method = "euler"', "solver.method", "euler"),
    ("speed in metres", 'speed = "9500 rpm"', 'speed = "9500 m"', "speed.speed", "9500 m"),
    ("ramp that goes nowhere", 'profile = "constant"\nspeed = "9500 rpm"',
     'profile = "ramp"\ninitial = "100 rpm"\nrate = "50 rpm/s"\nmax = "100 rpm"', "speed.max", "100 rpm"),
    ("unknown override", '"shocks.peak" = "2 G"', '"shocks.peek" = "2 G"', "overrides.shocks.peek", "2 G"),
    ("override NaN", '"shocks.peak" = "2 G"', '"shocks.peak" = nan', "overrides.shocks.peak", "nan"),
    ("override beyond the field's bound", '"shocks.peak" = "2 G"',
     '"reduction.damping_ratio" = 1.5', "overrides.reduction.damping_ratio", "1.5"),
    ("shock peak in mm", 'peak = "3 G"', 'peak = "3 mm"', "base_motion[0].peak", "3 mm"),
    ("shock count zero", "count = 2", "count = 0", "base_motion[0].count", "0"),
    ("period shorter than pulse", 'period = "0.5 s"', 'period = "5 ms"', "base_motion[0].period", "5 ms"),
    ("output step above duration", 'output_step = "1 ms"', 'output_step = "3 s"', "output_step", "3 s"),
    ("tolerance out of range", 'step = "5 us"', 'step = "5 us"\nrtol = 2.0', "solver.rtol", "2.0"),
]


@pytest.mark.parametrize("description, old, new, field, value", WRONG, ids=[w[0] for w in WRONG])
def test_wrong_scenario_gives_one_line(tmp_path, description, old, new, field, value):
    assert old in BASE, description
    path = write(tmp_path, BASE.replace(old, new, 1), "wrong_scenario.toml")
    one_line_input_error(sc.load_scenario, path, field, value)
