"""Force elements that a model file declares by a table: the plug-in point of a new element.

A new force element (a seal, a rub, a fault) is one module: its :class:`codegen.forces.
ForceElement` subclass, the declaration of its fields (``{field: codegen.fields.Spec}``) and
one registration::

    SEAL_FIELDS = {"position": Spec("length"),
                   "stiffness_xz": Spec("stiffness", role="parameter"), ...}

    register(ElementTable("seals", SEAL_FIELDS, lambda model, name, values: Seal(name, **values)))

The module is imported, and so registered, by whoever uses it first (a test, a script), or
for every model file through an entry point of the group ``onboard.element_tables`` in the
pyproject.toml of the package that ships it (onboard's own or a third party's)::

    [project.entry-points."onboard.element_tables"]
    seals = "mypackage.seal"

Model files then take ``[seals.NAME]`` tables. The model loader validates each with the
declarations (:func:`codegen.fields.read_table`: unknown or missing fields, units, bounds, as
one-line errors) and keeps the values (SI) in ``Model.element_tables["seals"]["NAME"]``;
:func:`codegen.rhs.model_elements` builds the elements after the model's bearings, AMBs and
TDBs, in registration order; a scenario override ``"seals.NAME.FIELD" = "2e5 N/m"`` is
converted with the field's declared kind (:func:`override_kind`). Nothing else changes:
the element's parameters reach p through its ``parameters()``, its outputs the results file.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Mapping

from onboard.errors import InputError


@dataclass(frozen=True)
class ElementTable:
    """``key``: the model file's table (``[KEY.NAME]``); ``fields``: {field: Spec};
    ``build(model, name, values) -> ForceElement`` with ``values`` {field: SI value}."""

    key: str
    fields: Mapping[str, Any]
    build: Callable[[Any, str, Mapping[str, Any]], Any]


TABLES: dict[str, ElementTable] = {}
_ENTRY_POINTS_LOADED = False


def _tables() -> dict[str, ElementTable]:
    """The registry, after importing the modules of the ``onboard.element_tables`` entry
    points (once per process)."""
    global _ENTRY_POINTS_LOADED
    if not _ENTRY_POINTS_LOADED:
        from importlib.metadata import entry_points

        _ENTRY_POINTS_LOADED = True
        for point in entry_points(group="onboard.element_tables"):
            point.load()
    return TABLES


def register(table: ElementTable, *, replace: bool = False) -> ElementTable:
    """Declare a model-file table of force elements (module docstring)."""
    if table.key in TABLES and not replace:
        raise ValueError(f"element table {table.key!r} is already registered")
    TABLES[table.key] = table
    return table


def unregister(key: str) -> None:
    TABLES.pop(key, None)


def keys() -> tuple[str, ...]:
    """The table keys a model file may use for registered elements."""
    return tuple(_tables())


def read_tables(data: Mapping, file: str | None) -> dict[str, dict[str, dict]]:
    """{key: {name: {field: SI value}}} of the registered tables present in a model file's
    TOML data, each validated against its declarations (one-line InputError)."""
    from onboard.codegen.fields import read_table

    out: dict[str, dict[str, dict]] = {}
    for key, table in _tables().items():
        if key not in data:
            continue
        entries = data[key]
        if not isinstance(entries, dict):
            raise InputError(file, key, entries, f"tables [{key}.NAME]")
        out[key] = {}
        for name, entry in entries.items():
            if not isinstance(entry, dict):
                raise InputError(file, f"{key}.{name}", entry, f"a table [{key}.{name}]")
            out[key][name] = dict(read_table(entry, table.fields, file=file,
                                             path=f"{key}.{name}"))
    return out


def build_elements(model) -> list:
    """The force elements of the model's registered tables, in registration order."""
    elements = []
    for key, table in _tables().items():
        for name, values in (getattr(model, "element_tables", {}) or {}).get(key, {}).items():
            elements.append(table.build(model, name, values))
    return elements


def override_kind(model, name: str) -> str | None:
    """The declared kind of ``KEY.NAME.FIELD`` when it names a field of a registered table
    of the model, else None."""
    parts = name.split(".")
    if len(parts) != 3 or parts[0] not in _tables():
        return None
    if parts[1] not in (getattr(model, "element_tables", {}) or {}).get(parts[0], {}):
        return None
    spec = TABLES[parts[0]].fields.get(parts[2])
    return None if spec is None else spec.kind
