"""Discrete unbalance on a moving base: force vectors.

GENERATED FILE - DO NOT EDIT. Made by ``onboard derive`` (derivation/generate.py) from the
SymPy derivation in derivation/; regenerate with ``onboard derive`` and check with
``onboard derive --check``.
"""

# fmt: off
# flake8: noqa

import numpy as np
from numpy import cos, sin


def unbalance_terms(mass_radius, phase, position):
    """Named terms of the unbalance element (see derivation.elements); arguments in SI units."""
    out = {}
    out['F_mu_Omega2_cos_psi'] = np.array([mass_radius*sin(phase), mass_radius*cos(phase), 0, 0], dtype=float)
    out['F_mu_Omega2_sin_psi'] = np.array([mass_radius*cos(phase), -mass_radius*sin(phase), 0, 0], dtype=float)
    out['F_mu_Omega_dot_cos_psi'] = np.array([-mass_radius*cos(phase), mass_radius*sin(phase), 0, 0], dtype=float)
    out['F_mu_Omega_dot_sin_psi'] = np.array([mass_radius*sin(phase), mass_radius*cos(phase), 0, 0], dtype=float)
    out['F_mu_bm_Omega_wy_cos_psi'] = np.array([2*mass_radius*sin(phase), 2*mass_radius*cos(phase), 0, 0], dtype=float)
    out['F_mu_bm_Omega_wy_sin_psi'] = np.array([2*mass_radius*cos(phase), -2*mass_radius*sin(phase), 0, 0], dtype=float)
    out['F_mu_bm_wx2_cos_psi'] = np.array([0, mass_radius*cos(phase), -mass_radius*position*cos(phase), mass_radius*position*sin(phase)], dtype=float)
    out['F_mu_bm_wx2_sin_psi'] = np.array([0, -mass_radius*sin(phase), mass_radius*position*sin(phase), mass_radius*position*cos(phase)], dtype=float)
    out['F_mu_bm_wx2_y0_cos_psi'] = np.array([0, 0, -mass_radius*cos(phase), mass_radius*sin(phase)], dtype=float)
    out['F_mu_bm_wx2_y0_sin_psi'] = np.array([0, 0, mass_radius*sin(phase), mass_radius*cos(phase)], dtype=float)
    out['F_mu_bm_wx_dot_z0_cos_psi'] = np.array([0, 0, -mass_radius*cos(phase), mass_radius*sin(phase)], dtype=float)
    out['F_mu_bm_wx_dot_z0_sin_psi'] = np.array([0, 0, mass_radius*sin(phase), mass_radius*cos(phase)], dtype=float)
    out['F_mu_bm_wx_z0_dot_cos_psi'] = np.array([0, 0, -2*mass_radius*cos(phase), 2*mass_radius*sin(phase)], dtype=float)
    out['F_mu_bm_wx_z0_dot_sin_psi'] = np.array([0, 0, 2*mass_radius*sin(phase), 2*mass_radius*cos(phase)], dtype=float)
    out['F_mu_bm_wxwy_x0_cos_psi'] = np.array([0, 0, mass_radius*cos(phase), -mass_radius*sin(phase)], dtype=float)
    out['F_mu_bm_wxwy_x0_sin_psi'] = np.array([0, 0, -mass_radius*sin(phase), -mass_radius*cos(phase)], dtype=float)
    out['F_mu_bm_wxwz_cos_psi'] = np.array([-mass_radius*cos(phase), -mass_radius*sin(phase), 0, 0], dtype=float)
    out['F_mu_bm_wxwz_sin_psi'] = np.array([mass_radius*sin(phase), -mass_radius*cos(phase), 0, 0], dtype=float)
    out['F_mu_bm_wy2_cos_psi'] = np.array([mass_radius*sin(phase), mass_radius*cos(phase), 0, 0], dtype=float)
    out['F_mu_bm_wy2_sin_psi'] = np.array([mass_radius*cos(phase), -mass_radius*sin(phase), 0, 0], dtype=float)
    out['F_mu_bm_wy_dot_cos_psi'] = np.array([-mass_radius*cos(phase), mass_radius*sin(phase), 0, 0], dtype=float)
    out['F_mu_bm_wy_dot_sin_psi'] = np.array([mass_radius*sin(phase), mass_radius*cos(phase), 0, 0], dtype=float)
    out['F_mu_bm_wywz_z0_cos_psi'] = np.array([0, 0, mass_radius*cos(phase), -mass_radius*sin(phase)], dtype=float)
    out['F_mu_bm_wywz_z0_sin_psi'] = np.array([0, 0, -mass_radius*sin(phase), -mass_radius*cos(phase)], dtype=float)
    out['F_mu_bm_wz2_cos_psi'] = np.array([mass_radius*sin(phase), 0, -mass_radius*position*cos(phase), mass_radius*position*sin(phase)], dtype=float)
    out['F_mu_bm_wz2_sin_psi'] = np.array([mass_radius*cos(phase), 0, mass_radius*position*sin(phase), mass_radius*position*cos(phase)], dtype=float)
    out['F_mu_bm_wz2_y0_cos_psi'] = np.array([0, 0, -mass_radius*cos(phase), mass_radius*sin(phase)], dtype=float)
    out['F_mu_bm_wz2_y0_sin_psi'] = np.array([0, 0, mass_radius*sin(phase), mass_radius*cos(phase)], dtype=float)
    out['F_mu_bm_wz_dot_x0_cos_psi'] = np.array([0, 0, mass_radius*cos(phase), -mass_radius*sin(phase)], dtype=float)
    out['F_mu_bm_wz_dot_x0_sin_psi'] = np.array([0, 0, -mass_radius*sin(phase), -mass_radius*cos(phase)], dtype=float)
    out['F_mu_bm_wz_x0_dot_cos_psi'] = np.array([0, 0, 2*mass_radius*cos(phase), -2*mass_radius*sin(phase)], dtype=float)
    out['F_mu_bm_wz_x0_dot_sin_psi'] = np.array([0, 0, -2*mass_radius*sin(phase), -2*mass_radius*cos(phase)], dtype=float)
    out['F_mu_bm_y0_ddot_cos_psi'] = np.array([0, 0, mass_radius*cos(phase), -mass_radius*sin(phase)], dtype=float)
    out['F_mu_bm_y0_ddot_sin_psi'] = np.array([0, 0, -mass_radius*sin(phase), -mass_radius*cos(phase)], dtype=float)
    return out
