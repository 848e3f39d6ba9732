"""Reproducibility: the same inputs give bit-identical results files, and each file records
what is needed to rerun it.

Compared: every variable and coordinate (values bit for bit, NaN = NaN, dtype), every
variable attribute and every global attribute except the ones that describe the run rather
than the numbers (VOLATILE: creation time, wall and compile times, whether the library came
from the cache, and the number of integration chunks, which simulate.run sizes from the wall
time of the previous chunk: test_chunking_does_not_change_the_numbers shows that the
integrator carries its state and step across chunks, so the numbers do not depend on it).
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import subprocess
import sys
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from onboard.design import sweep
from fuzz.sim_point import MODEL, simulate_point, write_scenario
from onboard.cli import main
from onboard.simulate.results import read_netcdf

VOLATILE = {"created", "wall_time_s", "integration_wall_time_s", "compile_time_s", "cache_hit",
            "n_chunks"}  # chunks follow the wall time; test_chunking_... shows the numbers do not


def assert_identical(a: xr.Dataset, b: xr.Dataset, ignore=VOLATILE):
    assert set(a.variables) == set(b.variables)
    for name in a.variables:
        x, y = a[name], b[name]
        assert x.dims == y.dims and x.dtype == y.dtype, name
        if x.dtype.kind in "fc":
            assert np.array_equal(x.values, y.values, equal_nan=True), name
        else:
            assert np.array_equal(x.values, y.values), name
        assert x.attrs == y.attrs, name
    keys = (set(a.attrs) | set(b.attrs)) - set(ignore)
    different = {k: (a.attrs.get(k), b.attrs.get(k)) for k in keys
                 if not _same(a.attrs.get(k), b.attrs.get(k))}
    assert not different, different


def _same(x, y):
    if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
        return np.array_equal(np.asarray(x), np.asarray(y))
    return x == y


@pytest.fixture(autouse=True)
def private_cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("ONBOARD_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "repro-cache"))


def cli(*args):
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = main(list(args))
    return code, out.getvalue(), err.getvalue()


@pytest.mark.long
def test_two_runs_and_a_fresh_process_give_identical_files(tmp_path):
    scenario = write_scenario(tmp_path, 3000.0)
    first, second, third = tmp_path / "1.nc", tmp_path / "2.nc", tmp_path / "3.nc"
    for out in (first, second):
        code, _, err = cli("simulate", str(scenario), "--out", str(out), "--no-progress", "--states")
        assert code == 0, err
    result = subprocess.run([sys.executable, "-m", "onboard.cli", "simulate", str(scenario),
                             "--out", str(third), "--no-progress", "--states"],
                            capture_output=True, text=True, timeout=120, env=dict(os.environ))
    assert result.returncode == 0, result.stderr
    a, b, c = read_netcdf(first), read_netcdf(second), read_netcdf(third)
    assert a.attrs["cache_hit"] == 0 and b.attrs["cache_hit"] == 1  # built, then loaded
    assert_identical(a, b)
    assert_identical(a, c)


def test_results_file_records_what_reruns_it(tmp_path):
    """From the file alone: the scenario text (rerun it), the model file path and hash (the
    model is the same file), the solver settings, the parameter vector and the versions."""
    scenario = write_scenario(tmp_path / "original", 3000.0)
    out = tmp_path / "run.nc"
    assert cli("simulate", str(scenario), "--out", str(out), "--no-progress")[0] == 0
    ds = read_netcdf(out)
    assert ds.attrs["scenario"] == scenario.read_text()
    assert Path(ds.attrs["model_file"]).resolve() == MODEL.resolve()
    assert ds.attrs["model_file_hash"] == hashlib.sha256(MODEL.read_bytes()).hexdigest()
    solver = json.loads(ds.attrs["solver"])
    assert solver["method"] == "dopri5" and solver["rtol"] == 1e-6 and solver["atol"] == 1e-9
    parameters = json.loads(ds.attrs["parameters"])
    assert parameters["speed"] == pytest.approx(3000 * 2 * np.pi / 60, rel=1e-15)
    assert parameters["shake.amplitude"] == 2.0
    versions = json.loads(ds.attrs["versions"])
    assert {"python", "onboard", "casadi", "numpy", "scipy", "xarray", "netCDF4"} <= set(versions)

    rerun_scenario = tmp_path / "rerun" / scenario.name
    rerun_scenario.parent.mkdir()
    rerun_scenario.write_text(ds.attrs["scenario"])
    rerun = tmp_path / "rerun.nc"
    assert cli("simulate", str(rerun_scenario), "--out", str(rerun), "--no-progress")[0] == 0
    again = read_netcdf(rerun)
    assert json.loads(again.attrs["parameters"]) == parameters
    # only the scenario's own path differs
    assert_identical(ds, again, VOLATILE | {"scenario_file"})


@pytest.mark.long
def test_local_processes_and_dask_sweeps_are_bit_identical(tmp_path):
    """Four simulations (speed x base amplitude through p) with an EMPTY cache on two Dask
    worker processes first (so the workers compile and load the same model at once), then
    on the local process pool and serially: the three Datasets are identical."""
    from dask.distributed import Client, LocalCluster

    cache_dir = tmp_path / "sweep-cache"
    grid = {"speed": [1000.0, 3000.0], "amplitude": [1.0, 2.0]}
    fixed = {"cache_dir": str(cache_dir), "work_dir": str(tmp_path / "work")}
    dims = {"final_state": ("state_name",)}
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        on_dask = sweep.run_sweep(simulate_point, grid=grid, fixed=fixed, scheduler=client,
                                  chunk_size=1, progress=False, output_dims=dims)
    assert not np.any(on_dask["error"].values != ""), on_dask["error"].values
    entries = [p for p in os.listdir(cache_dir) if not p.startswith(".")]
    assert len(entries) == 1
    local = sweep.run_sweep(simulate_point, grid=grid, fixed=fixed, scheduler="processes",
                            workers=2, chunk_size=1, progress=False, output_dims=dims)
    serial = sweep.run_sweep(simulate_point, grid=grid, fixed=fixed, scheduler="serial",
                             progress=False, output_dims=dims)
    ignore = {"executor"}
    assert_identical(on_dask, local, ignore)
    assert_identical(on_dask, serial, ignore)
    # and the points differ from each other (the sweep is not constant by accident)
    assert len(set(on_dask["digest"].values.ravel())) == 4


def test_chunking_does_not_change_the_numbers():
    """The chunk schedule adapts to the machine's speed (simulate.run.run_system aims at
    chunk_wall_time per chunk). Four schedules, from one chunk to about 80: bit-identical
    outputs and the same number of steps."""
    from onboard.codegen.compile import compile_system
    from onboard.simulate.prepared import build_scenario_system, scenario_parameters
    from onboard.simulate.run import run_system
    from onboard.simulate.scenario import load_scenario

    scenario = load_scenario(write_scenario(Path(os.environ["ONBOARD_CACHE_DIR"]) / "work", 3000.0))
    system = build_scenario_system(scenario)
    parameters = scenario_parameters(scenario, system)
    compiled = compile_system(system.rhs, system.outputs, system.structure_key)
    runs = [run_system(system, scenario.output_times, parameters=parameters,
                       settings=scenario.solver.settings(), compiled=compiled, progress=False,
                       first_chunk_duration=first, chunk_wall_time=wall)
            for first, wall in ((1e-3, 0.25), (5e-3, 0.25), (0.5e-3, 1e-6), (1.0, 10.0))]
    chunks = [run.stats["chunks"] for run in runs]
    assert max(chunks) >= 20 and min(chunks) == 1, chunks
    for run in runs[1:]:
        assert np.array_equal(run.y, runs[0].y) and np.array_equal(run.x, runs[0].x)
        assert run.n_steps == runs[0].n_steps
