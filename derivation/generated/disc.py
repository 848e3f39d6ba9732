"""Rigid symmetric disc on a moving base: matrices and force vectors.

GENERATED FILE - DO NOT EDIT. Made by ``onboard derive`` (derivation/generate.py) from the
SymPy derivation in derivation/; regenerate with ``onboard derive`` and check with
``onboard derive --check``.
"""

# fmt: off
# flake8: noqa

import numpy as np
from numpy import cos, sin


def disc_terms(mass, diametral_inertia, polar_inertia, position):
    """Named terms of the disc element (see derivation.elements); arguments in SI units."""
    out = {}
    out['C_bm_wy'] = np.array([
        [0, 2*mass, 0, 0],
        [-2*mass, 0, 0, 0],
        [0, 0, 0, 2*diametral_inertia - polar_inertia],
        [0, 0, -2*diametral_inertia + polar_inertia, 0],
    ], dtype=float)
    out['C_g'] = np.array([
        [0, 0, 0, 0],
        [0, 0, 0, 0],
        [0, 0, 0, -polar_inertia],
        [0, 0, polar_inertia, 0],
    ], dtype=float)
    out['F_bm_Omega_wx'] = np.array([0, 0, 0, -polar_inertia], dtype=float)
    out['F_bm_Omega_wz'] = np.array([0, 0, polar_inertia, 0], dtype=float)
    out['F_bm_wx2_z0'] = np.array([0, mass, 0, 0], dtype=float)
    out['F_bm_wx_dot'] = np.array([0, -mass*position, -diametral_inertia, 0], dtype=float)
    out['F_bm_wx_dot_y0'] = np.array([0, -mass, 0, 0], dtype=float)
    out['F_bm_wx_y0_dot'] = np.array([0, -2*mass, 0, 0], dtype=float)
    out['F_bm_wxwy'] = np.array([-mass*position, 0, 0, diametral_inertia - polar_inertia], dtype=float)
    out['F_bm_wxwy_y0'] = np.array([-mass, 0, 0, 0], dtype=float)
    out['F_bm_wxwz_x0'] = np.array([0, -mass, 0, 0], dtype=float)
    out['F_bm_wxwz_z0'] = np.array([-mass, 0, 0, 0], dtype=float)
    out['F_bm_wy2_x0'] = np.array([mass, 0, 0, 0], dtype=float)
    out['F_bm_wy2_z0'] = np.array([0, mass, 0, 0], dtype=float)
    out['F_bm_wy_dot_x0'] = np.array([0, mass, 0, 0], dtype=float)
    out['F_bm_wy_dot_z0'] = np.array([-mass, 0, 0, 0], dtype=float)
    out['F_bm_wy_x0_dot'] = np.array([0, 2*mass, 0, 0], dtype=float)
    out['F_bm_wy_z0_dot'] = np.array([-2*mass, 0, 0, 0], dtype=float)
    out['F_bm_wywz'] = np.array([0, -mass*position, -diametral_inertia + polar_inertia, 0], dtype=float)
    out['F_bm_wywz_y0'] = np.array([0, -mass, 0, 0], dtype=float)
    out['F_bm_wz2_x0'] = np.array([mass, 0, 0, 0], dtype=float)
    out['F_bm_wz_dot'] = np.array([mass*position, 0, 0, -diametral_inertia], dtype=float)
    out['F_bm_wz_dot_y0'] = np.array([mass, 0, 0, 0], dtype=float)
    out['F_bm_wz_y0_dot'] = np.array([2*mass, 0, 0, 0], dtype=float)
    out['F_bm_x0_ddot'] = np.array([-mass, 0, 0, 0], dtype=float)
    out['F_bm_z0_ddot'] = np.array([0, -mass, 0, 0], dtype=float)
    out['F_g_gx'] = np.array([mass, 0, 0, 0], dtype=float)
    out['F_g_gz'] = np.array([0, mass, 0, 0], dtype=float)
    out['K_Omega_dot'] = np.array([
        [0, 0, 0, 0],
        [0, 0, 0, 0],
        [0, 0, 0, 0],
        [0, 0, polar_inertia, 0],
    ], dtype=float)
    out['K_bm_Omega_wy'] = np.array([
        [0, 0, 0, 0],
        [0, 0, 0, 0],
        [0, 0, polar_inertia, 0],
        [0, 0, 0, polar_inertia],
    ], dtype=float)
    out['K_bm_wx2'] = np.array([
        [0, 0, 0, 0],
        [0, -mass, 0, 0],
        [0, 0, 0, 0],
        [0, 0, 0, diametral_inertia - polar_inertia],
    ], dtype=float)
    out['K_bm_wxwz'] = np.array([
        [0, mass, 0, 0],
        [mass, 0, 0, 0],
        [0, 0, 0, -diametral_inertia + polar_inertia],
        [0, 0, -diametral_inertia + polar_inertia, 0],
    ], dtype=float)
    out['K_bm_wy2'] = np.array([
        [-mass, 0, 0, 0],
        [0, -mass, 0, 0],
        [0, 0, -diametral_inertia + polar_inertia, 0],
        [0, 0, 0, -diametral_inertia + polar_inertia],
    ], dtype=float)
    out['K_bm_wy_dot'] = np.array([
        [0, mass, 0, 0],
        [-mass, 0, 0, 0],
        [0, 0, 0, diametral_inertia],
        [0, 0, -diametral_inertia + polar_inertia, 0],
    ], dtype=float)
    out['K_bm_wz2'] = np.array([
        [-mass, 0, 0, 0],
        [0, 0, 0, 0],
        [0, 0, diametral_inertia - polar_inertia, 0],
        [0, 0, 0, 0],
    ], dtype=float)
    out['M'] = np.array([
        [mass, 0, 0, 0],
        [0, mass, 0, 0],
        [0, 0, diametral_inertia, 0],
        [0, 0, 0, diametral_inertia],
    ], dtype=float)
    out['M_ro'] = np.array([
        [0, 0, 0, 0],
        [0, 0, 0, 0],
        [0, 0, diametral_inertia, 0],
        [0, 0, 0, diametral_inertia],
    ], dtype=float)
    out['M_tr'] = np.array([
        [mass, 0, 0, 0],
        [0, mass, 0, 0],
        [0, 0, 0, 0],
        [0, 0, 0, 0],
    ], dtype=float)
    return out
