"""Newton's method on the right-hand side for a static equilibrium of a built system.

One loop shared by :func:`simulate.prepared.levitated_state` (the levitated start of a run) and
:meth:`simulate.linearise.Linearizer.equilibrium` (the point the closed loop is linearised
about): x_{k+1} = x_k - J^-1 rhs(t, x_k, u, p) over the states ``keep`` (the others keep
their initial values), with the compiled Jacobian of ``codegen.rhs.System``; a singular
Jacobian falls back to the least-squares step.
"""

from __future__ import annotations

import math

import numpy as np


def newton_equilibrium(system, p, keep, *, x0=None, t: float = 0.0,
                       tolerance: float = 1e-9, max_iterations: int = 40):
    """Solve rhs(t, x, 0, p)[keep] = 0 for x[keep] from ``x0`` (default: the system's initial
    state). Converged when max |rhs[keep]| <= tolerance * max(1, max |rhs[keep]| at x0) (the
    right-hand side mixes m/s, m/s^2 and A/s, so the test is relative to the start).

    Returns (x, max |rhs[keep]| at x (SI), converged)."""
    x = np.array(system.state_initial if x0 is None else x0, dtype=float)
    u = np.zeros(system.nu)
    scale, residual = None, math.inf
    for _ in range(max_iterations):
        f = np.array(system.rhs(t, x, u, p)).ravel()[keep]
        residual = float(np.max(np.abs(f)))
        scale = max(residual, 1.0) if scale is None else scale
        if residual <= tolerance * scale:
            return x, residual, True
        jac = np.array(system.jacobian(t, x, u, p))[np.ix_(keep, keep)]
        try:
            x[keep] -= np.linalg.solve(jac, f)
        except np.linalg.LinAlgError:
            x[keep] -= np.linalg.lstsq(jac, f, rcond=None)[0]
    return x, residual, False
