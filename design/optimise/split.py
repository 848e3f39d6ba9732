"""Per-bearing controllers: one copy of a controller shared by several AMBs per AMB.

A problem file's ``[split_controllers]`` table names, for a controller of the model, the AMBs
that get their own copy::

    [split_controllers]
    augmented_pid = ["DE", "NDE"]

Each listed AMB's action lines that use ``augmented_pid`` then use the copy
``augmented_pid_DE`` (resp. ``augmented_pid_NDE``): the name is ``CONTROLLER_AMB``
(:func:`copy_name`). A copy starts as the original (same gains, derivative filter, filters,
feedforward and sensor fields: the baseline of each copy is the original's values), so the
split model behaves exactly as the model file until a variable names a copy's field, e.g.
``controllers.augmented_pid_DE.proportional_gain`` or
``controllers.augmented_pid_NDE.filters.0.zero_frequency``. When every AMB that used the
original is split, the original is no longer used (its fields are not in p).

The tuned model file (:mod:`design.optimise.model_writer`) writes the copies as real
``[controllers.CONTROLLER_AMB]`` tables and points the AMBs' action lines at them.
"""

from __future__ import annotations

import dataclasses
from types import MappingProxyType

from onboard.errors import InputError


def copy_name(controller: str, amb: str) -> str:
    """Name of the copy of ``controller`` used by AMB ``amb``: ``CONTROLLER_AMB``."""
    return f"{controller}_{amb}"


def read_split(reader, table: dict) -> dict:
    """``[split_controllers]`` -> {controller: (AMB name, ...)} (names checked against the
    model by :func:`split_model`)."""
    out = {}
    for controller, ambs in table.items():
        field = f"split_controllers.{controller}"
        if (not isinstance(ambs, list) or not ambs or not all(isinstance(a, str) and a for a in ambs)
                or len(set(ambs)) != len(ambs)):
            raise reader.error(field, ambs, 'a list of distinct AMB names, e.g. ["DE", "NDE"]')
        out[controller] = tuple(ambs)
    return out


def split_model(model, split: dict, file=None):
    """The model with one copy of each split controller per listed AMB, that AMB's action
    lines using its copy (module docstring). InputError (one line) for a controller or an AMB
    the model does not have, an AMB that does not use the controller, or a copy name already
    taken."""
    if not split:
        return model
    controllers = dict(model.controllers)
    ambs = {a.name: a for a in model.ambs}
    for controller, amb_names in split.items():
        field = f"split_controllers.{controller}"
        if controller not in model.controllers:
            raise InputError(file, field, controller,
                             f"a controller of the model ({', '.join(sorted(model.controllers))})")
        for amb_name in amb_names:
            if amb_name not in ambs:
                raise InputError(file, field, amb_name,
                                 f"an AMB of the model ({', '.join(a.name for a in model.ambs)})")
            amb = ambs[amb_name]
            if not any(line.controller == controller for line in amb.action_lines):
                raise InputError(file, field, amb_name,
                                 f"an AMB with an action line using controller {controller}")
            name = copy_name(controller, amb_name)
            if name in model.controllers:
                raise InputError(file, field, amb_name,
                                 f"an AMB whose copy name {name} is not already a controller")
            controllers[name] = dataclasses.replace(model.controllers[controller], name=name)
            lines = tuple(dataclasses.replace(line, controller=name)
                          if line.controller == controller else line
                          for line in amb.action_lines)
            ambs[amb_name] = dataclasses.replace(amb, action_lines=lines)
    used = {line.controller for a in ambs.values() for line in a.action_lines}
    controllers = {k: v for k, v in controllers.items() if k in used or k not in split}
    return dataclasses.replace(model, ambs=tuple(ambs[a.name] for a in model.ambs),
                               controllers=MappingProxyType(controllers))


def copies_named(names, controllers, ambs_of) -> dict:
    """{copy name: (controller, AMB)} of the names ``controllers.COPY.FIELD`` in ``names``
    whose COPY is not a controller of ``controllers`` but is ``copy_name(C, A)`` of a
    controller C and an AMB A using C (``ambs_of``: {controller: AMB names using it}).
    Raises ValueError when two (C, A) give the same copy name."""
    out = {}
    for name in names:
        parts = name.split(".")
        if len(parts) < 3 or parts[0] != "controllers" or parts[1] in controllers:
            continue
        matches = [(c, a) for c in controllers for a in ambs_of.get(c, ())
                   if copy_name(c, a) == parts[1]]
        if len(matches) > 1:
            raise ValueError(f"copy name {parts[1]} is ambiguous: {matches}")
        if matches:
            out[parts[1]] = matches[0]
    return out
