"""Damping of the first coupled rotor-TDB mode (seed 5.2, future work).

The coupled mode. The linear closed loop of :mod:`simulate.linearise` with the contact
stiffness k_eq of each TDB's contact law at its station (a rotor resting in contact, seed
4.4.2; k_eq = k_rd k_brg / (k_rd + k_brg), the series ribbon - ball bearing stiffness of
:func:`codegen.tdb.normal_laws.series_stiffness`, docs/tdb.md) has, besides the levitation
modes, modes whose stiffness is mostly the contact's. By Rayleigh's quotient the share of a
mode's strain energy stored in the contact springs is s = d ln(omega^2) / d ln(k) =
2 d ln f / d ln k (s = 1 for a mass on the contact spring alone). :func:`coupled_mode`
finds the lowest-frequency oscillatory mode with s >= 0.5 (half or more of its stiffness
from the contacts). s is the exact first-order eigenvalue sensitivity: the state matrix is
affine in the contact stiffnesses, A(alpha k) = A(k) + (alpha - 1) K with K = A(2k) - A(k), so
d lambda / d alpha = w^H K v / (w^H v) (v, w right and left eigenvectors) and
s = 2 Im(d lambda / d alpha) / Im(lambda). (A +10 % step with eigenvalues matched by nearest
frequency swapped close modes on the refitted rig: -0.62 for a 375 Hz mode whose share is
0.61.)

The section. A second-order phase-lead band section centred on f_0, of width (damping
ratio) zeta, with the complex gain G e^(j phi) at f_0:

    F(s) = [(1 + 2 zeta G sin phi) s^2 + 2 zeta w_0 G cos phi s + w_0^2]
           / [s^2 + 2 zeta w_0 s + w_0^2],            w_0 = 2 pi f_0

i.e. F = 1 + BP(s) (G cos phi - 1 + G sin phi s / w_0) with the unit band-pass
BP = 2 zeta w_0 s / (s^2 + 2 zeta w_0 s + w_0^2): F(0) = 1 (static stiffness and zone A at
low frequency unchanged), F(j w_0) = G e^(j phi) (phase lead phi at the mode), F(inf) =
1 + 2 zeta G sin phi (a narrow section leaves the high-frequency roll-off nearly as it was).
G = 1, phi = 0 gives F = 1: the section is neutral and the design problem starts from the
baseline controller. It is realised as a ``transfer_function`` filter appended to the
controller (numerator and denominator coefficients are entries of p, so one build serves
every section the optimiser tries).
"""

from __future__ import annotations

import dataclasses
import math

import casadi
import numpy as np

from onboard.errors import InputError

PREFIX = "tdb_mode_damping."
FIELDS = ("frequency", "width", "gain", "phase")   # Hz, 1, 1, rad
NEUTRAL = {"width": 0.3, "gain": 1.0, "phase": 0.0}
TWO_PI = 2.0 * math.pi


def section_polynomials(frequency, width, gain, phase):
    """(numerator, denominator) of F(s) (module docstring), descending powers of s, s in
    rad/s; frequency in Hz, width a damping ratio, gain (-), phase (rad). CasADi operations:
    floats give floats, SX/MX symbols expressions (the gradient solver's p)."""
    w0 = TWO_PI * frequency
    lead = gain * casadi.sin(phase)
    real = gain * casadi.cos(phase)
    return ([1.0 + 2.0 * width * lead, 2.0 * width * w0 * real, w0 * w0],
            [1.0, 2.0 * width * w0, w0 * w0])


def section_response(frequency, width, gain, phase, f):
    """F(j 2 pi f) at frequencies f (Hz)."""
    num, den = section_polynomials(frequency, width, gain, phase)
    s = 1j * TWO_PI * np.asarray(f, float)
    return np.polyval(num, s) / np.polyval(den, s)


def contact_stiffness(tdbs) -> dict:
    """{"tdb.NAME": k_eq (N/m)} of TDB configs (:func:`codegen.tdb.config.parse_tdbs`): the
    series ribbon - bearing stiffness of the seed's contact law (eq. 3.5, docs/tdb.md); a
    plain law's ``stiffness`` otherwise."""
    from onboard.codegen.tdb.normal_laws import series_stiffness
    out = {}
    for t in tdbs:
        fields = getattr(t, "values", None) or {}
        try:
            k = series_stiffness(t["ribbon_stiffness"], t["bearing_stiffness"])
        except (KeyError, TypeError):
            try:
                k = t["stiffness"]
            except (KeyError, TypeError):
                raise InputError(None, f"tdb.{t.name}", sorted(fields),
                                 "a contact law with ribbon and bearing stiffness or a stiffness") from None
        out[f"tdb.{t.name}"] = float(k)
    return out


@dataclasses.dataclass(frozen=True)
class CoupledMode:
    frequency: float        # Hz
    damping_ratio: float    # -
    contact_share: float    # share of the modal stiffness in the contacts, 2 dlnf/dlnk


def contact_modes(linearizer, contact: dict, parameters=None, speed: float = 0.0,
                  max_frequency: float = 2000.0) -> list:
    """Every oscillatory closed-loop mode between 1 Hz and ``max_frequency`` (Hz) with
    ``contact``, as :class:`CoupledMode` with its contact share (module docstring), by
    frequency."""
    import scipy.linalg

    a = linearizer.linearise(parameters, speed=speed, contact_stiffness=contact).state_matrix
    doubled = linearizer.linearise(parameters, speed=speed,
                                   contact_stiffness={k: 2.0 * v for k, v in contact.items()})
    k_matrix = doubled.state_matrix - a          # dA / d alpha for k -> alpha k
    lam, left, right = scipy.linalg.eig(a, left=True, right=True)
    out = []
    for j in np.argsort(lam.imag):
        f = lam[j].imag / TWO_PI
        if f <= 1.0:
            continue
        if f > max_frequency:
            break
        w, v = left[:, j], right[:, j]
        rate = (w.conj() @ k_matrix @ v) / (w.conj() @ v)
        out.append(CoupledMode(float(f), float(-lam[j].real / abs(lam[j])),
                               float(2.0 * rate.imag / lam[j].imag)))
    return out


def coupled_mode(linearizer, contact: dict, parameters=None, speed: float = 0.0,
                 share: float = 0.5, max_frequency: float = 2000.0,
                 near: float | None = None) -> CoupledMode:
    """The first coupled rotor-TDB mode (module docstring) of the closed loop of
    ``linearizer`` (a :class:`simulate.linearise.Linearizer` whose system has the TDB stations)
    with ``contact`` {station: N/m}, at ``speed`` (rad/s): the lowest mode with a contact
    share >= ``share``, or with ``near`` (Hz) the mode of share >= ``share`` nearest to that
    frequency (to follow the mode of a baseline design when a controller section moves it)."""
    modes = [m for m in contact_modes(linearizer, contact, parameters, speed, max_frequency)
             if m.contact_share >= share]
    if modes:
        if near is None:
            return modes[0]
        return min(modes, key=lambda m: abs(math.log(m.frequency / near)))
    raise InputError(None, "tdb_mode_damping", f"no mode below {max_frequency} Hz",
                     f"a closed-loop mode with >= {share} of its stiffness in the TDB contacts")


def with_section(model, controller: str, frequency: float):
    """(model with a neutral section appended to ``controller``'s filters, filter index)."""
    from onboard.codegen.model.schema import Filter
    if controller not in model.controllers:
        raise InputError(model.file, "tdb_mode_damping.controller", controller,
                         f"one of the controllers {sorted(model.controllers)}")
    num, den = section_polynomials(frequency, NEUTRAL["width"], NEUTRAL["gain"], NEUTRAL["phase"])
    c = model.controllers[controller]
    section = Filter("transfer_function", numerator=tuple(num), denominator=tuple(den))
    new = dataclasses.replace(c, filters=tuple(c.filters) + (section,))
    controllers = dict(model.controllers)
    controllers[controller] = new
    from types import MappingProxyType
    return dataclasses.replace(model, controllers=MappingProxyType(controllers)), len(c.filters)


def section_overrides(controller: str, index: int, values: dict) -> dict:
    """{p name: coefficient} of the section for {field: value} (fields of :data:`FIELDS`;
    floats or CasADi expressions)."""
    num, den = section_polynomials(values["frequency"], values["width"], values["gain"],
                                   values["phase"])
    prefix = f"controllers.{controller}.filters.{index}"
    out = {f"{prefix}.numerator.{k}": v for k, v in enumerate(num)}
    out.update({f"{prefix}.denominator.{k}": v for k, v in enumerate(den)})
    return out


def section_table(values: dict) -> dict:
    """The ``[[controllers.NAME.filters]]`` table of a section (coefficients in SI)."""
    num, den = section_polynomials(values["frequency"], values["width"], values["gain"],
                                   values["phase"])
    return {"kind": "transfer_function", "numerator": [float(v) for v in num],
            "denominator": [float(v) for v in den]}
