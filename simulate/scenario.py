"""Scenario files (TOML) -> :class:`Scenario`: what to simulate with a model file.

A scenario is plain data: the model's force elements (AMBs, bearings, TDBs) come from the
model file (:func:`codegen.rhs.model_elements`); the scenario says how long, how fast, how
the base moves, which events happen (AMB shutdown) and which parameters it changes.
Layout (paths are relative to the scenario file)::

    model = "../models/benchmark_amb_rotor.toml"
    description = "..."            # optional
    duration = "12 s"
    output_step = "0.1 ms"         # output sampling
    tdbs = ["DE", "NDE"]           # optional: the model's TDBs in the run (default all;
                                   # [] runs without them)
    initial_state = "levitated"    # optional: levitated | undeflected (default below)
    gravity_follows_base = false   # optional: turn gravity with the base (codegen.rhs)
    [solver]                       method (dopri5 | rk4 | rk5 | cvodes), rtol, atol,
                                   step (fixed step of rk4/rk5), max_step
    [speed]                        profile = "constant": speed
                                   profile = "ramp": initial, rate, max, start_time (0)
    [[base_motion]]                type = sine | shock | constant | accelerogram
                                   (see codegen.base_motion.motion_from_table)
    [amb_shutdown]                 event: time, decay_time (0: currents cut), ambs (default all)
    [overrides]                    "dotted.parameter.name" = value (SI number or with a unit),
                                   names of Model.parameters(), of the base-motion items or
                                   of the TDB fields (tdb.NAME.FIELD), unit-checked here and
                                   checked against the built system's p by
                                   :mod:`simulate.prepared`

``initial_state`` defaults to ``levitated`` (the static equilibrium with the AMBs carrying
the rotor, :meth:`simulate.prepared.Simulation.equilibrium`) when the run has contact
elements (TDBs) and AMBs that are on at t = 0: contact must come from the scenario (a
shutdown, base motion), not from the AMBs catching the rotor at t = 0; otherwise to
``undeflected`` (every state at its declared initial value). Errors are one line:
``InputError(file, field, value, expected)``.
"""

from __future__ import annotations

import hashlib
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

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
                              step=self.step, h_max=self.max_step)


@dataclass(frozen=True)
class AMBShutdown:
    """All coil currents of ``ambs`` go to zero at ``time`` (s), with exponential decay of
    ``decay_time`` (s, 0: cut); see :func:`codegen.amb.shutdown_factor`."""

    time: float
    decay_time: float = 0.0
    ambs: tuple[str, ...] = ()


INITIAL_STATES = ("levitated", "undeflected")


@dataclass(frozen=True)
class Scenario:
    name: str
    file: str | None
    file_hash: str
    model_file: str
    model: Model
    duration: float  # s
    output_step: float  # s
    solver: Solver
    speed: SpeedProfile
    base_motion: BaseMotion = BaseMotion()
    amb_shutdown: AMBShutdown | None = None
    overrides: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    #: the model's TDBs in the run (None: all of them; (): none)
    tdbs: tuple[str, ...] | None = None
    #: "levitated", "undeflected", or None for the default of the module docstring
    initial_state: str | None = None
    gravity_follows_base: bool = False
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

    def amb_on_at_start(self) -> bool:
        """The model has AMBs and they are not shut down at t = 0."""
        return bool(self.model.ambs) and (self.amb_shutdown is None or self.amb_shutdown.time > 0.0)

    def attributes(self) -> dict:
        """Flat provenance for the results file."""
        return {"scenario": self.name, "scenario_file": self.file or "",
                "scenario_hash": self.file_hash, "model_file": self.model_file,
                "model_hash": self.model.file_hash, "duration": self.duration,
                "output_step": self.output_step}


# ---- loading ---------------------------------------------------------------------------------

TOP_KEYS = ("model", "name", "description", "duration", "output_step", "tdbs",
            "initial_state", "gravity_follows_base", "solver", "speed", "base_motion",
            "amb_shutdown", "overrides")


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
    the last component of a model parameter name; None when unknown."""
    if unit is not None and unit in _UNIT_KINDS:
        return _UNIT_KINDS[unit]
    return _PARAMETER_KINDS.get(name.rsplit(".", 1)[-1])


def override_value(value, *, file=None, field_name="overrides", kind: str | None = None) -> float:
    """An override in SI. With a known ``kind`` the value is converted and its dimension
    checked like the model file's own field (:func:`codegen.units.to_si`: "18000 rpm" for a
    frequency is 300 Hz, "17 kg" for a mass_radius is an error); without one,
    :func:`codegen.units.to_base_si` (base SI units; Hz stays 1/s)."""
    if kind is not None:
        return to_si(value, kind, file=file, field=field_name)
    return to_base_si(value, file=file, field=field_name)


def _read_toml(path: Path) -> tuple[bytes, dict]:
    file = str(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise InputError(file, "<file>", file, f"a readable scenario file ({exc.strerror})") from None
    try:
        return raw, tomllib.loads(raw.decode("utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(file, "<syntax>", str(exc), "valid TOML") from None


def _model(file, data, base_dir: Path):
    model_ref = data.get("model", "<missing>")
    if not isinstance(model_ref, str):
        raise InputError(file, "model", model_ref, "the model file, relative to the scenario file")
    model_path = base_dir / model_ref
    if not model_path.is_file():
        raise InputError(file, "model", model_ref, f"an existing model file (looked for {model_path})")
    return model_path, load_model(model_path)


def _text(file, data, key, default) -> str:
    value = data.get(key, default)
    if not isinstance(value, str) or (key == "name" and not value):
        raise InputError(file, key, value, "a non-empty string" if key == "name" else "a string")
    return value


def _base_motion(file, data, base_dir: Path) -> BaseMotion:
    items = data.get("base_motion", [])
    if not isinstance(items, list):
        raise InputError(file, "base_motion", items, "an array of [[base_motion]] tables")
    for i, t in enumerate(items):
        # codegen.base_motion reads the record "<missing>" when the key is absent and then
        # names that non-file in its error: catch it here
        if isinstance(t, dict) and t.get("type") == "accelerogram" and "file" not in t:
            raise InputError(file, f"base_motion[{i}].file", "<missing>",
                             "a CSV file name (relative to the scenario)")
    motions = tuple(motion_from_table(t, file=file, path=f"base_motion[{i}]", base_dir=base_dir, index=i)
                    for i, t in enumerate(items))
    names = [m.name for m in motions]
    for i, n in enumerate(names):
        if n in names[:i]:
            raise InputError(file, f"base_motion[{i}].name", n, "a name not used by another item")
    return BaseMotion(motions)


def _tdbs(file, data, model) -> tuple[str, ...] | None:
    if "tdbs" not in data:
        return None
    names = data["tdbs"]
    known = list(model.tdb_tables)
    if not isinstance(names, list) or not all(isinstance(n, str) and n in known for n in names):
        raise InputError(file, "tdbs", names, "a list of TDB names of the model, from: "
                         + (", ".join(known) if known else "(none: the model has no [tdb.NAME])"))
    return tuple(names)


def _choice(file, data, key, choices, default):
    value = data.get(key, default)
    if value is not default and value not in choices:
        raise InputError(file, key, value, "one of: " + ", ".join(map(str, choices)))
    return value


def load_scenario(path) -> Scenario:
    """Read and validate a scenario file and the model it refers to."""
    path = Path(path)
    file = str(path)
    raw, data = _read_toml(path)
    _keys(file, data, TOP_KEYS, "")
    model_path, model = _model(file, data, path.parent)
    duration = _quantity(file, data, "duration", "time", "", positive=True)
    output_step = _quantity(file, data, "output_step", "time", "", positive=True)
    if output_step > duration:
        raise InputError(file, "output_step", data["output_step"], f"at most the duration {duration:g} s")
    base_motion = _base_motion(file, data, path.parent)
    shutdown = _shutdown(file, data, model)
    if shutdown is not None and not shutdown.time < duration:
        raise InputError(file, "amb_shutdown.time", shutdown.time,
                         f"a time before the end of the run ({duration:g} s)")
    follows = data.get("gravity_follows_base", False)
    if not isinstance(follows, bool):
        raise InputError(file, "gravity_follows_base", follows, "true or false")
    if model.tdb_tables:
        from onboard.codegen.tdb.config import parse_tdbs
        parse_tdbs(model.tdb_tables, model.file)      # the TDB tables' errors at load time
    return Scenario(name=_text(file, data, "name", path.stem), file=file,
                    file_hash=hashlib.sha256(raw).hexdigest(), model_file=str(model_path),
                    model=model, duration=duration, output_step=output_step,
                    solver=_solver(file, data), speed=_speed(file, data),
                    base_motion=base_motion, amb_shutdown=shutdown,
                    overrides=MappingProxyType(_overrides(file, data, model, base_motion)),
                    tdbs=_tdbs(file, data, model),
                    initial_state=_choice(file, data, "initial_state", INITIAL_STATES, None),
                    gravity_follows_base=follows,
                    description=_text(file, data, "description", ""))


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
    if not model.ambs:
        raise InputError(file, "amb_shutdown", "[amb_shutdown]", "a model with AMBs to shut down")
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
        if key not in known and not _tdb_field(model, key):
            raise InputError(file, where, value, "a parameter of the model, of the base motion "
                             "or of a TDB, e.g. " + ", ".join(sorted(known)[:4]) + ", ...")
        if key.startswith("tdb."):
            kind = _tdb_override_kind(model, key)
        else:
            kind = override_kind(key, motion_units.get(key))
        out[key] = override_value(value, file=file, field_name=where, kind=kind)
    return out


def _tdb_field(model, key: str) -> bool:
    """``tdb.NAME.FIELD`` names a TDB of the model (its field is checked against the built
    system's p by simulate.prepared)."""
    parts = key.split(".")
    return len(parts) == 3 and parts[0] == "tdb" and parts[1] in model.tdb_tables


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
