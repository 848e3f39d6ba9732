"""Smooth peak surrogates against their closed-form bounds, and the objective terms against
hand-computed series."""

import math

import casadi
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from onboard.design.optimise.objectives import (log_sum_exp, objective_samples, p_norm, smooth_min,
                                        true_value)
from onboard.design.optimise.problem import Objective

values = st.lists(st.floats(0.0, 500.0), min_size=1, max_size=60)


@settings(max_examples=60, deadline=None)
@given(values, st.floats(1.0, 200.0))
def test_log_sum_exp_bounds(v, k):
    """max v <= LSE <= max v + ln(N)/k (k = sharpness / scale); exact algebra, so only
    rounding (1e-9 relative) is allowed."""
    scale = 100.0
    lse = log_sum_exp(v, k, scale)
    top = max(v)
    assert lse >= top - 1e-9 * max(top, 1.0)
    assert lse <= top + math.log(len(v)) * scale / k + 1e-9 * max(top, 1.0)


@settings(max_examples=60, deadline=None)
@given(values, st.floats(1.0, 64.0))
def test_p_norm_bounds(v, p):
    """max v <= ||v||_p <= N^(1/p) max v for v >= 0."""
    norm = p_norm(v, p, 100.0)
    top = max(v)
    assert norm >= top * (1 - 1e-12)
    assert norm <= len(v) ** (1.0 / p) * top * (1 + 1e-12)


def test_surrogates_converge_to_the_peak():
    """On a sampled half sine (peak 150 N at one sample) both surrogates decrease towards
    the peak as the sharpness grows, the LSE within its ln(N)/k bound."""
    t = np.linspace(0.0, 1.0, 2001)
    v = 150.0 * np.sin(np.pi * t)
    gaps_lse = [log_sum_exp(v, k, 100.0) - 150.0 for k in (10, 100, 1000, 10000)]
    gaps_p = [p_norm(v, p, 100.0) - 150.0 for p in (4, 16, 64, 256)]
    assert all(a > b > 0 for a, b in zip(gaps_lse, gaps_lse[1:]))
    assert all(a > b > 0 for a, b in zip(gaps_p, gaps_p[1:]))
    assert gaps_lse[-1] < math.log(v.size) * 100.0 / 10000 and gaps_lse[-1] < 0.1
    assert gaps_p[-1] / 150.0 < 0.02


def test_symbolic_and_numeric_agree():
    """Same value from CasADi SX and numpy (the gradient path uses the SX form)."""
    v = np.array([3.0, 40.0, 41.0, 0.0, 12.5])
    x = casadi.SX.sym("x", 5)
    for numeric, symbolic in ((log_sum_exp(v, 30.0, 10.0), log_sum_exp(x, 30.0, 10.0)),
                              (p_norm(v, 8.0, 10.0), p_norm(x, 8.0, 10.0)),
                              (smooth_min(v, 30.0, 10.0), smooth_min(x, 30.0, 10.0))):
        value = float(casadi.Function("f", [x], [symbolic])(v))
        assert value == pytest.approx(numeric, rel=1e-12)
    assert smooth_min(v, 30.0, 10.0) <= 0.0


def test_objective_terms_by_hand():
    """Peak contact load, peak radial displacement (3-4-5 triangle) and RMS current."""
    coords = {"contact_force_normal": {"tdb": ["DE", "NDE"]},
              "displacement": {"station": ["sensor.DE", "tdb.DE"], "axis": ["x", "z"]},
              "control_current": {"action_line": ["a", "b"]}}
    series = {"coords": coords,
              "contact_force_normal": np.array([[0.0, 5.0], [80.0, 1.0], [20.0, 0.0]]),
              "displacement": np.array([[[0, 0], [3e-5, 4e-5]], [[0, 0], [0, 1e-5]],
                                        [[0, 0], [-6e-5, 0.0]]]),
              "control_current": np.array([[1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])}
    load = Objective("peak_contact_load", "c", "DE", 1.0, 100.0)
    disp = Objective("peak_displacement", "c", "tdb.DE", 1.0, 1e-4)
    effort = Objective("control_effort", "c", None, 1.0, 1.0)
    assert true_value(load, series) == 80.0
    assert true_value(disp, series) == pytest.approx(6e-5)
    assert objective_samples(disp, series)[0] == pytest.approx(5e-5)
    assert true_value(effort, series) == pytest.approx(1.0)
