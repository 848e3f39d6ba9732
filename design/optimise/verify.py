"""Checks of a tuned design beyond what the search saw: the full shock train of a load
case's scenario, scored per shock window, and the linear closed loop on a fine speed grid
with the ISO 14839-3 peak of every action line.

``shock_train_check(evaluator, case, values, window)``: the scenario run over its whole
duration from the settled start (:meth:`Evaluator.simulate` at t = 0: the levitated
equilibrium, so no start-up contact), peak TDB normal load per TDB in each window
[t_k, t_k + window] of the scenario's shocks (:func:`problem.shock_starts`), the largest
|i_c| of every line and the coil-current range over the same windows (A). Unlike the search,
which scores shocks 1 - 3 (they hold every unbalance phase of the rig's train), this checks
every shock.

``fine_linear_check(evaluator, values, speeds_rpm)``: spectral abscissa (1/s), least damping
ratio, and the peak |S| of each action line (:class:`constraints.ModalSensitivity`, loop
broken at that line's controller input, the others closed) over the speeds, on the
problem's sensitivity frequency grid.
"""

from __future__ import annotations

import math

import numpy as np

from . import constraints as cons
from .problem import shock_starts

RPM = 2 * math.pi / 60


def shock_train_check(evaluator, case_name: str, values: dict, window: float = 0.08) -> dict:
    """{"status", "shocks": [start s], "peaks": {tdb: [N per shock]}, "max": {tdb: N},
    "max_control_current": A, "coil_current": (min A, max A)} over the shock windows."""
    case = evaluator.problem.load_case(case_name)
    scenario = evaluator.cases[case_name].scenario
    starts = shock_starts(case.scenario)
    step = float(np.median(np.diff(scenario.output_times)))
    times = np.arange(0.0, float(scenario.duration) + 0.5 * step, step)
    result = evaluator.simulate(case_name, values, times=times)
    out = {"status": result.status, "shocks": starts}
    if result.status != "completed":
        return out
    ds = result.dataset
    t = result.t
    loads = np.asarray(ds["contact_force_normal"].values)
    current = np.abs(np.asarray(ds["control_current"].values))
    coils = np.asarray(ds["coil_current"].values)
    tdbs = [str(n) for n in ds["tdb"].values]
    peaks = {n: [] for n in tdbs}
    inside = np.zeros(t.shape, dtype=bool)
    for start in starts:
        w = (t >= start - 1e-12) & (t <= start + window + 1e-12)
        inside |= w
        for j, n in enumerate(tdbs):
            peaks[n].append(float(loads[w, j].max()))
    out.update(peaks=peaks, max={n: max(v) for n, v in peaks.items()},
               max_control_current=float(current[inside].max()),
               coil_current=(float(coils[inside].min()), float(coils[inside].max())))
    return out


def fine_linear_check(evaluator, values: dict, speeds_rpm) -> dict:
    """{"spectral_abscissa", "min_damping_ratio", "sensitivity_peak", "line_peaks"
    {line: |S| max over speeds}, "speeds_rpm"} of the design's levitated closed loop."""
    lin = evaluator.linear["linearizer"]
    names = set(evaluator.linear["system"].parameter_names)
    overrides = {k: v for k, v in evaluator.overrides(values).items() if k in names}
    f0, f1, n = evaluator.problem.constraints.sensitivity_frequencies
    frequencies = np.geomspace(f0, f1, n)
    abscissa, zeta, x0 = -math.inf, math.inf, None
    line_peaks: dict = {}
    for rpm in speeds_rpm:
        l = lin.linearise(overrides, speed=float(rpm) * RPM, x0=x0)
        x0 = l.equilibrium
        summary = cons.spectral_summary(l.state_matrix)
        abscissa = max(abscissa, summary["spectral_abscissa"])
        zeta = min(zeta, summary["min_damping_ratio"])
        modal = cons.ModalSensitivity(l.state_matrix, l.disturbance_inputs, l.measured_rows)
        for line, (peak, _) in zip(l.lines, modal.peaks(frequencies)):
            line_peaks[line] = max(line_peaks.get(line, 0.0), float(peak))
    return {"spectral_abscissa": abscissa, "min_damping_ratio": zeta,
            "sensitivity_peak": max(line_peaks.values()), "line_peaks": line_peaks,
            "speeds_rpm": [float(s) for s in speeds_rpm]}
