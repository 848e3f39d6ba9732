"""Pseudo-modal reduction (codegen.reduction, eq. 2.5 - 2.10) against the full FE model."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

from onboard.errors import InputError
from onboard.codegen.model import load_model
from onboard.codegen.reduction import modal_basis
from onboard.codegen.rhs import build_system

MODELS = Path(__file__).resolve().parents[1] / "examples" / "models"


def jeffcott(**changes):
    model = load_model(MODELS / "jeffcott_rotor.toml")
    return dataclasses.replace(model, unbalances=(), **changes)


def test_too_many_modes_is_a_one_line_input_error():
    model = jeffcott()
    n_dof = 4 * 11
    with pytest.raises(InputError) as error:
        build_system(model, n_modes=n_dof + 1)
    message = str(error.value)
    assert "reduction.modes" in message and str(n_dof) in message and "\n" not in message
    with pytest.raises(InputError):
        modal_basis(np.eye(3), np.eye(3), 0)


def test_modes_are_mass_normalised_and_ordered():
    # oracle: psi^T M psi = I and psi^T (K_e + K_r) psi = diag(w^2), w increasing (the
    # definition of the basis); tolerance 1e-9 (round-off on K ~ 1e10).
    rng = np.random.default_rng(3)
    a = rng.normal(size=(6, 6))
    M = a @ a.T + 6 * np.eye(6)
    b = rng.normal(size=(6, 6))
    K = b @ b.T
    basis = modal_basis(M, K, 4)
    np.testing.assert_allclose(basis.modes.T @ M @ basis.modes, np.eye(4), atol=1e-9)
    np.testing.assert_allclose(basis.modes.T @ K @ basis.modes, np.diag(basis.frequencies**2),
                               atol=1e-9)
    assert np.all(np.diff(basis.frequencies) >= 0)


def test_modal_damping_ratio_of_free_free_bending_modes():
    # oracle: C_psi = 2 alpha sqrt(K_psi M_psi) gives each elastic mode of a free-free
    # shaft the damping ratio alpha exactly: eigenvalues -alpha w +- i w sqrt(1 - alpha^2)
    # (eq. 2.5). Rigid-body modes get none. Tolerance 1e-6 (eigenvalue round-off).
    model = jeffcott(linear_bearings=(), discs=())
    alpha = 0.03
    system = build_system(model, n_modes=12)
    p = system.parameter_vector({"reduction.damping_ratio": alpha})
    eigenvalues = np.linalg.eigvals(np.array(system.jacobian(0.0, system.initial_state(), [], p)))
    oscillating = eigenvalues[eigenvalues.imag > 1.0]
    ratios = -oscillating.real / np.abs(oscillating)
    assert len(oscillating) == 12 - 4  # 4 rigid-body modes (2 translations, 2 tilts)
    np.testing.assert_allclose(ratios, alpha, rtol=1e-6)


def _step_response(A, b, times):
    """Exact response of x' = A x + b from x(0) = 0 at ``times``: the matrix exponential of
    the augmented system [[A, b], [0, 0]] (no integrator error)."""
    n = A.shape[0]
    augmented = np.zeros((n + 1, n + 1))
    augmented[:n, :n] = A
    augmented[:n, n] = b
    start = np.zeros(n + 1)
    start[n] = 1.0
    return np.array([(scipy.linalg.expm(augmented * t) @ start)[:n] for t in times]).T


def _full_fe_response(system, model, speed, times):
    """Gravity step response of the *unreduced* FE model in physical coordinates:
    M d'' + (Omega C_g + C_b) d' + (K_e + K_b) d = F_g from rest, with the bearings' k, c
    placed here through the Hermite rows (independently of the force elements)."""
    from onboard.derivation import elements

    assembled = system.assembled
    M = assembled.matrices["M"]
    n = assembled.n_dof
    K = assembled.matrices["K_e"].copy()
    C = speed * assembled.matrices["C_g"]
    for bearing in model.linear_bearings:
        T = assembled.interpolation(bearing.position)
        K += bearing.stiffness_x * np.outer(T[0], T[0]) + bearing.stiffness_z * np.outer(T[1], T[1])
        C += bearing.damping_x * np.outer(T[0], T[0]) + bearing.damping_z * np.outer(T[1], T[1])
    coefficients = elements.force_coefficients(gravity_z=-model.gravity_acceleration)
    F = sum(coefficients[name] * vector for name, vector in assembled.vectors.items()
            if name.startswith("F_g"))
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    b = np.concatenate([np.zeros(n), Minv @ F])
    return _step_response(A, b, times)[:n]


def test_all_modes_reproduce_the_full_fe_response():
    # oracle: with every mode kept the modal transformation is a change of coordinates, so
    # the reduced model (rhs + reduction + force elements) must reproduce the unreduced FE
    # equations assembled here in physical coordinates. The Jeffcott rotor spins at
    # 300 rad/s (gyroscopic coupling), its bearings are damped (c = 50 N s/m), gravity is
    # switched on at t = 0. Both responses are exact LTI step responses (matrix
    # exponentials; the reduced one from the rhs Jacobian and rhs(0), valid because this rhs
    # is affine in x), so the comparison has no integrator error: tolerance 1e-6 of the
    # peak displacement (round-off of expm on modes up to 68 kHz).
    bearings = tuple(dataclasses.replace(b, damping_x=50.0, damping_z=50.0)
                     for b in load_model(MODELS / "jeffcott_rotor.toml").linear_bearings)
    model = jeffcott(linear_bearings=bearings)
    system = build_system(model)          # no reduction in the file: all 44 modes
    n = system.n_modes
    assert n == system.assembled.n_dof
    speed = 300.0
    p = system.parameter_vector({"speed": speed})
    x0 = system.initial_state()
    J = np.array(system.jacobian(0.0, x0, [], p))[: 2 * n, : 2 * n]
    f0 = np.array(system.rhs(0.0, x0, [], p)).ravel()[: 2 * n]
    times = np.linspace(0.0, 0.05, 11)
    reduced = system.basis.modes @ _step_response(J, f0, times)[:n]
    full = _full_fe_response(system, model, speed, times)
    scale = np.max(np.abs(full))
    assert scale > 1e-5  # the rotor sags by tens of micrometres
    np.testing.assert_allclose(reduced, full, atol=1e-6 * scale, rtol=0)
    # and a truncated basis (8 modes) is close but not exact: the test can tell them apart
    truncated = build_system(model, n_modes=8)
    J8 = np.array(truncated.jacobian(0.0, truncated.initial_state(), [], p))[:16, :16]
    f8 = np.array(truncated.rhs(0.0, truncated.initial_state(), [], p)).ravel()[:16]
    approx = truncated.basis.modes @ _step_response(J8, f8, times)[:8]
    error = np.max(np.abs(approx - full)) / scale
    assert 1e-6 < error < 0.1


def test_isotropic_rotor_modes_are_split_into_x_and_z_planes():
    # oracle: an isotropic rotor's equal-frequency pairs are one x-plane (u, phi) and one
    # z-plane (w, theta) mode after the plane separation; the basis stays M-orthonormal.
    system = build_system(jeffcott(), n_modes=8)
    psi, M = system.basis.modes, system.assembled.matrices["M"]
    x_part = np.abs(psi[0::4]).sum(0) + np.abs(psi[3::4]).sum(0)
    z_part = np.abs(psi[1::4]).sum(0) + np.abs(psi[2::4]).sum(0)
    share = x_part / (x_part + z_part)
    assert np.all((share < 1e-8) | (share > 1 - 1e-8))  # eigensolver round-off ~1e-10
    assert np.count_nonzero(share > 0.5) == 4
    np.testing.assert_allclose(psi.T @ M @ psi, np.eye(8), atol=1e-10)


def test_mass_matrix_that_is_not_positive_definite_is_an_input_error():
    """A mass matrix the generalised eigen-solver cannot factor (here a negative mass, as a
    sign or unit typo gives) is one line naming the model file, not a LinAlgError."""
    mass = np.diag([2.0, -1.0, 1.0])
    with pytest.raises(InputError) as info:
        modal_basis(mass, np.eye(3), 2, file="rotor.toml")
    message = str(info.value)
    assert message.startswith("rotor.toml: mass and stiffness matrices")
    assert "positive-definite" in message and "\n" not in message
