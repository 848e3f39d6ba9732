"""TDB rotational dynamics (seed 2.4.2, eq. 2.53 - 2.69).

One state per TDB, the inner-race speed Omega_tdb (rad/s):

    J_eq dOmega_tdb/dt + Phi Omega_tdb = T_drive - M_1 sgn(Omega_tdb)          (eq. 2.69)

T_drive = -f_t R_ir is the torque of the rotor's friction on the race (f_t the tangential
force on the rotor along t, :mod:`codegen.tdb.friction`; the seed writes f_t R_ir with f_t
the driving magnitude). The seed's M_1 carries no sign: as printed it would spin a race at
rest backwards under load. A resistance torque opposes rotation, so we multiply it by the
smooth sign (2/pi) atan(Omega_tdb/omega_ref).

Equivalent inertia, eq. 2.62, re-derived (:func:`equivalent_inertia`): with rolling without
slipping on a fixed outer race and the inner race turning at omega_ir,

- the ball centres orbit at omega_c = (1 - gamma)/2 omega_ir (eq. 2.60, right), at the
  radius d_m/2: J_c = m_b (d_m/2)^2. Eq. 2.58 prints m_b d_m^2, four times too large;
- the balls' *absolute* spin is omega_b = (d_m/(2 D)) (1 - gamma) omega_ir. Eq. 2.59,
  (d_m/(2D)) (1 - gamma^2) omega_ir, is the spin relative to the cage (Harris' ball-pass
  speed), which is not the one that enters the kinetic energy.

``seed_kinematics=True`` reproduces eq. 2.58 - 2.62 as printed for comparison.

Resistance torque M_1 = f_1 F_beta d_m (eq. 2.63), f_1 = z (F_s/C_s)^y (eq. 2.66). For the
radial deep-groove TDB (contact angle 0, no axial load): F_beta = F_r (eq. 2.64 - 2.65, the
larger) and F_s = max(X_s F_r + Y_s F_a, F_r) = F_r (eq. 2.68 with ISO 76's rule that F_s is
not taken below F_r). Palmgren's coefficients for radial deep-groove ball bearings
(Harris, Rolling Bearing Analysis, table of f_1): z = 0.0004 - 0.0006, y = 0.55; we take
z = 0.0005, y = 0.55.
"""

from __future__ import annotations

import math

import casadi as ca

DEEP_GROOVE_Z = 0.0005
DEEP_GROOVE_Y = 0.55


def equivalent_inertia(inner_race_mass, inner_groove_diameter, inner_race_radius, ball_mass,
                       ball_diameter, pitch_diameter, balls, seed_kinematics=False):
    """J_eq (kg m^2) of eq. 2.62 (corrected, see module docstring).

    inner_race_mass m_ir (kg); inner_groove_diameter d_ir (m, outer surface of the ring);
    inner_race_radius R_ir (m, bore); ball_mass m_b (kg); D, d_m (m); Z balls.
    """
    gamma = ball_diameter / pitch_diameter
    j_ir = 0.5 * inner_race_mass * ((inner_groove_diameter / 2.0) ** 2 + inner_race_radius**2)  # eq. 2.54
    j_b = 0.4 * ball_mass * (ball_diameter / 2.0) ** 2                                          # eq. 2.56
    if seed_kinematics:
        j_c = ball_mass * pitch_diameter**2                                                    # eq. 2.58 as printed
        spin = 0.5 * pitch_diameter / ball_diameter * (1.0 - gamma**2)                         # eq. 2.59 as printed
    else:
        j_c = ball_mass * (pitch_diameter / 2.0) ** 2
        spin = 0.5 * pitch_diameter / ball_diameter * (1.0 - gamma)
    orbit = 0.5 * (1.0 - gamma)                                                                 # eq. 2.60
    return j_ir + balls * (j_c * orbit**2 + j_b * spin**2)


def resistance_torque(radial_load, static_capacity, pitch_diameter, z=DEEP_GROOVE_Z,
                      y=DEEP_GROOVE_Y):
    """M_1 = z (F_r/C_s)^y F_r d_m (N m) for a radial deep-groove bearing (eq. 2.63 - 2.68).

    Written as the algebraically identical z F_r^(1+y) d_m / C_s^y with F_r = max(f_n, 0):
    the printed form's chain rule gives d/dF (F/C_s)^y * F = inf * 0 = NaN at F = 0 (out of
    contact) in automatic differentiation, while the derivative of F^(1+y) there is 0
    ((1+y) F^y), which is the true one-sided derivative of the torque.
    """
    load = ca.fmax(radial_load, 0.0)
    return z * load ** (1.0 + y) / static_capacity ** y * pitch_diameter


def spin_acceleration(race_speed, drive_torque, resistance, inertia, rotational_damping,
                      reference_speed=1.0):
    """dOmega_tdb/dt (rad/s^2) of eq. 2.69 with the resistance torque opposing rotation."""
    direction = (2.0 / math.pi) * ca.atan(race_speed / reference_speed)
    return (drive_torque - resistance * direction - rotational_damping * race_speed) / inertia


def spin_up_closed_form(t, torque, inertia, rotational_damping, initial_speed=0.0):
    """Solution of J dOmega/dt + Phi Omega = T for constant T (rad/s): eq. 2.69 integrated.

    Phi = 0 gives Omega0 + T t / J.
    """
    if rotational_damping == 0.0:
        return initial_speed + torque * t / inertia
    final = torque / rotational_damping
    decay = ca.exp(-rotational_damping * t / inertia)
    return final + (initial_speed - final) * decay
