"""simulate.plots: figures are produced and show what they claim (checked on their data)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from onboard.simulate import plots
from onboard.simulate.results import build_dataset

LAYOUT = [
    {"name": "displacement", "dims": ("station", "axis"),
     "coords": {"station": ["DE", "NDE"], "axis": ["x", "z"]}, "unit": "m"},
    {"name": "control_current", "dims": ("action_line",),
     "coords": {"action_line": ["DE.v", "DE.w"]}, "unit": "A"},
]


def circular_orbit_dataset(frequency=120.0, radius=50e-6, n=4001, duration=0.2):
    t = np.linspace(0, duration, n)
    w = 2 * math.pi * frequency
    x, z = radius * np.cos(w * t), radius * np.sin(w * t)
    y = np.column_stack([x, z, 0.5 * x, 0.5 * z, 1e3 * x, 1e3 * z])
    return build_dataset(t, y, LAYOUT)


def test_time_traces_and_orbit(tmp_path):
    ds = circular_orbit_dataset()
    fig = plots.time_traces(ds, path=tmp_path / "traces.png")
    assert len(fig.axes) >= 2 and (tmp_path / "traces.png").stat().st_size > 1000
    # displacement is drawn in um: the plotted maximum is the radius in um
    line = fig.axes[0].lines[0]
    assert max(line.get_ydata()) == pytest.approx(50.0, rel=1e-3)
    fig = plots.orbit(ds, "DE", clearance=100e-6, path=tmp_path / "orbit.png")
    ax = fig.axes[0]
    circle = [ln for ln in ax.lines if ln.get_label() == "clearance"][0]
    radius = np.hypot(circle.get_xdata(), circle.get_ydata())
    np.testing.assert_allclose(radius, 100.0, rtol=1e-12)
    trace = ax.lines[0]
    np.testing.assert_allclose(np.hypot(trace.get_xdata(), trace.get_ydata()), 50.0, rtol=1e-9)


def test_spectrogram_ridge_at_the_signal_frequency(tmp_path):
    """A 120 Hz orbit: the spectrogram maximum lies within one frequency bin of 120 Hz."""
    ds = circular_orbit_dataset(frequency=120.0)
    fig = plots.spectrogram(ds, "displacement", {"station": "DE", "axis": "z"},
                            path=tmp_path / "spec.png", window_duration=0.05)
    frequencies, _, level = fig.spectrum
    peak = frequencies[int(np.argmax(level.mean(axis=1)))]
    df = frequencies[1] - frequencies[0]
    assert abs(peak - 120.0) <= df


def _independent_deviation(i_c, x, *, mu0, area, turns, gap, mu_r, length, alpha, bias):
    """Eq. 2.17 and 2.18-2.20 written out here, independently of codegen.amb."""
    l0 = length / mu_r + 2 * gap
    c = 4 * math.cos(alpha) * mu0 * area * turns ** 2
    f_nl = c * ((bias - i_c) ** 2 / (l0 - 2 * x * math.cos(alpha)) ** 2
                - (bias + i_c) ** 2 / (l0 + 2 * x * math.cos(alpha)) ** 2)
    k_i = -16 * math.cos(alpha) * mu0 * area * turns ** 2 / l0 ** 2 * bias
    k_x = 32 * math.cos(alpha) ** 2 * mu0 * area * turns ** 2 / l0 ** 3 * bias ** 2
    return (k_i * i_c + k_x * x - f_nl) / f_nl


def test_linearity_map_counts_the_trajectory_outside_the_10_percent_zone(tmp_path):
    from onboard.codegen.model.schema import Electromagnet

    data = dict(mu0=4e-7 * math.pi, area=233e-6, turns=138, gap=0.432e-3, mu_r=5000,
                length=0.114, alpha=math.pi / 8, bias=1.0)  # seed Table 4.2
    magnet = Electromagnet(pole_angle=data["alpha"], pole_area=data["area"], turns=data["turns"],
                           air_gap=data["gap"], relative_permeability=data["mu_r"],
                           iron_path_length=data["length"], vacuum_permeability=data["mu0"])
    rng = np.random.default_rng(0)
    x = rng.uniform(-0.3e-3, 0.3e-3, 400)
    i_c = rng.uniform(-0.9, 0.9, 400)
    fig = plots.linearity_map(magnet, 1.0, x, i_c, path=tmp_path / "lin.png")
    expected = np.mean(np.abs(_independent_deviation(i_c, x, **data)) > 0.10)
    assert 0.05 < expected < 0.95  # the sample straddles the limit, so the check can fail
    assert fig.outside_fraction == pytest.approx(expected, abs=1e-12)
    assert (tmp_path / "lin.png").stat().st_size > 1000


def test_save_all_writes_the_standard_set(tmp_path):
    ds = circular_orbit_dataset(n=801)
    written = plots.save_all(ds, tmp_path / "plots", clearances={"DE": 100e-6})
    names = sorted(p.name for p in written)
    assert names == ["orbit_DE.png", "orbit_NDE.png", "spectrogram_DE_z.png", "time_traces.png"]
    assert all(p.stat().st_size > 1000 for p in written)
