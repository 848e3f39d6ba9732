"""Results written without xarray (simulate/results_file.py) are the file xarray writes.

Oracle: ``xarray.Dataset.to_netcdf(engine="netcdf4")`` of the same content, read back with
the netCDF4 library: the same format, dimensions (order, sizes), variables (order, type,
dimensions, chunking, filters, fill value, every attribute in order with its type) and
values (bytes), global attributes (order, type, value); and ``xarray.open_dataset`` of both
files identical. Then a whole cached ``onboard simulate`` (memo and compiled library warm)
against a cold one in a fresh cache: every variable and attribute bit for bit, except the
timings, the cache hit and the creation time.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import netCDF4
import numpy as np
import pytest
import xarray as xr

from onboard.simulate.results import results_content, write_netcdf

LAYOUT = [{"name": "displacement", "dims": ("station", "axis"),
           "coords": {"station": ["a", "b"], "axis": ["x", "z"]}, "unit": "m"},
          {"name": "speed", "dims": (), "coords": {}, "unit": "rad/s"},
          {"name": "amb_force", "dims": ("action_line",),
           "coords": {"action_line": ["DE_45", "DE_135", "NDE_45"]}, "unit": "N"}]


def file_content(path) -> list:
    """Everything the file holds (module docstring), in order, values as bytes."""
    out = []
    with netCDF4.Dataset(path) as nc:
        out.append(("format", nc.data_model, nc.disk_format))
        out += [("dim", n, len(d), d.isunlimited()) for n, d in nc.dimensions.items()]
        for name, var in nc.variables.items():
            var.set_auto_maskandscale(False)
            attrs = [(k, type(var.getncattr(k)).__name__, repr(var.getncattr(k)))
                     for k in var.ncattrs()]
            data = var[...]
            data = (data.tobytes() if isinstance(data, np.ndarray) and data.dtype != object
                    else repr(list(np.asarray(data).ravel())))
            out.append(("var", name, str(var.dtype), var.dimensions, var.chunking(),
                        sorted(var.filters().items()), attrs, data))
        out += [("global", k, type(nc.getncattr(k)).__name__, repr(nc.getncattr(k)))
                for k in nc.ncattrs()]
    return out


def content(states: bool, late: bool, samples: int = 5):
    rng = np.random.default_rng(7)
    t = np.linspace(0.0, 1e-3, samples)
    y = rng.standard_normal((samples, 8))
    y[-1:, 2] = np.nan
    x = rng.standard_normal((samples, 3))
    made = results_content(t, y, LAYOUT, x=x if states else None,
                           state_names=["q.0", "q_dot.0", "spin_angle"] if states else None,
                           state_units=["m*kg^0.5", "m*kg^0.5/s", "rad"],
                           attributes={"solver": {"rtol": 1e-3}, "n_steps": 12,
                                       "compiled": True, "wall_time_s": 0.25,
                                       "scenario": "model = \"m.toml\"\n"},
                           status="partial")
    if late and samples:
        made.add_variable("final_state", ("state_name",), x[-1],
                          {"units": "SI (see state_units)", "time": float(t[-1])})
        made.add_coordinate("state_name", ["q.0", "q_dot.0", "spin_angle"])
        made.add_variable("driver_state", ("driver_state_index",), np.arange(4.0),
                          {"long_name": "buffer", "units": "1"})
    return made


@pytest.mark.parametrize("states,late,samples", [(False, True, 5), (True, False, 5),
                                                 (False, False, 1), (False, False, 0)])
def test_direct_write_is_the_file_xarray_writes(tmp_path, states, late, samples):
    direct, through_xarray = tmp_path / "direct.nc", tmp_path / "xarray.nc"
    made = content(states, late, samples)
    dataset = made.to_dataset()               # before describe(): as the old writer got it
    dataset.attrs["created"] = made.attrs["created"]
    write_netcdf(made, direct)
    write_netcdf(dataset, through_xarray)
    assert file_content(direct) == file_content(through_xarray)
    with xr.open_dataset(direct) as a, xr.open_dataset(through_xarray) as b:
        xr.testing.assert_identical(a.load(), b.load())


TIMING = {"created", "wall_time_s", "integration_wall_time_s", "compile_time_s", "cache_hit"}


def comparable(path) -> list:
    return [item for item in file_content(path)
            if not (item[0] == "global" and item[1] in TIMING)]


PROBE = r"""
import json, sys
from onboard.cli import main
code = main(sys.argv[1:])
print(json.dumps({"code": code, "loaded": sorted(m for m in ("pint", "xarray", "pandas",
                                                              "scipy.linalg")
                                                 if m in sys.modules)}))
"""


def test_warm_simulate_is_bit_identical_to_a_cold_one(tmp_path):
    """A cold run (fresh cache: pint converts, the system is built, the library compiled)
    and a warm one (memo, built system and library from the cache: no pint, xarray, pandas
    or scipy.linalg) write the same file."""
    from test_startup import scenario_file

    scenario = scenario_file(tmp_path, duration="2 ms")
    env = dict(os.environ, ONBOARD_CACHE_DIR=str(tmp_path / "cache"),
               ONBOARD_CACHE_KEY_FILE=str(tmp_path / "config" / "cache_key"))
    reports = []
    for name in ("cold", "warm"):
        result = subprocess.run([sys.executable, "-c", PROBE, "simulate", str(scenario),
                                 "--no-progress", "--states", "--out",
                                 str(tmp_path / f"{name}.nc")],
                                capture_output=True, text=True, env=env, timeout=600)
        assert result.returncode == 0, result.stderr[-2000:]
        reports.append(json.loads(result.stdout.splitlines()[-1]))
    assert reports[0]["code"] == 0 and {"pint", "scipy.linalg"} <= set(reports[0]["loaded"])
    assert reports[1] == {"code": 0, "loaded": []}
    assert comparable(tmp_path / "warm.nc") == comparable(tmp_path / "cold.nc")
    with netCDF4.Dataset(tmp_path / "warm.nc") as nc:
        assert int(nc.getncattr("cache_hit")) == 1
