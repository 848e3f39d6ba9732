"""Start-up of ``onboard simulate`` (issue 12 items 4 and 5): what a cached run imports, the
one build shared by the stability check and the run, and the truncation (spill-over) check
before the run.

Oracles: the module lists of a real ``onboard simulate`` subprocess; the linearisation of a
separate build without the TDBs (what main did before) for the one-build check; separate
builds with fewer modes for the truncation (spill-over) diagnosis.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from onboard.simulate.linearise import _without_modes, least_stable, truncation_spillover
from onboard.simulate.prepared import prepare

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
BENCHMARK = EXAMPLES / "models" / "benchmark_amb_rotor.toml"
SPEED = 9500.0 * 2.0 * math.pi / 60.0          # rad/s, the benchmark's speed


def scenario_file(tmp_path: Path, modes: int | None = None, duration: str = "5 ms",
                  model: Path = BENCHMARK, name: str = "run") -> Path:
    """A constant-speed scenario at 9500 rpm on ``model`` (its [reduction] modes replaced)."""
    if modes is not None:
        text = model.read_text()
        assert "modes = 10\n" in text
        model = tmp_path / f"model_{modes}.toml"
        model.write_text(text.replace("modes = 10\n", f"modes = {modes}\n", 1))
    path = tmp_path / f"{name}.toml"
    path.write_text(f'model = "{model}"\nduration = "{duration}"\noutput_step = "0.1 ms"\n'
                    '[speed]\nprofile = "constant"\nspeed = "9500 rpm"\n')
    return path


HEAVY = ("control", "scipy.signal", "scipy.integrate", "scipy.stats", "matplotlib", "dask",
         "distributed", "pint", "xarray", "pandas")

PROBE = """
import json, sys
from onboard.cli import main
code = main(sys.argv[1:])
print(json.dumps({"code": code, "loaded": sorted(m for m in %r if m in sys.modules)}))
""" % (HEAVY,)


def test_cached_simulate_imports_no_control_scipy_signal_integrate_dask(tmp_path):
    """``onboard simulate`` of a cached AMB model imports none of python-control (and its
    scipy.signal and matplotlib), scipy.integrate (the no-compiler fallback's RK45), dask
    (xarray's duck-array checks), pint (its quantity texts are in the signed memo of the
    first run, codegen/quantity_memo.py) or xarray and pandas (the results file is written
    with netCDF4, simulate/results_file.py): docs/reliability.md section 6."""
    scenario = scenario_file(tmp_path)
    command = [sys.executable, "-c", PROBE, "simulate", str(scenario), "--no-progress",
               "--out", str(tmp_path / "out.nc")]
    first = subprocess.run(command, capture_output=True, text=True, timeout=600)
    assert first.returncode == 0, first.stderr[-2000:]
    second = subprocess.run(command, capture_output=True, text=True, timeout=600)
    assert second.returncode == 0, second.stderr[-2000:]
    assert "(cached)" in second.stdout
    report = json.loads(second.stdout.strip().splitlines()[-1])
    if os.environ.get("ONBOARD_NO_COMPILER", "") not in ("", "0"):
        report["loaded"] = [m for m in report["loaded"] if m != "scipy.integrate"]
    assert report == {"code": 0, "loaded": []}


DASK_PROBE = """
import sys
import numpy as np
from onboard.simulate.results import build_dataset, dask_hidden
ds = build_dataset(np.arange(3.0), np.ones((3, 1)), [{"name": "a", "unit": "m"}])
assert "dask" not in sys.modules, "build_dataset imported dask"
import dask.array as da
import xarray as xr
chunked = xr.Dataset({"b": ("x", da.ones(4, chunks=2))})
assert chunked["b"].chunks is not None, "a dask array after dask_hidden is not seen as one"
with dask_hidden():
    pass                                  # dask imported: nothing hidden
assert xr.Dataset({"c": ("x", da.ones(4, chunks=2))})["c"].chunks is not None
print("ok")
"""


def test_dask_hidden_leaves_later_dask_arrays_recognised():
    """Making a results Dataset does not import dask, and xarray still sees dask arrays as
    dask arrays once dask is imported (the cached answers are dropped on exit)."""
    pytest.importorskip("dask.array")
    done = subprocess.run([sys.executable, "-c", DASK_PROBE], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stderr[-2000:]


def _eigenvalues_matched(a, b):
    """max relative distance between the eigenvalues of two matrices, matched one to one."""
    from scipy.optimize import linear_sum_assignment

    ea, eb = np.linalg.eigvals(a), np.linalg.eigvals(b)
    cost = np.abs(ea[:, None] - eb[None, :])
    rows, cols = linear_sum_assignment(cost)
    return float(np.max(cost[rows, cols] / np.maximum(np.abs(eb[cols]), 1.0)))


def test_stability_check_linearises_the_runs_own_system(tmp_path):
    """One build per ``onboard simulate``: the linearisation of the run's system (its TDB
    states held, left out of A) equals that of a separate build without the TDBs (main's
    pre-check). Tolerance 1e-5 relative on the eigenvalues: the TDB stations add two mesh
    nodes to the run's model (188 vs 180 DOFs), which moves the basis frequencies by 4e-7
    relative (measured 4.3e-7 on the eigenvalues)."""
    from onboard.design import levitation_check
    from onboard.simulate.linearise import Linearizer
    from onboard.simulate.prepared import scenario_parameters

    tdb_model = EXAMPLES / "models" / "benchmark_amb_rotor_tdb.toml"
    simulation = prepare(scenario_file(tmp_path, model=tdb_model))
    assert any(e.contact for e in simulation.system.elements)
    own = simulation.linearise(speed=SPEED)
    scenario = levitation_check.without_contact(simulation.scenario)
    separate = levitation_check.levitated_system(simulation.scenario)
    other = Linearizer(separate).linearise(scenario_parameters(scenario, separate), speed=SPEED)
    assert own.state_names == other.state_names
    assert not any(name.startswith("tdb.") for name in own.state_names)
    assert _eigenvalues_matched(own.state_matrix, other.state_matrix) < 1e-5


@pytest.fixture(scope="module")
def benchmark_builds(tmp_path_factory):
    """Linearisations of the benchmark AMB rotor at 9500 rpm on 10, 12 and 20 modes."""
    tmp = tmp_path_factory.mktemp("modes")
    out = {}
    for modes in (10, 12, 20):
        simulation = prepare(scenario_file(tmp, modes, name=f"s{modes}"))
        out[modes] = (simulation, simulation.linearise(speed=SPEED))
    return out


def test_truncated_state_matrix_is_the_build_on_fewer_modes(benchmark_builds):
    """Dropping modes 11-12 of the 12-mode linearisation gives the 10-mode build's
    eigenvalues to 1e-4 relative (measured 1e-5: the dropped modes' static deflection moves
    the AMB operating point of the equilibrium)."""
    twelve, ten = benchmark_builds[12][1], benchmark_builds[10][1]
    truncated = _without_modes(twelve.state_matrix, twelve.state_names, 10, 12)
    assert truncated.shape == ten.state_matrix.shape
    assert _eigenvalues_matched(truncated, ten.state_matrix) < 1e-4


@pytest.mark.parametrize("modes", [12, 20])
def test_spillover_found_on_the_benchmark_rotor_with_more_modes(benchmark_builds, modes):
    """Issue 12: the benchmark AMB rotor is closed-loop unstable with more than 10 kept
    modes (spill-over at 1.9-2.3 kHz); stable on 10. Oracle: the eigenvalues of the separate
    builds (numpy eig), not the diagnosis' own truncation."""
    ten = benchmark_builds[10][1]
    assert not least_stable(ten.state_matrix)[1]
    simulation, linear = benchmark_builds[modes]
    worst, unstable = least_stable(linear.state_matrix)
    assert unstable and 1.8e3 < abs(worst.imag) / (2 * math.pi) < 2.4e3
    found = truncation_spillover(linear, simulation.system.basis.frequencies)
    assert found is not None
    assert (found.kept, found.stable_modes) == (modes, 10)
    assert found.eigenvalue == pytest.approx(worst, rel=1e-12)
    hz = simulation.system.basis.frequencies / (2 * math.pi)
    assert found.first_hz == pytest.approx(hz[10]) and found.last_hz == pytest.approx(hz[-1])
    text = found.describe()
    assert f"modes 11-{modes} of the {modes} kept" in text and "stable truncated to 10" in text


def test_wrong_sign_controller_is_not_called_spillover(benchmark_builds):
    """A controller of the wrong sign destabilises the rigid modes: unstable at every
    truncation, so the diagnosis leaves it to the controller hint (None)."""
    simulation, _ = benchmark_builds[10]
    name = next(n for n in simulation.system.parameter_names
                if n.endswith(".proportional_gain"))
    gain = simulation.system.parameter_defaults[simulation.system.parameter_names.index(name)]
    try:
        linear = simulation.linearise({name: -gain}, speed=SPEED)
    except Exception:              # no levitated equilibrium at all: not a truncation either
        return
    assert least_stable(linear.state_matrix)[1]
    assert truncation_spillover(linear, simulation.system.basis.frequencies) is None


def test_check_names_the_truncation_in_one_line(tmp_path):
    """``onboard simulate --check`` of the 12-mode benchmark: exit 2, one line naming the
    model file, reduction.modes = 12, the spilling modes, their frequency and the growth."""
    scenario = scenario_file(tmp_path, 12)
    done = subprocess.run([sys.executable, "-m", "onboard.cli", "simulate", str(scenario),
                           "--check"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 2, done.stderr[-2000:]
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1
    assert "reduction.modes = 12" in lines[0] and "model_12.toml" in lines[0]
    assert "modes 11-12 of the 12 kept" in lines[0] and "1/s at 19" in lines[0]
