"""Generalised Dahl model of the ribbon damper (seed 3.1.3.1, eq. 3.1 - 3.3).

State: the ribbon restoring force f_rd (N) along one direction; input: the ribbon
deflection u (m) and its rate u_dot (m/s). CasADi operations only.

Eq. 3.1 as printed, df/dt = beta u_dot (h - f sign(u_dot)), equals beta |u_dot| (h sign(u_dot)
- f): it drives f towards +h_u on loading and towards -h_l on unloading, so it is right only
if h_l denotes the *mirror* of the lower envelope. We write the same model with the
envelopes themselves (the red curves of Figure 3.8, h_l < h_u):

    df/dt = beta |u_dot| (h - f),  h = ((h_u + h_l) + sgn(u_dot) (h_u - h_l)) / 2  (eq. 3.2)

so f relaxes exponentially in u (rate beta, 1/m) towards h_u while u grows and towards h_l
while it decreases: the loop is bounded by the envelopes. sgn and |.| are regularised with
v_ref: sgn(v) ~ (2/pi) atan(v/v_ref), |v| ~ v sgn(v).

Envelopes, eq. 3.3 (only their structure survived the extraction, seed_notes.md):

    h_u = +mu F_N + k_slip u + a exp(b u) - c exp(-d u)
    h_l = -mu F_N + k_slip u + a exp(b u) - c exp(-d u)

mu F_N the slipping threshold (N), k_slip the slipping stiffness (N/m), a, c (N) and b, d
(1/m) the hardening of the double stopped ends. The seed gives no fitted values.
"""

from __future__ import annotations

import math

import casadi as ca


def envelopes(u, slip_threshold, slip_stiffness, a=0.0, b=0.0, c=0.0, d=0.0):
    """(h_u, h_l) of eq. 3.3 at the deflection u (N)."""
    backbone = slip_stiffness * u + a * ca.exp(b * u) - c * ca.exp(-d * u)
    return backbone + slip_threshold, backbone - slip_threshold


def dahl_force_rate(force, u_dot, upper, lower, beta, reference_velocity):
    """df_rd/dt (N/s) of eq. 3.1 - 3.2 (rewritten, see module docstring)."""
    direction = (2.0 / math.pi) * ca.atan(u_dot / reference_velocity)
    h = 0.5 * ((upper + lower) + direction * (upper - lower))
    return beta * (u_dot * direction) * (h - force)
