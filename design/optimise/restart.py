"""Shock windows run from the settled state (``windows_from = "settled_state"`` of a load
case): the shocks of a train scored one by one, each from the settled unbalance response,
instead of simulating the whole train with its settling gaps.

Why it is the same problem. In a train at constant speed Omega the gap between two shocks
only lets the response settle back to the periodic unbalance response and advances the
unbalance phase (at 9500 rpm and a 1 s period by 1/3 rev). Between shocks the only forcing
is the unbalance, periodic with one revolution P = 2 pi / Omega, so the settled state before
shock k is the settled state at any earlier time with the same spin angle modulo 2 pi.

The run: one settling run from the case's start (``settle`` before the first window, from
the levitated equilibrium, :meth:`Evaluator.start_state`) through the first window: that
part is the full train itself up to the first window's end. Window k > 1, starting at
shock start a_k, is run from the state of the settling run at

    u_k = a_k - m_k P   with m_k the integer putting u_k in (a_1 - P, a_1]

(the same unbalance phase, no shock begun yet: the first pulse starts at a_1), its time
set to a_k and its spin-angle state to the train's at a_k (:func:`evaluate.spin_angle`), so
that the base motion and the shock are the train's. Simulated: settle + first window +
(windows - 1) x window length, e.g. 0.3 + 0.08 + 2 x 0.08 s = 0.54 s instead of 2.4 s.

What it leaves out, by construction: the decay of an earlier shock's response not yet over
at a_k (the full train has 1 s minus the window for it; the slowest closed-loop mode of the
academic rig decays with about -8 to -10 1/s, i.e. e^-8 in 1 s) and the TDB race speed
left by an earlier shock's contacts (the settled state has the race at the settling run's
speed). The difference of the per-window peaks against the full train is measured in
tests/test_tune_restart.py and docs/optimisation.md. Needs: a constant speed, a base
motion of shock trains only, every window starting at a shock start (``shock_windows``).
"""

from __future__ import annotations

import math

import numpy as np

from onboard.errors import InputError

TRAIN = "train"
SETTLED_STATE = "settled_state"
#: the values of ``load_cases.windows_from``
WINDOWS_FROM = (TRAIN, SETTLED_STATE)


def check_restartable(problem, case, scenario) -> None:
    """InputError (one line) unless the case can be run window by window from the settled
    state: constant speed, base motion of shock trains only, each window at a shock start,
    a settling time of at least one revolution."""
    from onboard.codegen.base_motion import ShockTrain
    from .problem import shock_starts

    field = f"load_cases.{case.name}.windows_from"
    speed = scenario.speed
    if speed.profile != "constant" or speed.rate or speed.initial <= 0.0:
        raise InputError(problem.file, field, SETTLED_STATE,
                         "a scenario at a constant speed > 0 (the unbalance response is periodic)")
    items = scenario.base_motion.items if scenario.base_motion is not None else ()
    if not items or not all(isinstance(item, ShockTrain) for item in items):
        raise InputError(problem.file, field, SETTLED_STATE,
                         "a scenario whose base motion is shock trains only")
    starts = shock_starts(case.scenario)
    for t0, _ in case.windows:
        if not any(abs(t0 - s) <= 1e-9 for s in starts):
            raise InputError(problem.file, field, SETTLED_STATE,
                             f"windows that start at shock starts (shock_windows); {t0:g} s is not one")


def revolution(parameters: dict) -> float:
    """P = 2 pi / Omega (s) at the case's constant speed (p entry ``speed``, rad/s)."""
    omega = float(parameters.get("speed", 0.0))
    if omega <= 0.0:
        raise ValueError("windows from the settled state need a positive constant speed")
    return 2.0 * math.pi / omega


def source_times(windows, period: float) -> list[float]:
    """u_k (s) of the module docstring for the windows after the first: a_k - m_k P in
    (a_1 - P, a_1]."""
    first = windows[0][0]
    out = []
    for t0, _ in windows[1:]:
        m = math.ceil((t0 - first) / period - 1e-12)
        u = t0 - m * period
        if u <= first - period:        # rounding at the interval's lower edge
            u += period
        out.append(u)
    return out


def run_windows(evaluator, case, values: dict, perturbation=None):
    """[(window, RunResult)] of a load case run from the settled state (module docstring):
    the settling run through the first window, then one run per further window. A run that
    did not complete is returned as is (the caller scores it as failed)."""
    c = evaluator.cases[case.name]
    params = evaluator.case_parameters(case.name, values, perturbation)
    simulation, nx = c.simulation, c.system.nx
    dt = float(c.times[1] - c.times[0])
    windows = case.windows
    period = revolution(params)
    sources = source_times(windows, period)
    first_end = windows[0][1]
    settle_times = c.times[c.times <= first_end + 1e-12]
    extra = np.asarray(sources, dtype=float)
    grid = np.unique(np.concatenate([settle_times, extra]))
    x0 = evaluator.start_state(case.name, values, parameters=params, at=float(grid[0]))
    settled = simulation.run(params, x0=x0, t=grid, progress=False)
    out = [(windows[0], settled)]
    if settled.status != "completed":
        return out
    states = np.asarray(settled.x)
    for (t0, t1), u in zip(windows[1:], sources):
        k = int(np.argmin(np.abs(grid - u)))
        x = np.array(states[k], dtype=float)
        x[nx - 1] = _spin(params, t0)
        times = t0 + dt * np.arange(int(math.floor((t1 - t0) / dt + 0.5)) + 1)
        result = simulation.run(params, x0=x, t=times, progress=False)
        out.append(((t0, t1), result))
        if result.status != "completed":
            break
    return out


def _spin(params, t):
    from .evaluate import spin_angle
    return spin_angle(params, t)
