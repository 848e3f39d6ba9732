"""Interrupted sweeps: SIGTERM / Ctrl-C keep every finished point, marked partial; a resume
evaluates only the points not done.

The sweep runs in a real subprocess (tests/fuzz/slow_sweep.py: f(x, y) = x^2 + 10 y, each
point sleeping 50 ms and appending its coordinates to a log file). The parent waits until
the subprocess has written a checkpoint, signals it once, then checks the file against the
closed form and resumes. (``onboard simulate`` under SIGINT/SIGTERM is covered by
tests/test_simulate_cli.py::test_sigterm_writes_partial_results.)
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from onboard.design import sweep

HELPER = Path(__file__).parent / "fuzz" / "slow_sweep.py"
X = np.arange(8.0)
Y = np.arange(5.0)


def _start(out: Path, log: Path, scheduler: str):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(HELPER.parent), os.environ.get("PYTHONPATH", "")]))
    return subprocess.Popen([sys.executable, str(HELPER), str(out), str(log), scheduler],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for_checkpoint(process, out: Path, timeout: float = 60.0):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if out.exists():
            return
        if process.poll() is not None:
            raise AssertionError(process.communicate()[1][-2000:])
        time.sleep(0.05)
    raise AssertionError("no checkpoint written")


def _logged(log: Path) -> list[tuple[float, float]]:
    if not log.exists():
        return []
    return [tuple(float(v) for v in line.split()) for line in log.read_text().splitlines() if line]


@pytest.mark.parametrize("scheduler, signal_number", [
    ("serial", signal.SIGTERM), ("serial", signal.SIGINT), ("processes", signal.SIGTERM)])
@pytest.mark.long
def test_signalled_sweep_keeps_finished_points_and_resumes(tmp_path, scheduler, signal_number):
    out, log = tmp_path / "sweep.nc", tmp_path / "calls.log"
    process = _start(out, log, scheduler)
    _wait_for_checkpoint(process, out)
    time.sleep(0.2)
    process.send_signal(signal_number)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err[-2000:]

    data = sweep.read(out)
    assert data.attrs["status"] == "partial", data.attrs
    done = data["done"].values
    total = X.size * Y.size
    assert 0 < done.sum() < total, done.sum()
    # every point marked done holds the closed-form value, exactly (x^2 + 10 y of small
    # integers is exact in binary floating point); the others are NaN
    expected = X[:, None] ** 2 + 10.0 * Y[None, :]
    np.testing.assert_array_equal(data["value"].values[done], expected[done])
    assert np.all(np.isnan(data["value"].values[~done]))

    # resume in this process: only the points not done are evaluated (the log of the second
    # run lists exactly those), and the result is complete
    before = len(_logged(log))
    sys.path.insert(0, str(HELPER.parent))
    try:
        import slow_sweep
        resumed = sweep.run_sweep(slow_sweep.slow_point, grid={"x": X, "y": Y},
                                  fixed={"log": str(log), "delay": 0.0}, scheduler="serial",
                                  output=out, resume=True, progress=False)
    finally:
        sys.path.remove(str(HELPER.parent))
    second = set(_logged(log)[before:])
    missing = {(float(X[i]), float(Y[j])) for i, j in zip(*np.nonzero(~done))}
    assert second == missing, (len(second), len(missing))
    assert resumed.attrs["status"] == "completed"
    np.testing.assert_array_equal(resumed["value"].values, expected)
    assert sweep.read(out).attrs["status"] == "completed"


def test_completed_sweep_is_marked_completed(tmp_path):
    data = sweep.run_sweep(_square, grid={"x": [1.0, 2.0, 3.0]}, scheduler="serial",
                           output=tmp_path / "s.nc", progress=False)
    assert data.attrs["status"] == "completed"
    assert sweep.read(tmp_path / "s.nc").attrs["status"] == "completed"


def _square(x):
    return x * x
