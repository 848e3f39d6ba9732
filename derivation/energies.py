"""Energies of a rotor cross-section, a rigid disc and a discrete unbalance on a moving base.

All energies are written for one *section* at axial coordinate y of the base frame R, with
the section DOFs (u, w, theta, phi) of :mod:`derivation.kinematics`:

* :func:`section_kinetic_energy`: a rigid, axisymmetric thin body of mass ``mass`` (kg),
  diametral inertia ``diametral`` and polar inertia ``polar`` (kg m^2). With (m, I_d, I_p)
  it is the rigid disc (eq. A.17 - A.28); with (rho S, rho I, 2 rho I) per unit length it
  is the kinetic energy density of a shaft slice (Rayleigh beam, as Lalanne & Ferraris).
  T = 1/2 m |v_c|^2 + 1/2 I_d (w'_x^2 + w'_z^2) + 1/2 I_p (w'_y + psi_dot)^2, with v_c the
  Galilean velocity of the centre and w' the Galilean angular velocity of the non-spinning
  section frame (components in that frame), truncated to second order in the DOFs.
* :func:`unbalance_kinetic_energy`: a point mass m_u at radius d in the spinning section,
  at phase eta: only the cross term m_u v_c . v_rel, linear in the product m_u d and
  truncated to first order in the DOFs, is kept. The term 1/2 m_u |v_c|^2 is the kinetic
  energy of a point mass on the axis (model it as a disc if it matters) and 1/2 m_u |v_rel|^2
  is of order m_u d^2 and independent of the DOFs to first order; terms of order m_u d q^2
  (unbalance-induced parametric stiffness) are neglected as in the seed and in Lalanne &
  Ferraris, since m_u d is small against the rotor's mass times its deflection scale.
* :func:`gravity_potential`: U = -m g . r_c with the gravity vector (g_x, g_y, g_z) given in R
  (m/s^2), so that a rotated base may supply the rotated gravity.
"""

from __future__ import annotations

import sympy as sp

from . import kinematics as kin


def section_kinetic_energy(mass, diametral, polar, y):
    om, _ = kin.section_angular_velocity()
    v = kin.galilean_velocity(kin.section_position(y))
    translational = sp.Rational(1, 2) * mass * (v.T * v)[0]
    spin = om[1] + kin.spin_angle.diff(kin.t)
    rotational = sp.Rational(1, 2) * diametral * (om[0] ** 2 + om[2] ** 2) \
        + sp.Rational(1, 2) * polar * spin**2
    return kin.truncate(translational + rotational, 2)


def unbalance_kinetic_energy(mass_radius, phase, y):
    """Cross term m_u v_c . (omega x rho + rho_dot) with rho = R' R_y(psi + eta) (0, 0, d)."""
    _, r_prime = kin.section_angular_velocity()
    psi = kin.spin_angle
    # R_y(psi + eta) applied to e_z, with the sum expanded so that the element vectors carry
    # cos(eta), sin(eta) and the force coefficients carry cos(psi), sin(psi).
    c = sp.cos(psi) * sp.cos(phase) - sp.sin(psi) * sp.sin(phase)
    s = sp.sin(psi) * sp.cos(phase) + sp.cos(psi) * sp.sin(phase)
    rho_hat = r_prime * sp.Matrix([s, 0, c])
    v_rel = kin.base_angular_velocity().cross(rho_hat) + rho_hat.diff(kin.t)
    v_c = kin.galilean_velocity(kin.section_position(y))
    return kin.truncate(mass_radius * (v_c.T * v_rel)[0], 1)


gravity_x, gravity_y, gravity_z = sp.symbols("g_x g_y g_z", real=True)


def gravity_potential(mass, y):
    r = kin.section_position(y)
    return kin.truncate(-mass * (gravity_x * r[0] + gravity_y * r[1] + gravity_z * r[2]), 2)
