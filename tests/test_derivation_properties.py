"""Structural properties of the generated element matrices for random elements.

Oracle: energy arguments. M comes from a kinetic energy 1/2 q_d^T M q_d > 0 (symmetric,
positive definite for a shaft element and for a disc with m, I_d > 0); K_e from a strain
energy that vanishes exactly on the 4 rigid-body modes of an element (symmetric, positive
semi-definite with rank 4); gyroscopic terms do no work (C_g and C_bm_wy skew-symmetric);
the centrifugal matrices come from a quadratic potential-like term (symmetric).
Tolerances: relative 1e-12 of the largest entry (double rounding), eigenvalue sign tests
with -1e-10 of the largest eigenvalue.
"""

import math

import numpy as np
import pytest

from onboard.derivation import elements

rng = np.random.default_rng(20261212)


def random_shaft():
    D = rng.uniform(0.005, 0.3)
    return elements.shaft(length=rng.uniform(0.005, 0.6), outer_diameter=D,
                          inner_diameter=rng.uniform(0.0, 0.9) * D,
                          density=rng.uniform(1500, 9000), young_modulus=rng.uniform(5e10, 2.2e11),
                          shear_modulus=rng.uniform(2e10, 8.5e10),
                          shear_coefficient=rng.uniform(0.5, 0.95), position=rng.uniform(-1, 1))


def sym_err(a):
    return np.abs(a - a.T).max() / max(np.abs(a).max(), 1e-300)


def skew_err(a):
    return np.abs(a + a.T).max() / max(np.abs(a).max(), 1e-300)


@pytest.mark.parametrize("trial", range(20))
def test_shaft_properties(trial):
    sh = random_shaft()
    assert sym_err(sh["M"]) < 1e-12
    assert np.linalg.eigvalsh(sh["M"]).min() > 0
    assert sym_err(sh["K_e"]) < 1e-12
    ev = np.linalg.eigvalsh(sh["K_e"])
    assert ev.min() > -1e-10 * ev.max()
    # exactly four rigid-body modes (2 translations, 2 rotations) -> rank 4
    assert np.sum(ev > 1e-9 * ev.max()) == 4
    for name in ("C_g", "C_bm_wy"):
        assert skew_err(sh[name]) < 1e-12, name
    for name in ("K_bm_wx2", "K_bm_wy2", "K_bm_wz2", "K_bm_wxwz", "K_bm_Omega_wy",
                 "K_geo_0", "K_geo_1", "K_geo_2"):
        assert sym_err(sh[name]) < 1e-12, name
    # unit constant tension: K_geo_0 positive semi-definite, zero on rigid translations
    g = np.linalg.eigvalsh(sh["K_geo_0"])
    assert g.min() > -1e-10 * g.max()
    assert np.sum(g > 1e-9 * g.max()) == 6  # translations u, w are the null space


def test_rigid_body_modes_of_k_e():
    """A rigid translation and a rigid rotation of the element store no strain energy."""
    l = 0.2
    sh = elements.shaft(length=l, outer_diameter=0.05, inner_diameter=0.0, density=7800,
                        young_modulus=2.1e11, shear_modulus=8.1e10, shear_coefficient=0.9)
    a = 1e-3
    # rotation about z by a: u = -a y, phi = a (phi = -du/dy)
    q_rot_z = np.array([0, 0, 0, a, -a * l, 0, 0, a])
    # rotation about x by a: w = a y, theta = a
    q_rot_x = np.array([0, 0, a, 0, 0, a * l, a, 0])
    q_tr = np.array([1, 2, 0, 0, 1, 2, 0, 0]) * a
    for q in (q_rot_z, q_rot_x, q_tr):
        np.testing.assert_allclose(sh["K_e"] @ q, 0, atol=1e-9 * np.abs(sh["K_e"]).max() * a)


def test_disc_properties():
    for _ in range(10):
        m, Id = rng.uniform(0.1, 100), rng.uniform(1e-4, 5)
        Ip = rng.uniform(0.5, 2.0) * Id
        d = elements.disc(mass=m, diametral_inertia=Id, polar_inertia=Ip,
                          position=rng.uniform(-1, 1))
        assert sym_err(d["M"]) == 0 and np.linalg.eigvalsh(d["M"]).min() > 0
        assert skew_err(d["C_g"]) == 0 and skew_err(d["C_bm_wy"]) == 0


def test_bad_input_raises_input_error():
    from onboard.errors import InputError
    with pytest.raises(InputError, match="shaft.length"):
        elements.shaft(length=-1, outer_diameter=0.05, density=7800, young_modulus=2e11,
                       shear_modulus=8e10, shear_coefficient=0.9)
    with pytest.raises(InputError, match="inner_diameter"):
        elements.shaft(length=0.1, outer_diameter=0.05, inner_diameter=0.06, density=7800,
                       young_modulus=2e11, shear_modulus=8e10, shear_coefficient=0.9)
    with pytest.raises(InputError, match="disc.mass"):
        elements.disc(mass="heavy", diametral_inertia=1, polar_inertia=1)
    with pytest.raises(InputError, match="unbalance.phase"):
        elements.unbalance(mass_radius=1e-4, phase=math.inf)


def test_coefficients_work_on_casadi_symbols():
    """force_coefficients / matrix_coefficients build CasADi expressions that evaluate to the
    float results (same formulas, so agreement to 1e-14 relative)."""
    import casadi
    names = ["x0", "y0", "z0", "x0_dot", "y0_dot", "z0_dot", "x0_ddot", "y0_ddot", "z0_ddot",
             "omega_x", "omega_y", "omega_z", "omega_x_dot", "omega_y_dot", "omega_z_dot",
             "Omega", "Omega_dot", "spin_angle", "gravity_x", "gravity_y", "gravity_z"]
    for kind in (casadi.SX, casadi.MX):
        sym = {n: kind.sym(n) for n in names}
        fc = elements.force_coefficients(**sym)
        mc = elements.matrix_coefficients(**sym)
        keys_f, keys_m = sorted(fc), sorted(mc)
        f = casadi.Function("f", [sym[n] for n in names],
                            [casadi.vertcat(*[fc[k] for k in keys_f]),
                             casadi.vertcat(*[casadi.DM(mc[k]) if isinstance(mc[k], (int, float)) else mc[k]
                                              for k in keys_m])])
        vals = {n: float(v) for n, v in zip(names, rng.normal(size=len(names)))}
        out_f, out_m = f(*[vals[n] for n in names])
        ref_f = elements.force_coefficients(**vals)
        ref_m = elements.matrix_coefficients(**vals)
        np.testing.assert_allclose(np.array(out_f).ravel(), [ref_f[k] for k in keys_f],
                                   rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose(np.array(out_m).ravel(), [ref_m[k] for k in keys_m],
                                   rtol=1e-14, atol=1e-14)
    assert set(elements.MATRIX_COEFFICIENTS) >= {"M", "K_e", "C_g", "C_bm_wy", "K_Omega_dot",
                                                 "K_bm_wy_dot", "K_bm_Omega_wy", "K_bm_wx2",
                                                 "K_bm_wy2", "K_bm_wz2", "K_bm_wxwz"}
