"""Modal analysis, whirl classification and Campbell diagram against hand-built oracles.

The oracle rotor is a rigid disc at the free end of a massless cantilever shaft (overhung
Jeffcott / Stodola-Green rotor), built here by hand, independently of the toolkit's FE code:

    DOFs q = (u, w, theta, phi), theta = dw/dy, phi = -du/dy (seed eq. A.29 convention)
    kinetic energy T = m/2 (u'^2 + w'^2) + Id/2 (theta'^2 + phi'^2) + Ip Omega phi' theta
    (Lalanne & Ferraris, the disc with small tilts theta about x and phi about z),
    so Lagrange gives Id theta'' - Ip Omega phi' + ... and Id phi'' + Ip Omega theta' + ...
    Cantilever tip stiffness in (w, theta): EI [[12/L^3, -6/L^2], [-6/L^2, 4/L]]; in
    (u, phi) the coupling changes sign because phi = -du/dy.

For a circular forward whirl at omega > 0 (u = Re(-j W e^{j omega t}), phi = Re(j Theta ..)),
the equations reduce to (k11 - m w^2)(k22 - Id w^2 + Ip Omega w) - k12^2 = 0, i.e. the quartic

    m Id w^4 - m Ip Omega w^3 - (k11 Id + m k22) w^2 + k11 Ip Omega w + (k11 k22 - k12^2) = 0,

whose positive roots are the forward whirl frequencies and whose negative roots are (minus)
the backward ones. This closed form is the oracle for the Campbell frequencies (0.5 %).
"""

import json

import numpy as np
import pytest

from onboard.errors import InputError
from onboard.design import campbell as cb
from onboard.design.modal import (BACKWARD, FORWARD, PLANAR, classify_whirl, mac, modal_analysis,
                          spectral_abscissa, whirl_ratio)

MASS = 10.0                     # kg
RADIUS = 0.15                   # m, thin disc
POLAR = MASS * RADIUS**2 / 2    # kg m^2
DIAMETRAL = MASS * RADIUS**2 / 4
LENGTH = 0.4                    # m
EI = 2.1e11 * np.pi * 0.03**4 / 64  # N m^2, 30 mm steel shaft
K11, K12, K22 = 12 * EI / LENGTH**3, -6 * EI / LENGTH**2, 4 * EI / LENGTH


def overhung_rotor_state_matrix(speed):
    """State matrix of the overhung disc, states (q, q'), q = (u, w, theta, phi)."""
    mass = np.diag([MASS, MASS, DIAMETRAL, DIAMETRAL])
    stiffness = np.array([[K11, 0, 0, -K12],
                          [0, K11, K12, 0],
                          [0, K12, K22, 0],
                          [-K12, 0, 0, K22]])
    gyroscopic = np.zeros((4, 4))
    gyroscopic[2, 3] = -POLAR   # Id theta'' - Ip Omega phi'
    gyroscopic[3, 2] = POLAR    # Id phi''   + Ip Omega theta'
    minv = np.linalg.inv(mass)
    top = np.hstack([np.zeros((4, 4)), np.eye(4)])
    bottom = np.hstack([-minv @ stiffness, -minv @ (speed * gyroscopic)])
    return np.vstack([top, bottom])


X_ROWS = np.eye(8)[[0]]   # u of the disc
Z_ROWS = np.eye(8)[[1]]   # w of the disc


def closed_form_whirl(speed):
    """Forward and backward whirl frequencies (Hz) from the quartic of the module docstring."""
    roots = np.roots([MASS * DIAMETRAL, -MASS * POLAR * speed, -(K11 * DIAMETRAL + MASS * K22),
                      K11 * POLAR * speed, K11 * K22 - K12**2])
    real = np.sort(roots[np.abs(roots.imag) < 1e-6 * np.abs(roots)].real)
    forward = np.sort(real[real > 0]) / (2 * np.pi)
    backward = np.sort(-real[real < 0]) / (2 * np.pi)
    return forward, backward


def test_circular_forward_and_backward_modes_are_classified():
    # x = Re(X e^{jwt}), z = Re(Z e^{jwt}); X = -j, Z = 1 gives x = sin, z = cos:
    # z x' - x z' = w (cos^2 + sin^2) > 0, i.e. turning about +y: forward.
    assert whirl_ratio([-1j], [1.0]) == pytest.approx(1.0, abs=1e-12)
    assert classify_whirl(whirl_ratio([-1j], [1.0])) == FORWARD
    assert whirl_ratio([1j], [1.0]) == pytest.approx(-1.0, abs=1e-12)
    assert classify_whirl(whirl_ratio([1j], [1.0])) == BACKWARD
    assert classify_whirl(whirl_ratio([1.0], [1.0])) == PLANAR  # in-phase: straight line

    # The same through the eigenvectors: a 2-DOF isotropic oscillator with a skew-symmetric
    # coupling g (x'' + g z' + k x = 0, z'' - g x' + k z = 0) has circular modes; the one
    # whose orbit turns from z towards x (about +y) must come out "forward".
    k, g = 100.0, 4.0
    a = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [-k, 0, 0, -g], [0, -k, g, 0]], float)
    modes = modal_analysis(a, np.eye(4)[[0]], np.eye(4)[[1]])
    # Try x = cos, z = ? : for frequency w, X = 1, Z = z; eq.1: (k - w^2) + j w g Z = 0
    # -> Z = j (k - w^2)/(w g); forward needs Im(conj(X) Z) > 0 -> k > w^2: the LOWER mode.
    w_low = (-g + np.sqrt(g**2 + 4 * k)) / 2
    w_high = (g + np.sqrt(g**2 + 4 * k)) / 2
    assert modes.frequencies * 2 * np.pi == pytest.approx([w_low, w_high], rel=1e-10)
    assert modes.whirl == [FORWARD, BACKWARD]
    assert np.allclose(np.abs(modes.whirl_ratios), 1.0, atol=1e-10)  # circular
    # a negative spin direction swaps the labels
    assert modal_analysis(a, np.eye(4)[[0]], np.eye(4)[[1]], spin_direction=-1).whirl == \
        [BACKWARD, FORWARD]


def test_damping_ratio_and_log_decrement_of_a_damped_oscillator():
    # x'' + 2 zeta wn x' + wn^2 x = 0: lambda = -zeta wn +- j wn sqrt(1 - zeta^2),
    # log decrement 2 pi zeta / sqrt(1 - zeta^2). Exact up to eig round-off (1e-12).
    wn, zeta = 2 * np.pi * 50.0, 0.07
    modes = modal_analysis([[0, 1], [-wn**2, -2 * zeta * wn]])
    assert len(modes) == 1
    assert modes.damping_ratios[0] == pytest.approx(zeta, rel=1e-12)
    assert modes.natural_frequencies[0] == pytest.approx(50.0, rel=1e-12)
    assert modes.frequencies[0] == pytest.approx(50.0 * np.sqrt(1 - zeta**2), rel=1e-12)
    assert modes.log_decrements[0] == pytest.approx(2 * np.pi * zeta / np.sqrt(1 - zeta**2),
                                                    rel=1e-12)
    assert not modes.unstable[0]
    assert modal_analysis([[0, 1], [-wn**2, +0.1]]).unstable[0]  # negative damping
    assert spectral_abscissa([[0, 1], [-wn**2, -2 * zeta * wn]]) == pytest.approx(-zeta * wn)


def test_mac():
    assert mac([1, 1j], [2j, -2]) == pytest.approx(1.0)  # same vector up to a complex factor
    assert mac([-1j, 1], [1j, 1]) == pytest.approx(0.0, abs=1e-15)  # forward vs backward


def test_bad_input_is_one_line_input_error():
    with pytest.raises(InputError) as error:
        modal_analysis(np.ones((2, 3)))
    assert "\n" not in str(error.value)
    with pytest.raises(InputError):
        modal_analysis(np.eye(2), x_rows=np.ones((1, 3)), z_rows=np.ones((1, 3)))
    with pytest.raises(InputError):
        cb.campbell(overhung_rotor_state_matrix, [10.0, 5.0])


def test_campbell_of_the_overhung_disc_matches_the_closed_form_whirl_frequencies():
    speeds = np.linspace(0.0, 3000.0, 61)  # rad/s, up to ~28 600 rpm
    data = cb.campbell(overhung_rotor_state_matrix, speeds, X_ROWS, Z_ROWS)
    assert data.sizes["mode"] == 4
    # tracks keep their whirl sense at every speed > 0 (no swap at the forward/backward
    # crossing that sorting by frequency would produce)
    for m in range(4):
        labels = set(data["whirl"].values[1:, m])
        assert len(labels) == 1 and labels <= {FORWARD, BACKWARD}, labels
    whirls = list(data["mode_whirl"].values)
    assert sorted(whirls) == [BACKWARD, BACKWARD, FORWARD, FORWARD]
    for i, speed in enumerate(speeds[1:], start=1):
        forward, backward = closed_form_whirl(speed)
        f = data["frequency"].values[i]
        got_forward = np.sort(f[[w == FORWARD for w in whirls]])
        got_backward = np.sort(f[[w == BACKWARD for w in whirls]])
        # 0.5 % is the required accuracy; eig of an 8x8 gives ~1e-12, so this is loose.
        np.testing.assert_allclose(got_forward, forward, rtol=5e-3)
        np.testing.assert_allclose(got_backward, backward, rtol=5e-3)
        np.testing.assert_allclose(got_forward, forward, rtol=1e-9)
        np.testing.assert_allclose(got_backward, backward, rtol=1e-9)
    assert not data["unstable"].values.any()  # undamped: round-off is not an instability

    # 1X critical speeds: Omega = w in the quartic (forward: w -> Omega, backward w -> -Omega)
    # gives m (Id -+ Ip) W^4 - (k11 (Id -+ Ip) + m k22) W^2 + det K = 0 in W = Omega.
    det = K11 * K22 - K12**2
    expected = {}
    for whirl, sign in ((FORWARD, -1), (BACKWARD, +1)):
        inertia = DIAMETRAL + sign * POLAR
        roots = np.roots([MASS * inertia, -(K11 * inertia + MASS * K22), det])
        expected[whirl] = sorted(np.sqrt(r.real) for r in roots if r.real > 0 and
                                 np.sqrt(r.real) < speeds[-1])
    for whirl in (FORWARD, BACKWARD):
        found = sorted(data["critical_speed"].values[data["critical_whirl"].values == whirl])
        # linear interpolation between speeds 50 rad/s apart on a smooth curve: 0.5 %
        np.testing.assert_allclose(found, expected[whirl], rtol=5e-3)
    assert len(expected[FORWARD]) == 1 and len(expected[BACKWARD]) == 2

    doc = cb.to_json(data)
    text = json.dumps(doc)  # must be serialisable
    assert len(doc["speeds"]) == 61
    assert set(doc["speeds"][10]["whirl"]) == {FORWARD, BACKWARD}
    assert json.loads(text)["speeds"][10]["frequencies_hz"] == \
        pytest.approx(list(data["frequency"].values[10]))


def test_tracking_follows_modes_through_a_frequency_crossing():
    # Two decoupled skew-coupled oscillators (see the whirl test) with g = gamma Omega:
    # each has w = (-+g + sqrt(g^2 + 4k))/2 (forward lower, backward upper). The backward
    # branch of k=100 rises through the forward branch of k=200, which falls: sorting by
    # frequency would swap them at the crossing; tracking must not.
    def block(k, g):
        return np.array([[0, 0, 1, 0], [0, 0, 0, 1], [-k, 0, 0, -g], [0, -k, g, 0]], float)
    gamma = 1.0
    def a_of(speed):
        a = np.zeros((8, 8))
        a[:4, :4] = block(100.0, gamma * speed)
        a[4:, 4:] = block(200.0, gamma * speed)
        return a
    # outputs: x and z of both oscillators as two stations
    x_rows = np.eye(8)[[0, 4]]
    z_rows = np.eye(8)[[1, 5]]
    speeds = np.linspace(0.0, 10.0, 101)
    data = cb.campbell(a_of, speeds, x_rows, z_rows)
    g = gamma * speeds
    branches = {(FORWARD, 100.0): (-g + np.sqrt(g**2 + 400)) / 2,
                (BACKWARD, 100.0): (g + np.sqrt(g**2 + 400)) / 2,
                (FORWARD, 200.0): (-g + np.sqrt(g**2 + 800)) / 2,
                (BACKWARD, 200.0): (g + np.sqrt(g**2 + 800)) / 2}
    assert np.any(branches[(BACKWARD, 100.0)] > branches[(FORWARD, 200.0)])  # they cross
    matched = set()
    for m in range(4):
        f = data["frequency"].values[1:, m] * 2 * np.pi
        hits = [key for key, w in branches.items() if np.allclose(f, w[1:], rtol=1e-9)]
        assert len(hits) == 1, f"track {m} does not follow one branch"
        assert data["mode_whirl"].values[m] == hits[0][0]
        matched.add(hits[0])
    assert len(matched) == 4


def test_unstable_modes_are_marked_and_plot_is_written(tmp_path):
    # Jeffcott rotor with rotating (internal) damping c_i and stationary damping c_e. The
    # rotating damper force is -c_i (r' - Omega e_y x r) with e_y x (x, 0, z) = (z, 0, -x):
    #   m x'' + (c_e + c_i) x' + k x - c_i Omega z = 0
    #   m z'' + (c_e + c_i) z' + k z + c_i Omega x = 0
    # Classical result: the forward mode is unstable above Omega = w_n (1 + c_e / c_i).
    m, k, c_e, c_i = 5.0, 2.0e6, 20.0, 60.0
    def a_of(speed):
        return np.array([[0, 0, 1, 0], [0, 0, 0, 1],
                         [-k / m, c_i * speed / m, -(c_e + c_i) / m, 0],
                         [-c_i * speed / m, -k / m, 0, -(c_e + c_i) / m]])
    threshold = np.sqrt(k / m) * (1 + c_e / c_i)
    speeds = np.linspace(0.0, 2 * threshold, 201)
    data = cb.campbell(a_of, speeds, np.eye(4)[[0]], np.eye(4)[[1]], harmonics=(1, 2))
    unstable_any = np.any(data["unstable"].values, axis=1)
    onset = speeds[np.argmax(unstable_any)]
    step = speeds[1] - speeds[0]
    assert threshold <= onset <= threshold + step   # first grid speed above the threshold
    assert np.all(unstable_any[speeds > threshold + 1e-9])
    unstable_modes = np.any(data["unstable"].values, axis=0)
    assert list(data["mode_whirl"].values[unstable_modes]) == [FORWARD]
    # one forward 1X crossing near w_n (the damped frequency moves little with Omega: 0.2 %), and
    # a 2X crossing at w_n / 2
    crit = data["critical_speed"].values[(data["critical_whirl"].values == FORWARD)]
    harm = data["critical_harmonic"].values[(data["critical_whirl"].values == FORWARD)]
    assert crit[harm == 1.0] == pytest.approx([np.sqrt(k / m)], rel=2e-3)
    assert crit[harm == 2.0] == pytest.approx([np.sqrt(k / m) / 2], rel=2e-3)
    path = tmp_path / "campbell.png"
    cb.plot(data, path)
    assert path.stat().st_size > 10_000


def test_degenerate_pair_at_standstill_is_split_into_forward_and_backward():
    # at Omega = 0 the isotropic rotor has double eigenvalues; eig returns an arbitrary basis
    # of each eigenspace. The rotated basis must be one circular forward and one circular
    # backward orbit (|whirl ratio| = 1 for a single station), at the same frequency.
    modes = modal_analysis(overhung_rotor_state_matrix(0.0), X_ROWS, Z_ROWS)
    assert len(modes) == 4
    assert sorted(modes.whirl) == [BACKWARD, BACKWARD, FORWARD, FORWARD]
    np.testing.assert_allclose(np.abs(modes.whirl_ratios), 1.0, atol=1e-9)
    forward, backward = closed_form_whirl(0.0)
    np.testing.assert_allclose(np.sort(modes.frequencies), np.sort(np.r_[forward, backward]),
                               rtol=1e-9)
