"""Tangential contact laws of the TDB (seed 2.5.3, eq. 2.91 - 2.93), CasADi operations.

Each law returns a *signed* friction coefficient mu(v_s), odd in the sliding velocity v_s
(m/s, :mod:`codegen.tdb.kinematics`); the tangential force on the rotor along t is

    f_t = -mu(v_s) f_n - c_t w_rs g(delta),

opposing the sliding (eq. 2.91) plus the optional viscous term of the contact law that
counteracts the whirl (seed 3.2.2; c_t in N s/m, g the contact entry step so that it acts
only in contact).
"""

from __future__ import annotations

import math

import casadi as ca


def coulomb(sliding_velocity, coefficient):
    """Eq. 2.91: mu sign(v_s) (non-smooth; reference only)."""
    return coefficient * ca.sign(sliding_velocity)


def regularised_coulomb(sliding_velocity, coefficient, reference_velocity):
    """Eq. 2.92: mu (2/pi) atan(v_s / v_ref) (-)."""
    return coefficient * (2.0 / math.pi) * ca.atan(sliding_velocity / reference_velocity)


def stribeck(sliding_velocity, dry, dynamic, reference_velocity):
    """Eq. 2.93 (Duran et al.): signed coefficient, slope 1/v_ref at v_s = 0, peak mu_dry at
    |v_s| = 2 v_ref mu_dyn / (s (1 - s)) with s = sqrt(1 - mu_dyn/mu_dry), tending to mu_dyn.

    Requires 0 < dynamic <= dry. (Peak and asymptote are derived in
    tests/test_tdb_friction.py.)
    """
    s = ca.sqrt(1.0 - dynamic / dry)
    a = 1.0 - s
    b = 1.0 + s
    y = ca.fabs(sliding_velocity) / (2.0 * reference_velocity * dynamic) * a
    return sliding_velocity / (2.0 * reference_velocity) * (a / (1.0 + y) + b / (1.0 + y) ** 2)


def tangential_force(normal_force, friction_coefficient, whirl_velocity=0.0,
                     tangential_damping=0.0, contact_gate=0.0):
    """f_t on the rotor along t (N): -mu f_n - c_t w_rs g."""
    return (-friction_coefficient * normal_force
            - tangential_damping * whirl_velocity * contact_gate)
