"""Design problem file (TOML) -> validated :class:`Problem` (SI units inside).

Layout (paths relative to the problem file; quantities as numbers in SI or strings with
units)::

    model = "academic_rig/model.toml"

    [[variables]]                       # any parameter of the built system by dotted name
    name = "controllers.augmented_pid.proportional_gain"
    lower = "1500 A/m"
    upper = "6000 A/m"
    scale = "log"                       # "log" (gains, corners) or "linear"

    [[variables]]
    name = "tdb_clearance_ratio"        # TDB clearance / AMB air gap, mapped on every TDB
    lower = 0.25
    upper = 0.5
    scale = "linear"

    [[variables]]                       # feedforward of the base acceleration (A s^2/m,
    name = "controllers.augmented_pid.base_acceleration_gain"   # negative with k_i < 0)
    lower = -0.03
    upper = 0.0

    [tdb_mode_damping]                  # optional: phase-lead section on the first coupled
    controller = "augmented_pid"        # rotor-TDB mode (design.optimise.tdb_mode); fixed
    width = 0.2                         # values of the fields that are not variables
    # frequency = "250 Hz"              # default: the coupled mode at the highest speed
    [[variables]]                       # its fields as variables: tdb_mode_damping.frequency
    name = "tdb_mode_damping.phase"     # (Hz), .width, .gain (-), .phase (rad)
    lower = 0.0
    upper = 0.8

    [[load_cases]]
    name = "shock"
    scenario = "academic_rig/scenarios/shock_9500rpm.toml"
    end = "1.12 s"                      # the scenario is simulated from 0 to ``end``
    window = ["0.995 s", "1.12 s"]      # objectives are taken over this window
    gradient_window = ["0.995 s", "1.06 s"]  # differentiable RK4 simulation (default: window)

    [[objectives]]
    kind = "peak_contact_load"          # or peak_displacement, control_effort
    load_case = "shock"
    tdb = "DE"                          # peak_contact_load: a TDB; peak_displacement: a station
    weight = 1.0
    reference = "100 N"                 # the term enters as weight * value / reference

    [constraints]
    speeds = ["0 rpm", "9500 rpm"]
    speed_points = 5
    min_damping_ratio = 0.001
    max_sensitivity = 3.0               # ISO 14839-3 zone A
    current_saturation = true           # true (enforced), "report" or false
    report = ["current_saturation.shock"]   # per load case: computed, not enforced
    amb_load_capacity = true
    tdb_static_capacity = true

    [global_search]
    seed = 1
    population = 6                      # per variable (scipy's popsize)
    generations = 8
    [gradient]
    iterations = 10
    step = "5 us"                       # fixed RK4 step of the differentiable simulation
    surrogate = "log_sum_exp"           # or "p_norm"
    sharpness = 100.0                   # log-sum-exp: k in units of 1/reference; p-norm: p

Every error is :class:`codegen.errors.InputError` (one line).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from onboard.codegen.errors import InputError
from onboard.codegen.units import to_base_si, to_si

CLEARANCE_RATIO = "tdb_clearance_ratio"
SECTION_PREFIX = "tdb_mode_damping."          # variables of the coupled-mode section
SECTION_FIELDS = ("frequency", "width", "gain", "phase")
OBJECTIVE_KINDS = ("peak_contact_load", "peak_displacement", "control_effort")
SCALES = ("log", "linear")
SURROGATES = ("log_sum_exp", "p_norm")
RPM = 2.0 * math.pi / 60.0


@dataclass(frozen=True)
class Variable:
    """A decision variable: a system parameter (SI) or the TDB clearance ratio (-)."""

    name: str
    lower: float
    upper: float
    scale: str = "linear"

    def to_unit(self, value: float) -> float:
        """Physical value -> position in [0, 1] (log or linear)."""
        if self.scale == "log":
            return (math.log(value) - math.log(self.lower)) / (math.log(self.upper) - math.log(self.lower))
        return (value - self.lower) / (self.upper - self.lower)

    def from_unit(self, unit: float):
        """Position in [0, 1] -> physical value (works on floats and CasADi symbols)."""
        if self.scale == "log":
            import casadi
            log_value = math.log(self.lower) + unit * (math.log(self.upper) - math.log(self.lower))
            return casadi.exp(log_value) if isinstance(unit, (casadi.SX, casadi.MX)) else math.exp(log_value)
        return self.lower + unit * (self.upper - self.lower)


@dataclass(frozen=True)
class LoadCase:
    name: str
    scenario: Path
    end: float            # s, simulated from 0 to end
    window: tuple         # (t0, t1) s, objective window
    weight: float = 1.0
    gradient_window: tuple | None = None   # (t0, t1) s of the differentiable simulation


@dataclass(frozen=True)
class Objective:
    kind: str
    load_case: str
    target: str | None    # TDB name (contact load) or station name (displacement)
    weight: float
    reference: float      # SI, normalises the term

    @property
    def label(self) -> str:
        return f"{self.kind}.{self.load_case}" + (f".{self.target}" if self.target else "")


@dataclass(frozen=True)
class Constraints:
    speeds: tuple                     # rad/s
    min_damping_ratio: float | None = 0.001
    max_sensitivity: float | None = 3.0
    current_saturation: bool = True
    amb_load_capacity: bool = True
    tdb_static_capacity: bool = True
    sensitivity_frequencies: tuple = (1.0, 5000.0, 1200)   # Hz, Hz, points (log grid)
    reported: tuple = ()              # constraint kinds computed and reported, not enforced

    def enforced(self, constraint_name: str) -> bool:
        """Whether a constraint (``kind`` or ``kind.load_case``) enters the penalty / NLP:
        not when its kind or its full name is listed as reported."""
        return constraint_name.split(".")[0] not in self.reported and \
            constraint_name not in self.reported


@dataclass(frozen=True)
class GlobalSearch:
    seed: int = 1
    population: int = 6
    generations: int = 8
    tolerance: float = 0.0
    workers: int | None = None
    penalty: float = 100.0


@dataclass(frozen=True)
class Gradient:
    iterations: int = 10
    step: float = 5e-6
    surrogate: str = "log_sum_exp"
    sharpness: float = 100.0


@dataclass(frozen=True)
class TdbModeDamping:
    """Switch for the coupled rotor-TDB mode damping section (:mod:`design.optimise.tdb_mode`)
    on controller ``controller``: the values of the section's fields that are not decision
    variables (frequency None: the first coupled mode's, computed at the problem's highest
    speed)."""

    controller: str
    frequency: float | None = None   # Hz
    width: float = 0.3               # damping ratio of the section
    gain: float = 1.0                # |F| at the centre
    phase: float = 0.0               # rad, phase lead at the centre

    def fixed(self, frequency_default: float) -> dict:
        return {"frequency": self.frequency if self.frequency is not None else frequency_default,
                "width": self.width, "gain": self.gain, "phase": self.phase}


@dataclass(frozen=True)
class Problem:
    file: Path
    model: Path
    variables: tuple
    load_cases: tuple
    objectives: tuple
    constraints: Constraints
    global_search: GlobalSearch = field(default_factory=GlobalSearch)
    gradient: Gradient = field(default_factory=Gradient)
    initial: dict = field(default_factory=dict)   # name -> physical start value (optional)
    tdb_mode_damping: TdbModeDamping | None = None

    def load_case(self, name: str) -> LoadCase:
        for case in self.load_cases:
            if case.name == name:
                return case
        raise KeyError(name)

    def physical(self, unit_vector) -> dict:
        """{variable name: physical value} of a point of the unit cube."""
        return {v.name: v.from_unit(float(u)) for v, u in zip(self.variables, unit_vector)}

    def unit(self, values: dict) -> list:
        return [v.to_unit(values[v.name]) for v in self.variables]


def _keys(file, table, allowed, path):
    for key in table:
        if key not in allowed:
            raise InputError(file, f"{path}.{key}" if path else key, table[key],
                             f"one of the keys {', '.join(allowed)}")


def _number(file, table, key, path, *, default=None, positive=False, kind=None):
    if key not in table:
        if default is None:
            raise InputError(file, f"{path}.{key}", "<missing>", "a value")
        return default
    value = table[key]
    number = to_si(value, kind, file=file, field=f"{path}.{key}") if kind else \
        to_base_si(value, file=file, field=f"{path}.{key}")
    if positive and not number > 0:
        raise InputError(file, f"{path}.{key}", value, "a positive value")
    return number


def _path(file, base, value, field_name):
    if not isinstance(value, str) or not value:
        raise InputError(file, field_name, value, "a file path (relative to the problem file)")
    path = (base / value).resolve()
    if not path.is_file():
        raise InputError(file, field_name, value, "an existing file")
    return path


def _list_of_tables(file, data, key, required=True):
    items = data.get(key, [])
    if not isinstance(items, list) or not all(isinstance(t, dict) for t in items) \
            or (required and not items):
        raise InputError(file, key, "<missing>" if key not in data else data[key],
                         f"one or more [[{key}]] tables")
    return items


def load_problem(path) -> Problem:
    """Read and validate a design problem file (module docstring)."""
    file = Path(path)
    if not file.is_file():
        raise InputError(file, "problem", str(file), "an existing design problem TOML file")
    try:
        data = tomllib.loads(file.read_text())
    except tomllib.TOMLDecodeError as error:
        raise InputError(file, "toml", str(error), "valid TOML") from None
    base = file.resolve().parent
    _keys(file, data, ("model", "variables", "load_cases", "objectives", "constraints",
                       "global_search", "gradient", "initial", "tdb_mode_damping"), "")
    if "model" not in data:
        raise InputError(file, "model", "<missing>", "the path of a model TOML file")
    model = _path(file, base, data["model"], "model")

    variables, names = [], set()
    for k, t in enumerate(_list_of_tables(file, data, "variables")):
        p = f"variables.{k}"
        _keys(file, t, ("name", "lower", "upper", "scale"), p)
        name = t.get("name")
        if not isinstance(name, str) or not name:
            raise InputError(file, f"{p}.name", name if "name" in t else "<missing>",
                             "a parameter name (dotted, e.g. controllers.pid.proportional_gain) "
                             f"or {CLEARANCE_RATIO}")
        if name in names:
            raise InputError(file, f"{p}.name", name, "a variable not already listed")
        names.add(name)
        scale = t.get("scale", "linear")
        if scale not in SCALES:
            raise InputError(file, f"{p}.scale", scale, "'log' or 'linear'")
        lower = _number(file, t, "lower", p)
        upper = _number(file, t, "upper", p)
        if not upper > lower:
            raise InputError(file, f"{p}.upper", t["upper"], f"a value above lower ({lower})")
        if scale == "log" and not lower > 0:
            raise InputError(file, f"{p}.lower", t["lower"], "a positive bound (log scale)")
        if name.startswith(SECTION_PREFIX):
            if "tdb_mode_damping" not in data:
                raise InputError(file, f"{p}.name", name,
                                 "a [tdb_mode_damping] table switching the section on")
            if name.removeprefix(SECTION_PREFIX) not in SECTION_FIELDS:
                raise InputError(file, f"{p}.name", name,
                                 f"one of {', '.join(SECTION_PREFIX + f for f in SECTION_FIELDS)}")
        if name == CLEARANCE_RATIO and not (0 < lower and upper < 1):
            raise InputError(file, f"{p}.lower", t["lower"],
                             "clearance-ratio bounds inside (0, 1): TDB clearance below the air gap")
        variables.append(Variable(name, lower, upper, scale))

    load_cases = []
    for k, t in enumerate(_list_of_tables(file, data, "load_cases")):
        p = f"load_cases.{k}"
        _keys(file, t, ("name", "scenario", "end", "window", "weight", "gradient_window"), p)
        name = t.get("name")
        if not isinstance(name, str) or not name or name in {c.name for c in load_cases}:
            raise InputError(file, f"{p}.name", name if "name" in t else "<missing>",
                             "a unique load-case name")
        scenario = _path(file, base, t.get("scenario"), f"{p}.scenario")
        end = _number(file, t, "end", p, positive=True, kind="time")
        window = t.get("window", [0.0, end])
        if not isinstance(window, list) or len(window) != 2:
            raise InputError(file, f"{p}.window", window, "[start, end] times")
        w0 = to_si(window[0], "time", file=file, field=f"{p}.window")
        w1 = to_si(window[1], "time", file=file, field=f"{p}.window")
        if not (0 <= w0 < w1 <= end + 1e-12):
            raise InputError(file, f"{p}.window", window, f"0 <= start < end <= {end} s")
        weight = _number(file, t, "weight", p, default=1.0)
        gradient_window = None
        if "gradient_window" in t:
            gw = t["gradient_window"]
            if not isinstance(gw, list) or len(gw) != 2:
                raise InputError(file, f"{p}.gradient_window", gw, "[start, end] times")
            g0 = to_si(gw[0], "time", file=file, field=f"{p}.gradient_window")
            g1 = to_si(gw[1], "time", file=file, field=f"{p}.gradient_window")
            if not (0 < g0 < g1 <= end + 1e-12):
                raise InputError(file, f"{p}.gradient_window", gw, f"0 < start < end <= {end} s")
            gradient_window = (g0, g1)
        load_cases.append(LoadCase(name, scenario, end, (w0, w1), weight, gradient_window))
    case_names = [c.name for c in load_cases]

    objectives = []
    for k, t in enumerate(_list_of_tables(file, data, "objectives")):
        p = f"objectives.{k}"
        _keys(file, t, ("kind", "load_case", "tdb", "station", "weight", "reference"), p)
        kind = t.get("kind")
        if kind not in OBJECTIVE_KINDS:
            raise InputError(file, f"{p}.kind", kind if "kind" in t else "<missing>",
                             f"one of {', '.join(OBJECTIVE_KINDS)}")
        case = t.get("load_case")
        if case not in case_names:
            raise InputError(file, f"{p}.load_case", case if "load_case" in t else "<missing>",
                             f"a load case of the file ({', '.join(case_names)})")
        target = None
        if kind == "peak_contact_load":
            target = t.get("tdb")
            if not isinstance(target, str):
                raise InputError(file, f"{p}.tdb", target if "tdb" in t else "<missing>",
                                 "the name of a TDB of the model")
            default_reference = 100.0
        elif kind == "peak_displacement":
            target = t.get("station")
            if not isinstance(target, str):
                raise InputError(file, f"{p}.station", target if "station" in t else "<missing>",
                                 "an output station, e.g. 'tdb.DE' or 'sensor.DE'")
            default_reference = 1e-4
        else:
            default_reference = 1.0
        weight = _number(file, t, "weight", p, default=1.0)
        if weight < 0:
            raise InputError(file, f"{p}.weight", t["weight"], "a weight >= 0")
        reference = _number(file, t, "reference", p, default=default_reference, positive=True)
        objectives.append(Objective(kind, case, target, weight, reference))

    c = data.get("constraints", {})
    if not isinstance(c, dict):
        raise InputError(file, "constraints", c, "a [constraints] table")
    _keys(file, c, ("speeds", "speed_points", "min_damping_ratio", "max_sensitivity",
                    "current_saturation", "amb_load_capacity", "tdb_static_capacity",
                    "sensitivity_frequencies", "report"), "constraints")
    speeds = c.get("speeds", ["0 rpm", "0 rpm"])
    if not isinstance(speeds, list) or len(speeds) != 2:
        raise InputError(file, "constraints.speeds", speeds, "[lowest, highest] speeds, e.g. ['0 rpm', '9500 rpm']")
    s0 = to_si(speeds[0], "angular_speed", file=file, field="constraints.speeds")
    s1 = to_si(speeds[1], "angular_speed", file=file, field="constraints.speeds")
    if s1 < s0:
        raise InputError(file, "constraints.speeds", speeds, "lowest <= highest")
    points = c.get("speed_points", 5)
    if not isinstance(points, int) or isinstance(points, bool) or points < 1:
        raise InputError(file, "constraints.speed_points", points, "an integer >= 1")
    grid = tuple(s0 + (s1 - s0) * i / max(points - 1, 1) for i in range(points)) if s1 > s0 else (s0,)
    reported = []
    for key in ("current_saturation", "amb_load_capacity", "tdb_static_capacity"):
        if key in c and not (isinstance(c[key], bool) or c[key] == "report"):
            raise InputError(file, f"constraints.{key}", c[key],
                             "true (enforced), 'report' (computed, not enforced) or false")
        if c.get(key) == "report":
            reported.append(key)
    extra = c.get("report", [])
    if not isinstance(extra, list) or not all(isinstance(n, str) for n in extra):
        raise InputError(file, "constraints.report", extra,
                         "a list of constraint names computed but not enforced, e.g. "
                         "['current_saturation.shock']")
    reported += extra
    zeta = c.get("min_damping_ratio", 0.001)
    if zeta is not False and not (isinstance(zeta, (int, float)) and not isinstance(zeta, bool) and 0 <= zeta < 1):
        raise InputError(file, "constraints.min_damping_ratio", zeta, "a damping ratio in [0, 1) or false")
    peak = c.get("max_sensitivity", 3.0)
    if peak is not False and not (isinstance(peak, (int, float)) and not isinstance(peak, bool) and peak > 1):
        raise InputError(file, "constraints.max_sensitivity", peak, "a sensitivity peak above 1 or false")
    freq = c.get("sensitivity_frequencies", [1.0, 5000.0, 1200])
    if not (isinstance(freq, list) and len(freq) == 3 and isinstance(freq[2], int) and freq[2] >= 10):
        raise InputError(file, "constraints.sensitivity_frequencies", freq,
                         "[lowest Hz, highest Hz, points >= 10]")
    f0 = to_si(freq[0], "frequency", file=file, field="constraints.sensitivity_frequencies")
    f1 = to_si(freq[1], "frequency", file=file, field="constraints.sensitivity_frequencies")
    if not 0 < f0 < f1:
        raise InputError(file, "constraints.sensitivity_frequencies", freq, "0 < lowest < highest")
    constraints = Constraints(grid, None if zeta is False else float(zeta),
                              None if peak is False else float(peak),
                              c.get("current_saturation", True) is not False,
                              c.get("amb_load_capacity", True) is not False,
                              c.get("tdb_static_capacity", True) is not False, (f0, f1, freq[2]),
                              tuple(reported))

    g = data.get("global_search", {})
    if not isinstance(g, dict):
        raise InputError(file, "global_search", g, "a [global_search] table")
    _keys(file, g, ("seed", "population", "generations", "tolerance", "workers", "penalty"),
          "global_search")
    for key, minimum in (("seed", 0), ("population", 2), ("generations", 0), ("workers", 1)):
        if key in g and not (isinstance(g[key], int) and not isinstance(g[key], bool) and g[key] >= minimum):
            raise InputError(file, f"global_search.{key}", g[key], f"an integer >= {minimum}")
    search = GlobalSearch(seed=g.get("seed", 1), population=g.get("population", 6),
                          generations=g.get("generations", 8),
                          tolerance=_number(file, g, "tolerance", "global_search", default=0.0),
                          workers=g.get("workers"),
                          penalty=_number(file, g, "penalty", "global_search", default=100.0,
                                          positive=True))

    d = data.get("gradient", {})
    if not isinstance(d, dict):
        raise InputError(file, "gradient", d, "a [gradient] table")
    _keys(file, d, ("iterations", "step", "surrogate", "sharpness"), "gradient")
    if "iterations" in d and not (isinstance(d["iterations"], int) and d["iterations"] >= 0):
        raise InputError(file, "gradient.iterations", d["iterations"], "an integer >= 0")
    surrogate = d.get("surrogate", "log_sum_exp")
    if surrogate not in SURROGATES:
        raise InputError(file, "gradient.surrogate", surrogate, "'log_sum_exp' or 'p_norm'")
    sharpness = _number(file, d, "sharpness", "gradient", default=100.0, positive=True)
    if surrogate == "p_norm" and sharpness < 1:
        raise InputError(file, "gradient.sharpness", d.get("sharpness"), "p >= 1 for a p-norm")
    gradient = Gradient(iterations=d.get("iterations", 10),
                        step=_number(file, d, "step", "gradient", default=5e-6, positive=True,
                                     kind="time"),
                        surrogate=surrogate, sharpness=sharpness)

    initial = {}
    raw = data.get("initial", {})
    if not isinstance(raw, dict):
        raise InputError(file, "initial", raw, "an [initial] table of variable = value")
    by_name = {v.name: v for v in variables}
    for name, value in raw.items():
        if name not in by_name:
            raise InputError(file, f"initial.{name}", value, "a variable of the problem")
        number = to_base_si(value, file=file, field=f"initial.{name}")
        v = by_name[name]
        if not v.lower <= number <= v.upper:
            raise InputError(file, f"initial.{name}", value, f"a value within [{v.lower}, {v.upper}]")
        initial[name] = number
    section = None
    if "tdb_mode_damping" in data:
        t = data["tdb_mode_damping"]
        if not isinstance(t, dict):
            raise InputError(file, "tdb_mode_damping", t, "a [tdb_mode_damping] table")
        _keys(file, t, ("controller",) + SECTION_FIELDS, "tdb_mode_damping")
        if not isinstance(t.get("controller"), str) or not t["controller"]:
            raise InputError(file, "tdb_mode_damping.controller", t.get("controller", "<missing>"),
                             "the name of the controller that gets the section")
        section = TdbModeDamping(
            controller=t["controller"],
            frequency=(_number(file, t, "frequency", "tdb_mode_damping", positive=True,
                               kind="frequency") if "frequency" in t else None),
            width=_number(file, t, "width", "tdb_mode_damping", default=0.3, positive=True),
            gain=_number(file, t, "gain", "tdb_mode_damping", default=1.0, positive=True),
            phase=_number(file, t, "phase", "tdb_mode_damping", default=0.0, kind="angle"))
    return Problem(file, model, tuple(variables), tuple(load_cases), tuple(objectives),
                   constraints, search, gradient, initial, section)
