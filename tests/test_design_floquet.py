"""Floquet machinery against the Mathieu equation and the damped parametric oscillator.

Oracles (perturbation theory, e.g. Nayfeh & Mook, Nonlinear Oscillations, ch. 5):
- x'' + (delta + eps cos t) x = 0: the first instability tongue is bounded by
  delta = 1/4 +- eps/2 - eps^2/8 + O(eps^3).
- x'' + c x' + (delta + eps cos t) x = 0 at delta = 1/4: unstable for eps > c (first order),
  i.e. for x'' + 2 zeta w0 x' + w0^2 (1 + a sin(2 pi f t)) x = 0 at 2 pi f = 2 w0 (time scaled
  by 2 pi f: c = zeta, eps = a / 4), unstable for a > 4 zeta.
"""

import casadi
import numpy as np
import pytest
from scipy.optimize import brentq

from onboard.errors import InputError
from onboard.design import floquet

T = casadi.SX.sym("t")


def mathieu():
    p = casadi.SX.sym("p", 2)  # delta, eps
    a = casadi.vertcat(casadi.horzcat(0, 1), casadi.horzcat(-(p[0] + p[1] * casadi.cos(T)), 0))
    return casadi.Function("mathieu", [T, p], [a])


def pumped_oscillator():
    p = casadi.SX.sym("p", 4)  # base frequency f (Hz), amplitude a, w0 (rad/s), zeta
    w0, zeta = p[2], p[3]
    stiffness = w0**2 * (1 + p[1] * casadi.sin(2 * np.pi * p[0] * T))
    a = casadi.vertcat(casadi.horzcat(0, 1), casadi.horzcat(-stiffness, -2 * zeta * w0))
    return casadi.Function("pumped", [T, p], [a])


def test_monodromy_of_a_constant_system_is_the_matrix_exponential():
    # A constant: Phi(T) = expm(A T). RK4 with h|lambda| = 0.1 has a global error of about
    # T h^4 |lambda|^5 / 120 = 2e-5 (relative): tolerance 1e-4 against expm. Exactly, RK4
    # applied to a constant A is the power R(hA)^N of its stability polynomial
    # R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24: tolerance 1e-12 (round-off).
    from scipy.linalg import expm
    p = casadi.SX.sym("p", 1)
    a_const = np.array([[0.0, 1.0], [-4.0, -0.3]])
    f = casadi.Function("const", [T, p], [casadi.DM(a_const) * (1 + 0 * p[0])])
    m = floquet.Monodromy(f, steps=256)
    phi = m(12.8, [0.0])
    np.testing.assert_allclose(phi, expm(a_const * 12.8), rtol=1e-4, atol=1e-4 * 0.14)
    z = a_const * 12.8 / 256
    r = np.eye(2) + z + z @ z / 2 + z @ z @ z / 6 + z @ z @ z @ z / 24
    np.testing.assert_allclose(phi, np.linalg.matrix_power(r, 256), rtol=1e-12, atol=1e-14)
    # Liouville: det Phi(T) = exp(trace(A) T) for a periodic A too
    mm = floquet.Monodromy(mathieu(), steps=256)
    assert np.linalg.det(mm(2 * np.pi, [0.3, 0.2])) == pytest.approx(1.0, abs=1e-9)


def test_mathieu_first_tongue_boundaries():
    m = floquet.Monodromy(mathieu(), steps=400)
    eps = 0.1
    unstable = lambda delta: m.largest_multiplier(2 * np.pi, [delta, eps]) - 1.0 - 1e-6
    assert unstable(0.25) > 0 and unstable(0.15) < 0 and unstable(0.35) < 0
    lower = brentq(unstable, 0.15, 0.25, xtol=1e-9)
    upper = brentq(unstable, 0.25, 0.35, xtol=1e-9)
    # the required check: first-order boundaries 1/4 -+ eps/2 within 2 %
    assert lower == pytest.approx(0.25 - eps / 2, rel=0.02)
    assert upper == pytest.approx(0.25 + eps / 2, rel=0.02)
    # sharper: second order, the O(eps^3) remainder is ~eps^3/32 = 3e-5 (0.02 % of 0.2)
    assert lower == pytest.approx(0.25 - eps / 2 - eps**2 / 8, rel=1e-3)
    assert upper == pytest.approx(0.25 + eps / 2 - eps**2 / 8, rel=1e-3)
    # the multipliers of a Hamiltonian system come in pairs mu, 1/mu
    mu = m.multipliers(2 * np.pi, [0.25, eps])
    assert mu[0] * mu[1] == pytest.approx(1.0, abs=1e-8)


def test_damped_parametric_threshold_and_base_frequency_amplitude_map(tmp_path):
    w0, zeta = 2 * np.pi * 10.0, 0.01
    m = floquet.Monodromy(pumped_oscillator(), max_rate=w0, courant=0.25)
    # threshold amplitude at f = 2 f0: a = 4 zeta (first order in zeta)
    g = lambda a: m.largest_multiplier(1 / 20.0, [20.0, a, w0, zeta]) - 1.0
    threshold = brentq(g, 0.5 * 4 * zeta, 1.5 * 4 * zeta, xtol=1e-10)
    assert threshold == pytest.approx(4 * zeta, rel=0.01)  # O(zeta) correction: 1 %
    # a 3 x 2 map: unstable only inside the principal tongue
    data = floquet.base_rotation_map(m, [15.0, 20.0, 25.0], [0.02, 0.06], [0, 0, w0, zeta],
                                     frequency_index=0, amplitude_index=1, scheduler="serial",
                                     progress=False, output=tmp_path / "map.nc")
    expected = np.array([[False, False], [False, True], [False, False]])
    np.testing.assert_array_equal(data["unstable"].values, expected)
    # at a = 0.02 (below threshold) the damping wins: |mu| < 1 everywhere, and with no pump
    # the multipliers are exp(-zeta w0 T) exactly: check the a -> 0 limit
    free = m.largest_multiplier(1 / 15.0, [15.0, 0.0, w0, zeta])
    assert free == pytest.approx(np.exp(-zeta * w0 / 15.0), rel=1e-6)
    # same map on two local processes (the Monodromy pickles through CasADi serialisation)
    parallel = floquet.base_rotation_map(m, [15.0, 20.0, 25.0], [0.02, 0.06], [0, 0, w0, zeta],
                                         frequency_index=0, amplitude_index=1, workers=2,
                                         progress=False)
    np.testing.assert_allclose(parallel["largest_multiplier"], data["largest_multiplier"],
                               rtol=1e-12)
    path = tmp_path / "map.png"
    floquet.plot_map(data, path=path)
    assert path.stat().st_size > 5_000


def test_spectral_abscissa_map_of_an_amb_pd_loop():
    # m x'' = k_x x + k_i (K_P x + K_D x'): poles of m s^2 - k_i K_D s - (k_x + k_i K_P)
    mass, ki, kx = 3.25, -104.8, 2.18e5
    p = casadi.SX.sym("p", 2)
    a = casadi.vertcat(casadi.horzcat(0, 1),
                       casadi.horzcat((kx + ki * p[0]) / mass, ki * p[1] / mass))
    f = casadi.Function("closed_loop", [p], [a])
    kp = np.linspace(1000.0, 8000.0, 6)
    kd = np.linspace(-1.0, 6.0, 5)
    data = floquet.spectral_abscissa_map(f, {"proportional_gain": kp, "derivative_gain": kd},
                                         [0.0, 0.0], {"proportional_gain": 0, "derivative_gain": 1},
                                         scheduler="serial", progress=False)
    for i, gp in enumerate(kp):
        for j, gd in enumerate(kd):
            roots = np.roots([mass, -ki * gd, -(kx + ki * gp)])
            assert data["spectral_abscissa"].values[i, j] == pytest.approx(
                np.max(roots.real), rel=1e-9, abs=1e-9)
    # stable iff K_D > 0 and -k_i K_P > k_x
    stable = (kd[None, :] > 0) & (-ki * kp[:, None] > kx)
    np.testing.assert_array_equal(data["stable"].values, stable)


def test_numpy_backend_equals_the_compiled_casadi_period_map():
    # same RK4 recurrence, two implementations: round-off only (1e-12)
    a = floquet.Monodromy(mathieu(), steps=300)
    b = floquet.Monodromy(mathieu(), steps=300, backend="numpy")
    np.testing.assert_allclose(b(2 * np.pi, [0.27, 0.3]), a(2 * np.pi, [0.27, 0.3]),
                               rtol=1e-12, atol=1e-12)


def test_magnus_integrator_recovers_the_tongue_and_has_no_numerical_damping():
    # fourth-order Magnus, 64 steps per period: the same second-order boundaries (0.1 %)
    m = floquet.Monodromy(mathieu(), steps=64, method="magnus4")
    eps = 0.1
    unstable = lambda delta: m.largest_multiplier(2 * np.pi, [delta, eps]) - 1.0 - 1e-6
    assert brentq(unstable, 0.15, 0.25, xtol=1e-9) == pytest.approx(0.25 - eps / 2 - eps**2 / 8,
                                                                    rel=1e-3)
    assert brentq(unstable, 0.25, 0.35, xtol=1e-9) == pytest.approx(0.25 + eps / 2 - eps**2 / 8,
                                                                    rel=1e-3)
    # a constant, lightly damped fast oscillator over a long period with few steps:
    # exact (expm), whereas RK4 at h w = 0.7 loses ~(h w)^6/144 per step
    w, zeta, period = 2 * np.pi * 1000.0, 1e-4, 0.05
    p = casadi.SX.sym("p", 1)
    a = casadi.vertcat(casadi.horzcat(0, 1), casadi.horzcat(-w**2 * (1 + 0 * p[0]), -2 * zeta * w))
    f = casadi.Function("fast", [T, p], [a])
    exact = np.exp(-zeta * w * period)
    magnus = floquet.Monodromy(f, steps=8, method="magnus4").largest_multiplier(period, [0.0])
    assert magnus == pytest.approx(exact, rel=1e-9)
    rk4 = floquet.Monodromy(f, steps=450).largest_multiplier(period, [0.0])
    assert rk4 < exact * 0.9    # the RK4 numerical damping this method avoids


def test_bad_input():
    with pytest.raises(InputError):
        floquet.Monodromy(np.eye(2))
    m = floquet.Monodromy(mathieu(), steps=16)
    with pytest.raises(InputError):
        m(-1.0, [0.2, 0.1])
    with pytest.raises(InputError):
        m(1.0, [0.2])
