"""Qualification study file (TOML) -> validated :class:`Study` (SI inside).

Layout (paths relative to the study file; quantities in SI or as strings with units)::

    scenario = "rig_earthquake.toml"    # the base scenario: model, duration, base motion
    description = "..."                 # optional
    realisations = 200                  # runs of the ensemble
    sampler = "latin_hypercube"         # or "monte_carlo" (design.qualify.distributions)
    seed = 20261216                     # the sampler's seed: same file, same samples
    histories = ["contact_force_normal"]   # optional: outputs kept as full time histories

    [intensity]                         # the intensity measure IM, one input sampled like
    name = "PGA"                        # the others; name and unit of tables and plots
    unit = "G"
    measure = "pga"                     # "pga": IM = peak |acceleration| of the component
    motion = "quake"                    # of the accelerogram item ``motion`` (record PGA at
    component = "z0"                    # scale 1 computed once); its ``scale`` = IM / PGA
    # measure = "scale"; motion = "ship"; reference = "2.5 m"   # or: IM = reference x the
                                        # item's scale (any item with a scale, e.g. a ship
                                        # motion's Hs: reference = the Hs at scale 1)
    # motion = ["quake_1", "quake_2"]   # or several accelerogram items of the scenario (all
                                        # in the one build): each run draws one record
                                        # (equally likely; column ``record``), the others'
                                        # scale is 0
    # measure = "parameter"             # or: IM is the value of a parameter of p
    # parameter = "shocks.peak"         # (a shock train's peak, a sine's acceleration)
    distribution = "uniform"            # any distribution of design.qualify.distributions
    lower = "0.5 G"
    upper = "8 G"

    [inputs.unbalance_phase]            # uncertain inputs: any parameters of p (one build)
    parameters = ["unbalances.disc.phase"]
    mode = "value"                      # "value" (sample = value), "offset" (nominal +
    distribution = "uniform"            # sample, e.g. a clearance tolerance) or "factor"
    lower = "0 deg"                     # (nominal x sample, e.g. a clearance ratio)
    upper = "360 deg"

    [limits.de_load]                    # limits: exceeded when the run's figure > threshold
    quantity = "peak_load"              # peak_load, contact, contact_time, saturation_time,
    tdb = "DE"                          # displacement, tdb_speed (design.qualify.limits)
    threshold = "300 N"                 # or fraction_of_static_capacity = 0.05 (peak_load)

    [report]                            # optional
    confidence = 0.95                   # of the Clopper-Pearson intervals
    bins = 8                            # IM bins of the empirical points on the plots

Every bad value is the one-line InputError naming file, field, value and what was expected.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from onboard.errors import InputError
from onboard.codegen.fields import (OPTIONAL, POSITIVE, Spec, bound, check_keys, check_value,
                                    read_table)
from onboard.codegen.units import kind_of_unit

from .distributions import SAMPLERS, Distribution, read_distribution
from .limits import Limit, check_named_table, read_limit

TOP = {
    "scenario": Spec("string"),
    "description": Spec("string", default=""),
    "realisations": Spec("integer", minimum=1, maximum=1_000_000),
    "sampler": Spec("choice", choices=SAMPLERS, default="latin_hypercube"),
    "seed": Spec("integer", minimum=0),
}
MODES = ("value", "offset", "factor")
REPORT = {"confidence": Spec("number", default=0.95,
                             bound=bound(lambda v: 0.5 <= v < 1, "a confidence in [0.5, 1)")),
          "bins": Spec("integer", default=8, minimum=1, maximum=1000)}
INTENSITY = {"name": Spec("string", default="IM"), "unit": Spec("string", default=""),
             "measure": Spec("choice", choices=("pga", "scale", "parameter")),
             "reference": Spec("base_si", default=OPTIONAL),
             "motion": Spec("literal", choices=(), default=OPTIONAL),   # checked below
             "component": Spec("choice", choices=("x0", "y0", "z0"), default=OPTIONAL),
             "parameter": Spec("string", default=OPTIONAL)}
INPUT = {"mode": Spec("choice", choices=MODES, default="value")}   # parameters: a list


@dataclass(frozen=True)
class Input:
    name: str
    parameters: tuple[str, ...]
    mode: str
    distribution: Distribution


@dataclass(frozen=True)
class Intensity:
    name: str
    unit: str               # display unit (the IM is SI inside)
    factor: float           # SI value per display unit (1 G -> 9.80665)
    measure: str            # "pga", "scale" or "parameter"
    target: str             # the p entry set: MOTION.scale (pga, scale) or the parameter
    component: str | None
    distribution: Distribution
    records: tuple[str, ...] = ()   # pga, scale: the motion items (one drawn per run)
    reference: float | None = None  # scale: the IM (SI) of every item at scale 1


@dataclass(frozen=True)
class Study:
    file: Path
    scenario: Path
    description: str
    realisations: int
    sampler: str
    seed: int
    histories: tuple[str, ...]
    intensity: Intensity
    inputs: tuple[Input, ...]
    limits: tuple[Limit, ...]
    confidence: float = 0.95
    bins: int = 8
    raw: dict = field(default_factory=dict, repr=False)


def read_header(path) -> tuple[dict, Path]:
    """(parsed TOML, scenario path) of a study file: what is needed to build its system."""
    from onboard.codegen.fields import read_toml_file

    path = Path(path)
    if not path.is_file():
        raise InputError(path, "study", str(path), "an existing qualification study TOML file")
    _, data = read_toml_file(path, "qualification study file")
    top = read_table({k: v for k, v in data.items() if k in TOP}, TOP, file=path)
    scenario = (path.parent / top["scenario"]).resolve()
    if not scenario.is_file():
        raise InputError(path, "scenario", top["scenario"],
                         "an existing scenario file (relative to the study file)")
    return data, scenario


def read_study(path, data: dict, scenario: Path, units: dict, motions: dict) -> Study:
    """The study of ``data`` (parsed file ``path``); ``units``: parameter name -> SI unit of
    every p entry of the built system; ``motions``: base-motion item name -> its type name."""
    path = Path(path)
    check_keys(data, tuple(TOP) + ("histories", "intensity", "inputs", "limits", "report"),
               file=path)
    top = read_table({k: v for k, v in data.items() if k in TOP}, TOP, file=path)
    histories = data.get("histories", [])
    if not isinstance(histories, list) or not all(isinstance(h, str) for h in histories):
        raise InputError(path, "histories", histories, "a list of output names")
    intensity = _intensity(data.get("intensity"), path, units, motions)
    inputs_table = data.get("inputs", {})
    if not isinstance(inputs_table, dict):
        raise InputError(path, "inputs", inputs_table, "tables [inputs.NAME]")
    inputs = tuple(_input(name, table, path, units) for name, table in inputs_table.items())
    limits_table = data.get("limits")
    if not isinstance(limits_table, dict) or not limits_table:
        raise InputError(path, "limits", "<missing>" if limits_table is None else limits_table,
                         "at least one table [limits.NAME]")
    limits = tuple(read_limit(name, table, file=path) for name, table in limits_table.items())
    report = read_table(data.get("report", {}), REPORT, file=path, path="report")
    taken = {intensity.target} | {f"{r}.scale" for r in intensity.records}
    for item in inputs:
        for name in item.parameters:
            if name in taken:
                raise InputError(path, f"inputs.{item.name}.parameters", name,
                                 "a parameter no other input (or the intensity) sets")
            taken.add(name)
    return Study(path, scenario, top["description"], top["realisations"], top["sampler"],
                 top["seed"], tuple(histories), intensity, inputs, limits,
                 report["confidence"], report["bins"], data)


def _intensity(table, file, units, motions) -> Intensity:
    if not isinstance(table, dict):
        raise InputError(file, "intensity", "<missing>" if table is None else table,
                         "a table [intensity] (measure, distribution...)")
    plain = {k: v for k, v in table.items() if k in INTENSITY and k != "motion"}
    own = read_table(plain, {k: v for k, v in INTENSITY.items() if k != "motion"}, file=file,
                     path="intensity")
    records, reference = (), None
    if own["measure"] in ("pga", "scale"):
        records = _records(table, file, motions, units, own["measure"])
        if own["measure"] == "pga" and "component" not in own:
            raise InputError(file, "intensity.component", "<missing>",
                             "x0, y0 or z0 (measure = 'pga' needs motion and component)")
        target, kind = f"{records[0]}.scale", "acceleration"
        if own["measure"] == "scale":
            kind, reference = _reference(table, file)
    else:
        for key in ("motion", "component", "reference"):
            if key in table:
                raise InputError(file, f"intensity.{key}", table[key],
                                 "no value with measure = 'parameter' (motion, component and "
                                 "reference belong to measure = 'pga' or 'scale')")
        if "parameter" not in own:
            raise InputError(file, "intensity.parameter", "<missing>",
                             "a parameter of p (measure = 'parameter')")
        target = own["parameter"]
        kind = _kind(target, units, file, "intensity.parameter")
    factor = 1.0
    if own["unit"]:
        try:
            factor = check_value(f"1 {own['unit']}", Spec(kind), file=file,
                                 field="intensity.unit")
        except InputError:
            raise InputError(file, "intensity.unit", own["unit"],
                             f"a unit of {Spec(kind).kind_words()}") from None
    distribution = read_distribution(table, kind, file=file, path="intensity",
                                     skip=tuple(INTENSITY))
    if distribution.ppf(1e-12) <= 0:
        raise InputError(file, "intensity.distribution", distribution.name,
                         "a distribution of positive intensities (a lognormal fragility "
                         "needs IM > 0)")
    return Intensity(own["name"], own["unit"], factor, own["measure"], target,
                     own.get("component"), distribution, records, reference)


#: kinds tried, in order, for the unit of ``intensity.reference``
_REFERENCE_KINDS = ("length", "acceleration", "velocity", "angle", "angular_speed", "time",
                    "frequency", "force")


def _reference(table, file) -> tuple[str, float]:
    """(kind, SI value) of ``intensity.reference`` (the IM at scale 1, e.g. "2.5 m")."""
    raw = table.get("reference")
    if raw is None:
        raise InputError(file, "intensity.reference", "<missing>",
                         "the IM at scale 1 with its unit, e.g. '2.5 m' (measure = 'scale')")
    if isinstance(raw, (int, float)) and not isinstance(raw, bool):
        kinds = ("dimensionless",)
    else:
        kinds = _REFERENCE_KINDS
    for kind in kinds:
        try:
            value = check_value(raw, Spec(kind, bound=POSITIVE), file=file,
                                field="intensity.reference")
        except InputError:
            continue
        return kind, value
    raise InputError(file, "intensity.reference", raw, "a positive quantity with a unit, e.g. "
                     "'2.5 m' (the IM at scale 1)")


def _records(table, file, motions, units, measure) -> tuple[str, ...]:
    """The motion items of ``intensity.motion`` (a name or a list of names): accelerograms
    for measure = "pga", any item with a ``scale`` parameter for "scale"."""
    motion = table.get("motion")
    names = [motion] if isinstance(motion, str) else motion
    if not isinstance(names, list) or not names or len(set(map(str, names))) != len(names):
        raise InputError(file, "intensity.motion", "<missing>" if motion is None else motion,
                         "a motion item's name or a list of distinct names "
                         f"(measure = '{measure}')")
    items = ", ".join(f"{k} ({v})" for k, v in motions.items())
    for name in names:
        if measure == "pga" and motions.get(name) != "Accelerogram":
            raise InputError(file, "intensity.motion", name, "the name of an accelerogram item "
                             f"of the scenario's base motion (items: {items})")
        if measure == "scale" and (name not in motions or f"{name}.scale" not in units):
            raise InputError(file, "intensity.motion", name, "the name of a base-motion item "
                             f"with a scale parameter (items: {items})")
    return tuple(names)


def _kind(name, units, file, where) -> str:
    if name not in units:
        raise InputError(file, where, name, "a parameter of the scenario's built system "
                         "(see its parameter names, e.g. tdb.DE.clearance)")
    try:
        return kind_of_unit(units[name])
    except ValueError:
        raise InputError(file, where, name, "a parameter with a unit kind") from None


def _input(name, table, file, units) -> Input:
    path = f"inputs.{name}"
    check_named_table(file, path, name, table,
                      "an input name of letters, digits and _ (it names the dataset's coordinate)",
                      "a table (parameters, mode, distribution...)")
    names = table.get("parameters")
    if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
        raise InputError(file, f"{path}.parameters", "<missing>" if names is None else names,
                         "a non-empty list of parameter names")
    mode = check_value(table.get("mode", "value"), INPUT["mode"], file=file,
                       field=f"{path}.mode")
    kinds = {_kind(n, units, file, f"{path}.parameters") for n in names}
    if len(kinds) > 1:
        raise InputError(file, f"{path}.parameters", names, "parameters of one unit kind")
    kind = "dimensionless" if mode == "factor" else kinds.pop()
    distribution = read_distribution(table, kind, file=file, path=path,
                                     skip=("parameters", "mode"))
    return Input(name, tuple(names), mode, distribution)
