"""Scenario kinds of the touchdown bearings, for :mod:`simulate.scenario`'s registry.

codegen does not import simulate (docs/ARCHITECTURE.md), so this module only *describes* the
kinds; :func:`register` is called with the registry's ``register_kind`` and ``Kind``:

    from onboard.codegen.tdb.scenarios import register
    register(register_kind, Kind)          # one line in simulate/scenario.py

Kinds (each needs ``[tdb.NAME]`` tables in the model; ``[KIND]`` may list ``tdbs = [...]``
to use only some of them):

``rotor_drop``
    AMB shutdown at ``[amb_shutdown] time`` = t_off with the rotor at rest or at speed
    (``[speed]``, constant); no base motion. Seed 3.3 and 4.2.2.
``drop_base_motion``
    AMBs shut down, then base motion (``[[base_motion]]``) with the rotor on its TDBs
    (seed 4.6.1: 1.1 G at 20 Hz, loads near 1 500 N).
``base_motion_contact``
    base motion with the AMBs on, contact when the motion exceeds the clearance (seed 4.3:
    harmonic and shock tests); no shutdown.

The kinds' options object gives the scenario builder the TDB force elements
(``force_elements(model)``, :func:`codegen.tdb.element.tdb_elements`).
"""

from __future__ import annotations

from dataclasses import dataclass

from onboard.codegen.errors import InputError
from onboard.codegen.tdb.config import parse_tdbs
from onboard.codegen.tdb.element import TdbElement


@dataclass(frozen=True)
class TdbScenarioOptions:
    """Options of a TDB scenario kind: the TDB names to use (None: all of the model's)."""

    tdbs: tuple[str, ...] | None = None

    def force_elements(self, model):
        gravity = model.gravity_acceleration if model.gravity else 0.0
        configs = parse_tdbs(model.tdb_tables, model.file)
        return [TdbElement(c, gravity) for c in configs
                if self.tdbs is None or c.name in self.tdbs]

    def extra_stations(self, model):
        return []


def _parse(kind_name):
    def parse(table, context):
        if not isinstance(table, dict):
            raise context.error(kind_name, table, "a table")
        for key in table:
            if key != "tdbs":
                raise context.error(f"{kind_name}.{key}", table[key], "a known field: tdbs")
        model = context.model
        if not model.tdb_tables:
            raise context.error("model", model.file, "a model with [tdb.NAME] tables")
        parse_tdbs(model.tdb_tables, model.file)      # errors at load time, one line
        names = table.get("tdbs")
        if names is None:
            return TdbScenarioOptions(None)
        if (not isinstance(names, list) or not names
                or not all(isinstance(n, str) and n in model.tdb_tables for n in names)):
            raise context.error(f"{kind_name}.tdbs", names,
                                "a list of TDB names of the model, from: "
                                + ", ".join(model.tdb_tables))
        return TdbScenarioOptions(tuple(names))
    return parse


def _needs_tdbs(scenario):
    if not scenario.model.tdb_tables:
        raise InputError(scenario.file, "model", scenario.model_file,
                         "a model with [tdb.NAME] tables")


def _check_shutdown_time(scenario):
    if scenario.amb_shutdown is None:
        raise InputError(scenario.file, "amb_shutdown", "<missing>", "an [amb_shutdown] section")
    if not scenario.model.ambs:
        raise InputError(scenario.file, "model", scenario.model_file, "a model with AMBs to shut down")
    if not scenario.amb_shutdown.time < scenario.duration:
        raise InputError(scenario.file, "amb_shutdown.time", scenario.amb_shutdown.time,
                         f"a time before the end of the run ({scenario.duration:g} s)")


def _check_rotor_drop(scenario):
    _needs_tdbs(scenario)
    _check_shutdown_time(scenario)
    if scenario.speed.profile != "constant":
        raise InputError(scenario.file, "speed.profile", scenario.speed.profile,
                         "'constant' (at rest: speed = 0) for a rotor_drop scenario")
    if _has_motion(scenario):
        raise InputError(scenario.file, "base_motion", "[[base_motion]]",
                         "no base motion in a rotor_drop (use drop_base_motion)")


def _has_motion(scenario) -> bool:
    motion = scenario.base_motion
    for attribute in ("items", "motions"):
        if hasattr(motion, attribute):
            return bool(getattr(motion, attribute))
    return bool(list(motion.parameters()))


def _check_drop_base_motion(scenario):
    _needs_tdbs(scenario)
    _check_shutdown_time(scenario)
    if not _has_motion(scenario):
        raise InputError(scenario.file, "base_motion", "<missing>",
                         "[[base_motion]] items for a drop_base_motion scenario")


def _check_base_motion_contact(scenario):
    _needs_tdbs(scenario)
    if scenario.amb_shutdown is not None:
        raise InputError(scenario.file, "amb_shutdown", "[amb_shutdown]",
                         "no shutdown (AMBs on) in a base_motion_contact scenario")
    if not _has_motion(scenario):
        raise InputError(scenario.file, "base_motion", "<missing>",
                         "[[base_motion]] items for a base_motion_contact scenario")


#: (name, description, required sections, check)
KIND_SPECS = (
    ("rotor_drop", "AMB shutdown at t_off onto the TDBs, rotor at rest or at speed",
     ("amb_shutdown",), _check_rotor_drop),
    ("drop_base_motion", "AMBs shut down, then base motion with the rotor on its TDBs",
     ("amb_shutdown", "base_motion"), _check_drop_base_motion),
    ("base_motion_contact", "base motion with the AMBs on and TDB contact",
     ("base_motion",), _check_base_motion_contact),
)


def register(register_kind, kind_class, replace: bool = True):
    """Register the TDB kinds with ``register_kind(kind_class(...), replace=...)``."""
    for name, description, requires, check in KIND_SPECS:
        register_kind(kind_class(name, description, requires, parse=_parse(name), check=check),
                      replace=replace)
