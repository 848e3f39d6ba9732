"""Numerical faults: a run that blows up stops with the time and the state components, writes
what it has, marked ``diverged``, and exits 3 (never a traceback).

Two provoked faults:
- a touchdown-bearing contact far too stiff for the fixed RK4 step: the rotor of
  examples/models/benchmark_amb_rotor_tdb.toml is dropped (AMBs cut at 1 ms) onto TDBs whose
  ribbon and bearing stiffness are 1e13 N/m (series 5e12 N/m). With about 3 kg per bearing,
  omega = sqrt(5e12 / 3) = 1.3e6 rad/s and h omega = 6.5 at h = 5 us, beyond RK4's stability
  limit on the imaginary axis (|h lambda| <= 2.83); with the nominal stiffness (series
  2.9e6 N/m, h omega = 0.005) the same run completes. Oracles: the stiffness acts only in
  contact, so until the nominal run's first contact both runs are bit-identical, and the
  stiff run cannot blow up before that contact. (A free-fall time is no bound: when the AMB
  forces vanish the bent, flexible rotor springs back and its overhung ends reach the NDE gap,
  sqrt(98^2 - 11^2) - 21 = 76.4 um, sooner than a rigid body falling at g would.)
- a controller that leaves the levitated rotor unstable (K_P = 1000 A/m below
  k_x / |k_i| = 2.2e3 A/m): a one-line warning before the run (design.levitation_check.check_stability),
  then the divergence.
"""

from __future__ import annotations

import io
import re
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import numpy as np
import pytest

from fuzz.mutations import EXAMPLES, load
from fuzz.toml_writer import dumps
from onboard.cli import main
from onboard.simulate.results import read_netcdf

TDB_MODEL = EXAMPLES / "models" / "benchmark_amb_rotor_tdb.toml"
DROP = f"""model = "{TDB_MODEL.as_posix()}"
duration = "40 ms"
output_step = "0.1 ms"
[solver]
method = "rk4"
step = "5 us"
[speed]
profile = "constant"
speed = "0 rpm"
[amb_shutdown]
time = "1 ms"
decay_time = "0 s"
"""
STIFF = """[overrides]
"tdb.DE.ribbon_stiffness" = "1e13 N/m"
"tdb.DE.bearing_stiffness" = "1e13 N/m"
"tdb.NDE.ribbon_stiffness" = "1e13 N/m"
"tdb.NDE.bearing_stiffness" = "1e13 N/m"
"""
DIVERGED = re.compile(r"diverged at t = (?P<t>[0-9.e+-]+) s: (?P<what>.+?) in states? (?P<states>.+)$")


@pytest.fixture(autouse=True)
def private_cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("ONBOARD_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "faults-cache"))


def cli(*args):
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = main(list(args))
    return code, out.getvalue(), err.getvalue()


def test_contact_too_stiff_for_the_step_diverges_after_first_contact(tmp_path):
    nominal = tmp_path / "nominal_drop.toml"
    nominal.write_text(DROP)
    code, stdout, stderr = cli("simulate", str(nominal), "--out", str(tmp_path / "n.nc"),
                               "--no-progress")
    assert code == 0, stderr
    reference = read_netcdf(tmp_path / "n.nc")
    force = np.abs(reference["contact_force_normal"].values).max(axis=1)
    assert force.max() > 0
    contact = int(np.argmax(force > 0))
    first_contact = float(reference["time"].values[contact])
    assert 1e-3 < first_contact < 40e-3

    scenario = tmp_path / "stiff_drop.toml"
    scenario.write_text(DROP + STIFF)
    out = tmp_path / "stiff.nc"
    code, stdout, stderr = cli("simulate", str(scenario), "--out", str(out), "--no-progress")
    assert code == 3, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    match = DIVERGED.search(lines[0])
    assert match, lines[0]
    t_bad = float(match["t"])
    step = 1e-4  # output step
    assert first_contact - step <= t_bad < 40e-3, (t_bad, first_contact)
    ds = read_netcdf(out)
    assert ds.attrs["status"] == "diverged" and ds.attrs["message"] in lines[0]
    assert 0 < ds.sizes["time"] and float(ds["time"][-1]) <= t_bad
    assert np.all(np.isfinite(ds["displacement"].values))   # what is written is the good part
    # before the contact the stiffness does nothing: bit-identical to the nominal run
    n = min(contact, ds.sizes["time"])
    assert n > 10
    assert np.array_equal(ds["displacement"].values[:n], reference["displacement"].values[:n])


def test_unstable_controller_warns_then_diverges_with_results_written(tmp_path):
    data = load(EXAMPLES / "models" / "benchmark_amb_rotor.toml")
    data["controllers"]["augmented_pid"]["proportional_gain"] = "1000 A/m"
    model = tmp_path / "model.toml"
    model.write_text(dumps(data))
    scenario = tmp_path / "scenario.toml"
    scenario.write_text(f'model = "{model.as_posix()}"\n'
                        'duration = "0.5 s"\noutput_step = "0.1 ms"\n'
                        '[speed]\nprofile = "constant"\nspeed = "0 rpm"\n')
    out = tmp_path / "run.nc"
    code, stdout, stderr = cli("simulate", str(scenario), "--out", str(out), "--no-progress")
    assert code == 3, stderr
    warning = [line for line in stdout.splitlines() if "warning" in line]
    assert len(warning) == 1 and "growing at" in warning[0] and "controllers.augmented_pid" in warning[0]
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and DIVERGED.search(lines[0]), stderr
    t_bad = float(DIVERGED.search(lines[0])["t"])
    ds = read_netcdf(out)
    assert ds.attrs["status"] == "diverged"
    assert 0 < float(ds["time"][-1]) <= t_bad < 0.5
    # before it stopped, the rotor had left the centre by more than a tenth of the air gap
    displacement = ds["amb_displacement"].values if "amb_displacement" in ds else ds["displacement"].values
    assert np.nanmax(np.abs(displacement)) > 0.1 * 0.432e-3


def test_divergence_message_carries_a_hint(tmp_path):
    scenario = tmp_path / "stiff_drop.toml"
    scenario.write_text(DROP + STIFF)
    code, stdout, stderr = cli("simulate", str(scenario), "--out", str(tmp_path / "s.nc"),
                               "--no-progress")
    assert code == 3
    assert "hint" in stderr.lower()


@pytest.mark.parametrize("kind", ["deep_toml", "binary_csv"])
def test_files_that_are_not_text_or_too_deep_are_bad_input(tmp_path, kind):
    """A TOML file nested 20 000 deep made tomllib raise RecursionError and a binary
    accelerogram UnicodeDecodeError: both ended as exit 1 ("internal error"); both are bad
    input: one line naming the file, exit 2."""
    import subprocess
    import sys

    model = (Path(__file__).resolve().parents[1] / "examples" / "models"
             / "benchmark_amb_rotor.toml").as_posix()
    scenario = tmp_path / "scenario.toml"
    head = f'model = "{model}"\nduration = "3 ms"\noutput_step = "1 ms"\n'
    if kind == "deep_toml":
        scenario.write_text(head + "x = " + "[" * 20000 + "]" * 20000 + "\n")
        named = scenario
    else:
        named = tmp_path / "record.csv"
        named.write_bytes(b"\xff\xfe\x00\x01binary\x00" * 50)
        scenario.write_text(head + '[[base_motion]]\ntype = "accelerogram"\nname = "q"\n'
                            'file = "record.csv"\n')
    result = subprocess.run([sys.executable, "-m", "onboard.cli", "simulate", str(scenario),
                             "--out", str(tmp_path / "o.nc"), "--no-progress"],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and str(named) in lines[0], lines
