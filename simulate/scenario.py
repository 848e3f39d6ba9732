"""Scenario files (TOML) -> :class:`Scenario`: what to simulate with a model file.

Layout (paths are relative to the scenario file)::

    kind = "constant_speed"        # a registered kind: run_up, constant_speed, amb_shutdown, ...
    model = "../models/benchmark_amb_rotor.toml"
    description = "..."            # optional
    duration = "12 s"
    output_step = "0.1 ms"         # output sampling
    [solver]                       method (dopri5 | rk4 | rk5 | cvodes), rtol, atol,
                                   step (fixed step of rk4/rk5), max_step
    [speed]                        profile = "constant": speed
                                   profile = "ramp": initial, rate, max, start_time (0)
    [[base_motion]]                type = sine | shock | constant | accelerogram
                                   (see codegen.base_motion.motion_from_table)
    [amb_shutdown]                 time, decay_time (0: currents cut), ambs (default all)
    [overrides]                    "dotted.parameter.name" = value (SI number or with a unit),
                                   names of Model.parameters() or of the base motion items;
                                   names starting with "tdb." are passed on unchecked
    [KIND]                         options of the kind (e.g. [rotor_drop]), parsed by the
                                   kind's registered parser

Kinds are a registry (:func:`register_kind`): a kind names its required sections and may
parse its own ``[KIND]`` table, so the TDB issue adds ``rotor_drop`` without touching this
file. Errors are one line: ``InputError(file, field, value, expected)``.
"""

from __future__ import annotations

import hashlib
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, Callable, Mapping

from onboard.codegen.base_motion import BaseMotion, motion_from_table
from onboard.codegen.errors import InputError
from onboard.codegen.model import load_model
from onboard.codegen.model.schema import Model
from onboard.codegen.units import to_base_si, to_si

SOLVER_METHODS = ("dopri5", "rk4", "rk5", "cvodes")


@dataclass(frozen=True)
class SpeedProfile:
    """Spin speed Omega(t) (rad/s): constant ``initial``, or from ``start_time`` (default 0)
    a ramp at ``rate`` (rad/s^2) from ``initial`` to ``maximum``, then held (a run-up; a
    run-down when the rate is negative). With start_time = 0 this is the engine's clipped
    ramp (:func:`codegen.rhs.speed_profile`: ``speed``, ``speed_final``, ``speed_ramp_rate``);
    a later start needs the engine parameter ``speed_ramp_start`` (simulate.run checks)."""

    profile: str  # "constant" or "ramp"
    initial: float  # rad/s
    rate: float = 0.0  # rad/s^2
    maximum: float = 0.0  # rad/s
    start_time: float = 0.0  # s

    def speed(self, t: float) -> float:
        """Omega(t) (rad/s), numeric."""
        if self.profile == "constant":
            return self.initial
        ramp = self.initial + self.rate * max(t - self.start_time, 0.0)
        return min(ramp, self.maximum) if self.rate >= 0 else max(ramp, self.maximum)

    @property
    def ramp_end_time(self) -> float:
        """Time (s) at which the ramp reaches its maximum (start_time for a constant speed)."""
        if self.profile == "constant" or self.rate == 0:
            return self.start_time
        return self.start_time + (self.maximum - self.initial) / self.rate

    def engine_parameters(self) -> dict[str, float]:
        """{"speed", "speed_final", "speed_ramp_rate"} of the compiled right-hand side, and
        ``speed_ramp_start`` when the ramp starts after t = 0."""
        if self.profile == "constant":
            return {"speed": self.initial, "speed_final": self.initial, "speed_ramp_rate": 0.0}
        out = {"speed": self.initial, "speed_final": self.maximum, "speed_ramp_rate": self.rate}
        if self.start_time != 0.0:
            out["speed_ramp_start"] = self.start_time
        return out


@dataclass(frozen=True)
class Solver:
    method: str = "dopri5"
    rtol: float = 1e-6
    atol: float = 1e-9
    step: float = 5e-6  # s, fixed step of rk4/rk5 (the seed used 5 us)
    max_step: float = math.inf  # s

    def settings(self):
        """The matching :class:`simulate.integrate.SolverSettings`."""
        from onboard.simulate.integrate import SolverSettings

        return SolverSettings(method=self.method, rtol=self.rtol, atol=self.atol,
                              step=self.step, max_step=self.max_step)


@dataclass(frozen=True)
class AMBShutdown:
    """All coil currents of ``ambs`` go to zero at ``time`` (s), with exponential decay of
    ``decay_time`` (s, 0: cut); see :func:`codegen.amb.shutdown_factor`."""

    time: float
    decay_time: float = 0.0
    ambs: tuple[str, ...] = ()


@dataclass(frozen=True)
class Scenario:
    name: str
    file: str | None
    file_hash: str
    kind: str
    model_file: str
    model: Model
    duration: float  # s
    output_step: float  # s
    solver: Solver
    speed: SpeedProfile
    base_motion: BaseMotion = BaseMotion()
    amb_shutdown: AMBShutdown | None = None
    overrides: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    options: Any = None  # what the kind's parser returned from the [KIND] table
    description: str = ""

    @property
    def output_times(self):
        import numpy as np

        count = int(round(self.duration / self.output_step))
        return np.linspace(0.0, count * self.output_step, count + 1)

    def model_with_overrides(self) -> Model:
        """The model with the overrides that name model parameters applied."""
        known = self.model.parameters()
        return self.model.with_parameters({k: v for k, v in self.overrides.items() if k in known})

    def parameter_values(self) -> dict[str, float]:
        """Every entry of p the scenario sets, by the engine's parameter names: the speed
        profile (``speed``, ``speed_final``, ``speed_ramp_rate``), the AMB shutdown
        (``ambs.NAME.shutdown_time``, ``ambs.NAME.shutdown_decay``) and the overrides."""
        out = dict(self.speed.engine_parameters())
        if self.amb_shutdown is not None:
            for name in self.amb_shutdown.ambs:
                out[f"ambs.{name}.shutdown_time"] = self.amb_shutdown.time
                out[f"ambs.{name}.shutdown_decay"] = self.amb_shutdown.decay_time
        out.update(self.overrides)
        return out

    def attributes(self) -> dict:
        """Flat provenance for the results file."""
        return {"scenario": self.name, "scenario_kind": self.kind, "scenario_file": self.file or "",
                "scenario_hash": self.file_hash, "model_file": self.model_file,
                "model_hash": self.model.file_hash, "duration": self.duration,
                "output_step": self.output_step}


# ---- kinds registry ----------------------------------------------------------------------

@dataclass(frozen=True)
class Kind:
    """A scenario kind: ``requires`` lists sections that must be present (``speed``,
    ``amb_shutdown``, ``base_motion``, or the kind's own table); ``parse(table, context)`` turns
    the ``[KIND]`` table (``{}`` if absent) into the scenario's ``options``; ``check(scenario)``
    may reject a combination (raise InputError)."""

    name: str
    description: str
    requires: tuple[str, ...] = ()
    parse: Callable[[dict, "ParseContext"], Any] | None = None
    check: Callable[[Scenario], None] | None = None


@dataclass(frozen=True)
class ParseContext:
    """Handed to a kind's parser: the file, the model and the scenario's directory."""

    file: str | None
    model: Model
    base_dir: Path

    def error(self, field_name, value, expected) -> InputError:
        return InputError(self.file, field_name, value, expected)


KINDS: dict[str, Kind] = {}


def register_kind(kind: Kind, *, replace: bool = False) -> Kind:
    """Add a scenario kind (the TDB issue registers ``rotor_drop`` here)."""
    if kind.name in KINDS and not replace:
        raise ValueError(f"scenario kind {kind.name!r} is already registered")
    KINDS[kind.name] = kind
    return kind


def _check_run_up(scenario: Scenario) -> None:
    if scenario.speed.profile != "ramp":
        raise InputError(scenario.file, "speed.profile", scenario.speed.profile,
                         "'ramp' for a run_up scenario")


def _check_constant(scenario: Scenario) -> None:
    if scenario.speed.profile != "constant":
        raise InputError(scenario.file, "speed.profile", scenario.speed.profile,
                         "'constant' for a constant_speed scenario")


def _check_shutdown(scenario: Scenario) -> None:
    if not scenario.model.ambs:
        raise InputError(scenario.file, "model", scenario.model_file, "a model with AMBs to shut down")
    if not scenario.amb_shutdown.time < scenario.duration:
        raise InputError(scenario.file, "amb_shutdown.time", scenario.amb_shutdown.time,
                         f"a time before the end of the run ({scenario.duration:g} s)")


register_kind(Kind("run_up", "unbalance run-up: speed ramp to a maximum", ("speed",),
                   check=_check_run_up))
register_kind(Kind("constant_speed", "constant speed, optionally with base motion", ("speed",),
                   check=_check_constant))
register_kind(Kind("amb_shutdown", "AMBs shut down at t_off (currents to zero)",
                   ("amb_shutdown",), check=_check_shutdown))


def _register_plug_ins() -> None:
    """Kinds of later issues, registered through their own modules (the plug-in point):
    the touchdown-bearing kinds (rotor_drop, drop_base_motion, base_motion_contact)."""
    from onboard.codegen.tdb.scenarios import register

    register(register_kind, Kind)


_register_plug_ins()


# ---- loading ---------------------------------------------------------------------------------

TOP_KEYS = ("kind", "model", "name", "description", "duration", "output_step", "solver",
            "speed", "base_motion", "amb_shutdown", "overrides")


def _keys(file, table, allowed, path):
    for key in table:
        if key not in allowed:
            where = f"{path}.{key}" if path else key
            raise InputError(file, where, table[key], "a known key, one of: " + ", ".join(allowed))


def _quantity(file, table, key, kind, path, default=None, positive=False, nonnegative=False):
    where = f"{path}.{key}" if path else key
    if key not in table:
        if default is None:
            raise InputError(file, where, "<missing>", f"a value ({kind.replace('_', ' ')})")
        return default
    value = to_si(table[key], kind, file=file, field=where)
    if positive and not value > 0:
        raise InputError(file, where, table[key], f"a positive value ({kind.replace('_', ' ')})")
    if nonnegative and value < 0:
        raise InputError(file, where, table[key], f"a value >= 0 ({kind.replace('_', ' ')})")
    return value


#: last component of a model parameter name -> quantity kind of codegen.units (checked
#: dimension, rpm -> Hz for frequencies); e.g. "controllers.DE.filters.0.pole_frequency"
_PARAMETER_KINDS = {
    "amplifier_bandwidth": "frequency", "bias_current": "current", "current_max": "current",
    "current_min": "current", "weight_current": "current", "sampling_delay": "time",
    "shutdown_time": "time", "shutdown_decay": "time",
    "proportional_gain": "proportional_gain", "integral_gain": "integral_gain",
    "derivative_gain": "derivative_gain", "derivative_filter_frequency": "frequency",
    "frequency": "frequency", "zero_frequency": "frequency", "pole_frequency": "frequency",
    "damping_ratio": "dimensionless", "zero_damping": "dimensionless",
    "pole_damping": "dimensionless", "depth_damping": "dimensionless",
    "stiffness_x": "stiffness", "stiffness_z": "stiffness", "damping_x": "damping",
    "damping_z": "damping", "mass_radius": "mass_radius", "phase": "angle",
}

#: SI unit strings of base-motion parameters -> quantity kind
_UNIT_KINDS = {"m/s**2": "acceleration", "m/s^2": "acceleration", "Hz": "frequency",
               "rad": "angle", "s": "time", "m": "length", "m/s": "velocity",
               "rad/s": "angular_speed", "rad/s**2": "angular_acceleration",
               "rad/s^2": "angular_acceleration", "1": "dimensionless", "": "dimensionless"}


def override_kind(name: str, unit: str | None = None) -> str | None:
    """The quantity kind of an override: from the base-motion parameter's ``unit``, else from
    the last component of a model parameter name; None when unknown (``tdb.*``)."""
    if unit is not None and unit in _UNIT_KINDS:
        return _UNIT_KINDS[unit]
    return _PARAMETER_KINDS.get(name.rsplit(".", 1)[-1])


def override_value(value, *, file=None, field_name="overrides", kind: str | None = None) -> float:
    """An override in SI. With a known ``kind`` the value is converted and its dimension
    checked like the model file's own field (:func:`codegen.units.to_si`: "18000 rpm" for a
    frequency is 300 Hz, "17 kg" for a mass_radius is an error). Without one (``tdb.*``):
    :func:`codegen.units.to_base_si` (base SI units; Hz stays 1/s).

    Replaces the first wave's to_base_si for every override: base units accepted any
    dimension and turned "18000 rpm" for a filter frequency into 1885 (rad/s) instead of
    300 Hz (found by tests/test_reliability_fuzz.py)."""
    if kind is not None:
        return to_si(value, kind, file=file, field=field_name)
    return to_base_si(value, file=file, field=field_name)


def load_scenario(path) -> Scenario:
    """Read and validate a scenario file and the model it refers to."""
    path = Path(path)
    file = str(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise InputError(file, "<file>", file, f"a readable scenario file ({exc.strerror})") from None
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(file, "<syntax>", str(exc), "valid TOML") from None
    kind_name = data.get("kind", "<missing>")
    if not isinstance(kind_name, str) or kind_name not in KINDS:  # a list is unhashable (fuzz)
        raise InputError(file, "kind", kind_name, "a scenario kind, one of: " + ", ".join(KINDS))
    kind = KINDS[kind_name]
    _keys(file, data, TOP_KEYS + (kind_name,), "")
    for section in kind.requires:
        if section not in data:
            raise InputError(file, section, "<missing>", f"a [{section}] section for a {kind_name} scenario")

    model_ref = data.get("model", "<missing>")
    if not isinstance(model_ref, str):
        raise InputError(file, "model", model_ref, "the model file, relative to the scenario file")
    base_dir = path.parent
    model_path = (base_dir / model_ref)
    if not model_path.is_file():
        raise InputError(file, "model", model_ref, f"an existing model file (looked for {model_path})")
    model = load_model(model_path)

    name = data.get("name", path.stem)
    if not isinstance(name, str) or not name:
        raise InputError(file, "name", name, "a non-empty string")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise InputError(file, "description", description, "a string")
    duration = _quantity(file, data, "duration", "time", "", positive=True)
    output_step = _quantity(file, data, "output_step", "time", "", positive=True)
    if output_step > duration:
        raise InputError(file, "output_step", data["output_step"], f"at most the duration {duration:g} s")

    solver = _solver(file, data)
    speed = _speed(file, data)
    items = data.get("base_motion", [])
    if not isinstance(items, list):
        raise InputError(file, "base_motion", items, "an array of [[base_motion]] tables")
    for i, t in enumerate(items):
        # codegen.base_motion reads the record "<missing>" when the key is absent and then
        # names that non-file in its error; catch it here (found by the fuzz)
        if isinstance(t, dict) and t.get("type") == "accelerogram" and "file" not in t:
            raise InputError(file, f"base_motion[{i}].file", "<missing>",
                             "a CSV file name (relative to the scenario)")
    motions = tuple(motion_from_table(t, file=file, path=f"base_motion[{i}]", base_dir=base_dir, index=i)
                    for i, t in enumerate(items))
    names = [m.name for m in motions]
    for i, n in enumerate(names):
        if n in names[:i]:
            raise InputError(file, f"base_motion[{i}].name", n, "a name not used by another item")
    base_motion = BaseMotion(motions)
    shutdown = _shutdown(file, data, model)
    overrides = _overrides(file, data, model, base_motion)
    context = ParseContext(file, model, base_dir)
    options = kind.parse(data.get(kind_name, {}), context) if kind.parse else None
    if kind.parse is None and kind_name in data and kind_name not in TOP_KEYS:
        raise InputError(file, kind_name, data[kind_name], f"no [{kind_name}] table (this kind has no options)")
    scenario = Scenario(name=name, file=file, file_hash=hashlib.sha256(raw).hexdigest(),
                        kind=kind_name, model_file=str(model_path), model=model, duration=duration,
                        output_step=output_step, solver=solver, speed=speed, base_motion=base_motion,
                        amb_shutdown=shutdown, overrides=MappingProxyType(overrides),
                        options=options, description=description)
    if kind.check:
        kind.check(scenario)
    return scenario


def _solver(file, data) -> Solver:
    if "solver" not in data:
        return Solver()
    t = data["solver"]
    if not isinstance(t, dict):
        raise InputError(file, "solver", t, "a table")
    _keys(file, t, ("method", "rtol", "atol", "step", "max_step"), "solver")
    method = t.get("method", "dopri5")
    if method not in SOLVER_METHODS:
        raise InputError(file, "solver.method", method, "one of: " + ", ".join(SOLVER_METHODS))
    tolerances = {}
    for key, default in (("rtol", 1e-6), ("atol", 1e-9)):
        value = t.get(key, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < 1:
            raise InputError(file, f"solver.{key}", value, "a tolerance in (0, 1)")
        tolerances[key] = float(value)
    step = _quantity(file, t, "step", "time", "solver", default=5e-6, positive=True)
    max_step = _quantity(file, t, "max_step", "time", "solver", default=math.inf, positive=True)
    return Solver(method, tolerances["rtol"], tolerances["atol"], step, max_step)


def _speed(file, data) -> SpeedProfile:
    if "speed" not in data:
        return SpeedProfile("constant", 0.0)
    t = data["speed"]
    if not isinstance(t, dict):
        raise InputError(file, "speed", t, "a table")
    profile = t.get("profile", "constant")
    if profile == "constant":
        _keys(file, t, ("profile", "speed"), "speed")
        return SpeedProfile("constant", _quantity(file, t, "speed", "angular_speed", "speed"))
    if profile == "ramp":
        _keys(file, t, ("profile", "initial", "rate", "max", "start_time"), "speed")
        initial = _quantity(file, t, "initial", "angular_speed", "speed", default=0.0)
        rate = _quantity(file, t, "rate", "angular_acceleration", "speed")
        if rate == 0:
            raise InputError(file, "speed.rate", t["rate"], "a non-zero ramp rate, e.g. '50 rpm/s'")
        maximum = _quantity(file, t, "max", "angular_speed", "speed")
        if (maximum - initial) * rate <= 0:
            raise InputError(file, "speed.max", t["max"], "a speed the ramp reaches (beyond the initial speed)")
        start = _quantity(file, t, "start_time", "time", "speed", default=0.0, nonnegative=True)
        return SpeedProfile("ramp", initial, rate, maximum, start)
    raise InputError(file, "speed.profile", profile, "one of: constant, ramp")


def _shutdown(file, data, model) -> AMBShutdown | None:
    if "amb_shutdown" not in data:
        return None
    t = data["amb_shutdown"]
    if not isinstance(t, dict):
        raise InputError(file, "amb_shutdown", t, "a table")
    _keys(file, t, ("time", "decay_time", "ambs"), "amb_shutdown")
    time = _quantity(file, t, "time", "time", "amb_shutdown", nonnegative=True)
    decay = _quantity(file, t, "decay_time", "time", "amb_shutdown", default=0.0, nonnegative=True)
    names = [amb.name for amb in model.ambs]
    chosen = t.get("ambs", names)
    if not isinstance(chosen, list) or not all(isinstance(n, str) and n in names for n in chosen) or not chosen:
        raise InputError(file, "amb_shutdown.ambs", chosen, "a list of AMB names of the model, from: "
                         + (", ".join(names) if names else "(none)"))
    return AMBShutdown(time, decay, tuple(chosen))


def _overrides(file, data, model, base_motion) -> dict[str, float]:
    t = data.get("overrides", {})
    if not isinstance(t, dict):
        raise InputError(file, "overrides", t, "a table of \"parameter.name\" = value")
    motion_units = {item.name: item.unit for item in base_motion.parameters()}
    known = set(model.parameters()) | set(motion_units)
    out = {}
    flat = _flatten(t)
    for key, value in flat.items():
        where = f"overrides.{key}"
        if key not in known and not key.startswith("tdb."):
            raise InputError(file, where, value, "a parameter of the model or of the base motion, e.g. "
                             + ", ".join(sorted(known)[:4]) + ", ...")
        if key.startswith("tdb."):
            kind = _tdb_override_kind(model, key)
        else:
            kind = override_kind(key, motion_units.get(key))
        out[key] = override_value(value, file=file, field_name=where, kind=kind)
    return out


def _tdb_override_kind(model, key: str) -> str | None:
    """Kind of an override ``tdb.NAME.FIELD`` from the TDB's law in the model file (its unit
    was not checked before: "5 kg" for a clearance went through as 5 m)."""
    from onboard.codegen.tdb.config import field_kind

    parts = key.split(".")
    table = model.tdb_tables.get(parts[1]) if len(parts) == 3 else None
    if table is None:
        return None
    return field_kind(table.get("law", "contact_law"), parts[2])


def _flatten(table, prefix=""):
    """TOML dotted keys without quotes come back as nested tables; flatten them."""
    out = {}
    for key, value in table.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(_flatten(value, name + "."))
        else:
            out[name] = value
    return out
