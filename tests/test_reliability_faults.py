"""Numerical faults: a run that blows up stops with the time and the state components, writes
what it has, marked ``diverged``, and exits 3 (never a traceback).

Two provoked faults:
- a touchdown-bearing contact far too stiff for the fixed RK4 step: the rotor of
  examples/models/benchmark_amb_rotor_tdb.toml is dropped (AMBs cut at 1 ms) onto TDBs whose
  ribbon and bearing stiffness are 1e13 N/m (series 5e12 N/m). With about 3 kg per bearing,
  omega = sqrt(5e12 / 3) = 1.3e6 rad/s and h omega = 6.5 at h = 5 us, beyond RK4's stability
  limit on the imaginary axis (|h lambda| <= 2.83): the run must blow up at the first contact.
  Oracle for the time: the rotor cannot reach the NDE TDB (vertical gap
  sqrt(c^2 - m_x^2) - m_z = sqrt(98^2 - 11^2) - 21 = 76.4 um) sooner than a free fall from
  t = 0, sqrt(2 x 76.4e-6 / 9.81) = 3.95 ms (the AMBs only hold it up), nor later than a free
  fall from the cut at 1 ms plus 0.5 ms (the smaller DE gap 87.7 um falls in 4.23 ms). With the
  nominal stiffness (series 2.9e6 N/m, h omega = 0.005) the same run completes.
- a controller that leaves the levitated rotor unstable (K_P = 1000 A/m below
  k_x / |k_i| = 2.2e3 A/m): a one-line warning before the run (onboard.cli.check_stability),
  then the divergence.
"""

from __future__ import annotations

import io
import math
import re
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import numpy as np
import pytest

from fuzz.mutations import EXAMPLES, load
from fuzz.toml_writer import dumps
from onboard.cli import main
from simulate.results import read_netcdf

TDB_MODEL = EXAMPLES / "models" / "benchmark_amb_rotor_tdb.toml"
DROP = f"""kind = "rotor_drop"
model = "{TDB_MODEL.as_posix()}"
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


def test_contact_too_stiff_for_the_step_diverges_at_first_contact(tmp_path):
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
    free_fall_from_rest = math.sqrt(2 * (math.sqrt(98.0**2 - 11.0**2) - 21.0) * 1e-6 / 9.80665)
    assert free_fall_from_rest <= t_bad <= 1e-3 + free_fall_from_rest + 0.5e-3, t_bad
    ds = read_netcdf(out)
    assert ds.attrs["status"] == "diverged" and ds.attrs["message"] in lines[0]
    assert float(ds["time"][-1]) <= t_bad and ds.sizes["time"] > 0
    assert np.all(np.isfinite(ds["displacement"].values))   # what is written is the good part

    nominal = tmp_path / "nominal_drop.toml"
    nominal.write_text(DROP)
    code, stdout, stderr = cli("simulate", str(nominal), "--out", str(tmp_path / "n.nc"),
                               "--no-progress")
    assert code == 0, stderr
    ds = read_netcdf(tmp_path / "n.nc")
    force = np.abs(ds["contact_force_normal"].values).max(axis=1)
    first_contact = float(ds["time"].values[np.argmax(force > 0)])
    assert free_fall_from_rest <= first_contact <= 1e-3 + free_fall_from_rest + 0.5e-3
    # the stiff run blew up at (within two output steps of) the nominal run's first contact
    assert abs(t_bad - first_contact) <= 2e-4, (t_bad, first_contact)


def test_unstable_controller_warns_then_diverges_with_results_written(tmp_path):
    data = load(EXAMPLES / "models" / "benchmark_amb_rotor.toml")
    data["controllers"]["augmented_pid"]["proportional_gain"] = "1000 A/m"
    model = tmp_path / "model.toml"
    model.write_text(dumps(data))
    scenario = tmp_path / "scenario.toml"
    scenario.write_text(f'kind = "constant_speed"\nmodel = "{model.as_posix()}"\n'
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


@pytest.mark.xfail(strict=True, reason="simulate/integrate.py divergence_message gives the time, "
                   "the cause and the states but no hint of what to change (issue 8 item 2)")
def test_divergence_message_carries_a_hint(tmp_path):
    scenario = tmp_path / "stiff_drop.toml"
    scenario.write_text(DROP + STIFF)
    code, stdout, stderr = cli("simulate", str(scenario), "--out", str(tmp_path / "s.nc"),
                               "--no-progress")
    assert code == 3
    assert "hint" in stderr.lower()
