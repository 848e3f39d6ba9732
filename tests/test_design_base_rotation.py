"""Harmonic base rotation: the quadratic A(t) sampler against the engine's own Jacobian and
against the derivation's base-motion matrices (seed eq. 2.10: -omega_y C_bm_wy q' and
-omega_y^2 K_bm_wy2 q on the modal equations)."""

import math

import numpy as np
import pytest

from onboard.errors import InputError
from onboard.design.base_rotation import (AMPLITUDE, FREQUENCY, HarmonicBaseRotation,
                                  QuadraticBaseRotation, periodic_state_matrix)
from onboard.design.study import load
from test_design_commands import write_model


@pytest.fixture(scope="module")
def rotor(tmp_path_factory):
    path = write_model(tmp_path_factory.mktemp("rotor"), integral=2.0e4)
    _, system, linearizer = load(path, base_motion=HarmonicBaseRotation("y"))
    lin = linearizer.linearise({}, speed=6000 * math.pi / 30)
    return system, linearizer, lin


def test_sampler_equals_the_engine_jacobian(rotor):
    system, linearizer, lin = rotor
    sampler = QuadraticBaseRotation(system, linearizer, lin)
    direct = periodic_state_matrix(system, linearizer, lin)
    rng = np.random.default_rng(3)
    for _ in range(4):
        f, a, t = rng.uniform(5, 300), rng.uniform(0, 80), rng.uniform(0, 0.3)
        p = lin.parameters.copy()
        p[system.parameter_index(FREQUENCY)] = f
        p[system.parameter_index(AMPLITUDE)] = a
        exact = np.array(direct(t, p))
        # a polynomial identity up to round-off of the finite differences: 1e-9 of max |A|
        np.testing.assert_allclose(sampler.sample([t], [f, a])[0], exact,
                                   atol=1e-9 * np.max(np.abs(exact)))


def test_parametric_matrices_are_the_derivations(rotor):
    system, linearizer, lin = rotor
    sampler = QuadraticBaseRotation(system, linearizer, lin)
    names = lin.state_names
    q = [names.index(f"q.{k}") for k in range(system.n_modes)]
    qd = [names.index(f"q_dot.{k}") for k in range(system.n_modes)]
    psi = system.basis.modes
    m_inv = np.linalg.inv(system.basis.mass)
    c_bm = m_inv @ psi.T @ system.assembled.matrices["C_bm_wy"] @ psi
    k_bm = m_inv @ psi.T @ system.assembled.matrices["K_bm_wy2"] @ psi
    m1, m3 = sampler.matrices[1], sampler.matrices[3]
    scale = np.max(np.abs(c_bm))
    np.testing.assert_allclose(m1[np.ix_(qd, qd)], -c_bm, atol=1e-9 * scale)  # no big entries there
    # the omega^2 part sits on stiffness entries up to ~1e15 in A: differences with a step of
    # 1e4 rad/s leave eps x 1e15 / 1e8 ~ 1e-8 of round-off: 1e-7 of max |K_bm|
    np.testing.assert_allclose(m3[np.ix_(qd, q)], -k_bm, atol=1e-7 * np.max(np.abs(k_bm)))
    # omega_y' multiplies K_bm_wy_dot: linear differences, ~1e-5 round-off (same reason)
    k_dot = m_inv @ psi.T @ system.assembled.matrices["K_bm_wy_dot"] @ psi
    np.testing.assert_allclose(sampler.matrices[2][np.ix_(qd, q)], -k_dot,
                               atol=1e-4 * np.max(np.abs(k_dot)))
    # the controller rows do not see the base rotation (sensors measure relative motion)
    others = [k for k in range(len(names)) if k not in q + qd]
    assert np.max(np.abs(sampler.matrices[1:][:, others, :])) == 0.0


def test_bad_axis():
    with pytest.raises(InputError):
        HarmonicBaseRotation("w")
