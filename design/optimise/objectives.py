"""Objectives of a design problem and smooth surrogates of their peaks.

Peaks over the time samples of a load case are not differentiable (the argmax jumps);
the gradient solver uses one of two smooth upper bounds (floats, numpy arrays or CasADi
SX/MX vectors alike):

* :func:`log_sum_exp`:  (1/k) ln sum_i exp(k v_i),
  max v <= LSE <= max v + ln(N)/k;
* :func:`p_norm`:  s (sum_i (v_i / s)^p)^(1/p) for v_i >= 0,
  max v <= p-norm <= N^(1/p) max v,

both tending to max v as k, p -> infinity. The reference scale s (same unit as v) keeps the
powers in floating-point range; it does not change the value.

Objective terms (seed 4.3: the quantities the shaker tests report):

* ``peak_contact_load``  peak TDB normal force f_n (N, output ``contact_force_normal``);
* ``peak_displacement``  peak radial displacement sqrt(x^2 + z^2) (m) at an output station;
* ``control_effort``     RMS of the control currents of all action lines over the window (A);
* ``rms_contact_load``   RMS of a TDB's f_n over the windows' samples (N): sqrt(mean f_n^2),
  the time RMS for the uniform output step;
* ``contact_impulse``    integral of a TDB's f_n dt over the windows (N s), trapezoidal rule
  on the output samples of each window, summed over the windows.

Every term is taken over the load case's scoring windows only (``series`` holds their
samples, window after window, and ``segments``, the sample range of each window), so a
start-up transient before the first window never enters it.
"""

from __future__ import annotations

import math

import casadi
import numpy as np


def _symbolic(values) -> bool:
    return isinstance(values, (casadi.SX, casadi.MX))


def log_sum_exp(values, sharpness: float, scale: float = 1.0):
    """Smooth max (1/k) ln sum exp(k v) with k = sharpness / scale (v in the unit of scale)."""
    k = sharpness / scale
    if _symbolic(values):
        top = casadi.mmax(values)   # shift for range only: the value is exactly LSE
        return top + casadi.log(casadi.sum1(casadi.exp(k * (values - top)))) / k
    v = np.asarray(values, dtype=float).ravel()
    top = float(np.max(v))
    return top + math.log(float(np.sum(np.exp(k * (v - top))))) / k


def p_norm(values, p: float, scale: float = 1.0):
    """Smooth max of non-negative values: s (sum (v / s)^p)^(1/p)."""
    if _symbolic(values):
        return scale * casadi.sum1((casadi.fmax(values, 0) / scale) ** p) ** (1.0 / p)
    v = np.asarray(values, dtype=float).ravel()
    if np.any(v < 0):
        raise ValueError("p_norm: the values must be >= 0 (contact loads, magnitudes)")
    top = float(np.max(v))
    if top == 0.0:
        return 0.0
    return top * float(np.sum((v / top) ** p)) ** (1.0 / p)


def smooth_max(values, surrogate: str, sharpness: float, scale: float):
    if surrogate == "log_sum_exp":
        return log_sum_exp(values, sharpness, scale)
    if surrogate == "p_norm":
        return p_norm(values, sharpness, scale)
    raise ValueError(f"unknown surrogate {surrogate!r}")


def smooth_min(values, sharpness: float, scale: float = 1.0):
    """-(smooth max of -v): a smooth lower bound of min v (log-sum-exp)."""
    if _symbolic(values):
        return -log_sum_exp(-values, sharpness, scale)
    return -log_sum_exp(-np.asarray(values, dtype=float), sharpness, scale)


def radial(x, z, regularisation: float = 0.0):
    """sqrt(x^2 + z^2 + eps^2) (m); eps > 0 keeps it differentiable at the centre."""
    if _symbolic(x) or _symbolic(z):
        return casadi.sqrt(x * x + z * z + regularisation * regularisation)
    return np.sqrt(np.asarray(x) ** 2 + np.asarray(z) ** 2 + regularisation ** 2)


def window_samples(t, windows) -> tuple[np.ndarray, list]:
    """(indices of the samples of ``t`` inside the windows ((t0, t1), ...) s, window after
    window; segments: the (first, last + 1) positions of each window in those indices).
    A sample at a window's edge belongs to it (1e-12 s slack for the float times)."""
    t = np.asarray(t, dtype=float)
    picks, segments, count = [], [], 0
    for t0, t1 in windows:
        index = np.flatnonzero((t >= t0 - 1e-12) & (t <= t1 + 1e-12))
        segments.append((count, count + len(index)))
        count += len(index)
        picks.append(index)
    return (np.concatenate(picks) if picks else np.zeros(0, int)), segments


def objective_samples(objective, series: dict):
    """Samples over the window of the quantity whose peak (or RMS) the objective takes.

    ``series``: output name -> array (time, ...) restricted to the window, with
    ``"coords"`` giving {output name: {dim: labels}}."""
    coords = series["coords"]
    if objective.kind in ("peak_contact_load", "rms_contact_load", "contact_impulse"):
        tdbs = list(coords["contact_force_normal"]["tdb"])
        return series["contact_force_normal"][:, tdbs.index(objective.target)]
    if objective.kind == "peak_displacement":
        stations = list(coords["displacement"]["station"])
        d = series["displacement"][:, stations.index(objective.target), :]
        return radial(d[:, 0], d[:, 1])
    if objective.kind == "control_effort":
        return series["control_current"]
    raise ValueError(objective.kind)


def true_value(objective, series: dict) -> float:
    """The objective's exact value over the windows: the true peak, the RMS (control
    effort, contact load) or the time integral (contact impulse)."""
    samples = np.asarray(objective_samples(objective, series), dtype=float)
    if objective.kind in ("control_effort", "rms_contact_load"):
        return float(np.sqrt(np.mean(samples ** 2)))
    if objective.kind == "contact_impulse":
        time = np.asarray(series["time"], dtype=float)
        segments = series.get("segments") or [(0, len(time))]
        return float(sum(np.trapezoid(samples[a:b], time[a:b]) for a, b in segments if b - a > 1))
    return float(np.max(samples))


def missing_target(objective, coords) -> str | None:
    """Why the objective's target is not in a load case's outputs (None when it is)."""
    if objective.kind in ("peak_contact_load", "rms_contact_load", "contact_impulse"):
        names = list(coords.get("contact_force_normal", {}).get("tdb", []))
        return None if objective.target in names else f"a TDB of the load case ({', '.join(names) or 'none'})"
    if objective.kind == "peak_displacement":
        names = list(coords["displacement"]["station"])
        return None if objective.target in names else f"an output station ({', '.join(names)})"
    return None
