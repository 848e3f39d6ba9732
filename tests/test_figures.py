"""The figures an engineer signs: resolution, units on the axes, legends clear of the data,
the range that shows what the title says. Checked on the matplotlib Figure objects the
functions return (structure, never pixels), built from synthetic inputs with known answers:

- Campbell: two isotropic gyroscopic oscillators (about 50 Hz and 4 kHz) whose 1X critical
  speeds are known; the default frequency axis must hold the critical speeds and stop well
  below 4 kHz.
- Run-up: a displacement A(Omega) cos(phi - theta(Omega)) over a speed ramp; the 1X fit must
  return A and theta.
- Lift-off: a 100 um transient decaying with 5 ms over that run-up, whose largest response
  (the resonance, 25 um) sets where the transient stops dominating: 5 ms ln(100/25) = 7 ms.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import math
import re

import numpy as np
import pytest

from onboard.cli import build_parser, main
from onboard.design import campbell as cb
from onboard.design import sensitivity as sn
from onboard.design import stability_map
from onboard.design.modal import REAL, modal_analysis
from onboard.simulate import plots
from onboard.simulate.results import build_dataset
from onboard.simulate.runup import is_run_up, run_up, synchronous_response

UNIT = re.compile(r"\(([^()]+)\)\s*$")   # "... (unit)" at the end of a label


def has_unit(label: str) -> bool:
    return bool(UNIT.search(label))


def written_dpi(path) -> float:
    """Resolution recorded in a PNG file (pHYs chunk), dots per inch."""
    from PIL import Image
    with Image.open(path) as image:
        return float(image.info["dpi"][0])


def right_of_axes(fig, ax) -> bool:
    """The axes' legend lies wholly right of or below the axes (not over the data)."""
    fig.canvas.draw()
    legend = ax.get_legend().get_window_extent()
    box = ax.get_window_extent()
    return legend.x0 >= box.x1 - 1 or legend.y1 <= box.y0 + 1


# ---- Campbell ------------------------------------------------------------------------------

F1, F2, GYRO = 50.0, 4000.0, 0.4


def gyroscopic_matrix(speed):
    """Two isotropic oscillators (x_k, z_k), k = 1, 2, at F1 and F2 (Hz), 1 % damping, with
    gyroscopic coupling GYRO * speed between x_k' and z_k' (the forward mode stiffens)."""
    n = 4
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    for k, f in enumerate((F1, F2)):
        w = 2 * math.pi * f
        ix, iz = 2 * k, 2 * k + 1
        a[n + ix, ix] = a[n + iz, iz] = -w * w
        a[n + ix, n + ix] = a[n + iz, n + iz] = -0.02 * w
        a[n + ix, n + iz] = -GYRO * speed
        a[n + iz, n + ix] = GYRO * speed
    return a


@pytest.fixture(scope="module")
def campbell_data():
    rows_x = np.zeros((2, 8))
    rows_z = np.zeros((2, 8))
    rows_x[0, 0] = rows_z[0, 1] = rows_x[1, 2] = rows_z[1, 3] = 1.0
    speeds = np.linspace(0, 6000, 41) * cb.RPM
    return cb.campbell(gyroscopic_matrix, speeds, rows_x, rows_z)


def test_campbell_default_band_holds_the_critical_speeds(campbell_data, tmp_path):
    data = campbell_data
    assert data.sizes["critical"] >= 2   # forward and backward crossings of 1X near 3000 rpm
    fig = cb.plot(data, tmp_path / "c.png")
    ax = fig.axes[0]
    top = ax.get_ylim()[1]
    critical_hz = data["critical_harmonic"].values * data["critical_speed"].values / (2 * np.pi)
    assert np.all(critical_hz < 0.9 * top) and top < 0.1 * F2
    assert written_dpi(tmp_path / "c.png") == pytest.approx(plots.DPI, abs=0.5)
    assert has_unit(ax.get_xlabel()) and has_unit(ax.get_ylabel())
    assert right_of_axes(fig, ax)
    texts = " ".join(t.get_text() for t in ax.texts)
    for rpm in data["critical_speed_rpm"].values:
        assert f"{rpm:.0f}" in texts   # every critical speed is labelled in rpm
    # forward solid and backward dashed, one line per mode in the band (the 4 kHz pair out)
    labels = [ln.get_label() for ln in ax.lines if ln.get_label().startswith("mode")]
    assert len(labels) == 2
    styles = {ln.get_label().split()[2]: ln.get_linestyle() for ln in ax.lines
              if ln.get_label().startswith("mode")}
    assert styles == {"forward": "-", "backward": "--"}


def test_campbell_all_modes_reaches_the_highest(campbell_data):
    fig = cb.plot(campbell_data, all_modes=True)
    assert fig.axes[0].get_ylim()[1] > F2
    assert len([ln for ln in fig.axes[0].lines if ln.get_label().startswith("mode")]) == 4


# ---- stability maps ------------------------------------------------------------------------

def floquet_like(values):
    import xarray as xr
    f, a = np.linspace(20, 300, 5), np.linspace(0, 60, 4)
    grid_f, grid_a = np.meshgrid(f, a, indexing="ij")
    data = xr.Dataset({"growth_rate": (("frequency", "amplitude"), values(grid_f, grid_a))},
                      coords={"frequency": f, "amplitude": a},
                      attrs={"kind": "base_rotation", "axis": "omega_y", "speed_rad_s": 100.0,
                             "model": "m.toml"})
    return stability_map.describe(data)


def test_stable_map_is_centred_on_zero_and_says_so(tmp_path):
    data = floquet_like(lambda f, a: -30.0 + 1e-4 * f * a)   # spread 0.0017 1/s
    fig = stability_map.plot(data, tmp_path / "map.png")
    ax = fig.axes[0]
    mesh = ax.collections[0]
    low, high = mesh.norm.vmin, mesh.norm.vmax
    assert low == -high and mesh.get_cmap().name == "RdBu_r"
    assert any("no instability in this map" in t.get_text() for t in ax.texts)
    assert ax.get_xlabel() == "base-rotation frequency f (Hz)"
    assert has_unit(ax.get_ylabel()) and "1/s" in fig.axes[1].get_ylabel()
    assert written_dpi(tmp_path / "map.png") == pytest.approx(plots.DPI, abs=0.5)


def test_map_with_an_instability_draws_the_boundary_without_the_note():
    data = floquet_like(lambda f, a: a - 30.0)
    fig = stability_map.plot(data)
    ax = fig.axes[0]
    assert not any("no instability" in t.get_text() for t in ax.texts)
    assert any("boundary" in t.get_text() for t in ax.get_legend().get_texts())


# ---- sensitivity ---------------------------------------------------------------------------

def test_sensitivity_figure_has_title_units_and_line_names(tmp_path):
    f = np.geomspace(1, 2000, 200)
    stiffness = sn.equivalent_stiffness_damping(f, lambda s: 8000 + 5 * s, -100.0, 2e5)
    stiffness = stiffness.assign_coords(line="DE.v")
    s_of = lambda s: np.stack([1 / (1 + 300 / (s + 50)), 1 / (1 + 200 / (s + 40))], axis=1)
    report = sn.sensitivity_report(f, s_of, names=["DE.v", "DE.w"])
    fig = sn.plot(stiffness, report, tmp_path / "s.png", title="AMB robustness: test")
    assert fig._suptitle.get_text() == "AMB robustness: test"
    assert "DE.v" in fig.axes[0].get_title()
    for ax in fig.axes:
        assert has_unit(ax.get_ylabel())
    assert has_unit(fig.axes[-1].get_xlabel())
    legend = [t.get_text() for t in fig.axes[-1].get_legend().get_texts()]
    assert legend[0].startswith("DE.v:") and legend[1].startswith("DE.w:")
    assert written_dpi(tmp_path / "s.png") == pytest.approx(plots.DPI, abs=0.5)


# ---- simulation figures --------------------------------------------------------------------

LAYOUT = [{"name": "displacement", "dims": ("station", "axis"),
           "coords": {"station": ["sensor.DE", "amb.DE"], "axis": ["x", "z"]}, "unit": "m"},
          {"name": "speed", "dims": (), "coords": {}, "unit": "rad/s"},
          {"name": "spin_angle", "dims": (), "coords": {}, "unit": "rad"},
          {"name": "gravity", "dims": (), "coords": {}, "unit": "m/s^2"}]


def amplitude_of(speed):      # m, a resonance at 2000 rpm (209 rad/s)
    return 5e-6 / np.sqrt((1 - (speed / 209.4) ** 2) ** 2 + (0.2 * speed / 209.4) ** 2)


def lag_of(speed):            # rad
    return np.arctan2(0.2 * speed / 209.4, 1 - (speed / 209.4) ** 2)


def run_up_dataset(transient=0.0):
    t = np.linspace(0, 4.0, 40001)
    speed = 100 * t                        # rad/s: 0 -> 3820 rpm
    phi = 50 * t ** 2
    amp, lag = amplitude_of(speed), lag_of(speed)
    x = amp * np.cos(phi - lag)
    z = amp * np.sin(phi - lag)
    z = z - transient * np.exp(-t / 5e-3)  # a lift-off from transient below the centre
    y = np.column_stack([x, z, x, z, speed, phi, np.full_like(t, -9.81)])
    return build_dataset(t, y, LAYOUT)


def test_synchronous_response_recovers_amplitude_and_phase():
    data = run_up_dataset()
    assert is_run_up(data)
    r = synchronous_response(data, "sensor.DE", "x", start=0.0)
    speed = r["speed"] * math.pi / 30
    inside = speed > 20    # windows of 2 revolutions at the lowest speeds average a change
    np.testing.assert_allclose(r["amplitude"][inside], amplitude_of(speed[inside]), rtol=2e-2)
    np.testing.assert_allclose(np.radians(r["phase"][inside]), lag_of(speed[inside]), atol=2e-2)
    fig = run_up(data, start=0.0)
    amplitude_axes, phase_axes, polar_axes = fig.axes
    assert all(has_unit(ax.get_ylabel()) for ax in fig.axes)
    assert has_unit(phase_axes.get_xlabel()) and has_unit(polar_axes.get_xlabel())
    peak = max(r["amplitude"])
    assert peak == pytest.approx(float(np.max(amplitude_of(speed))), rel=3e-2)


def test_time_traces_start_after_the_lift_off_unless_asked():
    data = run_up_dataset(transient=100e-6)
    end = plots.lift_off_end(data)
    assert 0.006 < end < 0.009   # 100 um exp(-t / 5 ms) below the 25 um resonance: 7 ms
    fig = plots.time_traces(data)
    first = min(float(ln.get_xdata()[0]) for ax in fig.axes for ln in ax.lines)
    assert first == pytest.approx(end, abs=1e-3)
    assert "gravity" in fig._suptitle.get_text()   # constant: listed, not drawn
    assert all("gravity" not in ax.get_ylabel() for ax in fig.axes)
    whole = plots.time_traces(data, start=0.0)
    assert min(float(ln.get_xdata()[0]) for ax in whole.axes for ln in ax.lines) == 0.0
    assert plots.lift_off_end(run_up_dataset()) == 0.0


def test_orbit_draws_the_clearance_on_top_and_save_all_writes_the_run_up(tmp_path):
    data = run_up_dataset()
    fig = plots.orbit(data, "sensor.DE", clearance=40e-6, centre=(5e-6, 10e-6))
    ax = fig.axes[0]
    circle = [ln for ln in ax.lines if ln.get_label() == "clearance"][0]
    orbit = [ln for ln in ax.lines if ln.get_label() == "orbit"][0]
    assert circle.get_zorder() > orbit.get_zorder()
    np.testing.assert_allclose(np.hypot(circle.get_xdata() - 5, circle.get_ydata() - 10), 40)
    fig.canvas.draw()
    assert ax.get_xlim()[0] <= 5 - 40 and ax.get_xlim()[1] >= 5 + 40
    written = plots.save_all(data, tmp_path)
    assert tmp_path / "run_up.png" in written
    assert all(written_dpi(path) == pytest.approx(plots.DPI, abs=0.5) for path in written)


# ---- modes and the command line --------------------------------------------------------------

def test_real_poles_are_labelled_real():
    a = np.array([[-5.0, 0.0], [0.0, -7.0]])   # two real poles, motion along x and z
    modes = modal_analysis(a, np.array([[1.0, 0.0]]), np.array([[0.0, 1.0]]))
    assert modes.whirl == [REAL, REAL] and np.all(modes.overdamped)


def test_onboard_alone_prints_the_help_and_exits_0():
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main([]) == 0
    assert "COMMAND" in out.getvalue()


def test_every_option_has_a_help_text():
    parser = build_parser()
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    missing = [(name, action.dest) for name, sub in commands.choices.items()
               for action in sub._actions if not action.help and action.dest != "help"]
    assert missing == []
