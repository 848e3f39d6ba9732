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
from simulate.results import read_netcdf

MODEL = Path(__file__).resolve().parents[1] / "examples" / "models" / "rigid_rotor_on_springs.toml"


@pytest.fixture(autouse=True)
def private_cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("ONBOARD_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "cache"))
    monkeypatch.delenv("ONBOARD_NO_COMPILER", raising=False)


def write_scenario(directory: Path, body: str, name="scenario.toml") -> Path:
    path = directory / name
    path.write_text(f'kind = "constant_speed"\nmodel = "{MODEL.as_posix()}"\n' + body)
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
    body = f"""kind = "constant_speed"
model = "{benchmark.as_posix()}"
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
    from simulate.run import run_scenario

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
    from codegen.rhs import build_system
    from simulate.integrate import SolverSettings
    from simulate.run import build_scenario_system, run_scenario, run_system, scenario_parameters
    from simulate.scenario import load_scenario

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
