"""Linear closed loop of the academic rig: reduced FE rotor + four AMB action lines.

Built from a model file (``codegen.model``) with the project's pieces: FE assembly
(``codegen.assembly``), pseudo-modal basis (``codegen.reduction``, eq. 2.5), linearised AMB
force (``codegen.amb``: eq. 2.18 with k_i of eq. 2.19 and k_x of eq. 2.20), controller
realisation (``codegen.controller``) and the interconnection of ``design.sensitivity``.

Plant, per spin speed Omega (rad/s), on n mass-normalised modes psi::

    q'' + (Omega psi^T C_g psi + alpha D) q' + psi^T K_e psi q = sum_j b_j f_j
    f_j = k_x (t_j psi q) + k_i i_j            (eq. 2.18, line j, along its unit vector e_j)
    y_j = s_j psi q                            (sensor displacement along e_j)

with t_j = sin(beta_j) T_u(y_amb) + cos(beta_j) T_w(y_amb), s_j the same at the sensor plane
(non-collocated), b_j = psi^T t_j^T, beta_j the line angle from the vertical (schema module
docstring), T the Hermite rows of ``AssembledRotor.interpolation``. The amplifier of each
line is first order, i' = w_a (i_ref - i), w_a = 2 pi x bandwidth (seed Table 2.1). The
controller i_ref = C(s) y is identical on the four lines (seed 4.1.2).

Gravity, unbalance and the nonlinear force law do not enter a linear stability study around
the centred rotor with I_W = 0 (the static current that carries the weight changes k_x by
(I0^2 + I_W^2) / I0^2, eq. 2.20: with the 45/135 deg lines each carries half the weight,
32 N / sqrt(2) / |k_i| = 0.22 A, +5 % on k_x; see the document).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from onboard.codegen import amb as amb_laws
from onboard.codegen.assembly import assemble_model
from onboard.codegen.controller import state_space, transfer_function
from onboard.codegen.reduction import modal_basis, reduction_stiffness
from onboard.design.sensitivity import close_loop

#: direct stiffness (N/m) at the AMBs for the reduction basis only (seed 4.1.1: 8e5 N/m)
BASIS_STIFFNESS = 8e5


@dataclass
class LinearRig:
    """The rotor and AMB data a linear analysis needs (SI units)."""

    model: object
    assembled: object
    basis: object
    line_names: list
    actuator_rows: np.ndarray     # (4, n_modes): t_j psi
    sensor_rows: np.ndarray       # (4, n_modes): s_j psi
    current_stiffness: float      # k_i, N/A (eq. 2.19)
    negative_stiffness: float     # k_x, N/m (eq. 2.20)
    amplifier_bandwidth: float    # Hz
    damping_ratio: float          # modal damping alpha


def line_rows(assembled, position, angle):
    """sin(beta) T_u + cos(beta) T_w at ``position``: displacement along the line (1, n_dof)."""
    T = assembled.interpolation(position)
    return math.sin(angle) * T[0] + math.cos(angle) * T[1]


def linear_rig(model, n_modes=None):
    """Assemble and reduce the model's rotor; collect the AMB lines' rows and constants."""
    stations = [s.position for s in model.sensors] + [a.position for a in model.ambs]
    assembled = assemble_model(model, extra_positions=stations)
    n_modes = n_modes or (model.reduction.modes if model.reduction else 16)
    alpha = model.reduction.damping_ratio if model.reduction else 0.0
    supports = [(a.position, BASIS_STIFFNESS, BASIS_STIFFNESS) for a in model.ambs]
    basis = modal_basis(assembled.matrices["M"], assembled.matrices["K_e"], n_modes,
                        reduction_stiffness(assembled, supports))
    names, act, sen = [], [], []
    ki = kx = bandwidth = None
    for amb, line in model.action_lines:
        names.append(line.name)
        act.append(line_rows(assembled, amb.position, line.angle) @ basis.modes)
        sensor = model.sensor(amb.sensor)
        sen.append(line_rows(assembled, sensor.position, line.angle) @ basis.modes)
        k_i = float(amb_laws.current_stiffness(amb.electromagnet, amb.bias_current))
        k_x = float(amb_laws.negative_stiffness(amb.electromagnet, amb.bias_current,
                                                amb.weight_current))
        if ki is not None and (abs(k_i - ki) > 1e-9 * abs(ki) or abs(k_x - kx) > 1e-9 * kx
                               or amb.amplifier_bandwidth != bandwidth):
            raise ValueError("this linear study assumes identical AMBs (seed 4.1.2)")
        ki, kx, bandwidth = k_i, k_x, amb.amplifier_bandwidth
    return LinearRig(model, assembled, basis, names, np.array(act), np.array(sen), ki, kx,
                     bandwidth, alpha)


def plant_matrices(rig: LinearRig, spin_speed: float):
    """(A_p, B_p, C_p) of the rotor with the AMBs' k_x, input coil currents, output sensors."""
    basis = rig.basis
    n = basis.n_modes
    K = basis.stiffness - rig.negative_stiffness * rig.actuator_rows.T @ rig.actuator_rows
    G = basis.modes.T @ rig.assembled.matrices["C_g"] @ basis.modes
    D = rig.damping_ratio * basis.damping_per_ratio
    Minv = np.linalg.inv(basis.mass)
    A = np.block([[np.zeros((n, n)), np.eye(n)],
                  [-Minv @ K, -Minv @ (spin_speed * G + D)]])
    B = np.vstack([np.zeros((n, len(rig.line_names))),
                   Minv @ rig.actuator_rows.T * rig.current_stiffness])
    C = np.hstack([rig.sensor_rows, np.zeros_like(rig.sensor_rows)])
    return A, B, C


def amplifier_matrices(rig: LinearRig):
    lines = len(rig.line_names)
    w = 2.0 * math.pi * rig.amplifier_bandwidth
    return -w * np.eye(lines), w * np.eye(lines), np.eye(lines)


def controller_matrices(controller, lines: int):
    """Block-diagonal state space of ``lines`` copies of the SISO controller."""
    a, b, c, d = state_space(controller)
    k = a.shape[0]
    A = np.kron(np.eye(lines), a)
    B = np.kron(np.eye(lines), b.reshape(k, 1))
    C = np.kron(np.eye(lines), c.reshape(1, k))
    D = np.kron(np.eye(lines), d.reshape(1, 1))
    return A, B, C, D


def closed_loop(rig: LinearRig, controller, spin_speed: float):
    """(A_cl, b_disturbance, c_measured) of design.sensitivity.close_loop."""
    Ap, Bp, Cp = plant_matrices(rig, spin_speed)
    Ac, Bc, Cc, Dc = controller_matrices(controller, len(rig.line_names))
    return close_loop(Ap, Bp, Cp, Ac, Bc, Cc, Dc, amplifier=amplifier_matrices(rig))


def lateral_rows(rig: LinearRig, positions, n_states: int):
    """x_rows, z_rows (len(positions), n_states) of the rotor displacement at positions."""
    n = rig.basis.n_modes
    xr, zr = [], []
    for y in positions:
        T = rig.assembled.interpolation(y) @ rig.basis.modes
        row_x = np.zeros(n_states)
        row_z = np.zeros(n_states)
        row_x[:n] = T[0]
        row_z[:n] = T[1]
        xr.append(row_x)
        zr.append(row_z)
    return np.array(xr), np.array(zr)


def to_si_length(value):
    """A TOML length ("35.15 mm" or metres) in m, through the project's units."""
    from onboard.codegen.units import to_si
    return to_si(value, "length")


def amplifier_transfer(rig: LinearRig):
    import control
    w = 2.0 * math.pi * rig.amplifier_bandwidth
    return control.tf([w], [1.0, w])


def controller_transfer(controller):
    return transfer_function(controller)
