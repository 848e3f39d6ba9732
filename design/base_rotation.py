"""Harmonic base rotation for Floquet maps: omega_axis(t) = amplitude cos(2 pi frequency t).

An adapter that presents one :class:`codegen.base_motion.Sine` item (angular-velocity
amplitude, ``amplitude_order = 1``) to :func:`codegen.rhs.build_system` as its base motion,
with the parameters ``base_rotation.amplitude`` (rad/s) and ``base_rotation.frequency`` (Hz)
in p, so one build serves a whole (frequency, amplitude) map. The parametric terms (the
base-motion matrices of the derivation multiplied by omega, omega^2 and d omega/dt) come from
the engine's right-hand side; its Jacobian about the levitated equilibrium is the periodic
A(t, p) of :mod:`design.floquet`.
"""

from __future__ import annotations

import casadi
import numpy as np

from onboard.codegen.base_motion import ROTATIONS, BaseMotion, Sine
from onboard.errors import InputError

NAME = "base_rotation"
AMPLITUDE = f"{NAME}.amplitude"
FREQUENCY = f"{NAME}.frequency"


class HarmonicBaseRotation:
    """Base motion protocol of codegen.rhs: ``parameters()``, ``kinematics(t, P)``."""

    def __init__(self, axis: str, amplitude: float = 0.0, frequency: float = 1.0):
        component = axis if axis.startswith("omega_") else f"omega_{axis}"
        if component not in ROTATIONS:
            raise InputError(None, "base_rotation.axis", axis, "x, y or z (omega_x, omega_y, omega_z)")
        if not frequency > 0:
            raise InputError(None, FREQUENCY, frequency, "a positive frequency in Hz")
        self.component = component
        # Sine gives angle = (a / w) sin(w t + phase); its rate a cos(w t + phase) is omega
        self.motion = BaseMotion((Sine(name=NAME, component=component, amplitude=amplitude,
                                       frequency=frequency, amplitude_order=1),))

    def parameters(self):
        return self.motion.parameters()

    def kinematics(self, t, parameters):
        return self.motion.kinematics(t, parameters)

    def structure_key(self) -> str:
        return f"harmonic_base_rotation_{self.component}"


def periodic_state_matrix(system, linearizer, linearisation) -> casadi.Function:
    """A(t, p) = d rhs / d x at the equilibrium of ``linearisation`` (spin angle removed), as
    a CasADi Function of t and the full p (base_rotation.* included)."""
    t = casadi.SX.sym("t")
    p = casadi.SX.sym("p", system.np)
    u = casadi.SX(system.nu, 1)
    x = casadi.DM(np.asarray(linearisation.equilibrium, float))
    jac = system.jacobian(t, x, u, p)
    keep = linearizer.keep
    return casadi.Function("periodic_state_matrix", [t, p], [jac[keep, keep]], ["t", "p"], ["A"])


class QuadraticBaseRotation:
    """A(t) of a harmonic base rotation as M0 + w M1 + w' M2 + w^2 M3 + w w' M4 + w'^2 M5.

    With one rotating axis the right-hand side depends on the base rotation only through the
    derivation's matrices times omega, omega^2 and d omega/dt (seed eq. 2.10) and the
    geometric stiffness times omega^2, so its Jacobian is a quadratic polynomial in
    (w, w') = (omega, d omega/dt). The six matrices are extracted from the engine's Jacobian at
    six (w, w') pairs (realised at t = 0 through the Sine's amplitude and phase) and the
    polynomial is checked at a seventh pair; a model that is not quadratic raises. Sampling
    A at many times is then a few array operations, independent of the model's size.

    The sampler's p is (frequency [Hz], amplitude [rad/s]); omega(t) = a cos(2 pi f t).

    ``scale`` (rad/s and rad/s^2) is the step of the differences: large, because the
    parametric entries (~ omega^2 x kg-scale inertia terms) sit on top of stiffness entries
    up to ~1e14 in A, whose round-off (~eps x 1e14) would swamp differences taken at 1 rad/s;
    the polynomial is exact, so a large step costs no accuracy. The check compares the
    parametric part A - M0 at a seventh point, relative to its own size.
    """

    def __init__(self, system, linearizer, linearisation, *, scale: float = 1.0e4,
                 tolerance: float = 1e-5):
        self.n = linearisation.n
        self.n_p = 2
        jac = periodic_state_matrix(system, linearizer, linearisation)
        p0 = np.asarray(linearisation.parameters, float).copy()
        i_a = system.parameter_index(AMPLITUDE)
        i_f = system.parameter_index(FREQUENCY)
        i_phase = system.parameter_index(f"{NAME}.phase")
        i_start = system.parameter_index(f"{NAME}.start_time")
        p0[i_start] = 0.0
        w_ref = 2 * np.pi  # 1 Hz carrier: w' = -a w sin(phase)

        def a_at(omega, omega_dot):
            p = p0.copy()
            p[i_f] = 1.0
            a = np.hypot(omega, omega_dot / w_ref)
            p[i_a] = a
            p[i_phase] = np.arctan2(-omega_dot / w_ref, omega) if a > 0 else 0.0
            return np.array(jac(0.0, p))

        s = float(scale)
        pairs = [(0, 0), (s, 0), (-s, 0), (0, s), (0, -s), (s, s)]
        values = [a_at(w, wd) for w, wd in pairs]
        m0 = values[0]
        m3 = (values[1] + values[2] - 2 * m0) / (2 * s**2)
        m1 = (values[1] - values[2]) / (2 * s)
        m5 = (values[3] + values[4] - 2 * m0) / (2 * s**2)
        m2 = (values[3] - values[4]) / (2 * s)
        m4 = (values[5] - m0 - s * m1 - s * m2 - s**2 * m3 - s**2 * m5) / s**2
        self.matrices = np.stack([m0, m1, m2, m3, m4, m5])
        check_w, check_wd = 0.37 * s, -0.81 * s
        direct = a_at(check_w, check_wd) - m0
        poly = self._combine(np.array([check_w]), np.array([check_wd]))[0] - m0
        size = np.max(np.abs(direct))
        error = np.max(np.abs(direct - poly)) / size if size > 0 else 0.0
        if error > tolerance:
            raise InputError(None, "base_rotation", f"polynomial error {error:.2e}",
                             "a right-hand side quadratic in the base angular velocity")
        self.check_error = float(error)

    def _combine(self, omega, omega_dot):
        basis = np.stack([np.ones_like(omega), omega, omega_dot, omega**2, omega * omega_dot,
                          omega_dot**2], axis=1)
        return np.einsum("kb,bij->kij", basis, self.matrices)

    def sample(self, times, p) -> np.ndarray:
        frequency, amplitude = float(p[0]), float(p[1])
        w = 2 * np.pi * frequency
        times = np.asarray(times, dtype=float)
        return self._combine(amplitude * np.cos(w * times), -amplitude * w * np.sin(w * times))
