"""``onboard simulate``: completed, bad input, diverged and interrupted runs end to end.

The model is examples/models/rigid_rotor_on_springs.toml (4 elements on two linear
bearings, compiles in about a second); the scenarios are written here.
"""

from __future__ import annotations

import hashlib
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from onboard.cli import main
from onboard.simulate.results import read_netcdf

MODEL = Path(__file__).resolve().parents[1] / "examples" / "models" / "rigid_rotor_on_springs.toml"


@pytest.fixture(autouse=True)
def private_cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("ONBOARD_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "cache"))
    monkeypatch.delenv("ONBOARD_NO_COMPILER", raising=False)


def write_scenario(directory: Path, body: str, name="scenario.toml") -> Path:
    path = directory / name
    path.write_text(f'model = "{MODEL.as_posix()}"\n' + body)
    return path


SINE = """
duration = "{duration}"
output_step = "{step}"
[speed]
profile = "constant"
speed = "3000 rpm"
[[base_motion]]
type = "sine"
component = "z0"
acceleration = "2 m/s^2"
frequency = "40 Hz"
"""


def test_completed_run_writes_results_and_plots(tmp_path, capsys):
    scenario = write_scenario(tmp_path, SINE.format(duration="50 ms", step="0.1 ms"))
    out = tmp_path / "out" / "run.nc"
    code = main(["simulate", str(scenario), "--out", str(out), "--plots", str(tmp_path / "plots"),
                 "--no-progress"])
    assert code == 0, capsys.readouterr().err
    ds = read_netcdf(out)
    assert ds.attrs["status"] == "completed"
    assert ds.attrs["scenario"] == scenario.read_text()
    assert ds.attrs["model_file_hash"] == hashlib.sha256(MODEL.read_bytes()).hexdigest()
    assert ds.sizes["time"] == 501
    # the base acceleration written is the scenario's sine, D sin(w t) with D w^2 = 2 m/s^2,
    # i.e. acceleration -2 sin(w t): closed form, to round-off (1e-12 m/s^2)
    t = ds["time"].values
    np.testing.assert_allclose(ds["base_acceleration"].sel(base_axis="z").values,
                               -2.0 * np.sin(2 * math.pi * 40 * t), atol=1e-12)
    np.testing.assert_allclose(ds["speed"].values, 3000.0, rtol=1e-12)  # rpm
    assert ds["displacement"].attrs["units"] == "m"
    assert (tmp_path / "plots" / "time_traces.png").is_file()
    assert "completed" in capsys.readouterr().out


def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys):
    scenario = write_scenario(tmp_path, SINE.format(duration="-5 ms", step="0.1 ms"))
    assert main(["simulate", str(scenario), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "duration" in err
    assert main(["simulate", str(tmp_path / "missing.toml")]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_diverging_run_names_time_and_state(tmp_path, capsys):
    """The benchmark AMB rotor with its controllers' gains set to zero: the negative
    stiffness k_x and gravity pull the rotor onto a pole, where the nonlinear force (eq. 2.17)
    is singular; the run stops there, names the time and state, writes what it has."""
    benchmark = MODEL.parent / "benchmark_amb_rotor.toml"
    body = f"""model = "{benchmark.as_posix()}"
duration = "1 s"
output_step = "1 ms"
[speed]
profile = "constant"
speed = "0 rpm"
[overrides]
"controllers.augmented_pid.proportional_gain" = 0.0
"controllers.augmented_pid.integral_gain" = 0.0
"controllers.augmented_pid.derivative_gain" = 0.0
"""
    scenario = tmp_path / "unstable.toml"
    scenario.write_text(body)
    out = tmp_path / "diverged.nc"
    assert main(["simulate", str(scenario), "--out", str(out), "--no-progress"]) == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "diverged at t = " in err[0] and " in state" in err[0], err
    ds = read_netcdf(out)
    assert ds.attrs["status"] == "diverged" and "diverged at t" in ds.attrs["message"]
    assert 0 < ds.sizes["time"] < 1001
    # before it stopped the rotor had fallen most of the way to the pole (0.48 mm along the
    # 45 deg lines, i.e. more than 0.3 mm vertically at the AMBs)
    assert float(-ds["displacement"].sel(station="amb.DE", axis="z").min()) > 0.3e-3


@pytest.mark.long
@pytest.mark.parametrize("signal_number", [signal.SIGTERM, signal.SIGINT])
def test_sigterm_writes_partial_results(tmp_path, signal_number):
    """A long run stopped with SIGTERM or Ctrl-C (SIGINT) writes the samples computed so
    far, marked partial, and exits 130."""
    scenario = write_scenario(tmp_path, SINE.format(duration="3000 s", step="5 ms"))
    out = tmp_path / "partial.nc"
    env = dict(os.environ)
    process = subprocess.Popen([sys.executable, "-m", "onboard.cli", "simulate", str(scenario),
                                "--out", str(out), "--progress"], env=env,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # wait for the progress bar to move (integration running), then terminate
    deadline = time.time() + 60
    seen = ""
    while time.time() < deadline and "s(sim)" not in seen and "/3000" not in seen:
        chunk = process.stderr.read(1)
        if not chunk:
            break
        seen += chunk
    time.sleep(1.0)
    process.send_signal(signal_number)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err[-500:]
    ds = read_netcdf(out)
    assert ds.attrs["status"] == "partial"
    assert 0 < float(ds["time"][-1]) < 3000.0


def test_parameter_variants_share_one_build(tmp_path, monkeypatch):
    """Design quantities are entries of p: a scenario that changes only values (speed, base
    level, bearing stiffness and damping) reuses the compiled library of the first."""
    from onboard.simulate.run import run_scenario

    monkeypatch.setenv("ONBOARD_CACHE_DIR", str(tmp_path / "fresh-cache"))
    first = write_scenario(tmp_path, SINE.format(duration="5 ms", step="0.1 ms"), "a.toml")
    body = SINE.format(duration="5 ms", step="0.1 ms").replace("3000 rpm", "4500 rpm") \
        .replace('"2 m/s^2"', '"7 m/s^2"') + \
        '[overrides]\n"linear_bearings.left.damping_z" = "350 N s/m"\n' \
        '"linear_bearings.right.stiffness_x" = "2e6 N/m"\n'
    second = write_scenario(tmp_path, body, "b.toml")
    a = run_scenario(first)
    b = run_scenario(second)
    assert not a.cache_hit and b.cache_hit
    assert a.dataset.attrs["model_structure_hash"] == b.dataset.attrs["model_structure_hash"]
    np.testing.assert_allclose(b.dataset["speed"].values, 4500.0, rtol=1e-12)
    t = b.dataset["time"].values
    np.testing.assert_allclose(b.dataset["base_acceleration"].sel(base_axis="z").values,
                               -7.0 * np.sin(2 * math.pi * 40 * t), atol=1e-12)


def test_overrides_through_p_equal_a_rebuilt_model(tmp_path):
    """A bearing-stiffness override applied through p (nominal basis, shared build) gives the
    response of the model rebuilt with that stiffness: the rigid rotor keeps all its DOFs,
    so both bases span the same space and only the integration error differs (rtol 1e-10,
    compared at 1e-6 of the peak displacement)."""
    from onboard.codegen.rhs import build_system
    from onboard.simulate.integrate import SolverSettings
    from onboard.simulate.prepared import build_scenario_system, scenario_parameters
    from onboard.simulate.run import run_scenario, run_system
    from onboard.simulate.scenario import load_scenario

    body = SINE.format(duration="20 ms", step="0.1 ms") + \
        '[solver]\nrtol = 1e-10\natol = 1e-16\n' + \
        '[overrides]\n"linear_bearings.left.stiffness_z" = "3e6 N/m"\n'
    path = write_scenario(tmp_path, body)
    scenario = load_scenario(path)
    shared = build_scenario_system(scenario)
    nominal = build_system(scenario.model, base_motion=shared_base(scenario))
    assert shared.structure_key == nominal.structure_key  # no rebuild for a value in p
    via_p = run_scenario(path)
    rebuilt_system = build_system(scenario.model_with_overrides(),
                                  base_motion=shared_base(scenario))
    assert rebuilt_system.structure_key != nominal.structure_key
    rebuilt = run_system(rebuilt_system, scenario.output_times,
                         parameters=scenario_parameters(scenario, rebuilt_system),
                         settings=SolverSettings(rtol=1e-10, atol=1e-16))
    a = via_p.dataset["displacement"].values
    b = rebuilt.dataset["displacement"].values
    assert np.max(np.abs(b)) > 1e-8
    np.testing.assert_allclose(a, b, atol=1e-6 * np.max(np.abs(b)))


def shared_base(scenario):
    return scenario.base_motion


# ---- touchdown-bearing scenarios ------------------------------------------------------
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
TDB_SCENARIOS = ("drop_at_rest.toml", "drop_at_speed.toml", "drop_base_motion.toml",
                 "shock_contact_amb_on.toml")


@pytest.mark.parametrize("name", TDB_SCENARIOS)
def test_tdb_example_scenarios_build_the_model_tdbs(name):
    # the model file owns its TDBs: the built system has both (their race-speed states and
    # p entries), the run starts levitated, and every scenario value reaches p
    from onboard.simulate.prepared import prepare

    simulation = prepare(EXAMPLES / "scenarios" / name)
    scenario, system = simulation.scenario, simulation.system
    for tdb in ("DE", "NDE"):
        assert f"tdb.{tdb}.race_speed" in system.state_names
        assert f"tdb.{tdb}.clearance" in system.parameter_names
    assert simulation.starts_levitated
    values = simulation.parameters
    if scenario.amb_shutdown is not None:
        assert values["ambs.DE.shutdown_time"] == scenario.amb_shutdown.time
    else:
        assert not any("shutdown" in k for k in values)
    assert set(values) <= set(system.parameters_read())


def test_drop_through_the_cli_writes_the_tdb_plots(tmp_path, capsys):
    """A short drop at rest of the TDB example model through ``onboard simulate --plots``:
    the TDB figures are written, the normal loads are never negative (no traction) and the
    first contact comes when a free fall from the state at t_off reaches the bottom of the
    DE clearance circle: t = (v + sqrt(v^2 + 2 g d)) / g for the drop height d and the
    downward speed v at t_off (0.3 ms, 6 output samples: the flexible rotor's gravity sag,
    released at t_off, moves the journal relative to the rigid free fall; measured 0.15 ms
    early)."""
    source = (EXAMPLES / "scenarios" / "drop_at_rest.toml").read_text()
    body = source.replace('"../models/benchmark_amb_rotor_tdb.toml"',
                          f'"{(EXAMPLES / "models" / "benchmark_amb_rotor_tdb.toml").as_posix()}"')
    body = body.replace('duration = "0.6 s"', 'duration = "0.1 s"').replace(
        'time = "0.2 s"', 'time = "0.05 s"')
    scenario = tmp_path / "drop.toml"
    scenario.write_text(body)
    out = tmp_path / "drop.nc"
    code = main(["simulate", str(scenario), "--out", str(out), "--plots",
                 str(tmp_path / "plots"), "--no-progress"])
    assert code == 0, capsys.readouterr().err
    names = {p.name for p in (tmp_path / "plots").iterdir()}
    assert {"tdb_orbits.png", "tdb_normal_loads.png", "tdb_speeds.png",
            "tdb_force_deflection.png"} <= names
    ds = read_netcdf(out)
    load = ds["contact_force_normal"]
    assert float(load.min()) >= 0.0 and float(load.max()) > 50.0
    t = ds["time"].values
    z = ds["displacement"].sel(station="tdb.DE", axis="z").values
    i_off = int(np.searchsorted(t, 0.05))
    v = -(z[i_off + 1] - z[i_off - 1]) / (t[i_off + 1] - t[i_off - 1])
    params = __import__("json").loads(ds.attrs["parameters"])
    bottom = params["tdb.DE.misalignment_z"] - params["tdb.DE.clearance"]
    depth = z[i_off] - bottom
    g = 9.80665
    expected = 0.05 + (v + math.sqrt(v * v + 2 * g * depth)) / g
    first = t[np.argmax(load.sel(tdb="DE").values > 0)]
    print(f"first contact at {first:.5f} s, free fall gives {expected:.5f} s")
    assert abs(first - expected) < 3e-4, (first, expected)


def test_scenario_gravity_follows_base_reaches_the_builder(tmp_path):
    # the scenario key gravity_follows_base reaches build_system (the base orientation
    # quaternion states appear) and changes the structure
    from onboard.simulate.prepared import build_scenario_system
    from onboard.simulate.scenario import load_scenario

    body = SINE.format(duration="10 ms", step="1 ms")
    scenario = load_scenario(write_scenario(tmp_path, body))
    turned = load_scenario(write_scenario(tmp_path, "gravity_follows_base = true\n" + body))
    plain, turned = build_scenario_system(scenario), build_scenario_system(turned)
    assert "base_orientation.w" not in plain.state_names
    assert turned.state_names[-5:-1] == [f"base_orientation.{c}" for c in "wxyz"]
    assert turned.structure_key != plain.structure_key


def test_levitated_state_carries_the_weight_and_tdb_scenarios_start_there(tmp_path):
    """simulate.prepared.levitated_state: every rate is zero (1e-9 of the first residual) and the
    AMB forces carry the rotor's weight, sum of f cos(beta) over the action lines = m g with
    m the assembled rotor mass, within 0.1 %: the balance holds in the reduced space, and the
    10 pseudo-modes do not span the rigid translation exactly (measured 8e-4 at 10 modes,
    7e-5 at 20, 3e-5 at 40); the TDB drop scenarios start from it, so there is no contact
    before the shutdown."""
    from onboard.simulate.prepared import prepare
    from onboard.simulate.run import run_scenario

    simulation = prepare(EXAMPLES / "scenarios" / "drop_at_rest.toml")
    scenario, system = simulation.scenario, simulation.system
    p = simulation.parameter_vector()
    x = simulation.equilibrium()
    names = [spec.name for spec in system.output_layout]
    outputs = system.outputs(0.0, x, [], p)
    force = np.array(outputs[names.index("amb_force")]).ravel()
    lines = [line for amb in scenario.model.ambs for line in amb.action_lines]
    vertical = sum(f * math.cos(line.angle) for f, line in zip(force, lines))
    weight = system.assembled.total_mass * 9.80665
    assert vertical == pytest.approx(weight, rel=1e-3)
    rates = np.array(system.rhs(0.0, x, [], p)).ravel()[:-1]
    assert np.max(np.abs(rates)) < 1e-6
    body = (EXAMPLES / "scenarios" / "drop_at_rest.toml").read_text().replace(
        '"../models/benchmark_amb_rotor_tdb.toml"',
        f'"{(EXAMPLES / "models" / "benchmark_amb_rotor_tdb.toml").as_posix()}"').replace(
        'duration = "0.6 s"', 'duration = "0.08 s"').replace('time = "0.2 s"', 'time = "0.05 s"')
    path = tmp_path / "drop.toml"
    path.write_text(body)
    ds = run_scenario(path).dataset
    before = ds.contact_force_normal.where(ds.time < 0.05, drop=True)
    assert float(before.max()) == 0.0
    assert float(ds.contact_force_normal.max()) > 50.0
    assert "levitated" in ds.attrs["initial_state"]


def test_override_of_a_tdb_the_system_lacks_is_an_error(tmp_path, capsys):
    # a "tdb.NAME.*" override on a model without that TDB would change nothing: one-line
    # error
    body = SINE.format(duration="5 ms", step="1 ms") + \
        '[overrides]\n"tdb.DE.clearance" = "100 um"\n'
    code = main(["simulate", str(write_scenario(tmp_path, body)), "--out",
                 str(tmp_path / "r.nc"), "--no-progress", "--no-stability-check"])
    err = capsys.readouterr().err
    assert code == 2
    assert "overrides.tdb.DE.clearance" in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("kind", ["directory", "symlink", "fifo", "device"])
def test_out_onto_a_special_path_is_refused_before_the_run(tmp_path, capsys, kind):
    """--out onto a directory, a symbolic link, a FIFO or a character device (a node like
    /dev/null, made in tmp_path): one line and exit 2 before anything runs (os.replace used
    to turn /dev/null into a regular file and replace links and FIFOs; a directory failed
    only after the whole run); the target is untouched."""
    import os
    import stat

    target = {"directory": tmp_path / "results", "symlink": tmp_path / "link.nc",
              "fifo": tmp_path / "pipe.nc", "device": tmp_path / "null.nc"}[kind]
    if kind == "directory":
        target.mkdir()
    elif kind == "symlink":
        (tmp_path / "real.nc").write_text("keep")
        target.symlink_to(tmp_path / "real.nc")
    elif kind == "fifo":
        os.mkfifo(target)
    elif kind == "device":
        try:
            os.mknod(target, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
        except PermissionError:
            pytest.skip("making a device node needs root")
    before = os.lstat(target).st_mode
    scenario = write_scenario(tmp_path, SINE.format(duration="5 ms", step="1 ms"))
    code = main(["simulate", str(scenario), "--out", str(target), "--no-progress",
                 "--no-stability-check"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and "--out" in err, err
    assert os.lstat(target).st_mode == before
    assert stat.S_IFMT(before) != stat.S_IFREG
