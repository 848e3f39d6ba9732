"""Rotor / touchdown-bearing contact kinematics in one TDB plane (seed 2.5.1, eq. 2.70 - 2.76).

All functions use CasADi operations only and work on SX/MX symbols and on floats alike.

Frame (docs/ARCHITECTURE.md): lateral x (horizontal), z (vertical, up), spin axis y, the
triad (x, y, z) right-handed. A positive spin speed Omega turns the rotor about +y, so a
surface point at the unit radial direction n moves along

    t = e_y x n = (n_z, 0, -n_x),

which is the seed's tangent of eq. 2.71. With this t:

- the relative whirl velocity of eq. 2.75, w_rs = t . (v_r - v_s), is positive for a
  forward whirl (same sense as the spin) and negative for a backward whirl. (The seed writes
  w_rs = r_rs d(gamma_rs)/dt with gamma_rs = atan((z_r - z_s)/(x_r - x_s)), eq. 2.76; that
  angle grows from x towards z, i.e. against the spin, so that identity holds with a minus
  sign. Eq. 2.75 itself, the formula we implement, is right.)
- the sliding velocity of the rotor surface on the inner-race surface at the contact point is

      v_s = Omega R_rotor + w_rs - Omega_tdb R_inner_race,

  the rotor material point moving at v_r + Omega R_rotor t and the race material point at
  v_s + Omega_tdb R_ir t.

The distance r_rs of eq. 2.73 is regularised, sqrt(dx^2 + dz^2 + eps^2), so that n, t and
the rates stay finite (and smooth) when the rotor is exactly centred; eps (m) is far below
any clearance (default 1 nm) and changes the penetration by eps^2 / (2 r) at most.

The seed's Lagrange-multiplier constraint, eq. 2.77, is misprinted (h_r = x^2 + y^2 - delta_0
must read x^2 + z^2 - delta_0^2); the penalty formulation used here does not need it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca

#: default regularisation length of the centre distance (m)
DISTANCE_REGULARISATION = 1e-9


@dataclass
class ContactKinematics:
    """Kinematic quantities of one rotor/stator contact plane (SI units).

    normal_x, normal_z: n of eq. 2.70 (from stator centre to rotor centre);
    tangent_x, tangent_z: t of eq. 2.71; distance: r_rs of eq. 2.73 (m);
    penetration: delta_rs = r_rs - delta_0 of eq. 2.72 (m, > 0 in contact);
    penetration_rate: eq. 2.74 (m/s); whirl_velocity: w_rs of eq. 2.75 (m/s);
    sliding_velocity: v_s of the rotor surface on the race surface along t (m/s).
    """

    normal_x: Any
    normal_z: Any
    tangent_x: Any
    tangent_z: Any
    distance: Any
    penetration: Any
    penetration_rate: Any
    whirl_velocity: Any
    sliding_velocity: Any


def contact_kinematics(x, z, x_dot, z_dot, *, clearance, centre_x=0.0, centre_z=0.0,
                       centre_x_dot=0.0, centre_z_dot=0.0, speed=0.0, rotor_radius=0.0,
                       race_speed=0.0, race_radius=0.0,
                       regularisation=DISTANCE_REGULARISATION) -> ContactKinematics:
    """Eq. 2.70 - 2.75 plus the sliding velocity.

    x, z, x_dot, z_dot: rotor centre at the TDB plane (m, m/s, base frame);
    centre_*: the stator (inner race) centre, e.g. the misalignment offsets of the TDB or
    the inner-race DOFs of the four-DOF model (m, m/s); clearance: delta_0 (m);
    speed: rotor spin Omega (rad/s); rotor_radius: rotor surface radius at the TDB (m);
    race_speed: Omega_tdb (rad/s); race_radius: inner-race bore radius R_ir (m).
    """
    dx = x - centre_x
    dz = z - centre_z
    dvx = x_dot - centre_x_dot
    dvz = z_dot - centre_z_dot
    distance = ca.sqrt(dx * dx + dz * dz + regularisation * regularisation)  # eq. 2.73
    nx = dx / distance                                                       # eq. 2.70
    nz = dz / distance
    tx = nz                                                                  # eq. 2.71
    tz = -nx
    penetration = distance - clearance                                       # eq. 2.72
    penetration_rate = (dx * dvx + dz * dvz) / distance                      # eq. 2.74
    whirl_velocity = (dvx * dz - dvz * dx) / distance                        # eq. 2.75
    sliding = speed * rotor_radius + whirl_velocity - race_speed * race_radius
    return ContactKinematics(nx, nz, tx, tz, distance, penetration, penetration_rate,
                             whirl_velocity, sliding)


def contact_force_components(kinematics: ContactKinematics, normal_force, tangential_force):
    """Force on the rotor (fx, fz) in N from the normal force f_n >= 0 (pushing the rotor
    back towards the stator centre, along -n) and the signed tangential force f_t along t."""
    fx = -normal_force * kinematics.normal_x + tangential_force * kinematics.tangent_x
    fz = -normal_force * kinematics.normal_z + tangential_force * kinematics.tangent_z
    return fx, fz
