"""Generalised Dahl ribbon model (seed eq. 3.1 - 3.3) under a harmonic displacement.

Oracle: the loop must stay between the envelopes h_l(u) <= f <= h_u(u) (the property that
defines the model, seed Figure 3.8) and, for a large beta U (macroslip), dissipate close to
the friction work of the slip threshold, 4 mu F_N U per cycle.
"""

import math

import casadi as ca
import numpy as np
import pytest

from onboard.codegen.tdb.dahl import dahl_force_rate, envelopes

# ribbon-like numbers (the seed gives only the structure of eq. 3.3)
SLIP = 40.0          # mu F_N, N
K_SLIP = 2e6         # N/m
A, B, C, D = 2.0, 8e4, 2.0, 8e4   # hardening: N, 1/m
U, FREQ = 30e-6, 20.0             # 30 um at 20 Hz (the seed's ribbon tests)


def _loop(beta, cycles=3, n=3000, slip=SLIP):
    t = ca.SX.sym("t")
    f = ca.SX.sym("f")
    omega = 2 * math.pi * FREQ
    u = U * ca.sin(omega * t)
    u_dot = U * omega * ca.cos(omega * t)
    upper, lower = envelopes(u, slip, K_SLIP, A, B, C, D)
    rate = dahl_force_rate(f, u_dot, upper, lower, beta, 1e-6)
    grid = np.linspace(0.0, cycles / FREQ, cycles * n + 1)[1:]
    # time as a state so that the ODE is autonomous for the integrator
    x = ca.vertcat(t, f)
    F = ca.integrator("dahl", "cvodes", {"x": x, "ode": ca.vertcat(1.0, rate)}, 0.0, grid,
                      {"abstol": 1e-10, "reltol": 1e-10, "max_num_steps": 100000})
    force = np.array(F(x0=[0.0, 0.0])["xf"])[1]
    ev = ca.Function("e", [t], [u, upper, lower]).map(grid.size)
    uu, hu, hl = (np.array(v).ravel() for v in ev(grid))
    return grid, uu, force, hu, hl


@pytest.mark.parametrize("beta", [2e5, 2e6])
def test_loop_bounded_by_envelopes(beta):
    """h_l(u) <= f <= h_u(u) at every sample (tolerance 1e-6 N for the integrator)."""
    t, u, f, hu, hl = _loop(beta)
    assert np.all(f <= hu + 1e-6)
    assert np.all(f >= hl - 1e-6)
    # and the loop does reach the envelopes: at the turning points f is within
    # (h_u - h_l) exp(-2 beta U) + k/beta-type lag of h_u(U), i.e. within 5 %
    last = t > 2 / FREQ
    i_max = np.argmax(np.where(last, u, -np.inf))
    gap = (hu[i_max] - f[i_max]) / (hu[i_max] - hl[i_max])
    assert gap < 0.05 if beta * U > 50 else gap < 0.5


def _area(t, u, f):
    last = t > 2 / FREQ
    integrate = getattr(np, "trapezoid", None) or np.trapz
    return abs(integrate(f[last], u[last]))


def test_macroslip_loop_dissipates_threshold_work():
    """beta U = 60: the loop area per cycle (work of the ribbon force) is within 10 % below
    4 mu F_N U = 4.8 mJ (deficit: the stick phases after each reversal, of length about
    1/beta in u). With no slip threshold the loop collapses onto the (conservative)
    backbone except for the Dahl lag of f behind it, about h'(u)/beta (1 N for
    k_slip = 2e6 N/m), i.e. about 4 (k_slip/beta) U = 0.12 mJ plus the hardening's share:
    we measure 0.16 mJ, and require < 5 % of 4.8 mJ."""
    ideal = 4 * SLIP * U
    area = _area(*_loop(2e6)[:3])
    print(f"Dahl loop area {area:.4e} J vs 4 mu F_N U = {ideal:.4e} J")
    assert 0.9 * ideal < area <= ideal * 1.001
    assert _area(*_loop(2e6, slip=0.0)[:3]) < 0.05 * ideal
