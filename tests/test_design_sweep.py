"""The sweep executor: same Dataset from local processes, Dask and serial; failed points."""

import numpy as np
import pytest

from onboard.errors import InputError
from onboard.design import sweep

A_VALUES = np.array([0.0, 1.0, 2.0, 3.0])
B_VALUES = np.array([-0.5, 0.5, 1.5])


def model(a, b, offset=0.0):
    """Closed form evaluated at each point; raises at one point."""
    if a == 2.0 and b == 0.5:
        raise ValueError("bad point for the test")
    return {"y": a * b + np.sin(a) + offset, "v": np.array([a, b, a + b])}


def expected():
    y = np.empty((4, 3))
    for i, a in enumerate(A_VALUES):
        for j, b in enumerate(B_VALUES):
            y[i, j] = a * b + np.sin(a) + 10.0
    y[2, 1] = np.nan
    return y


def check(data):
    np.testing.assert_array_equal(data["y"].values, expected())
    assert data["y"].dims == ("a", "b")
    assert data["v"].dims == ("a", "b", "v_dim0")
    np.testing.assert_array_equal(data["v"].values[3, 2], [3.0, 1.5, 4.5])
    assert np.all(np.isnan(data["v"].values[2, 1]))
    assert data["error"].values[2, 1].startswith("ValueError: bad point")
    assert (data["error"].values != "").sum() == 1
    assert data["done"].values.all()
    assert data.attrs["failed_points"] == 1
    np.testing.assert_array_equal(data["a"].values, A_VALUES)


def test_local_processes_dask_and_serial_give_identical_results(tmp_path):
    from dask.distributed import Client, LocalCluster

    grid = {"a": A_VALUES, "b": B_VALUES}
    serial = sweep.run_sweep(model, grid, fixed={"offset": 10.0}, scheduler="serial",
                             progress=False)
    check(serial)
    local = sweep.run_sweep(model, grid, fixed={"offset": 10.0}, workers=2, chunk_size=1,
                            progress=False, output=tmp_path / "local.nc")
    check(local)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        distributed = sweep.run_sweep(model, grid, fixed={"offset": 10.0}, scheduler=client,
                                      chunk_size=2, progress=False)
        # the same through the scheduler's address (what --scheduler tcp://... passes)
        by_address = sweep.run_sweep(model, grid, fixed={"offset": 10.0},
                                     scheduler=cluster.scheduler_address, progress=False)
    check(distributed)
    check(by_address)
    for name in ("y", "v", "error", "done"):
        np.testing.assert_array_equal(local[name].values, distributed[name].values)
        np.testing.assert_array_equal(local[name].values, serial[name].values)
    # the netCDF file round-trips
    back = sweep.read(tmp_path / "local.nc")
    check(back)


class Recorder:
    def __init__(self):
        self.calls = []

    def __call__(self, a, b):
        self.calls.append((a, b))
        return a - b


def test_resume_evaluates_only_the_missing_points(tmp_path):
    path = tmp_path / "partial.nc"
    grid = {"a": A_VALUES, "b": B_VALUES}
    first = Recorder()
    full = sweep.run_sweep(first, grid, scheduler="serial", progress=False, output=path)
    assert len(first.calls) == 12
    # make the file partial: forget the last row
    data = sweep.read(path)
    data["done"][3, :] = False
    data["value"][3, :] = np.nan
    data["done"] = data["done"].astype("int8")
    data.to_netcdf(path)
    second = Recorder()
    resumed = sweep.run_sweep(second, grid, scheduler="serial", progress=False, output=path,
                              resume=True)
    assert second.calls == [(3.0, -0.5), (3.0, 0.5), (3.0, 1.5)]
    np.testing.assert_array_equal(resumed["value"].values, full["value"].values)
    np.testing.assert_array_equal(resumed["value"].values,
                                  A_VALUES[:, None] - B_VALUES[None, :])
    with pytest.raises(InputError):
        sweep.run_sweep(second, {"a": A_VALUES[:2], "b": B_VALUES}, scheduler="serial",
                        progress=False, output=path, resume=True)


def test_samples_and_bad_input():
    draws = np.random.default_rng(1).uniform(0, 2 * np.pi, 7)
    data = sweep.run_sweep(lambda x: np.cos(x), samples={"x": draws}, scheduler="serial", progress=False)
    np.testing.assert_array_equal(data["value"].values, np.cos(draws))
    np.testing.assert_array_equal(data["x"].values, draws)
    with pytest.raises(InputError):
        sweep.run_sweep(np.cos, progress=False)
    with pytest.raises(InputError):
        sweep.run_sweep(np.cos, {"x": [1.0]}, scheduler="udp://nowhere", progress=False)
    with pytest.raises(InputError):
        sweep.run_sweep(np.cos, samples={"x": [1.0, 2.0], "y": [1.0]}, progress=False)
