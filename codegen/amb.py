"""AMB action line physics: magnetic force laws (eq. 2.16 - 2.20), amplifier, saturation,
linearity deviation (Figure 2.10), shutdown and sampling delay.

Every function is written with arithmetic and CasADi operations (``casadi.if_else``,
``casadi.fmin`` ...) when given CasADi symbols, and with numpy when given numbers or arrays,
so the same code builds the compiled right-hand side and post-processes results. The
electromagnet data (:class:`codegen.model.schema.Electromagnet`) are structure (floats);
currents, displacements, bandwidths and times may be symbols.

Sign convention (one action line)
---------------------------------
``x`` is the rotor displacement along the action line's unit vector e (see
:mod:`codegen.model.schema`: e = (sin beta, cos beta) in (x, z), beta from the vertical).
Magnet "upper" sits on the +e side and carries I0 - i_c, magnet "lower" on the -e side
carries I0 + i_c (differential driving, seed Figure 2.8). The force ``f`` on the rotor is
along +e. Each magnet *attracts* the rotor, and more strongly the closer it is, so a rotor
displaced by x > 0 towards the upper magnet is pulled further (f = +k_x x, k_x > 0: the
negative stiffness destabilises) and a positive control current weakens the upper magnet and
pulls the rotor back (k_i < 0). A controller with positive gains (i_c = K_P x + ...) then
gives the restoring stiffness -k_i K_P - k_x > 0. This is eq. 2.17 - 2.20 as printed; the
tests check the sign by finite differences of the nonlinear law.

Eq. 2.12 is misprinted (the iron reluctance is L / (mu0 mu_r S)); with mu0 S factored out
the effective magnetic length of the circuit is L / mu_r + 2 g (eq. 2.16, 2.17), used here.
"""

from __future__ import annotations

import math
from typing import Any

import casadi
import numpy as np

LINEARITY_LIMIT = 0.10  # seed 2.2.1: AMBs are "linear" where |deviation| <= 10 %


def _symbolic(*values) -> bool:
    return any(isinstance(v, (casadi.SX, casadi.MX, casadi.DM)) for v in values)


def _fmin(a, b):
    return casadi.fmin(a, b) if _symbolic(a, b) else np.minimum(a, b)


def _fmax(a, b):
    return casadi.fmax(a, b) if _symbolic(a, b) else np.maximum(a, b)


def _exp(a):
    return casadi.exp(a) if _symbolic(a) else np.exp(a)


def _log(a):
    return casadi.log(a) if _symbolic(a) else np.log(a)


def _fabs(a):
    return casadi.fabs(a) if _symbolic(a) else np.abs(a)


def _if_else(condition, if_true, if_false):
    if _symbolic(condition, if_true, if_false):
        return casadi.if_else(condition, if_true, if_false)
    return np.where(condition, if_true, if_false)


# ---- electromagnet ----------------------------------------------------------------------

def magnetic_length(electromagnet) -> float:
    """L / mu_r + 2 g0 (m): the circuit's reluctance times mu0 S (eq. 2.12 corrected, 2.16)."""
    return (electromagnet.iron_path_length / electromagnet.relative_permeability
            + 2.0 * electromagnet.air_gap)


def force_constant(electromagnet) -> float:
    """4 cos(alpha) mu0 S N^2 (N m^2 / A^2): the prefactor of eq. 2.17."""
    e = electromagnet
    return 4.0 * math.cos(e.pole_angle) * e.vacuum_permeability * e.pole_area * e.turns**2


def current_stiffness(electromagnet, bias_current) -> Any:
    """k_i = -16 cos(alpha) mu0 S N^2 I0 / (L/mu_r + 2 g0)^2 (N/A), eq. 2.19.

    Negative with this module's sign convention; -104.8 N/A with seed Table 4.2, I0 = 1 A.
    It does not depend on the static current I_W (d/di_c of eq. 2.17 at x = 0 is linear in I0
    only)."""
    return -4.0 * force_constant(electromagnet) * bias_current / magnetic_length(electromagnet) ** 2


def negative_stiffness(electromagnet, bias_current, weight_current=0.0) -> Any:
    """k_x = 32 cos^2(alpha) mu0 S N^2 (I0^2 + I_W^2) / (L/mu_r + 2 g0)^3 (N/m), eq. 2.20.

    Positive: f = +k_x x along the line (destabilising). 2.18e5 N/m with seed Table 4.2,
    I0 = 1 A, I_W = 0."""
    cos_alpha = math.cos(electromagnet.pole_angle)
    return (8.0 * cos_alpha * force_constant(electromagnet)
            * (bias_current**2 + weight_current**2) / magnetic_length(electromagnet) ** 3)


def coil_force(electromagnet, upper_current, lower_current, displacement) -> Any:
    """Force (N) along +e of a pair of magnets with coil currents ``upper_current`` (magnet on
    the +e side) and ``lower_current`` (A) at rotor displacement ``displacement`` (m) along e:

        f = 4 cos(alpha) mu0 S N^2 [ i_u^2 / (l - 2 x cos alpha)^2 - i_l^2 / (l + 2 x cos alpha)^2 ]

    with l = L/mu_r + 2 g0: eq. 2.17 with the two coil currents kept separate, so that each can
    be saturated on its own. Singular where the rotor touches a pole, x = l / (2 cos alpha)
    (0.48 mm on the rig); the touchdown bearings stop the rotor well before."""
    length = magnetic_length(electromagnet)
    two_cos = 2.0 * math.cos(electromagnet.pole_angle)
    upper_gap = length - two_cos * displacement
    lower_gap = length + two_cos * displacement
    return force_constant(electromagnet) * (upper_current**2 / upper_gap**2
                                            - lower_current**2 / lower_gap**2)


def nonlinear_force(electromagnet, bias_current, control_current, displacement) -> Any:
    """Eq. 2.17: f_amb,nl (N) along +e, coils at I0 - i_c (upper) and I0 + i_c (lower)."""
    return coil_force(electromagnet, bias_current - control_current,
                      bias_current + control_current, displacement)


def linear_force(current_stiffness_value, negative_stiffness_value, control_current,
                 displacement) -> Any:
    """Eq. 2.18: f_amb,l = k_i i_c + k_x x (N) along +e."""
    return current_stiffness_value * control_current + negative_stiffness_value * displacement


def linearity_deviation(electromagnet, bias_current, control_current, displacement,
                        weight_current=0.0) -> Any:
    """Relative deviation (f_l - f_nl) / f_nl of the linear law eq. 2.18 from eq. 2.17
    (dimensionless), seed Figure 2.10(a). Where f_nl = 0 exactly (e.g. the origin) the
    deviation is defined as 0 if f_l = 0 too. The AMB counts as linear where
    |deviation| <= LINEARITY_LIMIT (Figure 2.10(b))."""
    k_i = current_stiffness(electromagnet, bias_current)
    k_x = negative_stiffness(electromagnet, bias_current, weight_current)
    f_nl = nonlinear_force(electromagnet, bias_current, control_current, displacement)
    f_l = linear_force(k_i, k_x, control_current, displacement)
    tiny = 1e-300
    safe = _if_else(_fabs(f_nl) > tiny, f_nl, 1.0)
    return _if_else(_fabs(f_nl) > tiny, (f_l - f_nl) / safe,
                    _if_else(_fabs(f_l) > tiny, np.inf, 0.0))


def linearity_map(electromagnet, bias_current, displacements, control_currents,
                  weight_current=0.0):
    """Figure 2.10 on a grid: returns (deviation, linear) arrays of shape
    (len(control_currents), len(displacements)); ``linear`` is |deviation| <= 10 %."""
    x, i_c = np.meshgrid(np.asarray(displacements, float), np.asarray(control_currents, float))
    with np.errstate(divide="ignore", invalid="ignore"):
        deviation = np.asarray(linearity_deviation(electromagnet, bias_current, i_c, x,
                                                   weight_current), float)
    return deviation, np.abs(deviation) <= LINEARITY_LIMIT


# ---- amplifier and saturation -------------------------------------------------------------

def amplifier_time_constant(bandwidth) -> Any:
    """tau = 1 / (2 pi f_b) (s) of the first-order amplifier of bandwidth f_b (Hz), Table 2.1."""
    return 1.0 / (2.0 * math.pi * bandwidth)


def amplifier_rate(current, requested_current, bandwidth) -> Any:
    """di/dt = 2 pi f_b (i_request - i) (A/s): first-order low-pass amplifier, one per action
    line, acting on the control current (its step response is 1 - exp(-t / tau))."""
    return 2.0 * math.pi * bandwidth * (requested_current - current)


def smooth_clip(value, lower, upper, width) -> Any:
    """Clip ``value`` to [lower, upper] with corners rounded over ``width`` (same unit):

        lower + s(value - lower) - s(value - upper),  s(y) = max(y, 0) + w log(1 + exp(-|y|/w))

    (softplus, exact to within w log 2 at the corners, C-infinity; width 0 is a hard clip).
    Differentiable everywhere, for implicit integrators and Jacobians."""
    if not _symbolic(width) and width == 0.0:
        return _fmin(_fmax(value, lower), upper)

    def softplus(y):
        return _fmax(y, 0.0) + width * _log(1.0 + _exp(-_fabs(y) / width))

    return lower + softplus(value - lower) - softplus(value - upper)


def coil_currents(bias_current, control_current, current_min, current_max,
                  smooth_width=0.0) -> tuple[Any, Any]:
    """(upper, lower) coil currents (A): I0 - i_c and I0 + i_c, each clipped to
    [current_min, current_max] (seed Table 2.1: current saturation per coil; on the rig
    [0, 3] A). ``smooth_width`` > 0 rounds the clip (see :func:`smooth_clip`)."""
    upper = smooth_clip(bias_current - control_current, current_min, current_max, smooth_width)
    lower = smooth_clip(bias_current + control_current, current_min, current_max, smooth_width)
    return upper, lower


# ---- shutdown ---------------------------------------------------------------------------------

def shutdown_factor(t, shutdown_time, decay_time=0.0) -> Any:
    """Factor (0..1) on all coil currents of an AMB shut down at ``shutdown_time`` (s):
    1 before; after, exp(-(t - t_off) / decay_time), or 0 when decay_time is 0 (currents cut).
    Multiply the coil currents (bias and control) by it. Written with if_else so that t and
    both times may be CasADi symbols; decay_time must then be > 0 or the literal 0.0."""
    if not _symbolic(decay_time) and decay_time == 0.0:
        after = 0.0 * t
    else:
        after = _exp(-_fmax(t - shutdown_time, 0.0) / decay_time)
    return _if_else(t < shutdown_time, 1.0 + 0.0 * t, after)


# ---- sampling delay ---------------------------------------------------------------------------

def pade_coefficients(delay, order: int) -> tuple[list, list]:
    """(numerator, denominator) of the [n/n] Pade approximant of exp(-s T), descending powers
    of s, normalised so the denominator's leading coefficient is 1:

        exp(-s T) ~ sum_k (-1)^k c_k (s T)^k / sum_k c_k (s T)^k,
        c_k = (2n - k)! n! / ((2n)! k! (n - k)!)

    ``delay`` T (s) may be a CasADi symbol; order n >= 1."""
    if order < 1:
        raise ValueError("Pade order must be >= 1")
    n = order
    c = [math.factorial(2 * n - k) * math.factorial(n)
         / (math.factorial(2 * n) * math.factorial(k) * math.factorial(n - k)) for k in range(n + 1)]
    lead = c[n] * delay**n
    numerator = [(-1) ** k * c[k] * delay**k / lead for k in range(n, -1, -1)]
    denominator = [c[k] * delay**k / lead for k in range(n, -1, -1)]
    return numerator, denominator


def pade_state_space(delay, order: int):
    """Controllable-canonical (A, B, C, D) (CasADi SX or DM) of the Pade delay: input the
    signal, output the delayed signal. See :func:`codegen.controller.canonical_state_space`."""
    from onboard.codegen.controller import canonical_state_space

    numerator, denominator = pade_coefficients(delay, order)
    return canonical_state_space(numerator, denominator)
