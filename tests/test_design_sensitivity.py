"""AMB robustness tools against closed forms of a rigid rotor on one linear AMB line (1 DOF).

Plant: m x'' = k_x x + k_i i (seed eq. 2.18, f = k_i i_c + k_x x), seed rig values k_i =
-104.8 N/A and k_x = 2.18e5 N/m (academic_rig.md), m = 3.25 kg (half the 6.5 kg rotor).
Controller i = C(s) x (A/m). With C = K_P + K_D s the closed loop is
m s^2 - k_i K_D s - (k_x + k_i K_P) = 0.
"""

import control
import numpy as np
import pytest

from onboard.errors import InputError
from onboard.design import sensitivity as sn

MASS = 3.25
CURRENT_STIFFNESS = -104.8      # N/A
POSITION_STIFFNESS = 2.18e5     # N/m
NET_STIFFNESS = 3.0e5           # N/m wanted: -k_i K_P - k_x
KP = (NET_STIFFNESS + POSITION_STIFFNESS) / -CURRENT_STIFFNESS   # A/m
DAMPING = 2 * 0.2 * MASS * np.sqrt(NET_STIFFNESS / MASS)        # N s/m, zeta = 0.2
KD = DAMPING / -CURRENT_STIFFNESS                                # A s/m
TAU = 1.0 / (2 * np.pi * 800.0)      # derivative filter, s
AMPLIFIER_CORNER = 2 * np.pi * 2000  # rad/s, seed Table 2.1 "low pass 0 - 2 kHz"

PLANT_A = np.array([[0.0, 1.0], [POSITION_STIFFNESS / MASS, 0.0]])
PLANT_B = np.array([[0.0], [CURRENT_STIFFNESS / MASS]])


def plant(s):
    return CURRENT_STIFFNESS / (MASS * s**2 - POSITION_STIFFNESS)


def filtered_pd(s):
    return KP + KD * s / (1 + TAU * s)


def amplifier(s):
    return 1.0 / (1.0 + s / AMPLIFIER_CORNER)


def test_pd_closed_loop_poles_equal_the_quadratic_formula():
    # measured outputs (x, x'), controller a static gain [K_P, K_D]
    a, b, c = sn.close_loop(PLANT_A, PLANT_B, np.eye(2), None, None, None, [[KP, KD]])
    poles = np.sort_complex(np.linalg.eigvals(a))
    p, q = CURRENT_STIFFNESS * KD, POSITION_STIFFNESS + CURRENT_STIFFNESS * KP
    # m s^2 - p s - q = 0
    root = np.sqrt(complex(p**2 + 4 * MASS * q))
    expected = np.sort_complex(np.array([(p + root) / (2 * MASS), (p - root) / (2 * MASS)]))
    np.testing.assert_allclose(poles, expected, rtol=1e-10)  # 2x2 eig: round-off only
    # the chosen gains give zeta = 0.2 and the wanted net stiffness
    assert -poles[0].real / abs(poles[0]) == pytest.approx(0.2, rel=1e-10)
    assert abs(poles[0])**2 * MASS == pytest.approx(NET_STIFFNESS, rel=1e-10)


def test_filtered_pd_with_amplifier_poles_equal_the_characteristic_polynomial():
    # C = K_P + K_D s / (1 + tau s) = (K_P + K_D/tau) - (K_D/tau) / (1 + tau s)
    controller = (-1 / TAU, 1 / TAU, -KD / TAU, KP + KD / TAU)
    amp = (np.array([[-AMPLIFIER_CORNER]]), np.array([[AMPLIFIER_CORNER]]), np.array([[1.0]]))
    a, b, c = sn.close_loop(PLANT_A, PLANT_B, [[1.0, 0.0]], *controller, amplifier=amp)
    poles = np.sort_complex(np.linalg.eigvals(a))
    # (m s^2 - k_x)(1 + tau s)(1 + s/wa) - k_i (K_P (1 + tau s) + K_D s) = 0, by hand:
    p1 = np.polymul(np.polymul([MASS, 0, -POSITION_STIFFNESS], [TAU, 1]),
                    [1 / AMPLIFIER_CORNER, 1])
    p2 = CURRENT_STIFFNESS * np.array([KP * TAU + KD, KP])
    expected = np.sort_complex(np.roots(np.polysub(p1, p2)))
    np.testing.assert_allclose(poles, expected, rtol=1e-8)  # quartic roots: ~1e-12
    assert np.all(poles.real < 0)
    # state-space sensitivity (loop broken at the controller input) equals 1/(1 - G A C)
    s = 2j * np.pi * np.geomspace(1, 5000, 300)
    ss = sn.sensitivity_closed_loop(s, a, b[:, 0], c[0])
    tf = sn.sensitivity_siso(s, lambda s: plant(s) * amplifier(s), filtered_pd)
    np.testing.assert_allclose(ss, tf, rtol=1e-9)
    # two identical decoupled lines: the MIMO largest singular value is the SISO |S|
    n = a.shape[0]
    a2 = np.block([[a, np.zeros((n, n))], [np.zeros((n, n)), a]])
    b2 = np.block([[b, np.zeros((n, 1))], [np.zeros((n, 1)), b]])
    c2 = np.block([[c, np.zeros((1, n))], [np.zeros((1, n)), c]])
    np.testing.assert_allclose(sn.sensitivity_mimo(s, a2, b2, c2), np.abs(tf), rtol=1e-9)


def test_sensitivity_peak_equals_the_closed_form_for_pd():
    # |S|^2 = (m y + k_x)^2 / ((K - m y)^2 + D^2 y), y = w^2, K = -k_i K_P - k_x, D = -k_i K_D.
    # d/dy = 0 gives y* = (2 m K (K + k_x) - k_x D^2) / (m (2 m (K + k_x) - D^2)).
    K, D, kx, m = NET_STIFFNESS, DAMPING, POSITION_STIFFNESS, MASS
    y = (2 * m * K * (K + kx) - kx * D**2) / (m * (2 * m * (K + kx) - D**2))
    assert y > 0
    expected_peak = np.sqrt((m * y + kx)**2 / ((K - m * y)**2 + D**2 * y))
    pd = lambda s: KP + KD * s
    got, at = sn.peak(lambda f: np.abs(sn.sensitivity_siso(2j * np.pi * f, plant, pd)),
                      1.0, 1000.0)
    assert got == pytest.approx(expected_peak, rel=1e-8)   # bounded refinement to 1e-10 in log f
    assert at == pytest.approx(np.sqrt(y) / (2 * np.pi), rel=1e-3)  # flat maximum: f is loose
    # the same through python-control objects
    pd_tf = control.tf([KD, KP], [1])
    plant_tf = control.tf([CURRENT_STIFFNESS], [MASS, 0, -POSITION_STIFFNESS])
    report = sn.sensitivity_report(np.geomspace(1, 1000, 400),
                                   lambda s: sn.sensitivity_siso(s, plant_tf, pd_tf))
    assert float(report["peak"][0]) == pytest.approx(expected_peak, rel=1e-8)
    assert report["zone"].values[0] == sn.iso_zone(expected_peak)


def test_equivalent_stiffness_and_damping_closed_forms():
    f = np.geomspace(1.0, 3000.0, 50)
    w = 2 * np.pi * f
    pd = lambda s: KP + KD * s
    data = sn.equivalent_stiffness_damping(f, pd, CURRENT_STIFFNESS, POSITION_STIFFNESS)
    # ideal amplifier: k = -k_i K_P - k_x, c = -k_i K_D at every frequency
    np.testing.assert_allclose(data["stiffness"], NET_STIFFNESS, rtol=1e-12)
    np.testing.assert_allclose(data["damping"], DAMPING, rtol=1e-12)
    # first-order amplifier 1/(1 + jw/wa):
    #   k = -k_i (K_P + w^2 K_D / wa) / (1 + w^2/wa^2) - k_x,
    #   c = -k_i (K_D - K_P / wa) / (1 + w^2/wa^2)
    data = sn.equivalent_stiffness_damping(f, pd, CURRENT_STIFFNESS, POSITION_STIFFNESS,
                                           amplifier=amplifier)
    r = 1 + (w / AMPLIFIER_CORNER)**2
    k = -CURRENT_STIFFNESS * (KP + w**2 * KD / AMPLIFIER_CORNER) / r - POSITION_STIFFNESS
    c = -CURRENT_STIFFNESS * (KD - KP / AMPLIFIER_CORNER) / r
    np.testing.assert_allclose(data["stiffness"], k, rtol=1e-12)
    np.testing.assert_allclose(data["damping"], c, rtol=1e-12)
    # phase between 0 and 90 degrees where stiffness and damping are both positive
    both = (k > 0) & (c > 0)
    assert np.all((data["phase"].values[both] > 0) & (data["phase"].values[both] < 90))


def test_iso_zones_and_bad_input(tmp_path):
    assert [sn.iso_zone(v) for v in (1.5, 2.999, 3.0, 3.99, 4.0, 4.99, 5.0, 12.0)] == \
        ["A", "A", "B", "B", "C", "C", "D", "D"]
    assert sn.to_db(3.0) == pytest.approx(9.54, abs=0.01)   # the standard's 9.5 dB
    with pytest.raises(InputError):
        sn.iso_zone(float("nan"))
    with pytest.raises(InputError):
        sn.equivalent_stiffness_damping([0.0, 1.0], 1.0, 1.0, 1.0)
    with pytest.raises(InputError):
        sn.peak(np.abs, 10.0, 1.0)
    f = np.geomspace(1, 2000, 200)
    stiffness = sn.equivalent_stiffness_damping(f, filtered_pd, CURRENT_STIFFNESS,
                                                POSITION_STIFFNESS, amplifier)
    report = sn.sensitivity_report(f, lambda s: sn.sensitivity_siso(
        s, lambda s: plant(s) * amplifier(s), filtered_pd))
    path = tmp_path / "s.png"
    sn.plot(stiffness, report, path)
    assert path.stat().st_size > 10_000
