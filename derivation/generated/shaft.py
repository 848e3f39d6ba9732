"""Two-node Timoshenko shaft element on a moving base: matrices and force vectors.

GENERATED FILE - DO NOT EDIT. Made by ``onboard derive`` (derivation/generate.py) from the
SymPy derivation in derivation/; regenerate with ``onboard derive`` and check with
``onboard derive --check``.
"""

# fmt: off
# flake8: noqa

import numpy as np
from numpy import cos, sin


def shaft_terms(length, density, area, area_moment, young_modulus, shear_modulus, shear_coefficient, position):
    """Named terms of the shaft element (see derivation.elements); arguments in SI units."""
    out = {}
    out['C_bm_wy'] = np.array([
        [0, 26*area*density*length/35, 11*area*density*length**2/105, 0, 0, 9*area*density*length/35, -13*area*density*length**2/210, 0],
        [-26*area*density*length/35, 0, 0, 11*area*density*length**2/105, -9*area*density*length/35, 0, 0, -13*area*density*length**2/210],
        [-11*area*density*length**2/105, 0, 0, 2*area*density*length**3/105, -13*area*density*length**2/210, 0, 0, -area*density*length**3/70],
        [0, -11*area*density*length**2/105, -2*area*density*length**3/105, 0, 0, -13*area*density*length**2/210, area*density*length**3/70, 0],
        [0, 9*area*density*length/35, 13*area*density*length**2/210, 0, 0, 26*area*density*length/35, -11*area*density*length**2/105, 0],
        [-9*area*density*length/35, 0, 0, 13*area*density*length**2/210, -26*area*density*length/35, 0, 0, -11*area*density*length**2/105],
        [13*area*density*length**2/210, 0, 0, -area*density*length**3/70, 11*area*density*length**2/105, 0, 0, 2*area*density*length**3/105],
        [0, 13*area*density*length**2/210, area*density*length**3/70, 0, 0, 11*area*density*length**2/105, -2*area*density*length**3/105, 0],
    ], dtype=float)
    out['C_g'] = np.array([
        [0, -12*area_moment*density/(5*length), -area_moment*density/5, 0, 0, 12*area_moment*density/(5*length), -area_moment*density/5, 0],
        [12*area_moment*density/(5*length), 0, 0, -area_moment*density/5, -12*area_moment*density/(5*length), 0, 0, -area_moment*density/5],
        [area_moment*density/5, 0, 0, -4*area_moment*density*length/15, -area_moment*density/5, 0, 0, area_moment*density*length/15],
        [0, area_moment*density/5, 4*area_moment*density*length/15, 0, 0, -area_moment*density/5, -area_moment*density*length/15, 0],
        [0, 12*area_moment*density/(5*length), area_moment*density/5, 0, 0, -12*area_moment*density/(5*length), area_moment*density/5, 0],
        [-12*area_moment*density/(5*length), 0, 0, area_moment*density/5, 12*area_moment*density/(5*length), 0, 0, area_moment*density/5],
        [area_moment*density/5, 0, 0, area_moment*density*length/15, -area_moment*density/5, 0, 0, -4*area_moment*density*length/15],
        [0, area_moment*density/5, -area_moment*density*length/15, 0, 0, -area_moment*density/5, 4*area_moment*density*length/15, 0],
    ], dtype=float)
    out['F_bm_Omega_wx'] = np.array([-2*area_moment*density, 0, 0, 0, 2*area_moment*density, 0, 0, 0], dtype=float)
    out['F_bm_Omega_wz'] = np.array([0, -2*area_moment*density, 0, 0, 0, 2*area_moment*density, 0, 0], dtype=float)
    out['F_bm_wx2_z0'] = np.array([0, area*density*length/2, area*density*length**2/12, 0, 0, area*density*length/2, -area*density*length**2/12, 0], dtype=float)
    out['F_bm_wx_dot'] = np.array([0, -density*(3*area*length**2 + 10*area*length*position - 20*area_moment)/20, -area*density*length**2*(2*length + 5*position)/60, 0, 0, -density*(7*area*length**2 + 10*area*length*position + 20*area_moment)/20, area*density*length**2*(3*length + 5*position)/60, 0], dtype=float)
    out['F_bm_wx_dot_y0'] = np.array([0, -area*density*length/2, -area*density*length**2/12, 0, 0, -area*density*length/2, area*density*length**2/12, 0], dtype=float)
    out['F_bm_wx_y0_dot'] = np.array([0, -area*density*length, -area*density*length**2/6, 0, 0, -area*density*length, area*density*length**2/6, 0], dtype=float)
    out['F_bm_wxwy'] = np.array([-density*(3*area*length**2 + 10*area*length*position + 20*area_moment)/20, 0, 0, area*density*length**2*(2*length + 5*position)/60, -density*(7*area*length**2 + 10*area*length*position - 20*area_moment)/20, 0, 0, -area*density*length**2*(3*length + 5*position)/60], dtype=float)
    out['F_bm_wxwy_y0'] = np.array([-area*density*length/2, 0, 0, area*density*length**2/12, -area*density*length/2, 0, 0, -area*density*length**2/12], dtype=float)
    out['F_bm_wxwz_x0'] = np.array([0, -area*density*length/2, -area*density*length**2/12, 0, 0, -area*density*length/2, area*density*length**2/12, 0], dtype=float)
    out['F_bm_wxwz_z0'] = np.array([-area*density*length/2, 0, 0, area*density*length**2/12, -area*density*length/2, 0, 0, -area*density*length**2/12], dtype=float)
    out['F_bm_wy2_x0'] = np.array([area*density*length/2, 0, 0, -area*density*length**2/12, area*density*length/2, 0, 0, area*density*length**2/12], dtype=float)
    out['F_bm_wy2_z0'] = np.array([0, area*density*length/2, area*density*length**2/12, 0, 0, area*density*length/2, -area*density*length**2/12, 0], dtype=float)
    out['F_bm_wy_dot_x0'] = np.array([0, area*density*length/2, area*density*length**2/12, 0, 0, area*density*length/2, -area*density*length**2/12, 0], dtype=float)
    out['F_bm_wy_dot_z0'] = np.array([-area*density*length/2, 0, 0, area*density*length**2/12, -area*density*length/2, 0, 0, -area*density*length**2/12], dtype=float)
    out['F_bm_wy_x0_dot'] = np.array([0, area*density*length, area*density*length**2/6, 0, 0, area*density*length, -area*density*length**2/6, 0], dtype=float)
    out['F_bm_wy_z0_dot'] = np.array([-area*density*length, 0, 0, area*density*length**2/6, -area*density*length, 0, 0, -area*density*length**2/6], dtype=float)
    out['F_bm_wywz'] = np.array([0, -density*(3*area*length**2 + 10*area*length*position + 20*area_moment)/20, -area*density*length**2*(2*length + 5*position)/60, 0, 0, -density*(7*area*length**2 + 10*area*length*position - 20*area_moment)/20, area*density*length**2*(3*length + 5*position)/60, 0], dtype=float)
    out['F_bm_wywz_y0'] = np.array([0, -area*density*length/2, -area*density*length**2/12, 0, 0, -area*density*length/2, area*density*length**2/12, 0], dtype=float)
    out['F_bm_wz2_x0'] = np.array([area*density*length/2, 0, 0, -area*density*length**2/12, area*density*length/2, 0, 0, area*density*length**2/12], dtype=float)
    out['F_bm_wz_dot'] = np.array([density*(3*area*length**2 + 10*area*length*position - 20*area_moment)/20, 0, 0, -area*density*length**2*(2*length + 5*position)/60, density*(7*area*length**2 + 10*area*length*position + 20*area_moment)/20, 0, 0, area*density*length**2*(3*length + 5*position)/60], dtype=float)
    out['F_bm_wz_dot_y0'] = np.array([area*density*length/2, 0, 0, -area*density*length**2/12, area*density*length/2, 0, 0, area*density*length**2/12], dtype=float)
    out['F_bm_wz_y0_dot'] = np.array([area*density*length, 0, 0, -area*density*length**2/6, area*density*length, 0, 0, area*density*length**2/6], dtype=float)
    out['F_bm_x0_ddot'] = np.array([-area*density*length/2, 0, 0, area*density*length**2/12, -area*density*length/2, 0, 0, -area*density*length**2/12], dtype=float)
    out['F_bm_z0_ddot'] = np.array([0, -area*density*length/2, -area*density*length**2/12, 0, 0, -area*density*length/2, area*density*length**2/12, 0], dtype=float)
    out['F_g_gx'] = np.array([area*density*length/2, 0, 0, -area*density*length**2/12, area*density*length/2, 0, 0, area*density*length**2/12], dtype=float)
    out['F_g_gz'] = np.array([0, area*density*length/2, area*density*length**2/12, 0, 0, area*density*length/2, -area*density*length**2/12, 0], dtype=float)
    out['K_Omega_dot'] = np.array([
        [0, -12*area_moment*density/(5*length), -area_moment*density/5, 0, 0, 12*area_moment*density/(5*length), -area_moment*density/5, 0],
        [0, 0, 0, 0, 0, 0, 0, 0],
        [0, 0, 0, 0, 0, 0, 0, 0],
        [0, area_moment*density/5, 4*area_moment*density*length/15, 0, 0, -area_moment*density/5, -area_moment*density*length/15, 0],
        [0, 12*area_moment*density/(5*length), area_moment*density/5, 0, 0, -12*area_moment*density/(5*length), area_moment*density/5, 0],
        [0, 0, 0, 0, 0, 0, 0, 0],
        [0, 0, 0, 0, 0, 0, 0, 0],
        [0, area_moment*density/5, -area_moment*density*length/15, 0, 0, -area_moment*density/5, 4*area_moment*density*length/15, 0],
    ], dtype=float)
    out['K_bm_Omega_wy'] = np.array([
        [12*area_moment*density/(5*length), 0, 0, -area_moment*density/5, -12*area_moment*density/(5*length), 0, 0, -area_moment*density/5],
        [0, 12*area_moment*density/(5*length), area_moment*density/5, 0, 0, -12*area_moment*density/(5*length), area_moment*density/5, 0],
        [0, area_moment*density/5, 4*area_moment*density*length/15, 0, 0, -area_moment*density/5, -area_moment*density*length/15, 0],
        [-area_moment*density/5, 0, 0, 4*area_moment*density*length/15, area_moment*density/5, 0, 0, -area_moment*density*length/15],
        [-12*area_moment*density/(5*length), 0, 0, area_moment*density/5, 12*area_moment*density/(5*length), 0, 0, area_moment*density/5],
        [0, -12*area_moment*density/(5*length), -area_moment*density/5, 0, 0, 12*area_moment*density/(5*length), -area_moment*density/5, 0],
        [0, area_moment*density/5, -area_moment*density*length/15, 0, 0, -area_moment*density/5, 4*area_moment*density*length/15, 0],
        [-area_moment*density/5, 0, 0, -area_moment*density*length/15, area_moment*density/5, 0, 0, 4*area_moment*density*length/15],
    ], dtype=float)
    out['K_bm_wx2'] = np.array([
        [-6*area_moment*density/(5*length), 0, 0, area_moment*density/10, 6*area_moment*density/(5*length), 0, 0, area_moment*density/10],
        [0, -13*area*density*length/35, -11*area*density*length**2/210, 0, 0, -9*area*density*length/70, 13*area*density*length**2/420, 0],
        [0, -11*area*density*length**2/210, -area*density*length**3/105, 0, 0, -13*area*density*length**2/420, area*density*length**3/140, 0],
        [area_moment*density/10, 0, 0, -2*area_moment*density*length/15, -area_moment*density/10, 0, 0, area_moment*density*length/30],
        [6*area_moment*density/(5*length), 0, 0, -area_moment*density/10, -6*area_moment*density/(5*length), 0, 0, -area_moment*density/10],
        [0, -9*area*density*length/70, -13*area*density*length**2/420, 0, 0, -13*area*density*length/35, 11*area*density*length**2/210, 0],
        [0, 13*area*density*length**2/420, area*density*length**3/140, 0, 0, 11*area*density*length**2/210, -area*density*length**3/105, 0],
        [area_moment*density/10, 0, 0, area_moment*density*length/30, -area_moment*density/10, 0, 0, -2*area_moment*density*length/15],
    ], dtype=float)
    out['K_bm_wxwz'] = np.array([
        [0, density*(13*area*length**2 - 42*area_moment)/(35*length), density*(11*area*length**2 - 21*area_moment)/210, 0, 0, 3*density*(3*area*length**2 + 28*area_moment)/(70*length), -density*(13*area*length**2 + 42*area_moment)/420, 0],
        [density*(13*area*length**2 - 42*area_moment)/(35*length), 0, 0, -density*(11*area*length**2 - 21*area_moment)/210, 3*density*(3*area*length**2 + 28*area_moment)/(70*length), 0, 0, density*(13*area*length**2 + 42*area_moment)/420],
        [density*(11*area*length**2 - 21*area_moment)/210, 0, 0, -density*length*(area*length**2 - 14*area_moment)/105, density*(13*area*length**2 + 42*area_moment)/420, 0, 0, density*length*(3*area*length**2 - 14*area_moment)/420],
        [0, -density*(11*area*length**2 - 21*area_moment)/210, -density*length*(area*length**2 - 14*area_moment)/105, 0, 0, -density*(13*area*length**2 + 42*area_moment)/420, density*length*(3*area*length**2 - 14*area_moment)/420, 0],
        [0, 3*density*(3*area*length**2 + 28*area_moment)/(70*length), density*(13*area*length**2 + 42*area_moment)/420, 0, 0, density*(13*area*length**2 - 42*area_moment)/(35*length), -density*(11*area*length**2 - 21*area_moment)/210, 0],
        [3*density*(3*area*length**2 + 28*area_moment)/(70*length), 0, 0, -density*(13*area*length**2 + 42*area_moment)/420, density*(13*area*length**2 - 42*area_moment)/(35*length), 0, 0, density*(11*area*length**2 - 21*area_moment)/210],
        [-density*(13*area*length**2 + 42*area_moment)/420, 0, 0, density*length*(3*area*length**2 - 14*area_moment)/420, -density*(11*area*length**2 - 21*area_moment)/210, 0, 0, -density*length*(area*length**2 - 14*area_moment)/105],
        [0, density*(13*area*length**2 + 42*area_moment)/420, density*length*(3*area*length**2 - 14*area_moment)/420, 0, 0, density*(11*area*length**2 - 21*area_moment)/210, -density*length*(area*length**2 - 14*area_moment)/105, 0],
    ], dtype=float)
    out['K_bm_wy2'] = np.array([
        [-density*(13*area*length**2 - 42*area_moment)/(35*length), 0, 0, density*(11*area*length**2 - 21*area_moment)/210, -3*density*(3*area*length**2 + 28*area_moment)/(70*length), 0, 0, -density*(13*area*length**2 + 42*area_moment)/420],
        [0, -density*(13*area*length**2 - 42*area_moment)/(35*length), -density*(11*area*length**2 - 21*area_moment)/210, 0, 0, -3*density*(3*area*length**2 + 28*area_moment)/(70*length), density*(13*area*length**2 + 42*area_moment)/420, 0],
        [0, -density*(11*area*length**2 - 21*area_moment)/210, -density*length*(area*length**2 - 14*area_moment)/105, 0, 0, -density*(13*area*length**2 + 42*area_moment)/420, density*length*(3*area*length**2 - 14*area_moment)/420, 0],
        [density*(11*area*length**2 - 21*area_moment)/210, 0, 0, -density*length*(area*length**2 - 14*area_moment)/105, density*(13*area*length**2 + 42*area_moment)/420, 0, 0, density*length*(3*area*length**2 - 14*area_moment)/420],
        [-3*density*(3*area*length**2 + 28*area_moment)/(70*length), 0, 0, density*(13*area*length**2 + 42*area_moment)/420, -density*(13*area*length**2 - 42*area_moment)/(35*length), 0, 0, -density*(11*area*length**2 - 21*area_moment)/210],
        [0, -3*density*(3*area*length**2 + 28*area_moment)/(70*length), -density*(13*area*length**2 + 42*area_moment)/420, 0, 0, -density*(13*area*length**2 - 42*area_moment)/(35*length), density*(11*area*length**2 - 21*area_moment)/210, 0],
        [0, density*(13*area*length**2 + 42*area_moment)/420, density*length*(3*area*length**2 - 14*area_moment)/420, 0, 0, density*(11*area*length**2 - 21*area_moment)/210, -density*length*(area*length**2 - 14*area_moment)/105, 0],
        [-density*(13*area*length**2 + 42*area_moment)/420, 0, 0, density*length*(3*area*length**2 - 14*area_moment)/420, -density*(11*area*length**2 - 21*area_moment)/210, 0, 0, -density*length*(area*length**2 - 14*area_moment)/105],
    ], dtype=float)
    out['K_bm_wy_dot'] = np.array([
        [0, density*(13*area*length**2 - 42*area_moment)/(35*length), density*(11*area*length**2 - 21*area_moment)/210, 0, 0, 3*density*(3*area*length**2 + 28*area_moment)/(70*length), -density*(13*area*length**2 + 42*area_moment)/420, 0],
        [-density*(13*area*length**2 + 42*area_moment)/(35*length), 0, 0, density*(11*area*length**2 + 21*area_moment)/210, -3*density*(3*area*length**2 - 28*area_moment)/(70*length), 0, 0, -density*(13*area*length**2 - 42*area_moment)/420],
        [-density*(11*area*length**2 + 21*area_moment)/210, 0, 0, density*length*(area*length**2 + 14*area_moment)/105, -density*(13*area*length**2 - 42*area_moment)/420, 0, 0, -density*length*(3*area*length**2 + 14*area_moment)/420],
        [0, -density*(11*area*length**2 - 21*area_moment)/210, -density*length*(area*length**2 - 14*area_moment)/105, 0, 0, -density*(13*area*length**2 + 42*area_moment)/420, density*length*(3*area*length**2 - 14*area_moment)/420, 0],
        [0, 3*density*(3*area*length**2 + 28*area_moment)/(70*length), density*(13*area*length**2 + 42*area_moment)/420, 0, 0, density*(13*area*length**2 - 42*area_moment)/(35*length), -density*(11*area*length**2 - 21*area_moment)/210, 0],
        [-3*density*(3*area*length**2 - 28*area_moment)/(70*length), 0, 0, density*(13*area*length**2 - 42*area_moment)/420, -density*(13*area*length**2 + 42*area_moment)/(35*length), 0, 0, -density*(11*area*length**2 + 21*area_moment)/210],
        [density*(13*area*length**2 - 42*area_moment)/420, 0, 0, -density*length*(3*area*length**2 + 14*area_moment)/420, density*(11*area*length**2 + 21*area_moment)/210, 0, 0, density*length*(area*length**2 + 14*area_moment)/105],
        [0, density*(13*area*length**2 + 42*area_moment)/420, density*length*(3*area*length**2 - 14*area_moment)/420, 0, 0, density*(11*area*length**2 - 21*area_moment)/210, -density*length*(area*length**2 - 14*area_moment)/105, 0],
    ], dtype=float)
    out['K_bm_wz2'] = np.array([
        [-13*area*density*length/35, 0, 0, 11*area*density*length**2/210, -9*area*density*length/70, 0, 0, -13*area*density*length**2/420],
        [0, -6*area_moment*density/(5*length), -area_moment*density/10, 0, 0, 6*area_moment*density/(5*length), -area_moment*density/10, 0],
        [0, -area_moment*density/10, -2*area_moment*density*length/15, 0, 0, area_moment*density/10, area_moment*density*length/30, 0],
        [11*area*density*length**2/210, 0, 0, -area*density*length**3/105, 13*area*density*length**2/420, 0, 0, area*density*length**3/140],
        [-9*area*density*length/70, 0, 0, 13*area*density*length**2/420, -13*area*density*length/35, 0, 0, -11*area*density*length**2/210],
        [0, 6*area_moment*density/(5*length), area_moment*density/10, 0, 0, -6*area_moment*density/(5*length), area_moment*density/10, 0],
        [0, -area_moment*density/10, area_moment*density*length/30, 0, 0, area_moment*density/10, -2*area_moment*density*length/15, 0],
        [-13*area*density*length**2/420, 0, 0, area*density*length**3/140, -11*area*density*length**2/210, 0, 0, -area*density*length**3/105],
    ], dtype=float)
    out['K_e'] = np.array([
        [12*area*area_moment*shear_coefficient*shear_modulus*young_modulus/(length*(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus)), 0, 0, -6*area*area_moment*shear_coefficient*shear_modulus*young_modulus/(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus), -12*area*area_moment*shear_coefficient*shear_modulus*young_modulus/(length*(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus)), 0, 0, -6*area*area_moment*shear_coefficient*shear_modulus*young_modulus/(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus)],
        [0, 12*area*area_moment*shear_coefficient*shear_modulus*young_modulus/(length*(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus)), 6*area*area_moment*shear_coefficient*shear_modulus*young_modulus/(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus), 0, 0, -12*area*area_moment*shear_coefficient*shear_modulus*young_modulus/(length*(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus)), 6*area*area_moment*shear_coefficient*shear_modulus*young_modulus/(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus), 0],
        [0, 6*area*area_moment*shear_coefficient*shear_modulus*young_modulus/(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus), 4*area_moment*young_modulus*(area*length**2*shear_coefficient*shear_modulus + 3*area_moment*young_modulus)/(length*(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus)), 0, 0, -6*area*area_moment*shear_coefficient*shear_modulus*young_modulus/(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus), 2*area_moment*young_modulus*(area*length**2*shear_coefficient*shear_modulus - 6*area_moment*young_modulus)/(length*(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus)), 0],
        [-6*area*area_moment*shear_coefficient*shear_modulus*young_modulus/(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus), 0, 0, 4*area_moment*young_modulus*(area*length**2*shear_coefficient*shear_modulus + 3*area_moment*young_modulus)/(length*(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus)), 6*area*area_moment*shear_coefficient*shear_modulus*young_modulus/(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus), 0, 0, 2*area_moment*young_modulus*(area*length**2*shear_coefficient*shear_modulus - 6*area_moment*young_modulus)/(length*(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus))],
        [-12*area*area_moment*shear_coefficient*shear_modulus*young_modulus/(length*(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus)), 0, 0, 6*area*area_moment*shear_coefficient*shear_modulus*young_modulus/(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus), 12*area*area_moment*shear_coefficient*shear_modulus*young_modulus/(length*(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus)), 0, 0, 6*area*area_moment*shear_coefficient*shear_modulus*young_modulus/(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus)],
        [0, -12*area*area_moment*shear_coefficient*shear_modulus*young_modulus/(length*(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus)), -6*area*area_moment*shear_coefficient*shear_modulus*young_modulus/(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus), 0, 0, 12*area*area_moment*shear_coefficient*shear_modulus*young_modulus/(length*(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus)), -6*area*area_moment*shear_coefficient*shear_modulus*young_modulus/(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus), 0],
        [0, 6*area*area_moment*shear_coefficient*shear_modulus*young_modulus/(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus), 2*area_moment*young_modulus*(area*length**2*shear_coefficient*shear_modulus - 6*area_moment*young_modulus)/(length*(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus)), 0, 0, -6*area*area_moment*shear_coefficient*shear_modulus*young_modulus/(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus), 4*area_moment*young_modulus*(area*length**2*shear_coefficient*shear_modulus + 3*area_moment*young_modulus)/(length*(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus)), 0],
        [-6*area*area_moment*shear_coefficient*shear_modulus*young_modulus/(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus), 0, 0, 2*area_moment*young_modulus*(area*length**2*shear_coefficient*shear_modulus - 6*area_moment*young_modulus)/(length*(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus)), 6*area*area_moment*shear_coefficient*shear_modulus*young_modulus/(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus), 0, 0, 4*area_moment*young_modulus*(area*length**2*shear_coefficient*shear_modulus + 3*area_moment*young_modulus)/(length*(area*length**2*shear_coefficient*shear_modulus + 12*area_moment*young_modulus))],
    ], dtype=float)
    out['K_geo_0'] = np.array([
        [6/(5*length), 0, 0, -1/10, -6/(5*length), 0, 0, -1/10],
        [0, 6/(5*length), 1/10, 0, 0, -6/(5*length), 1/10, 0],
        [0, 1/10, 2*length/15, 0, 0, -1/10, -length/30, 0],
        [-1/10, 0, 0, 2*length/15, 1/10, 0, 0, -length/30],
        [-6/(5*length), 0, 0, 1/10, 6/(5*length), 0, 0, 1/10],
        [0, -6/(5*length), -1/10, 0, 0, 6/(5*length), -1/10, 0],
        [0, 1/10, -length/30, 0, 0, -1/10, 2*length/15, 0],
        [-1/10, 0, 0, -length/30, 1/10, 0, 0, 2*length/15],
    ], dtype=float)
    out['K_geo_1'] = np.array([
        [3/(5*length), 0, 0, -1/10, -3/(5*length), 0, 0, 0],
        [0, 3/(5*length), 1/10, 0, 0, -3/(5*length), 0, 0],
        [0, 1/10, length/30, 0, 0, -1/10, -length/60, 0],
        [-1/10, 0, 0, length/30, 1/10, 0, 0, -length/60],
        [-3/(5*length), 0, 0, 1/10, 3/(5*length), 0, 0, 0],
        [0, -3/(5*length), -1/10, 0, 0, 3/(5*length), 0, 0],
        [0, 0, -length/60, 0, 0, 0, length/10, 0],
        [0, 0, 0, -length/60, 0, 0, 0, length/10],
    ], dtype=float)
    out['K_geo_2'] = np.array([
        [12/(35*length), 0, 0, -1/14, -12/(35*length), 0, 0, 1/35],
        [0, 12/(35*length), 1/14, 0, 0, -12/(35*length), -1/35, 0],
        [0, 1/14, 2*length/105, 0, 0, -1/14, -length/70, 0],
        [-1/14, 0, 0, 2*length/105, 1/14, 0, 0, -length/70],
        [-12/(35*length), 0, 0, 1/14, 12/(35*length), 0, 0, -1/35],
        [0, -12/(35*length), -1/14, 0, 0, 12/(35*length), 1/35, 0],
        [0, -1/35, -length/70, 0, 0, 1/35, 3*length/35, 0],
        [1/35, 0, 0, -length/70, -1/35, 0, 0, 3*length/35],
    ], dtype=float)
    out['M'] = np.array([
        [density*(13*area*length**2 + 42*area_moment)/(35*length), 0, 0, -density*(11*area*length**2 + 21*area_moment)/210, 3*density*(3*area*length**2 - 28*area_moment)/(70*length), 0, 0, density*(13*area*length**2 - 42*area_moment)/420],
        [0, density*(13*area*length**2 + 42*area_moment)/(35*length), density*(11*area*length**2 + 21*area_moment)/210, 0, 0, 3*density*(3*area*length**2 - 28*area_moment)/(70*length), -density*(13*area*length**2 - 42*area_moment)/420, 0],
        [0, density*(11*area*length**2 + 21*area_moment)/210, density*length*(area*length**2 + 14*area_moment)/105, 0, 0, density*(13*area*length**2 - 42*area_moment)/420, -density*length*(3*area*length**2 + 14*area_moment)/420, 0],
        [-density*(11*area*length**2 + 21*area_moment)/210, 0, 0, density*length*(area*length**2 + 14*area_moment)/105, -density*(13*area*length**2 - 42*area_moment)/420, 0, 0, -density*length*(3*area*length**2 + 14*area_moment)/420],
        [3*density*(3*area*length**2 - 28*area_moment)/(70*length), 0, 0, -density*(13*area*length**2 - 42*area_moment)/420, density*(13*area*length**2 + 42*area_moment)/(35*length), 0, 0, density*(11*area*length**2 + 21*area_moment)/210],
        [0, 3*density*(3*area*length**2 - 28*area_moment)/(70*length), density*(13*area*length**2 - 42*area_moment)/420, 0, 0, density*(13*area*length**2 + 42*area_moment)/(35*length), -density*(11*area*length**2 + 21*area_moment)/210, 0],
        [0, -density*(13*area*length**2 - 42*area_moment)/420, -density*length*(3*area*length**2 + 14*area_moment)/420, 0, 0, -density*(11*area*length**2 + 21*area_moment)/210, density*length*(area*length**2 + 14*area_moment)/105, 0],
        [density*(13*area*length**2 - 42*area_moment)/420, 0, 0, -density*length*(3*area*length**2 + 14*area_moment)/420, density*(11*area*length**2 + 21*area_moment)/210, 0, 0, density*length*(area*length**2 + 14*area_moment)/105],
    ], dtype=float)
    out['M_ro'] = np.array([
        [6*area_moment*density/(5*length), 0, 0, -area_moment*density/10, -6*area_moment*density/(5*length), 0, 0, -area_moment*density/10],
        [0, 6*area_moment*density/(5*length), area_moment*density/10, 0, 0, -6*area_moment*density/(5*length), area_moment*density/10, 0],
        [0, area_moment*density/10, 2*area_moment*density*length/15, 0, 0, -area_moment*density/10, -area_moment*density*length/30, 0],
        [-area_moment*density/10, 0, 0, 2*area_moment*density*length/15, area_moment*density/10, 0, 0, -area_moment*density*length/30],
        [-6*area_moment*density/(5*length), 0, 0, area_moment*density/10, 6*area_moment*density/(5*length), 0, 0, area_moment*density/10],
        [0, -6*area_moment*density/(5*length), -area_moment*density/10, 0, 0, 6*area_moment*density/(5*length), -area_moment*density/10, 0],
        [0, area_moment*density/10, -area_moment*density*length/30, 0, 0, -area_moment*density/10, 2*area_moment*density*length/15, 0],
        [-area_moment*density/10, 0, 0, -area_moment*density*length/30, area_moment*density/10, 0, 0, 2*area_moment*density*length/15],
    ], dtype=float)
    out['M_tr'] = np.array([
        [13*area*density*length/35, 0, 0, -11*area*density*length**2/210, 9*area*density*length/70, 0, 0, 13*area*density*length**2/420],
        [0, 13*area*density*length/35, 11*area*density*length**2/210, 0, 0, 9*area*density*length/70, -13*area*density*length**2/420, 0],
        [0, 11*area*density*length**2/210, area*density*length**3/105, 0, 0, 13*area*density*length**2/420, -area*density*length**3/140, 0],
        [-11*area*density*length**2/210, 0, 0, area*density*length**3/105, -13*area*density*length**2/420, 0, 0, -area*density*length**3/140],
        [9*area*density*length/70, 0, 0, -13*area*density*length**2/420, 13*area*density*length/35, 0, 0, 11*area*density*length**2/210],
        [0, 9*area*density*length/70, 13*area*density*length**2/420, 0, 0, 13*area*density*length/35, -11*area*density*length**2/210, 0],
        [0, -13*area*density*length**2/420, -area*density*length**3/140, 0, 0, -11*area*density*length**2/210, area*density*length**3/105, 0],
        [13*area*density*length**2/420, 0, 0, -area*density*length**3/140, 11*area*density*length**2/210, 0, 0, area*density*length**3/105],
    ], dtype=float)
    return out
