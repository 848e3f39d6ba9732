"""Exact derivatives of the linear constraints (design.optimise.linear_gradient) against
central differences of the same functions: the soft-min damping ratio, the smooth spectral
abscissa and the LSE zone-A peak on the academic rig, with a variable that moves the
equilibrium (a bias current); repeated eigenvalues (the rig at standstill, and a synthetic
matrix with an exactly double pair) through their cluster mean."""

import numpy as np
import pytest
from tune_problems import objective, rig_problem, shock_case, variable

from onboard.design.optimise.evaluate import Evaluator
from onboard.design.optimise.global_search import baseline_values
from onboard.design.optimise.linear_gradient import (LinearGradient, ModalDerivatives,
                                                     eigen_clusters)
from onboard.design.optimise.problem import load_problem

VARIABLES = (
    variable("controllers.augmented_pid.proportional_gain", "1350 A/m", "2700 A/m", "log"),
    variable("controllers.augmented_pid.derivative_gain", "1.05 A s/m", "2.63 A s/m", "log"),
    variable("controllers.augmented_pid.filters.0.zero_frequency", "13.5 Hz", "30.3 Hz", "log"),
    variable("ambs.DE.bias_current", "0.8 A", "1.2 A"))


def _problem(tmp_path_factory, speeds: str, points: int):
    text = rig_problem(*VARIABLES, shock_case(), objective("peak_contact_load", "100 N", tdb="DE"),
                       f"""[constraints]
speeds = {speeds}
speed_points = {points}
min_damping_ratio = 0.001
max_sensitivity = 2.9
""")
    path = tmp_path_factory.mktemp("linear_gradient") / "problem.toml"
    path.write_text(text)
    problem = load_problem(path)
    evaluator = Evaluator(problem)
    return problem, LinearGradient(evaluator), np.array(problem.unit(baseline_values(problem)))


@pytest.fixture(scope="module")
def speed_grid(tmp_path_factory):
    return _problem(tmp_path_factory, '["0 rpm", "9500 rpm"]', 3)


@pytest.fixture(scope="module")
def standstill(tmp_path_factory):
    return _problem(tmp_path_factory, '["0 rpm", "0 rpm"]', 1)


def _values(linear, point) -> dict:
    r = linear(point)
    return dict(r["g"], spectral_abscissa=r["details"]["spectral_abscissa_smooth"])


def _check(linear, z, *, h=1e-4, tolerance=1e-5):
    """Each gradient against central differences with h = 1e-4 in the unit cube: truncation
    ~ h^2 times the third derivative and the rounding of the eigen-solver (cond(V) ~ 1e6
    times 1e-16, over h) are both ~1e-8 relative here (measured: 4e-8 of the largest
    component at h = 1e-4; 4e-5 per component at h = 1e-6, where rounding dominates);
    1e-5 relative to the largest component leaves room for both."""
    exact = linear(z)
    assert set(exact["g"]) == {"min_damping_ratio", "sensitivity_peak"}
    gradients = dict(exact["dg"], spectral_abscissa=exact["details"]["spectral_abscissa_gradient"])
    plus = [_values(linear, z + h * e) for e in np.eye(z.size)]
    minus = [_values(linear, z - h * e) for e in np.eye(z.size)]
    for name, gradient in gradients.items():
        fd = np.array([(p[name] - m[name]) / (2 * h) for p, m in zip(plus, minus)])
        assert np.max(np.abs(fd - gradient)) < tolerance * np.max(np.abs(fd)), name
    return exact


def test_linear_constraint_gradients_against_central_differences(speed_grid):
    problem, linear, z = speed_grid
    exact = _check(linear, z)
    # the soft min is conservative (<= the least damping ratio); the |S| LSE is >= the
    # maximum over its own points and within ln(N)/k of the Evaluator's refined peak (N =
    # (1200 + 5 per mode) frequencies x 4 lines x 3 speeds), on either side: the refined
    # peak of a lightly damped mode may lie between the LSE's points (measured at the
    # baseline on 5 speeds: 2.877 against 2.886)
    hard, details = linear.evaluator.linear_constraints(problem.physical(z))
    assert exact["g"]["min_damping_ratio"] >= hard["min_damping_ratio"] - 1e-12
    smooth = exact["details"]["sensitivity_peak_smooth"]
    assert smooth >= exact["details"]["sensitivity_peak_grid"]
    bound = np.log(1400 * 4 * 3) / linear.sensitivity_sharpness
    assert abs(smooth - details["sensitivity_peak"]) < bound


def test_the_moving_equilibrium_matters_for_a_bias_current_only(speed_grid):
    """dx_eq / dz (implicit function theorem) is zero for the controller gains (the currents
    that hold the rotor up do not depend on them) and not for the DE bias current: leaving
    it out changes the bias component of the zone-A gradient by 2.8e-4 relative and of the
    damping one by 4.6e-4 (measured), above the 1e-5 agreement with central differences."""
    _, linear, z = speed_grid
    full, frozen = linear(z), linear(z, equilibrium=False)
    for name in full["g"]:
        assert np.allclose(full["dg"][name][:3], frozen["dg"][name][:3], rtol=1e-12, atol=0)
    change = abs(full["dg"]["sensitivity_peak"][3] - frozen["dg"]["sensitivity_peak"][3])
    assert change > 1e-4 * abs(full["dg"]["sensitivity_peak"][3])


def test_standstill_repeated_pairs_through_their_cluster_mean(standstill):
    """At 0 rpm the rig's x/z modes are pairs split by ~1e-9 relative: each pair is one
    cluster, and the derivatives of the cluster means pass the same central-difference check."""
    _, linear, z = standstill
    lins = linear.evaluator.linearisations(linear.evaluator.problem.physical(z))
    lam = np.linalg.eigvals(lins[0].state_matrix)
    clusters = eigen_clusters(lam)
    assert sum(len(c) == 2 for c in clusters) >= 10       # the x/z pairs are double
    _check(linear, z)


def test_cluster_mean_of_an_exactly_double_pair():
    """A = T diag(B, B, C) T^-1 has each eigenvalue of B exactly twice; along a random dA the
    single eigenvalues of the pair are not differentiable, their mean is: its derivative
    (mean of the diagonal of V^-1 dA V over the cluster) equals the central difference of
    the mean of the pair's eigenvalues of A + h dA (h = 1e-6; a double eigenvalue splits as
    sqrt(h) but the mean moves as h, so the difference quotient converges; tolerance 1e-6
    relative: rounding 1e-16 |lambda| cond(T)^2 / h)."""
    rng = np.random.default_rng(3)
    b = np.array([[0.0, 1.0], [-400.0, -2.0]])
    c = np.array([[-5.0, 0.0], [0.0, -30.0]])
    block = np.zeros((6, 6))
    block[:2, :2] = block[2:4, 2:4] = b
    block[4:, 4:] = c
    t = np.eye(6) + 0.3 * rng.standard_normal((6, 6))
    a = t @ block @ np.linalg.inv(t)
    da = rng.standard_normal((6, 6))
    modal = ModalDerivatives(a, da[None])
    double = [k for k, cl in enumerate(modal.clusters) if len(cl) == 2]
    assert len(double) == 2

    def mean_near(matrix, target):
        lam = np.linalg.eigvals(matrix)
        return np.sort_complex(lam[np.argsort(np.abs(lam - target))[:2]]).mean()

    h = 1e-6
    for k in double:
        mu = modal.means[k]
        fd = (mean_near(a + h * da, mu) - mean_near(a - h * da, mu)) / (2 * h)
        assert modal.mean_derivatives[k, 0] == pytest.approx(fd, rel=1e-6)
