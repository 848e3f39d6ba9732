"""Quantities written in input files -> floats in SI units (pint underneath).

A value in a model, scenario or accelerogram file is either a plain number, taken as SI
(metres, kilograms, seconds, amperes, radians, rad/s, Hz for frequencies), or a string with
a unit, e.g. ``"100 um"``, ``"9500 rpm"``, ``"3 G"``, ``"45 deg"``, ``"17 g mm"``,
``"2 kHz"``. Each *kind* of quantity fixes the SI unit it is converted to and checks the
dimension; a mismatch raises :class:`onboard.errors.InputError` (one line).

Conventions that pint alone gets wrong, handled here:

- ``G`` is standard gravity, 9.80665 m/s^2 (pint reads it as gauss).
- pint treats the radian as dimensionless, so ``"9500 rpm"`` converted to Hz would give
  994.8 "Hz". Angular and cyclic rates are told apart by their unit names: a rotational
  speed (kind ``"angular_speed"``, rad/s) written in Hz means revolutions per second and is
  multiplied by 2 pi; a frequency (kind ``"frequency"``, Hz) written in rad/s or rpm is
  divided by 2 pi.
"""

from __future__ import annotations

import math
import re
from functools import lru_cache
from pathlib import Path


def _import_pint():
    """pint, imported without its dask support: pint imports ``dask.base`` at import time
    whenever dask is installed (pint.compat), which costs about 0.3 s and loads dask for
    every model file although onboard never hands pint a dask array. Dask is imported by the
    sweep executor only when a Dask run asks for it; if it already is, pint sees it."""
    import sys

    if "dask" in sys.modules:
        import pint
        return pint
    sys.modules["dask"] = None        # importlib.util.find_spec("dask") -> None
    try:
        import pint
    finally:
        del sys.modules["dask"]
    return pint


from onboard.errors import InputError
from onboard.codegen.quantity_memo import QuantityMemo

STANDARD_GRAVITY = 9.80665  # m/s^2, exact by definition (CGPM 1901)


class _Pint:
    """pint and its registry, made on first use (``_PINT.module``, ``_PINT.registry``): a
    run whose every quantity text is in the :class:`_Memo` never imports pint (0.3 s)."""

    _module = None
    _registry = None

    @property
    def module(self):
        if self._module is None:
            type(self)._module = _import_pint()
        return self._module

    @property
    def registry(self):
        if self._registry is None:
            type(self)._registry = _registry(self.module)
        return self._registry


_PINT = _Pint()


def _registry(pint):
    """pint's UnitRegistry with its parsed definitions cached on disk in the private cache
    root (``<root>/.pint``, hidden like the build and trash directories, so that the
    root lists only compiled entries; :func:`codegen.cache.private_subdir`; pint's own ``cache_folder``
    option, keyed by a hash of the definition files): parsing pint's ~1 000 definitions
    costs about 0.5 s of CPU at every start, reading them back about 0.05 s (measured in
    docs/reliability.md). Without a private root, or when the cache cannot be read, the
    registry parses its definitions as before: the same registry either way."""
    from onboard.codegen.cache import private_subdir

    folder = private_subdir(".pint")
    if folder is not None:
        try:
            return pint.UnitRegistry(cache_folder=folder)
        except Exception:       # a damaged or concurrently written cache: parse instead
            pass
    return pint.UnitRegistry()


# kind -> (SI unit for pint, words for the error message, example)
KINDS: dict[str, tuple[str, str, str]] = {
    "length": ("m", "a length", "'100 um'"),
    "area": ("m**2", "an area", "'233 mm^2'"),
    "mass": ("kg", "a mass", "'6.5 kg'"),
    "inertia": ("kg*m**2", "a moment of inertia", "'1.4e-5 kg m^2'"),
    "mass_radius": ("kg*m", "an unbalance (mass x radius)", "'17 g mm'"),
    "density": ("kg/m**3", "a density", "'7800 kg/m^3'"),
    "modulus": ("Pa", "an elastic modulus", "'210 GPa'"),
    "angle": ("rad", "an angle", "'45 deg'"),
    "angular_speed": ("rad/s", "a rotational speed", "'9500 rpm'"),
    "angular_acceleration": ("rad/s**2", "a rotational acceleration", "'50 rpm/s'"),
    "frequency": ("Hz", "a frequency", "'2 kHz'"),
    "time": ("s", "a time", "'5 us'"),
    "current": ("A", "a current", "'1 A'"),
    "acceleration": ("m/s**2", "an acceleration", "'3 G'"),
    "velocity": ("m/s", "a velocity", "'1 mm/s'"),
    "force": ("N", "a force", "'210 N'"),
    "power": ("W", "a power", "'1.5 MW'"),
    "stiffness": ("N/m", "a stiffness", "'8e5 N/m'"),
    "damping": ("N*s/m", "a damping coefficient", "'100 N s/m'"),
    "current_stiffness": ("N/A", "a current stiffness", "'-104.8 N/A'"),
    "proportional_gain": ("A/m", "a proportional gain", "'5000 A/m'"),
    "integral_gain": ("A/(m*s)", "an integral gain", "'1e5 A/(m s)'"),
    "derivative_gain": ("A*s/m", "a derivative gain", "'3 A s/m'"),
    "feedforward_gain": ("A*s**2/m", "a base-acceleration feedforward gain",
                         "'-0.02 A s^2/m'"),
    "permeability": ("H/m", "a magnetic permeability", "'1.2566e-6 H/m'"),
    "dimensionless": ("dimensionless", "a plain number", "'0.3'"),
}

#: SI unit strings that parameters declare (codegen.forces.Parameter.unit) -> their kind;
#: "Hz" is a frequency and "rad/s" a rotational speed (see the module docstring)
_KIND_OF_UNIT = {"m/s^2": "acceleration", "rad/s^2": "angular_acceleration", "1": "dimensionless",
                 "": "dimensionless", "N*s/m": "damping", "N s/m": "damping"}


def kind_of_unit(unit: str) -> str:
    """The kind of :data:`KINDS` whose SI unit is ``unit`` (as parameters declare it, e.g.
    ``"m/s**2"``, ``"Hz"``, ``"rad"``); raises ValueError for a unit without a kind."""
    if unit in _KIND_OF_UNIT:
        return _KIND_OF_UNIT[unit]
    for kind, (si_unit, _, _) in KINDS.items():
        if si_unit == unit:
            return kind
    raise ValueError(f"no quantity kind has the SI unit {unit!r}")


_ANGULAR_NAMES = ("radian", "revolution", "degree", "turn", "grade", "arcminute",
                  "arcsecond", "revolutions_per")
_G_TOKEN = re.compile(r"(?<![A-Za-z_])G(?![A-Za-z_])")


def _is_angular(quantity) -> bool:
    names = " ".join(str(name) for name in quantity._units.keys())
    return any(angular in names for angular in _ANGULAR_NAMES)


def _is_cyclic(quantity) -> bool:
    names = " ".join(str(name) for name in quantity._units.keys())
    return "hertz" in names


#: what an input file may write: one number, optionally followed by one unit, nothing else.
#: A unit is unit names (letters, the degree and micro signs, %) joined by "*", "/" or a
#: space, each with an optional integer exponent (^2, **-1), with at most one level of
#: parentheses and an optional leading "1/". pint alone also evaluates expressions
#: ("2 * 3 mm" = 6 mm, "--1 mm" = +1 mm, "25 mm 2" = 50 mm, "100 um + 8 um") and bare units
#: ("mm" = 1 mm), which in a hand-written file are typos, not quantities (found by
#: tests/test_reliability_fuzz.py and an adversarial probe)
_NUMBER = r"[+-]?(?:(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?|nan|inf(?:inity)?)"
_NAME = r"[A-Za-z_%\u00b0\u00b5\u03bc][A-Za-z_\u00b0\u00b5\u03bc]*"
_EXPONENT = r"(?:\s*(?:\^|\*\*)\s*[+-]?\d+)?"
_SEPARATOR = r"(?:\s*[*/]\s*|\s+)"
_PRODUCT = rf"{_NAME}{_EXPONENT}(?:{_SEPARATOR}{_NAME}{_EXPONENT})*"
_FACTOR = rf"(?:{_NAME}{_EXPONENT}|\(\s*{_PRODUCT}\s*\){_EXPONENT})"
_UNIT = rf"(?:1\s*/\s*)?{_FACTOR}(?:{_SEPARATOR}{_FACTOR})*"
_QUANTITY_TEXT = re.compile(rf"^{_NUMBER}(?:\s*{_UNIT})?$", re.IGNORECASE)


@lru_cache(maxsize=4096)
def _parse_text(text: str):
    """pint's Quantity (or plain number) of a quantity text that :data:`_QUANTITY_TEXT`
    admits; ValueError for any other text."""
    if not _QUANTITY_TEXT.match(text):
        raise ValueError(f"not a number with a unit: {text!r}")
    return _PINT.registry.Quantity(_G_TOKEN.sub("standard_gravity", text))


def _bad(file, field, value, kind):
    words, example = KINDS[kind][1], KINDS[kind][2]
    return InputError(file, field, value, f"{words} in {KINDS[kind][0]} or with a unit, e.g. {example}")


def to_si(value, kind: str, *, file=None, field: str = "<value>") -> float:
    """Return ``value`` as a float in the SI unit of ``kind`` (see :data:`KINDS`).

    Plain numbers (int or float, not bool) are taken as already in SI. Strings are parsed
    by pint after mapping ``G`` to standard gravity (a text converted before is taken from
    the signed memo, :mod:`codegen.quantity_memo`: the same float). NaN and infinite values
    are rejected. Raises InputError(file, field, value, expected) on anything else.
    """
    if kind not in KINDS:
        raise ValueError(f"unknown quantity kind {kind!r}; known: {sorted(KINDS)}")
    if isinstance(value, bool) or value is None:
        raise _bad(file, field, value, kind)
    if isinstance(value, (int, float)):
        number = float(value)
    elif isinstance(value, str):
        text = value.strip()
        number = _MEMO.get(kind, text)
        if number is None:
            number = _text_to_si(text, kind, file, field, value)
            if math.isfinite(number):
                _MEMO.put(kind, text, number)
    else:
        raise _bad(file, field, value, kind)
    if not math.isfinite(number):
        raise InputError(file, field, value, f"a finite number ({KINDS[kind][1]})")
    return number


def _text_to_si(text: str, kind: str, file, field, value) -> float:
    """A quantity text in the SI unit of ``kind``, converted by pint (:func:`to_si`)."""
    pint = _PINT.module
    try:
        quantity = _parse_text(text)
    except Exception:
        raise _bad(file, field, value, kind) from None
    if not isinstance(quantity, pint.Quantity) or not quantity._units:
        return float(getattr(quantity, "magnitude", quantity))  # bare number: SI
    return _convert(quantity, kind, KINDS[kind][0], file, field, value)


def _convert(quantity, kind, unit, file, field, value) -> float:
    pint = _PINT.module
    if kind in ("angular_speed", "angular_acceleration") and _is_cyclic(quantity):
        quantity = quantity * 2.0 * math.pi  # Hz written for a speed: revolutions per second
    try:
        number = float(quantity.to(unit).magnitude)
    except (pint.DimensionalityError, pint.UndefinedUnitError, AttributeError):
        raise _bad(file, field, value, kind) from None
    if kind == "frequency" and _is_angular(quantity):
        number /= 2.0 * math.pi  # rad/s or rpm written for a frequency in Hz
    return number


def parse_unit(text: str, kind: str, *, file=None, field: str = "<unit>") -> float:
    """Factor that converts a number written in unit ``text`` (e.g. ``"G"``, ``"mm/s"``)
    to the SI unit of ``kind``. Used for CSV headers such as ``z0_ddot [G]``."""
    return to_si(f"1 {text}", kind, file=file, field=field)


def to_base_si(value, *, file=None, field: str = "<value>") -> float:
    """Any quantity in pint's base SI units, for values whose kind is not known in advance
    (scenario parameter overrides): rpm -> rad/s, deg -> rad, "17 g mm" -> kg m, G -> m/s^2,
    Hz stays 1/s (the model keeps frequencies in Hz). Plain numbers are returned as SI."""
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise InputError(file, field, value, "a number (SI) or a quantity with a unit")
    if isinstance(value, str):
        text = value.strip()
        number = _MEMO.get(_BASE_SI, text)
        if number is None:
            try:
                quantity = _parse_text(text)
                number = (float(quantity.to_base_units().magnitude)
                          if isinstance(quantity, _PINT.module.Quantity) else float(quantity))
            except Exception:
                raise InputError(file, field, value,
                                 "a number (SI) or a quantity with a unit") from None
            if math.isfinite(number):
                _MEMO.put(_BASE_SI, text, number)
    else:
        number = float(value)
    if not math.isfinite(number):
        raise InputError(file, field, value, "a finite number")
    return number


#: memo kind of :func:`to_base_si` (not a kind of :data:`KINDS`)
_BASE_SI = "<base SI>"
#: texts converted before, by kind (codegen.quantity_memo; keyed by this module's source)
_MEMO = QuantityMemo([Path(__file__)])
