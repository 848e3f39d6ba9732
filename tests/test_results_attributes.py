"""Every kind of results file onboard writes carries CF-style attributes: a ``long_name`` and
``units`` on every variable and coordinate, and on a state vector (units "mixed") the
``state_units`` list it refers to, one unit per ``state_name``.

Oracle: the files themselves, written end to end by the commands (``onboard simulate`` with
and without ``--states``, ``onboard campbell --out``, ``onboard stability-map --out`` of both
kinds) and opened with xarray; plus the numbers of a results file, unchanged by the
attributes (the round trip of test_results).
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr

from onboard.simulate.results import MIXED_UNITS, build_dataset, describe, read_netcdf, \
    write_netcdf
from test_design_commands import run_cli, write_model
from test_simulate_cli import SINE, private_cache, write_scenario  # noqa: F401 (fixture)
from conftest import FLOQUET_SPEC


def assert_described(path):
    """Every variable and coordinate of the file at ``path`` has a non-empty long_name and
    units; a variable with units MIXED_UNITS has one state unit per state_name."""
    with xr.open_dataset(path) as data:
        for name, variable in data.variables.items():
            assert str(variable.attrs.get("long_name", "")).strip(), (path.name, name)
            assert str(variable.attrs.get("units", "")).strip(), (path.name, name)
            if variable.attrs["units"] == MIXED_UNITS:
                units = json.loads(variable.attrs["state_units"])
                assert len(units) == data.sizes["state_name"], (path.name, name)
                assert all(isinstance(u, str) and u for u in units)
        return {name: dict(v.attrs) for name, v in data.variables.items()}


@pytest.mark.parametrize("states", [False, True])
def test_simulation_results_are_described(tmp_path, states):
    scenario = write_scenario(tmp_path, SINE.format(duration="20 ms", step="1 ms"))
    out = tmp_path / "run.nc"
    code, _, err = run_cli("simulate", scenario, "--out", out, "--no-progress",
                           *(["--states"] if states else []))
    assert code == 0, err
    attrs = assert_described(out)
    vector = "state" if states else "final_state"
    assert attrs[vector]["units"] == MIXED_UNITS
    assert attrs["displacement"]["units"] == "m" and attrs["speed"]["units"] == "rpm"
    assert attrs["time"]["units"] == "s" and attrs["station"]["units"] == "1"


def test_campbell_results_are_described(tmp_path):
    path = write_model(tmp_path)
    code, _, err = run_cli("campbell", path, "--speeds", "0:30000:4", "--out", tmp_path / "c.nc")
    assert code == 0, err
    attrs = assert_described(tmp_path / "c.nc")
    assert attrs["frequency"]["units"] == "Hz" and attrs["speed"]["units"] == "rad/s"
    assert attrs["critical_speed_rpm"]["units"] == "rpm"


def test_stability_maps_are_described(tmp_path):
    path = write_model(tmp_path, integral=2.0e4)
    controller = tmp_path / "map.toml"
    controller.write_text(f"""
model = "{path.name}"
kind = "controller"
[controller]
x = {{ parameter = "controllers.pd.proportional_gain", start = 2500, stop = 9000, points = 2 }}
y = {{ parameter = "controllers.pd.derivative_gain", start = 1.0, stop = 6.0, points = 2 }}
""")
    floquet = tmp_path / "floquet.toml"
    floquet.write_text(FLOQUET_SPEC.format(model=path.name))
    for spec, name in ((controller, "map.nc"), (floquet, "f.nc")):
        code, _, err = run_cli("stability-map", spec, "--scheduler", "serial",
                               "--no-progress", "--out", tmp_path / name)
        assert code == 0, err
    gains = assert_described(tmp_path / "map.nc")
    assert gains["proportional_gain"]["units"] == "A/m"
    assert gains["spectral_abscissa"]["units"] == "1/s"
    rates = assert_described(tmp_path / "f.nc")
    assert rates["growth_rate"]["units"] == "1/s" and rates["frequency"]["units"] == "Hz"


def test_describe_keeps_the_numbers_and_fills_a_final_state(tmp_path):
    """A final_state added after build_dataset (as simulate.run does) gets the state units
    build_dataset kept; the values are written and read back bit for bit."""
    layout = [{"name": "displacement", "dims": ("station", "axis"),
               "coords": {"station": ["DE"], "axis": ["x", "z"]}, "unit": "m"},
              {"name": "speed", "dims": (), "coords": {}, "unit": "rad/s"}]
    rng = np.random.default_rng(5)
    t, y = np.linspace(0, 1e-2, 6), rng.normal(size=(6, 3))
    ds = build_dataset(t, y, layout, state_units=["m", "m/s", "rad"])
    ds["final_state"] = (("state_name",), np.array([1.0, 2.0, 3.0]), {"units": "x"})
    ds = ds.assign_coords(state_name=["q", "q_dot", "phi"])
    back = read_netcdf(write_netcdf(ds, tmp_path / "r.nc"))
    assert json.loads(back["final_state"].attrs["state_units"]) == ["m", "m/s", "rad"]
    assert back["final_state"].attrs["units"] == MIXED_UNITS
    np.testing.assert_array_equal(back["displacement"].values, ds["displacement"].values)
    assert describe(back) is back
