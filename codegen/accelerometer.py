"""Housing accelerometer of the base-acceleration feedforward (issue 11, item 6).

Model-file table ``[controllers.NAME.accelerometer]`` (:class:`codegen.model.schema.Accelerometer`);
the AMB element (:mod:`codegen.amb_element`) builds one sensor per action line whose
controller has the table. Input: the exact housing acceleration along the line, a_e (m/s^2,
:func:`codegen.amb_element.housing_acceleration` projected on e, gravity excluded). Output:

    a_m(t) = (1 + gain_error) y(t) + bias + n(t),     Y(s) = H_B(s) H_D(s) A_e(s)

* H_B: Butterworth low-pass of order N (1..4), corner w_c = 2 pi ``bandwidth``,
  H_B(s) = 1 / B_N(s / w_c), B_N(x) = prod_k (x - x_k), x_k = exp(j pi (2k + N - 1) / (2N)),
  k = 1..N (the left-half-plane roots of 1 + (-x^2)^N = 0), so |H_B(jw)|^2 = 1 / (1 + (w/w_c)^(2N));
* H_D: the [n/n] Pade approximant of exp(-s T), T = ``delay``, of
  :func:`codegen.amb.pade_coefficients` (the realisation the AMB's sampling delay uses),
  n = ``delay_pade_order`` (0: no section, H_D = 1);
* both in series, each a frequency-scaled controllable canonical section of
  :func:`codegen.controller.canonical_state_space` (states of the order of the input, m/s^2);
  the matrices are CasADi expressions of ``bandwidth`` and ``delay``, entries of p;
* n(t): the noise, a deterministic band-limited signal of t (:func:`noise_signal`)

      n(t) = sum_{k=1..K} A sin(2 pi f_k t + phi_k),   A = noise_rms sqrt(2 / K),

  f_k = (k - u_k) B / K (one frequency in each of K equal strata of (0, B], B =
  ``noise_band``), u_k in [0, 1) and phi_k in [0, 2 pi) drawn by numpy's PCG64 from
  ``noise_seed`` and a stable key of the line (crc32 of "AMB.LINE"), so the lines'
  noises are independent and the same seed gives the same signal bit for bit. The mean
  square over a long window tends to K A^2 / 2 = noise_rms^2 (distinct frequencies), the
  spectrum is empty above B, and n is a smooth function of t (the compiled right-hand side
  stays a function of t: reproducible, adaptive-step friendly).

Units: bandwidth Hz, delay s, gain_error 1, bias and noise_rms m/s^2, noise_band Hz.
"""

from __future__ import annotations

import math
import zlib
from typing import Any, Mapping

import casadi
import numpy as np

from onboard.codegen import amb as amb_physics
from onboard.codegen.controller import SymbolicStateSpace, canonical_state_space, series

TWO_PI = 2.0 * math.pi


def butterworth_roots(order: int) -> np.ndarray:
    """x_k = exp(j pi (2k + N - 1) / (2N)), k = 1..N: the roots of the normalised
    Butterworth polynomial B_N (corner 1 rad/s), all in the left half plane."""
    k = np.arange(1, order + 1)
    return np.exp(1j * math.pi * (2 * k + order - 1) / (2 * order))


def butterworth_polynomial(order: int) -> list[float]:
    """Coefficients of B_N(x) = prod (x - x_k), descending powers, real (conjugate pairs);
    e.g. N = 2: [1, sqrt(2), 1]."""
    return [float(v) for v in np.real(np.poly(butterworth_roots(order)))]


def butterworth_section(bandwidth, order: int) -> tuple[list, list]:
    """(numerator, denominator) of H_B(s) = 1 / B_N(s / w_c), w_c = 2 pi ``bandwidth`` (Hz, a
    float or CasADi symbol), descending powers of s, monic denominator:
    den = s^N + b_1 w_c s^(N-1) + ... + b_N w_c^N, num = w_c^N."""
    if not 1 <= order <= 4:
        raise ValueError("Butterworth order must be 1..4")
    corner = TWO_PI * bandwidth
    b = butterworth_polynomial(order)
    denominator = [b[k] * corner**k for k in range(order + 1)]
    return [corner**order], denominator


def sections(sensor, values: Mapping[str, Any] | None = None) -> list[tuple[list, list]]:
    """[(numerator, denominator)] of the low-pass and (with ``delay_pade_order`` > 0) the Pade
    delay, from ``values`` (local names ``bandwidth``, ``delay`` -> symbol or float) falling
    back to the model values of ``sensor`` (schema.Accelerometer)."""
    values = dict(values or {})
    out = [butterworth_section(values.get("bandwidth", sensor.bandwidth), sensor.filter_order)]
    if sensor.delay_pade_order > 0:
        out.append(amb_physics.pade_coefficients(values.get("delay", sensor.delay),
                                                 sensor.delay_pade_order))
    return out


def state_space(sensor, values: Mapping[str, Any] | None = None) -> SymbolicStateSpace:
    """x' = A x + B a_e, y = C x + D a_e of H_B H_D (module docstring); order
    ``filter_order + delay_pade_order`` (structure), states in m/s^2."""
    total = None
    for numerator, denominator in sections(sensor, values):
        section = canonical_state_space(numerator, denominator)
        total = section if total is None else series(total, section)
    return total


def order(sensor) -> int:
    """Number of states of one line's sensor."""
    return int(sensor.filter_order + sensor.delay_pade_order)


def line_key(amb_name: str, line_name: str) -> int:
    """Stable integer of an action line (crc32 of "AMB.LINE"): the spawn key of its noise."""
    return zlib.crc32(f"{amb_name}.{line_name}".encode())


def noise_components(sensor, key: int) -> tuple[np.ndarray, np.ndarray]:
    """(frequencies f_k in Hz, phases phi_k in rad) of the K sinusoids of one line's noise
    (module docstring): PCG64 seeded by SeedSequence(noise_seed, spawn_key=(key,))."""
    count = int(sensor.noise_components)
    generator = np.random.default_rng(np.random.SeedSequence(int(sensor.noise_seed),
                                                             spawn_key=(int(key),)))
    offsets = generator.random(count)
    phases = TWO_PI * generator.random(count)
    frequencies = (np.arange(1, count + 1) - offsets) * (float(sensor.noise_band) / count)
    return frequencies, phases


def noise_signal(t, rms, frequencies, phases):
    """n(t) = sum_k A sin(2 pi f_k t + phi_k), A = rms sqrt(2 / K) (m/s^2); ``t`` a float,
    numpy array or CasADi symbol, ``rms`` a float or symbol."""
    amplitude = rms * math.sqrt(2.0 / len(frequencies))
    if isinstance(t, (casadi.SX, casadi.MX)) or isinstance(rms, (casadi.SX, casadi.MX)):
        total = 0.0
        for f, phi in zip(frequencies, phases):
            total = total + casadi.sin(TWO_PI * float(f) * t + float(phi))
        return amplitude * total
    t = np.asarray(t, dtype=float)
    argument = TWO_PI * np.multiply.outer(t, frequencies) + phases
    return amplitude * np.sin(argument).sum(axis=-1)


def measured(sensor, filtered, t, values: Mapping[str, Any], key: int):
    """a_m = (1 + gain_error) y + bias + n(t) (m/s^2) from the sensor's filtered and delayed
    signal y; ``values``: local names gain_error, bias (and noise_rms when the noise exists)."""
    out = (1.0 + values["gain_error"]) * filtered + values["bias"]
    if sensor.noise:
        frequencies, phases = noise_components(sensor, key)
        out = out + noise_signal(t, values["noise_rms"], frequencies, phases)
    return out


def structure(sensor) -> tuple:
    """What of the sensor changes the generated code (the AMB element's structure key)."""
    return (sensor.filter_order, sensor.delay_pade_order, sensor.noise,
            float(sensor.noise_band), int(sensor.noise_seed), int(sensor.noise_components))
