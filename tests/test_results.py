"""simulate.results: layout -> Dataset, netCDF round trip of values, units, provenance."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from onboard.simulate.results import build_dataset, read_netcdf, write_netcdf

LAYOUT = [
    {"name": "displacement", "dims": ("station", "axis"),
     "coords": {"station": ["sensor.DE", "amb.DE", "tdb.NDE"], "axis": ["x", "z"]}, "unit": "m"},
    {"name": "speed", "dims": (), "coords": {}, "unit": "rad/s"},
    {"name": "amb_force", "dims": ("action_line",),
     "coords": {"action_line": ["DE.v", "DE.w"]}, "unit": "N"},
    {"name": "coil_current", "dims": ("action_line", "coil"),
     "coords": {"action_line": ["DE.v", "DE.w"], "coil": ["plus", "minus"]}, "unit": "A"},
]


def test_layout_reshape_and_netcdf_round_trip(tmp_path):
    rng = np.random.default_rng(3)
    t = np.linspace(0, 0.01, 11)
    y = rng.normal(size=(11, 6 + 1 + 2 + 4))
    attrs = {"model_file_hash": "abc123", "model_structure_hash": "def456",
             "scenario": "[run]\nduration = '10 ms'\n", "solver": {"method": "dopri5",
                                                                   "rtol": 1e-6}}
    ds = build_dataset(t, y, LAYOUT, x=y[:, :3], state_names=["q.0", "q.1", "q.2"],
                       attributes=attrs, status="partial")
    # C-order flattening: displacement[:, 1, 0] is column 2 (amb.DE, x)
    np.testing.assert_array_equal(ds["displacement"].sel(station="amb.DE", axis="x"), y[:, 2])
    np.testing.assert_array_equal(ds["coil_current"].sel(action_line="DE.w", coil="plus"),
                                  y[:, 6 + 1 + 2 + 2])
    # speed converted from rad/s to rpm: exact factor 60 / (2 pi)
    np.testing.assert_allclose(ds["speed"], y[:, 6] * 60 / (2 * math.pi), rtol=1e-15)
    assert ds["speed"].attrs["units"] == "rpm"
    path = write_netcdf(ds, tmp_path / "run.nc")
    back = read_netcdf(path)
    for name in ("displacement", "speed", "amb_force", "coil_current", "state"):
        np.testing.assert_array_equal(back[name].values, ds[name].values)
        assert back[name].attrs["units"] == ds[name].attrs["units"]
    assert list(back["station"].values) == ["sensor.DE", "amb.DE", "tdb.NDE"]
    assert back.attrs["status"] == "partial"
    assert back.attrs["model_file_hash"] == "abc123"
    assert back.attrs["scenario"] == attrs["scenario"]
    assert json.loads(back.attrs["solver"]) == {"method": "dopri5", "rtol": 1e-6}
    for key in ("onboard_version", "casadi_version", "created", "model_structure_hash"):
        assert key in back.attrs
    assert back["time"].attrs["units"] == "s"


def test_layout_mismatch_is_an_error():
    with pytest.raises(ValueError, match="columns"):
        build_dataset(np.zeros(3), np.zeros((3, 5)), LAYOUT)
    with pytest.raises(ValueError, match="status"):
        build_dataset(np.zeros(3), np.zeros((3, 13)), LAYOUT, status="done")


def test_empty_run_still_writes(tmp_path):
    """A run interrupted before its first chunk still gives a valid (empty) file."""
    ds = build_dataset(np.zeros(0), np.zeros((0, 13)), LAYOUT, status="partial")
    back = read_netcdf(write_netcdf(ds, tmp_path / "empty.nc"))
    assert back.sizes["time"] == 0 and back.attrs["status"] == "partial"
