"""Run-time API of the derived element matrices (no SymPy import; wraps derivation/generated).

Equations of one element (eq. 2.4 / A.1), signs as M q_dd + C q_d + K q = F::

    M q_dd + sum_c c * C_c q_d + (K_e + sum_k k * K_k) q = sum_f f * F_f

where each matrix name (``C_g``, ``C_bm_wy``, ``K_Omega_dot``, ``K_bm_wx2``, ...) multiplies
the scalar given in :data:`MATRIX_COEFFICIENTS` (evaluate them with
:func:`matrix_coefficients`) and each force-vector name multiplies the scalar of
:func:`force_coefficients`. DOF order: shaft (u1, w1, theta1, phi1, u2, w2, theta2, phi2),
disc and unbalance (u, w, theta, phi); u along x, w along z, theta = dw/dy, phi = -du/dy.

Element functions
-----------------
``shaft(length, outer_diameter, inner_diameter, density, young_modulus, shear_modulus,
shear_coefficient, position=0.0)`` -> dict of 8x8 matrices and 8-vectors;
``disc(mass, diametral_inertia, polar_inertia, position=0.0)`` -> 4x4 and 4-vectors;
``unbalance(mass_radius, phase, position=0.0)`` -> 4-vectors. ``position`` is the axial
coordinate y (m) of the first node (of the disc, of the unbalance) in the base frame.

Matrix keys (all elements where they are non-zero)
-------------------------------------------------
- ``M`` = ``M_tr`` + ``M_ro`` (kg, kg m^2): mass, translational and rotary parts (A.13, A.36).
- ``K_e`` (N/m): shaft bending + shear stiffness, shear factor a = 12 E I/(k_S G S l^2).
- ``C_g``: gyroscopic, times Omega (A.19, A.41).
- ``K_Omega_dot``: times Omega_dot (A.21, A.44).
- ``C_bm_wy``: times omega_y (A.20, A.42).
- ``K_bm_wy_dot``: times omega_y_dot (A.22, A.45); ``K_bm_Omega_wy``: times Omega omega_y;
  ``K_bm_wx2``, ``K_bm_wy2``, ``K_bm_wz2``: times omega_x^2, omega_y^2, omega_z^2;
  ``K_bm_wxwz``: times omega_x omega_z (A.23 - A.27, A.46 - A.50). These are the
  kinetic ("re") parts only.
- ``K_geo_0``, ``K_geo_1``, ``K_geo_2`` (shaft, 1/m): geometric stiffness per unit axial
  tension, for a tension N(s) = n0 + n1 s/l + n2 (s/l)^2 along the element the stiffness is
  n0 K_geo_0 + n1 K_geo_1 + n2 K_geo_2. They are not in MATRIX_COEFFICIENTS: the tension
  comes from :func:`derivation.axial_force.tension_coefficients` (per unit of the load
  factors of :func:`derivation.axial_force.axial_load_factors`: "rotation" =
  omega_x^2 + omega_z^2 and "axial" = g_y - a_Oy, the axial acceleration of the base origin
  with its Coriolis and centripetal parts); this replaces eq. A.51, see docs/errata.md.

Force keys
----------
``F_<family>_<monomial>`` multiplies the monomial of the base kinematics in its name, see
:data:`FORCE_COEFFICIENTS` for its exact expression. Families: ``F_g_gx``, ``F_g_gz``
(gravity, times the components of the gravity vector in the base frame, F_g);
``F_bm_...`` (base translation and rotation, A.16, A.52: e.g. ``F_bm_x0_ddot`` times
x0_ddot, ``F_bm_wy_z0_dot`` times omega_y z0_dot, ``F_bm_Omega_wx`` times Omega omega_x);
``F_mu_...`` (unbalance with spin only, A.2, e.g. ``F_mu_Omega2_cos_psi`` times
Omega^2 cos(psi), ``F_mu_Omega_dot_sin_psi`` times Omega_dot sin(psi));
``F_mu_bm_...`` (unbalance with base motion, A.4, e.g. ``F_mu_bm_wx2_cos_psi``).
The total force is ``sum(element[k] * coefficients[k] for k in element if k.startswith("F_"))``.
"""

from __future__ import annotations

import math

import numpy as np

from onboard.errors import InputError

from .generated import coefficients as _coefficients
from .generated import disc as _disc
from .generated import shaft as _shaft
from .generated import shaft_timoshenko as _shaft_timoshenko
from .generated import unbalance as _unbalance

#: matrix name -> the scalar (Python expression in the argument names of
#: :func:`force_coefficients`) that multiplies it; ``M``, ``M_tr``, ``M_ro``, ``K_e`` -> "1".
MATRIX_COEFFICIENTS = dict(_coefficients.MATRIX_COEFFICIENTS)
#: force-vector name -> the scalar that multiplies it (same argument names).
FORCE_COEFFICIENTS = dict(_coefficients.FORCE_COEFFICIENTS)

STANDARD_GRAVITY = 9.80665  # m/s^2

#: shaft element formulations, name -> generated function (same arguments, same term names):
#: "seed_hermite": Appendix A (Hermite functions in the kinetic energy, eq. A.33 - A.34; shear
#: in the stiffness only; derivation/shaft.py); "timoshenko": the consistent element of Nelson
#: (1980) / Friswell et al. (2010, ch. 5), shear-dependent shape functions in every term
#: (derivation/shaft_timoshenko.py, docs/timoshenko_element.md)
SHAFT_ELEMENTS = {"seed_hermite": _shaft.shaft_terms,
                  "timoshenko": _shaft_timoshenko.shaft_timoshenko_terms}


def _positive(field, value, unit, allow_zero=False):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(None, field, value, f"a number in {unit}") from None
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        raise InputError(None, field, value, f"a {'non-negative' if allow_zero else 'positive'} "
                         f"value in {unit}")
    return v


def _finite(field, value, unit):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(None, field, value, f"a number in {unit}") from None
    if not math.isfinite(v):
        raise InputError(None, field, value, f"a finite number in {unit}")
    return v


def shaft(*, length, outer_diameter, inner_diameter=0.0, density, young_modulus,
          shear_modulus, shear_coefficient, position=0.0, element="seed_hermite"):
    """Terms of a two-node Timoshenko shaft element (circular tube), dict name -> array.

    Parameters (SI): length l (m), outer/inner diameter (m), density rho (kg/m^3), Young
    and shear moduli E, G (Pa), shear coefficient k_S (-), position y_i of node 1 (m);
    ``element``: the formulation, a key of :data:`SHAFT_ELEMENTS` (same term names).
    S = pi (D^2 - d^2)/4, I = pi (D^4 - d^4)/64 (diametral second moment of area).
    """
    if not isinstance(element, str) or element not in SHAFT_ELEMENTS:
        raise InputError(None, "shaft.element", element, "one of: " + ", ".join(SHAFT_ELEMENTS))
    length = _positive("shaft.length", length, "m")
    outer = _positive("shaft.outer_diameter", outer_diameter, "m")
    inner = _positive("shaft.inner_diameter", inner_diameter, "m", allow_zero=True)
    if inner >= outer:
        raise InputError(None, "shaft.inner_diameter", inner_diameter,
                         f"less than the outer diameter {outer} m")
    area = math.pi * (outer**2 - inner**2) / 4
    area_moment = math.pi * (outer**4 - inner**4) / 64
    return SHAFT_ELEMENTS[element](
        length, _positive("shaft.density", density, "kg/m^3"), area, area_moment,
        _positive("shaft.young_modulus", young_modulus, "Pa"),
        _positive("shaft.shear_modulus", shear_modulus, "Pa"),
        _positive("shaft.shear_coefficient", shear_coefficient, "-"),
        _finite("shaft.position", position, "m"))


def disc(*, mass, diametral_inertia, polar_inertia, position=0.0):
    """Terms of a rigid symmetric disc (mass kg, inertias kg m^2, position m): 4x4, 4-vectors."""
    return _disc.disc_terms(
        _positive("disc.mass", mass, "kg", allow_zero=True),
        _positive("disc.diametral_inertia", diametral_inertia, "kg m^2", allow_zero=True),
        _positive("disc.polar_inertia", polar_inertia, "kg m^2", allow_zero=True),
        _finite("disc.position", position, "m"))


def unbalance(*, mass_radius, phase, position=0.0):
    """Force vectors (4) of an unbalance m_u r_u (kg m) at phase eta (rad), position y (m)."""
    return _unbalance.unbalance_terms(
        _positive("unbalance.mass_radius", mass_radius, "kg m", allow_zero=True),
        _finite("unbalance.phase", phase, "rad"), _finite("unbalance.position", position, "m"))


def _trig(angle):
    """(cos, sin) of ``angle`` for floats, numpy arrays and CasADi SX/MX/DM."""
    if type(angle).__module__.startswith("casadi"):
        import casadi
        return casadi.cos(angle), casadi.sin(angle)
    return np.cos(angle), np.sin(angle)


def _kinematics(x0, y0, z0, x0_dot, y0_dot, z0_dot, x0_ddot, y0_ddot, z0_ddot, omega_x,
                omega_y, omega_z, omega_x_dot, omega_y_dot, omega_z_dot, Omega, Omega_dot,
                spin_angle, gravity_x, gravity_y, gravity_z):
    cos_psi, sin_psi = _trig(spin_angle)
    return dict(x0=x0, y0=y0, z0=z0, x0_dot=x0_dot, y0_dot=y0_dot, z0_dot=z0_dot,
                x0_ddot=x0_ddot, y0_ddot=y0_ddot, z0_ddot=z0_ddot, omega_x=omega_x,
                omega_y=omega_y, omega_z=omega_z, omega_x_dot=omega_x_dot,
                omega_y_dot=omega_y_dot, omega_z_dot=omega_z_dot, Omega=Omega,
                Omega_dot=Omega_dot, cos_psi=cos_psi, sin_psi=sin_psi,
                gravity_x=gravity_x, gravity_y=gravity_y, gravity_z=gravity_z)


def force_coefficients(*, x0=0.0, y0=0.0, z0=0.0, x0_dot=0.0, y0_dot=0.0, z0_dot=0.0,
                       x0_ddot=0.0, y0_ddot=0.0, z0_ddot=0.0, omega_x=0.0, omega_y=0.0,
                       omega_z=0.0, omega_x_dot=0.0, omega_y_dot=0.0, omega_z_dot=0.0,
                       Omega=0.0, Omega_dot=0.0, spin_angle=0.0, gravity_x=0.0,
                       gravity_y=0.0, gravity_z=-STANDARD_GRAVITY):
    """Scalars multiplying each force vector: dict name -> value (+ - * and sin/cos only).

    Base kinematics (seed eq. 2.1): x0, y0, z0 (m) the components in the base frame R of
    the vector from the Galilean origin to the base origin O, their first and second time
    derivatives of the components (m/s, m/s^2); omega_x, omega_y, omega_z (rad/s) the base
    angular velocity in R and omega_*_dot (rad/s^2) the derivatives of those components;
    Omega, Omega_dot (rad/s, rad/s^2) the spin speed and acceleration; spin_angle psi (rad);
    gravity_* (m/s^2) the gravity vector in R (default: 9.80665 m/s^2 along -z). Every
    argument may be a float, a numpy array or a CasADi SX/MX symbol.
    """
    kin = _kinematics(x0, y0, z0, x0_dot, y0_dot, z0_dot, x0_ddot, y0_ddot, z0_ddot,
                      omega_x, omega_y, omega_z, omega_x_dot, omega_y_dot, omega_z_dot,
                      Omega, Omega_dot, spin_angle, gravity_x, gravity_y, gravity_z)
    return _coefficients.force_coefficients(**kin)


def matrix_coefficients(*, omega_x=0.0, omega_y=0.0, omega_z=0.0, omega_x_dot=0.0,
                        omega_y_dot=0.0, omega_z_dot=0.0, Omega=0.0, Omega_dot=0.0, **_ignored):
    """Scalars multiplying each matrix of :data:`MATRIX_COEFFICIENTS` (dict name -> value).

    Accepts the same keywords as :func:`force_coefficients` (unused ones are ignored)."""
    kin = _kinematics(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, omega_x, omega_y, omega_z,
                      omega_x_dot, omega_y_dot, omega_z_dot, Omega, Omega_dot, 0.0, 0.0, 0.0,
                      0.0)
    return _coefficients.matrix_coefficients(**kin)


def assemble_element(terms, **kinematics):
    """(M, C, K, F) of one element for the given kinematics (numbers), a convenience for
    tests and small studies; the engine assembles the named terms itself. The geometric
    stiffness (K_geo_*) is not included."""
    mc = matrix_coefficients(**kinematics)
    fc = force_coefficients(**kinematics)
    n = next(iter(terms.values())).shape[0]
    M = np.zeros((n, n))
    C = np.zeros((n, n))
    K = np.zeros((n, n))
    F = np.zeros(n)
    for name, value in terms.items():
        if name.startswith("F_"):
            F = F + fc[name] * value
        elif name in ("M_tr", "M_ro") or name.startswith("K_geo"):
            continue
        elif name == "M":
            M = M + value
        elif name.startswith("C_"):
            C = C + mc[name] * value
        else:
            K = K + mc[name] * value
    return M, C, K, F
