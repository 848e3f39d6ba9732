"""Declarations of input-file fields, and the one reader that follows them.

Every quantity of a model, scenario, design-problem or TDB table is declared once, as a
:class:`Spec`: its kind (a :data:`codegen.units.KINDS` kind such as ``"length"``,
``"stiffness"``, ``"proportional_gain"``, converted with :func:`codegen.units.to_si`; or one
of the non-quantity kinds of :data:`VALUE_KINDS`), its default (:data:`REQUIRED`,
:data:`OPTIONAL` = absent from the result, or a value), its bound (:data:`POSITIVE`,
:data:`NONNEGATIVE`, :func:`bound` for any other condition, choices for ``"choice"``) and
its role (``"parameter"``: may vary in p without a rebuild; ``"structure"``: changes the
generated code).

Two ways to declare, one reader:

- on a dataclass field: ``stiffness_x: float = quantity("stiffness", nonnegative=True,
  role="parameter")`` (:func:`quantity`, :func:`integer`, :func:`choice`, ... return
  ``dataclasses.field`` objects carrying the Spec in their metadata; :func:`specs_of`
  collects them);
- as a table ``{key: Spec}`` (``{"clearance": Spec("length", bound=POSITIVE)}``).

:func:`read_table` then does, for one TOML table: unknown-key errors, missing-field
errors, parsing and unit conversion, bound checks, each a one-line
``InputError(file, field, value, expected)``. A scenario table reads the same way::

    SPEED = {"profile": Spec("choice", choices=("constant", "ramp")),
             "speed": Spec("angular_speed", bound=NONNEGATIVE, role="parameter"),
             "ramp_rate": Spec("angular_acceleration", default=0.0, role="parameter")}
    values = read_table(data["speed"], SPEED, file=file, path="speed")

:func:`check_value` converts and checks one value against a Spec (a scenario override of a
field, a Python-built dataclass in ``__post_init__`` through :func:`check_declared`).
:func:`check_override` does it for a model parameter by its dotted name
(``Model.parameter_specs()`` / ``Model.parameter_kinds()`` give the Spec / kind of every
name of ``Model.parameters()``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping

from onboard.errors import InputError
from onboard.codegen.units import KINDS, to_base_si, to_si

MISSING_TEXT = "<missing>"


class _Marker:
    def __init__(self, name: str):
        self.name = name

    def __repr__(self) -> str:
        return self.name


REQUIRED = _Marker("REQUIRED")   # the field must be given
OPTIONAL = _Marker("OPTIONAL")   # may be absent; then it is absent from read_table's result

#: kinds that are not quantities of codegen.units:
#: integer (int, not bool, within minimum..maximum), string, choice (one of Spec.choices),
#: boolean, literal (one of Spec.choices, of any TOML type: true, "report", false),
#: plain (a finite int/float in the SI unit Spec.unit, for units pint cannot check),
#: number (an int/float, not bool, the bound decides), base_si (a quantity of a kind not
#: known in advance: codegen.units.to_base_si)
VALUE_KINDS = ("integer", "string", "choice", "boolean", "literal", "plain", "number", "base_si")


@dataclass(frozen=True)
class Bound:
    """A condition on a converted value: ``test(value)``, said as ``words`` in the error;
    ``of_kind``: the words are followed by the kind's, e.g. "a positive value (a length)"."""

    test: Callable[[Any], bool]
    words: str
    of_kind: bool = True


POSITIVE = Bound(lambda v: v > 0.0, "a positive value")
NONNEGATIVE = Bound(lambda v: v >= 0.0, "a non-negative value")


def bound(test: Callable[[Any], bool], words: str) -> Bound:
    """Any other condition, e.g. ``bound(lambda v: -1 < v < 0.5, "a Poisson ratio in (-1, 0.5)")``."""
    return Bound(test, words, of_kind=False)


@dataclass(frozen=True)
class Spec:
    """The declaration of one field (module docstring)."""

    kind: str
    default: Any = REQUIRED
    bound: Bound | None = None
    role: str = "structure"
    choices: tuple = ()
    minimum: int | None = None       # integer
    maximum: int | None = None       # integer
    unit: str = ""                   # plain: the SI unit, in words
    allow_false: bool = False        # ``false`` is a value (e.g. a constraint switched off)

    def __post_init__(self):
        if self.kind not in KINDS and self.kind not in VALUE_KINDS:
            raise ValueError(f"unknown field kind {self.kind!r}")
        if self.role not in ("parameter", "structure"):
            raise ValueError(f"unknown role {self.role!r}")

    def replace(self, **changes) -> "Spec":
        return dataclasses.replace(self, **changes)

    def expected(self) -> str:
        """What the field expects, in words (the end of the one-line error)."""
        if self.kind == "choice":
            words = "one of: " + ", ".join(self.choices)
        elif self.kind == "literal":
            words = "one of: " + ", ".join(_toml(c) for c in self.choices)
        elif self.kind == "integer":
            words = _integer_words(self.minimum, self.maximum)
        elif self.kind == "boolean" or (self.kind == "string" and self.bound is None):
            words = self.kind_words()
        elif self.bound is not None:  # (a string's bound says what it names)
            words = self.bound.words + (f" ({self.kind_words()})" if self.bound.of_kind else "")
        elif self.kind == "plain":
            words = self.kind_words()
        else:
            words = f"a value ({self.kind_words()})"
        return words + (" or false" if self.allow_false else "")

    def kind_words(self) -> str:
        """The kind in words: "a length", "a plain number in N/m^1.5", "true or false"."""
        if self.kind in KINDS:
            return KINDS[self.kind][1]
        return {"plain": f"a plain number in {self.unit}", "number": "a number",
                "base_si": "a number (SI) or a quantity with a unit", "string": "a string",
                "boolean": "true or false"}.get(self.kind, self.kind)


def _toml(value) -> str:
    return ("true" if value else "false") if isinstance(value, bool) else repr(value)


def _integer_words(minimum, maximum) -> str:
    if maximum is not None:
        return f"an integer {minimum}..{maximum}"
    return f"an integer >= {minimum}" if minimum is not None else "an integer"


# ---- declaring on dataclass fields ------------------------------------------------------

_AUTO = _Marker("AUTO")


def declare(spec: Spec, *, python_default=_AUTO, **field_kwargs) -> dataclasses.Field:
    """A dataclass field carrying ``spec``. Its dataclass default (``python_default``) is by
    default the file default ``spec.default`` when that is a value; REQUIRED keeps the
    constructor argument required (e.g. to keep the field order), any other value is the
    dataclass default."""
    if python_default is _AUTO:
        python_default = spec.default if spec.default is not OPTIONAL else REQUIRED
    if python_default is not REQUIRED and "default_factory" not in field_kwargs:
        field_kwargs["default"] = python_default
    return dataclasses.field(metadata={"spec": spec}, **field_kwargs)


def quantity(kind: str, *, default=REQUIRED, positive: bool = False, nonnegative: bool = False,
             condition: Bound | None = None, role: str = "structure", python_default=_AUTO,
             **field_kwargs) -> dataclasses.Field:
    """A dataclass field holding a quantity of ``kind`` (SI float), e.g.
    ``quantity("stiffness", nonnegative=True, role="parameter")``."""
    chosen = condition or (POSITIVE if positive else NONNEGATIVE if nonnegative else None)
    return declare(Spec(kind, default, chosen, role), python_default=python_default, **field_kwargs)


def integer(*, default=REQUIRED, minimum: int = 1, maximum: int | None = None,
            role: str = "structure", python_default=_AUTO, **field_kwargs) -> dataclasses.Field:
    """A dataclass field holding an integer in ``minimum..maximum``."""
    return declare(Spec("integer", default, minimum=minimum, maximum=maximum, role=role),
                   python_default=python_default, **field_kwargs)


def choice(choices: tuple[str, ...], *, default=REQUIRED, **field_kwargs) -> dataclasses.Field:
    """A dataclass field holding one string of ``choices`` (a structure switch)."""
    return declare(Spec("choice", default, choices=tuple(choices)), **field_kwargs)


def text(*, default=REQUIRED, **field_kwargs) -> dataclasses.Field:
    """A dataclass field holding a string (a name, a reference to another table)."""
    return declare(Spec("string", default), **field_kwargs)


def spec_of(f: dataclasses.Field) -> Spec | None:
    return f.metadata.get("spec")


def specs_of(cls, *, exclude: tuple[str, ...] = ()) -> dict[str, Spec]:
    """{field name: Spec} of the declared fields of dataclass ``cls``, in field order."""
    return {f.name: spec_of(f) for f in dataclasses.fields(cls)
            if spec_of(f) is not None and f.name not in exclude}


def is_parameter(f: dataclasses.Field) -> bool:
    spec = spec_of(f)
    return spec is not None and spec.role == "parameter"


# ---- reading ---------------------------------------------------------------------------

def check_value(raw, spec: Spec, *, file=None, field: str = "<value>"):
    """``raw`` (as written in a file, or a Python value) converted and checked against
    ``spec``: an SI float for quantities, the value itself for the other kinds. Raises the
    one-line InputError(file, field, raw, spec.expected())."""
    if spec.allow_false and raw is False:
        return False
    kind = spec.kind
    if kind in KINDS:
        value = to_si(raw, kind, file=file, field=field)
    elif kind == "base_si":
        value = to_base_si(raw, file=file, field=field)
    elif kind == "integer":
        if (isinstance(raw, bool) or not isinstance(raw, int)
                or (spec.minimum is not None and raw < spec.minimum)
                or (spec.maximum is not None and raw > spec.maximum)):
            raise InputError(file, field, raw, spec.expected())
        value = raw
    elif kind in ("string", "choice"):
        if not isinstance(raw, str) or (kind == "choice" and raw not in spec.choices):
            raise InputError(file, field, raw, spec.expected())
        value = raw
    elif kind == "boolean":
        if not isinstance(raw, bool):
            raise InputError(file, field, raw, spec.expected())
        return raw
    elif kind == "literal":
        if not any(type(raw) is type(c) and raw == c for c in spec.choices):
            raise InputError(file, field, raw, spec.expected())
        return raw
    else:  # plain, number
        if isinstance(raw, bool) or not isinstance(raw, (int, float)) or (
                kind == "plain" and not math.isfinite(raw)):
            raise InputError(file, field, raw, spec.kind_words() if kind == "plain" else spec.expected())
        value = float(raw) if kind == "plain" else raw
    if spec.bound is not None and not spec.bound.test(value):
        raise InputError(file, field, raw, spec.expected())
    return value


def check_keys(table: Mapping, allowed, *, file=None, path: str = "") -> None:
    """Unknown keys of ``table`` -> InputError naming the first, with the allowed ones."""
    allowed = tuple(allowed)
    for key in table:
        if key not in allowed:
            where = f"{path}.{key}" if path else key
            raise InputError(file, where, table[key], "a known key, one of: " + ", ".join(allowed))


def read_table(table: Mapping, specs: Mapping[str, Spec], *, file=None, path: str = "",
               skip: tuple[str, ...] = ()) -> dict[str, Any]:
    """Every field of ``specs`` read from ``table`` (module docstring): {key: value}, in the
    order of ``specs``; OPTIONAL fields that are absent are left out. Keys in ``skip`` are
    allowed and not read (sub-tables the caller reads)."""
    if not isinstance(table, Mapping):
        raise InputError(file, path, table, "a table")
    check_keys(table, tuple(specs) + tuple(skip), file=file, path=path)
    out = {}
    for key, spec in specs.items():
        where = f"{path}.{key}" if path else key
        if key in table:
            out[key] = check_value(table[key], spec, file=file, field=where)
        elif spec.default is REQUIRED:
            raise InputError(file, where, MISSING_TEXT, spec.expected())
        elif spec.default is not OPTIONAL:
            out[key] = spec.default
    return out


def check_declared(obj, *, path: str, file=None) -> None:
    """Check the fields of a dataclass instance built in Python against their declarations
    (the same conditions a file is read with): integers, strings, choices and booleans as
    in a file, numbers (taken as SI) against their bound; symbolic values are not checked."""
    for f in dataclasses.fields(obj):
        spec = spec_of(f)
        if spec is None:
            continue
        value = getattr(obj, f.name)
        where = f"{path}.{f.name}"
        if spec.kind in ("integer", "string", "choice", "boolean", "literal"):
            check_value(value, spec, file=file, field=where)
        elif (isinstance(value, (int, float)) and not isinstance(value, bool)
              and spec.bound is not None and not spec.bound.test(value)):
            raise InputError(file, where, value, spec.expected())


def check_override(model, name: str, value, *, file=None, field: str | None = None) -> float:
    """A new value of the model parameter ``name`` (a name of ``model.parameters()``) in SI,
    converted with the field's declared kind and checked against its bound, like the model
    file's own field: ``"18000 rpm"`` for an amplifier_bandwidth is 300 Hz, ``"17 kg"`` for
    a mass_radius and ``"-1 A"`` for a bias_current are errors. Cross-field conditions
    (min <= bias < max, positions on the shaft) are not checked here."""
    where = field or name
    specs = model.parameter_specs()
    if name not in specs:
        raise InputError(file, where, name, "a parameter of the model (Model.parameters())")
    return float(check_value(value, specs[name], file=file, field=where))


def read_toml_file(path, what: str) -> tuple[bytes, dict]:
    """(bytes, parsed TOML) of an input file; ``what`` names it in the error ("model file").
    Every way a file can fail to be TOML is the one-line InputError: unreadable, not UTF-8
    (a binary file), bad syntax, or nested so deep that the parser runs out of recursion."""
    import tomllib

    file = str(path)
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise InputError(file, "<file>", file, f"a readable {what} ({exc.strerror})") from None
    try:
        return raw, tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise InputError(file, "<encoding>", "not UTF-8 text",
                         f"a {what} in TOML (UTF-8 text)") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(file, "<syntax>", str(exc), "valid TOML") from None
    except RecursionError:
        raise InputError(file, "<syntax>", "tables or arrays nested too deep",
                         "valid TOML of a reasonable depth") from None
