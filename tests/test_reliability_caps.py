"""Resource caps (issue 17 item 6; codegen/limits.py, simulate/caps.py): inputs valid in
form that would exhaust the machine are refused in under a second with one line and exit 2,
``--no-caps`` (or ``ONBOARD_CAP_<NAME>``) lifts them, and ``--check`` prints the memory
estimate of the run.

On main before the caps: ``file = "/dev/zero"`` read without end (9.7 GB in 2.4 min),
``duration = "1e6 s"`` / ``output_step = "1 ns"`` passed ``--check``, 100 000 shocks passed
it after 550 s (issue 17); measured here on main's code, 6 000 elements and 20 000 shocks
were still being built when pytest was stopped after 60 s.
"""

from __future__ import annotations

import io
import os
import subprocess
import sys
import time
from contextlib import redirect_stderr, redirect_stdout

import pytest

from fuzz.mutations import EXAMPLES, load
from fuzz.toml_writer import dumps
from onboard.cli import main
from onboard.simulate.results import read_netcdf

MODEL = (EXAMPLES / "models" / "benchmark_amb_rotor.toml").as_posix()
RECORD = EXAMPLES / "scenarios" / "records" / "synthetic_quake.csv"


@pytest.fixture(autouse=True)
def private_cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("ONBOARD_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "caps-cache"))
    monkeypatch.delenv("ONBOARD_NO_CAPS", raising=False)


def cli(*args):
    """main(args) in-process: (exit code, stdout, stderr, seconds). The seconds of a first
    call include the imports of the toolkit (about 2 s); :func:`timed` calls twice."""
    out, err = io.StringIO(), io.StringIO()
    start = time.perf_counter()
    with redirect_stdout(out), redirect_stderr(err):
        code = main(list(args))
    return code, out.getvalue(), err.getvalue(), time.perf_counter() - start


def scenario(tmp_path, body="", *, model=MODEL, duration="3 ms", step="1 ms", name="s.toml"):
    path = tmp_path / name
    path.write_text(f'model = "{model}"\nduration = "{duration}"\noutput_step = "{step}"\n' + body)
    return path


def timed(*args):
    """The second of two calls (the refusal itself, the imports paid by the first)."""
    cli(*args)
    return cli(*args)


def refused(result, *names):
    code, _, stderr, elapsed = result
    lines = stderr.strip().splitlines()
    assert code == 2, stderr
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    for name in names:
        assert name in lines[0], lines[0]
    return lines[0], elapsed


ACCELEROGRAM = '[[base_motion]]\ntype = "accelerogram"\nname = "q"\nfile = "{file}"\n'


def test_dev_zero_record_refused_before_reading(tmp_path):
    """A device has no size and no end: refused by os.stat before a byte is read. Run in a
    subprocess with a timeout (on main it grew without bound)."""
    path = scenario(tmp_path, ACCELEROGRAM.format(file="/dev/zero"))
    start = time.perf_counter()
    result = subprocess.run([sys.executable, "-m", "onboard.cli", "simulate", str(path), "--check"],
                            capture_output=True, text=True, timeout=60,
                            env=dict(os.environ, ONBOARD_CACHE_DIR=str(tmp_path / "c")))
    assert time.perf_counter() - start < 30          # process start and imports included
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2 and len(lines) == 1, result.stderr
    assert "base_motion[0].file" in lines[0] and "regular" in lines[0]


def test_record_larger_than_the_cap_refused_in_under_a_second(tmp_path):
    big = tmp_path / "big.csv"
    with open(big, "wb") as stream:       # sparse: 300 MB of size, no disk used
        stream.truncate(300_000_000)
    line, elapsed = refused(timed("simulate", str(scenario(tmp_path, ACCELEROGRAM.format(file="big.csv"))),
                                "--check"), "base_motion[0].file", "record_file_bytes", "--no-caps")
    assert "300 MB" in line
    assert elapsed < 1.0


def test_record_cap_lifted_by_no_caps(tmp_path, monkeypatch):
    """The real record (0.3 MB) under a cap of 1 kB: refused; --no-caps: accepted."""
    (tmp_path / "quake.csv").write_bytes(RECORD.read_bytes())
    path = scenario(tmp_path, ACCELEROGRAM.format(file="quake.csv"))
    monkeypatch.setenv("ONBOARD_CAP_RECORD_FILE_BYTES", "1000")
    refused(cli("simulate", str(path), "--check"), "record_file_bytes")
    code, stdout, stderr, _ = cli("simulate", str(path), "--check", "--no-caps")
    assert code == 0 and "check passed" in stdout, stderr


def test_output_samples_refused_before_the_build(tmp_path):
    """1e6 s at 1 ns: 1e15 samples, 4e16 bytes even for one output column; main passed
    --check and then failed on a 7.11 PiB allocation."""
    path = scenario(tmp_path, duration="1e6 s", step="1 ns")
    line, elapsed = refused(timed("simulate", str(path), "--check"), "output_step", "output_bytes")
    assert "1e+15 samples" in line
    assert elapsed < 1.0


def test_memory_estimate_after_the_build_and_printed_by_check(tmp_path, monkeypatch):
    """The estimate samples x 8 x (2 (1 + nx + ny) + ny) with nx, ny of the built system: the
    state and output widths printed by --check are those of the results file (its
    final_state and its variables per time sample), and a cap below the estimate refuses
    the run after the build."""
    path = scenario(tmp_path, duration="20 ms", step="1 ms")
    code, stdout, stderr, _ = cli("simulate", str(path), "--check")
    assert code == 0, stderr
    estimate = [line for line in stdout.splitlines() if "estimate:" in line]
    assert len(estimate) == 1, stdout
    out = tmp_path / "run.nc"
    code, _, stderr, _ = cli("simulate", str(path), "--out", str(out), "--no-progress",
                             "--no-stability-check")
    assert code == 0, stderr
    ds = read_netcdf(out)
    samples = ds.sizes["time"]
    nx = ds.sizes["state_name"]
    ny = sum(int(ds[name].size // samples) for name in ds.data_vars if "time" in ds[name].dims)
    assert f"{samples} output samples x ({nx} states, {ny} outputs)" in estimate[0]
    expected = samples * 8 * (2 * (1 + nx + ny) + ny)
    assert f"{expected / 1e6:.4g} MB" in estimate[0]
    monkeypatch.setenv("ONBOARD_CAP_OUTPUT_BYTES", str(expected / 2))
    refused(cli("simulate", str(path), "--check"), "output_step", "output_bytes")
    code, _, stderr, _ = cli("simulate", str(path), "--out", str(out), "--no-progress",
                             "--no-stability-check", "--no-caps")   # the run's check too
    assert code == 0, stderr


def test_element_count_refused_in_under_a_second(tmp_path):
    data = load(EXAMPLES / "models" / "benchmark_amb_rotor.toml")
    data["shaft"]["sections"][1]["elements"] = 6000
    model = tmp_path / "model.toml"
    model.write_text(dumps(data))
    line, elapsed = refused(timed("simulate", str(scenario(tmp_path, model=model.as_posix())),
                                "--check"), str(model), "shaft.sections.elements", "shaft_elements")
    assert "6020 in all" in line
    assert elapsed < 1.0


SHOCKS = ('[[base_motion]]\ntype = "shock"\nname = "shocks"\ncomponent = "z0"\n'
          'shape = "half_sine"\npeak = "1 G"\nduration = "1 ms"\ncount = {count}\n'
          'period = "2 ms"\nstart_time = "0 s"\n')


def test_shock_count_refused_in_under_a_second(tmp_path):
    path = scenario(tmp_path, SHOCKS.format(count=20000))
    line, elapsed = refused(timed("simulate", str(path), "--check"), "base_motion[0].count", "events")
    assert elapsed < 1.0


def test_shock_cap_lifted_by_no_caps(tmp_path, monkeypatch):
    monkeypatch.setenv("ONBOARD_CAP_EVENTS", "5")
    path = scenario(tmp_path, SHOCKS.format(count=10))
    refused(cli("simulate", str(path), "--check"), "base_motion[0].count", "events")
    code, stdout, stderr, _ = cli("simulate", str(path), "--check", "--no-caps")
    assert code == 0 and "check passed" in stdout, stderr
