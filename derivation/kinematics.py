"""Kinematics of a rotor section on a moving rigid base (seed 2.1, eq. 2.1), symbolic.

Frames (docs/ARCHITECTURE.md): the Galilean frame R^g, the base frame R(x, y, z) attached to
the rigid support (spin axis y, z up) and the section frame of a rotor cross-section.

* Base: the vector O^g O has components (x0, y0, z0) in R and the base angular velocity
  has components (omega_x, omega_y, omega_z) in R (eq. 2.1), all arbitrary functions of t.
  The Galilean velocity of a point with R-components r is then
  ``v = d/dt(r_O) + omega x r_O + d/dt(r) + omega x r`` (time derivatives of components).
* Section: its centre is at r_c = (u, y, w) in R. Its orientation relative to R is the
  rotation sequence of Lalanne & Ferraris: phi about z, then theta about the new x, then the
  spin angle psi about the new y (psi_dot = Omega). With theta = dw/dy and phi = -du/dy
  (eq. A.32) this is the sequence that gives the K_Omega_dot matrix of eq. A.21 (entry
  (phi, theta) = +I_p).

Everything here is exact in the rotor DOFs; :func:`truncate` keeps the Taylor expansion to
a given order in the small quantities (u, w, theta, phi and their rates), which is how the
energies are kept "second order in q, q_dot" while the base motion and the spin stay
arbitrary.
"""

from __future__ import annotations

import sympy as sp

t = sp.Symbol("t", real=True)

# Base kinematics (functions of time) and spin.
x0, y0, z0 = (sp.Function(n, real=True)(t) for n in ("x0", "y0", "z0"))
omega_x, omega_y, omega_z = (sp.Function(n, real=True)(t) for n in ("omega_x", "omega_y", "omega_z"))
spin_speed = sp.Function("Omega", real=True)(t)
spin_angle = sp.Function("psi", real=True)(t)

# Section DOFs (functions of time).
u, w, theta, phi = (sp.Function(n, real=True)(t) for n in ("u", "w", "theta", "phi"))
SECTION_DOFS = (u, w, theta, phi)

#: bookkeeping parameter of the small quantities
epsilon = sp.Symbol("epsilon", positive=True)


def base_angular_velocity():
    return sp.Matrix([omega_x, omega_y, omega_z])


def base_origin():
    return sp.Matrix([x0, y0, z0])


def galilean_velocity(r):
    """Galilean velocity (components in R) of the point with R-components ``r`` (m/s)."""
    om = base_angular_velocity()
    r_o = base_origin()
    return r_o.diff(t) + om.cross(r_o) + r.diff(t) + om.cross(r)


def small(expr):
    """Mark the section DOFs as small: u -> epsilon u, ... (for truncation)."""
    return expr.subs({d: epsilon * d for d in SECTION_DOFS}, simultaneous=True)


def truncate(expr, order, keep_epsilon=False):
    """Taylor-truncate ``expr`` to ``order`` in epsilon, then set epsilon = 1 (unless
    ``keep_epsilon``, for intermediate results that are multiplied further).

    ``expr`` must be polynomial in epsilon after the trigonometric functions of the small
    angles have been replaced by their polynomial expansions (see :func:`small_rotation`).
    """
    expr = sp.expand(expr)
    poly = sp.Poly(expr, epsilon)
    out = 0
    for (power,), coeff in poly.terms():
        if power <= order:
            out += coeff * (epsilon**power if keep_epsilon else 1)
    return sp.expand(out)


def _series_trig(angle):
    """sin and cos of a small angle to second order (enough for energies of order 2)."""
    return angle, 1 - angle**2 / 2


def small_rotation_matrix():
    """Rotation R_rel = R_z(phi) R_x(theta) of the section (before spin), with the small
    angles multiplied by epsilon and sin/cos expanded to second order."""
    sth, cth = _series_trig(epsilon * theta)
    sph, cph = _series_trig(epsilon * phi)
    rz = sp.Matrix([[cph, -sph, 0], [sph, cph, 0], [0, 0, 1]])
    rx = sp.Matrix([[1, 0, 0], [0, cth, -sth], [0, sth, cth]])
    return rz, rx


def section_angular_velocity():
    """Galilean angular velocity of the (non-spinning) section frame R' = R_z(phi) R_x(theta),
    components in R', truncated to second order; and the spin rate about y' (rad/s).

    omega' = R'^T omega_base + theta_dot e_x' + phi_dot R_x(theta)^T e_z, and the spinning
    section has in addition psi_dot along y'.
    """
    rz, rx = small_rotation_matrix()
    r_prime = (rz * rx).applyfunc(lambda e: truncate(e, 2, keep_epsilon=True))
    om = r_prime.T * base_angular_velocity()
    om += sp.Matrix([epsilon * theta.diff(t), 0, 0])
    om += rx.T * sp.Matrix([0, 0, epsilon * phi.diff(t)])
    om = om.applyfunc(lambda e: truncate(e, 2, keep_epsilon=True))
    return om, r_prime


def section_position(y):
    """Centre of the section at axial coordinate y (m): (u, y, w) in R, u, w small."""
    return sp.Matrix([epsilon * u, y, epsilon * w])
