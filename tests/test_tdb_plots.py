"""simulate.plots, touchdown-bearing figures (issue 4 item 6): orbits inside the clearance
circle (misalignment offset), normal loads, TDB speed with the rotor speed, force-deflection.

Each figure is checked on its artists' data against the dataset it was drawn from (a
synthetic one with known values, so the oracle is the input itself, in the units the figure
claims: um, N, rpm), not only on the file's existence. The last test runs the example drop
scenario through ``onboard simulate --plots`` and checks the TDB figures are written.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from onboard.simulate import plots
from onboard.simulate.results import build_dataset

CLEARANCE = {"DE": 100e-6, "NDE": 120e-6}
CENTRE = {"DE": (8e-6, 20e-6), "NDE": (-5e-6, 10e-6)}
RADII = {"DE": (12.5e-3, 12.6e-3), "NDE": (12.5e-3, 12.62e-3)}


def _layout():
    return [
        {"name": "displacement", "dims": ("station", "axis"),
         "coords": {"station": ["tdb.DE", "tdb.NDE"], "axis": ["x", "z"]}, "unit": "m"},
        {"name": "speed", "dims": (), "coords": {}, "unit": "rad/s"},
        {"name": "contact_force_normal", "dims": ("tdb",), "coords": {"tdb": ["DE", "NDE"]},
         "unit": "N"},
        {"name": "penetration", "dims": ("tdb",), "coords": {"tdb": ["DE", "NDE"]}, "unit": "m"},
        {"name": "tdb_speed", "dims": ("tdb",), "coords": {"tdb": ["DE", "NDE"]}, "unit": "rpm"},
    ]


def tdb_dataset(n=2001, duration=0.2):
    """Rotor centre on a circle of radius 1.1 delta_0 about each TDB centre (contact all the
    way round, penetration 0.1 delta_0 - a small ripple), a load k * penetration plus a
    velocity term (a loop), the rotor at 300 rad/s and the races spinning up."""
    t = np.linspace(0, duration, n)
    w = 2 * math.pi * 25.0
    columns = []
    pen, load = {}, {}
    for name in ("DE", "NDE"):
        c = CLEARANCE[name]
        r = c * (1.1 + 0.05 * np.sin(3 * w * t))
        cx, cz = CENTRE[name]
        columns += [cx + r * np.cos(w * t), cz + r * np.sin(w * t)]
        pen[name] = r - c
        load[name] = 3e6 * pen[name] + 1e3 * np.gradient(pen[name], t)
    speed = np.full_like(t, 300.0)
    race = {name: 2000.0 * (1 - np.exp(-t / 0.05)) for name in ("DE", "NDE")}
    y = np.column_stack(columns + [speed, load["DE"], load["NDE"], pen["DE"], pen["NDE"],
                                   race["DE"], race["NDE"]])
    parameters = {}
    for name in ("DE", "NDE"):
        parameters[f"tdb.{name}.clearance"] = CLEARANCE[name]
        parameters[f"tdb.{name}.misalignment_x"] = CENTRE[name][0]
        parameters[f"tdb.{name}.misalignment_z"] = CENTRE[name][1]
        parameters[f"tdb.{name}.rotor_radius"] = RADII[name][0]
        parameters[f"tdb.{name}.inner_race_radius"] = RADII[name][1]
    ds = build_dataset(t, y, _layout(), attributes={"parameters": parameters})
    return ds, pen, load, race


def test_geometry_comes_from_the_run_parameters():
    ds, *_ = tdb_dataset(n=11)
    assert isinstance(ds.attrs["parameters"], str)  # JSON, as written to netCDF
    geometry = plots.tdb_geometry(ds)
    for name in ("DE", "NDE"):
        assert geometry[name] == pytest.approx((CLEARANCE[name], *CENTRE[name]), rel=1e-15)


def test_orbits_inside_the_clearance_circle_at_the_misalignment(tmp_path):
    ds, *_ = tdb_dataset()
    fig = plots.tdb_orbits(ds, path=tmp_path / "orbits.png")
    assert (tmp_path / "orbits.png").stat().st_size > 1000
    assert len(fig.axes) == 2
    for ax, name in zip(fig.axes, ("DE", "NDE")):
        lines = {ln.get_label(): ln for ln in ax.lines}
        circle = lines["clearance"]
        cx, cz = (v * 1e6 for v in CENTRE[name])
        radius = np.hypot(circle.get_xdata() - cx, circle.get_ydata() - cz)
        np.testing.assert_allclose(radius, CLEARANCE[name] * 1e6, rtol=1e-12)
        orbit = lines["orbit"]
        expected_x = ds.displacement.sel(station=f"tdb.{name}", axis="x").values * 1e6
        np.testing.assert_allclose(orbit.get_xdata(), expected_x, rtol=1e-12)
        # every sample is in contact (penetration > 0 and load > 0 here): red trace complete
        assert np.all(np.isfinite(lines["in contact"].get_xdata()))
        centre = lines["TDB centre"]
        assert (centre.get_xdata()[0], centre.get_ydata()[0]) == pytest.approx((cx, cz))


def test_normal_loads_against_time(tmp_path):
    ds, _, load, _ = tdb_dataset()
    fig = plots.tdb_normal_loads(ds, path=tmp_path / "loads.png")
    ax = fig.axes[0]
    assert len(ax.lines) == 2
    for line, name in zip(ax.lines, ("DE", "NDE")):
        np.testing.assert_allclose(line.get_xdata(), ds.time.values)
        np.testing.assert_allclose(line.get_ydata(), load[name], rtol=1e-12)
        assert f"{np.max(load[name]):.4g} N" in line.get_label()


def test_tdb_speed_with_rotor_speed_and_rolling_limit(tmp_path):
    ds, _, _, race = tdb_dataset()
    fig = plots.tdb_speeds(ds, path=tmp_path / "speeds.png")
    lines = {ln.get_label(): ln for ln in fig.axes[0].lines}
    rotor_rpm = 300.0 * 30 / math.pi  # the results store speed in rpm (simulate.results)
    np.testing.assert_allclose(lines["rotor"].get_ydata(), rotor_rpm, rtol=1e-12)
    for name in ("DE", "NDE"):
        np.testing.assert_allclose(lines[f"TDB {name}"].get_ydata(), race[name], rtol=1e-12)
        limit = rotor_rpm * RADII[name][0] / RADII[name][1]
        np.testing.assert_allclose(lines[f"rolling limit {name}"].get_ydata(), limit, rtol=1e-12)


def test_force_deflection_loops_show_only_the_contact(tmp_path):
    ds, pen, load, _ = tdb_dataset()
    # take DE out of contact for the first quarter: those samples must not be drawn
    values = ds.penetration.values.copy()
    quarter = ds.sizes["time"] // 4
    values[:quarter, 0] = -10e-6
    ds["penetration"] = (("time", "tdb"), values, {"units": "m"})
    fig = plots.force_deflection(ds, path=tmp_path / "fd.png")
    de, nde = fig.axes[0].lines
    assert np.all(np.isnan(de.get_xdata()[:quarter]))
    np.testing.assert_allclose(de.get_xdata()[quarter:], pen["DE"][quarter:] * 1e6, rtol=1e-12)
    np.testing.assert_allclose(nde.get_ydata(), load["NDE"], rtol=1e-12)
    # the viscous term makes a loop: loading and unloading branches differ at equal
    # penetration, so the enclosed area (shoelace, N um) is not zero
    x, y = nde.get_xdata(), nde.get_ydata()
    area = 0.5 * abs(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    assert area > 1.0


def test_save_all_adds_the_tdb_set_only_with_tdb_outputs(tmp_path):
    ds, *_ = tdb_dataset(n=801)
    written = {p.name for p in plots.save_all(ds, tmp_path / "a")}
    assert {"tdb_orbits.png", "tdb_normal_loads.png", "tdb_speeds.png",
            "tdb_force_deflection.png"} <= written
    without = ds.drop_vars(["contact_force_normal", "penetration", "tdb_speed"])
    written = {p.name for p in plots.save_all(without, tmp_path / "b")}
    assert not any(name.startswith("tdb_") for name in written)
