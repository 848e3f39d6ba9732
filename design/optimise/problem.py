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
    lower = 0.25                        # (tdb_clearance_ratio.DE: the DE TDB only)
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
    end = "1.12 s"                      # the scenario is simulated up to ``end``
    window = ["0.995 s", "1.12 s"]      # objectives are taken over this window, or
    # windows = [["0.99 s", "1.1 s"], ["1.99 s", "2.1 s"]]   # over these windows, or
    # shock_windows = "80 ms"           # one window of 80 ms from each shock's start
    # settle = "0.3 s"                  # run starts 0.3 s before the first window
    # windows_from = "settled_state"    # or "train" (default): design.optimise.restart
    gradient_window = ["0.995 s", "1.06 s"]  # differentiable RK4 simulation (default: window)

    Every load case starts from the levitated equilibrium (controller and amplifier states
    at their steady state, simulate.prepared.levitated_state) at its start time: 0, or
    ``settle`` before its first window (the settling time is simulated, never scored).

    [split_controllers]                 # one copy of a shared controller per AMB
    augmented_pid = ["DE", "NDE"]       # -> controllers augmented_pid_DE, augmented_pid_NDE

    [[objectives]]
    kind = "peak_contact_load"          # or peak_displacement, control_effort,
                                        # rms_contact_load, contact_impulse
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
    starts = 3                          # independent starts, seeds 1, 2, 3 (default 1)
    initial_screen = 10                 # initial population: the linearly feasible of 10 x
                                        # members screened LHS points (0: plain LHS)
    stall_generations = 10              # stop a start after 10 generations without a
    stall_tolerance = 1e-3              # relative improvement > 1e-3 (0: off)
    agreement = 0.1                     # "optimum established": starts within 10 %
    active_tolerance = 0.01             # |g| < 0.01: constraint active at the best
    [gradient]
    iterations = 10
    step = "5 us"                       # fixed RK4 step of the differentiable simulation
    surrogate = "log_sum_exp"           # or "p_norm"
    sharpness = 100.0                   # log-sum-exp: k in units of 1/reference; p-norm: p

    [robust]                            # robust objectives: see design.optimise.robust
    statistic = "worst"

Each field's unit kind, default and bound is declared once, on the dataclasses below
(:mod:`codegen.fields`); every table is read from those declarations with
:func:`codegen.fields.read_table`, plus the checks that span fields (bounds of a variable,
windows inside the run, references to load cases). Bounds and initial values of variables
are quantities of any kind (``"1.5 kA/m"``, ``"2 kHz"``) converted to base SI units, since
their kind depends on the parameter named. Every error is
:class:`onboard.errors.InputError` (one line).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from onboard.errors import InputError
from onboard.codegen.fields import (OPTIONAL, POSITIVE, REQUIRED, Spec, bound,
                                    check_keys, check_value, choice, declare, integer, quantity,
                                    read_table, read_toml_file, specs_of)

CLEARANCE_RATIO = "tdb_clearance_ratio"
SECTION_PREFIX = "tdb_mode_damping."          # variables of the coupled-mode section
SECTION_FIELDS = ("frequency", "width", "gain", "phase")
OBJECTIVE_KINDS = ("peak_contact_load", "peak_displacement", "control_effort",
                   "rms_contact_load", "contact_impulse")
#: objective kinds whose target is a TDB
TDB_OBJECTIVES = ("peak_contact_load", "rms_contact_load", "contact_impulse")
SCALES = ("log", "linear")
SURROGATES = ("log_sum_exp", "p_norm")


def _any_quantity(default=REQUIRED, condition=None, **kwargs):
    """A number in SI or a quantity of any kind, in base SI units (codegen.units.to_base_si)."""
    return declare(Spec("base_si", default, condition), **kwargs)


@dataclass(frozen=True)
class Variable:
    """A decision variable: a system parameter (SI) or the TDB clearance ratio (-)."""

    name: str = declare(Spec("string", bound=bound(bool, (
        "a parameter name (dotted, e.g. controllers.pid.proportional_gain) "
        f"or {CLEARANCE_RATIO} or {CLEARANCE_RATIO}.TDB"))))
    lower: float = _any_quantity()
    upper: float = _any_quantity()
    scale: str = choice(SCALES, default="linear")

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


_PATH_WORDS = "a file path (relative to the problem file)"
#: a [start, end] pair of times (s); read by _pair
_TIMES = Spec("time")


def is_clearance_ratio(name: str) -> bool:
    """``tdb_clearance_ratio`` (every TDB) or ``tdb_clearance_ratio.NAME`` (one TDB)."""
    return name == CLEARANCE_RATIO or name.startswith(CLEARANCE_RATIO + ".")


@dataclass(frozen=True)
class LoadCase:
    """A scenario simulated up to ``end`` and scored over ``windows`` ((t0, t1) pairs, s,
    sorted, not overlapping); the run starts at :attr:`start` from the levitated
    equilibrium."""

    name: str = declare(Spec("string", bound=bound(bool, "a unique load-case name")))
    scenario: Path = declare(Spec("string", bound=bound(bool, _PATH_WORDS)))
    end: float = quantity("time", positive=True)   # s, simulated from start to end
    #: ((t0, t1), ...) s, the scoring windows (window, windows or shock_windows)
    windows: tuple = declare(_TIMES, python_default=REQUIRED)
    weight: float = _any_quantity(1.0)
    #: (t0, t1) s of the differentiable simulation (default: the objective window)
    gradient_window: tuple | None = declare(_TIMES.replace(default=OPTIONAL), python_default=None)
    #: s, simulated before the first window and never scored (None: the run starts at 0)
    settle: float | None = quantity("time", default=OPTIONAL, nonnegative=True,
                                    python_default=None)
    #: "train": the scenario simulated from the start through every window; "settled_state":
    #: the settling run through the first window, then each further shock window from the
    #: settled state at the same unbalance phase (design.optimise.restart)
    windows_from: str = declare(Spec("literal", "train", choices=("train", "settled_state")))

    @property
    def window(self) -> tuple:
        """(first window's start, last window's end) s: the span of the scoring windows."""
        return (self.windows[0][0], self.windows[-1][1])

    @property
    def start(self) -> float:
        """Start time of the run (s): ``settle`` before the first window, or 0."""
        return 0.0 if self.settle is None else self.windows[0][0] - self.settle


@dataclass(frozen=True)
class Objective:
    kind: str = choice(OBJECTIVE_KINDS)
    load_case: str = declare(Spec("string"))
    target: str | None    # TDB name (contact load) or station name (displacement)
    weight: float = _any_quantity(1.0, bound(lambda v: v >= 0, "a weight >= 0"),
                                  python_default=REQUIRED)
    #: SI, normalises the term; default by kind (_REFERENCES)
    reference: float = _any_quantity(OPTIONAL, POSITIVE)

    @property
    def label(self) -> str:
        return f"{self.kind}.{self.load_case}" + (f".{self.target}" if self.target else "")


#: a constraint switch: true (enforced), "report" (computed, not enforced) or false
_SWITCH = Spec("literal", True, choices=(True, "report", False))


@dataclass(frozen=True)
class Constraints:
    speeds: tuple                     # rad/s, the grid of speed_points speeds
    min_damping_ratio: float | None = declare(Spec(
        "number", 0.001, bound(lambda v: 0 <= v < 1, "a damping ratio in [0, 1)"), allow_false=True))
    max_sensitivity: float | None = declare(Spec(
        "number", 3.0, bound(lambda v: v > 1, "a sensitivity peak above 1"), allow_false=True))
    #: enforced: true, "report" (computed, not enforced: listed in reported) or false
    current_saturation: bool = declare(_SWITCH)
    amb_load_capacity: bool = declare(_SWITCH)
    tdb_static_capacity: bool = declare(_SWITCH)
    #: which coil-current range current_saturation checks (design.optimise.constraints.
    #: current_headroom): "both_coils" = neither coil leaves [i_min, i_max] (no clipping at
    #: all, |i_c| <= min(I0 - i_min, i_max - I0)); "amplifier_maximum" = the driven coil stays
    #: below i_max while the other may switch off at i_min (|i_c| <= i_max - I0; the force law
    #: eq. 2.17 with clipped currents models that cut-off)
    current_range: str = declare(Spec("literal", "both_coils",
                                      choices=("both_coils", "amplifier_maximum")))
    sensitivity_frequencies: tuple = (1.0, 5000.0, 1200)   # Hz, Hz, points (log grid)
    reported: tuple = ()              # constraint kinds computed and reported, not enforced

    def enforced(self, constraint_name: str) -> bool:
        """Whether a constraint (``kind`` or ``kind.load_case``) enters the penalty / NLP:
        not when its kind or its full name is listed as reported."""
        return constraint_name.split(".")[0] not in self.reported and \
            constraint_name not in self.reported


@dataclass(frozen=True)
class GlobalSearch:
    seed: int = integer(default=1, minimum=0)
    population: int = integer(default=6, minimum=2)    # per variable (scipy's popsize)
    generations: int = integer(default=8, minimum=0)
    tolerance: float = _any_quantity(0.0)
    workers: int | None = integer(default=OPTIONAL, minimum=1, python_default=None)
    penalty: float = _any_quantity(100.0, POSITIVE)
    #: independent starts (seeds seed, seed + 1, ...; design.optimise.multistart)
    starts: int = integer(default=1, minimum=1)
    #: initial population from initial_screen x members screened candidates (0: plain LHS)
    initial_screen: int = integer(default=10, minimum=0)
    #: designs assessed by the Nelder-Mead polish of each start's best (design.optimise.
    #: polish; 0: no polish)
    polish_evaluations: int = integer(default=0, minimum=0)
    #: stop a start when its best feasible objective improved by no more than
    #: stall_tolerance (relative) over the last stall_generations generations (0: off)
    stall_generations: int = integer(default=10, minimum=0)
    stall_tolerance: float = _any_quantity(1e-3, bound(lambda v: v >= 0, "a tolerance >= 0"))
    #: "optimum established" when the starts' best objectives agree within this spread
    agreement: float = _any_quantity(0.1, POSITIVE)
    #: a constraint is reported active at a best design when |g| < active_tolerance
    active_tolerance: float = _any_quantity(0.01, POSITIVE)


@dataclass(frozen=True)
class Gradient:
    iterations: int = integer(default=10, minimum=0)
    step: float = quantity("time", default=5e-6, positive=True)   # s, fixed RK4 step
    surrogate: str = choice(SURROGATES, default="log_sum_exp")
    sharpness: float = _any_quantity(100.0, POSITIVE)   # log-sum-exp k or p-norm p


@dataclass(frozen=True)
class TdbModeDamping:
    """Switch for the coupled rotor-TDB mode damping section (:mod:`design.optimise.tdb_mode`)
    on controller ``controller``: the values of the section's fields that are not decision
    variables (frequency None: the first coupled mode's, computed at the problem's highest
    speed)."""

    controller: str = declare(Spec("string", bound=bound(
        bool, "the name of the controller that gets the section")))
    frequency: float | None = quantity("frequency", default=OPTIONAL, positive=True,
                                       python_default=None)   # Hz
    width: float = _any_quantity(0.3, POSITIVE)     # damping ratio of the section
    gain: float = _any_quantity(1.0, POSITIVE)      # |F| at the centre
    phase: float = quantity("angle", default=0.0)   # rad, phase lead at the centre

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
    #: {controller: (AMB names, ...)}: one copy per AMB (design.optimise.split)
    split_controllers: dict = field(default_factory=dict)
    robust: object | None = None      # design.optimise.robust.Robust, or None
    #: {controller: schema.Accelerometer} put on the model (design.optimise.sensors)
    accelerometers: dict = field(default_factory=dict)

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


_TOP_KEYS = ("model", "variables", "load_cases", "objectives", "constraints", "global_search",
             "gradient", "initial", "tdb_mode_damping", "split_controllers", "robust", "accelerometers")
MISSING = "<missing>"
#: objective kind -> (key naming its target, what the target is); the others have none
_TARGETS = {**{kind: ("tdb", "the name of a TDB of the model") for kind in TDB_OBJECTIVES},
            "peak_displacement": ("station", "an output station, e.g. 'tdb.DE' or 'sensor.DE'")}
#: objective kind -> default reference (SI: N, m, A, N s)
_REFERENCES = {"peak_contact_load": 100.0, "peak_displacement": 1e-4, "control_effort": 1.0,
               "rms_contact_load": 10.0, "contact_impulse": 1.0}
_SPEED = Spec("angular_speed")
_FREQUENCY = Spec("frequency")


class _Reader:
    """The problem file and its folder, shared by the table readers."""

    def __init__(self, file: Path):
        self.file = file
        self.base = file.resolve().parent

    def error(self, field: str, value, expected: str) -> InputError:
        return InputError(self.file, field, value, expected)

    def read(self, table: dict, cls_or_specs, path: str, skip=(), exclude=()) -> dict:
        specs = cls_or_specs if isinstance(cls_or_specs, dict) else specs_of(cls_or_specs, exclude=exclude)
        return read_table(table, specs, file=self.file, path=path, skip=tuple(skip))

    def value(self, raw, spec: Spec, field: str):
        return check_value(raw, spec, file=self.file, field=field)

    def path(self, value, field: str) -> Path:
        """An existing file, ``value`` relative to the problem file."""
        if not isinstance(value, str) or not value:
            raise self.error(field, value, _PATH_WORDS)
        path = (self.base / value).resolve()
        if not path.is_file():
            raise self.error(field, value, "an existing file")
        return path

    def tables(self, data: dict, key: str) -> list[tuple[dict, str]]:
        """[(table, path)] of the one or more ``[[key]]`` tables."""
        items = data.get(key, [])
        if not isinstance(items, list) or not all(isinstance(t, dict) for t in items) or not items:
            raise self.error(key, MISSING if key not in data else data[key],
                             f"one or more [[{key}]] tables")
        return [(t, f"{key}.{k}") for k, t in enumerate(items)]

    def section(self, data: dict, key: str) -> dict:
        table = data.get(key, {})
        if not isinstance(table, dict):
            raise self.error(key, table, f"a [{key}] table")
        return table

    def pair(self, raw, spec: Spec, field: str, expected: str) -> tuple:
        """A [low, high] list of two values of ``spec`` (both named ``field`` on error)."""
        if not isinstance(raw, list) or len(raw) != 2:
            raise self.error(field, raw, expected)
        return tuple(self.value(item, spec, field) for item in raw)


def load_problem(path) -> Problem:
    """Read and validate a design problem file (module docstring)."""
    file = Path(path)
    if not file.is_file():
        raise InputError(file, "problem", str(file), "an existing design problem TOML file")
    _, data = read_toml_file(file, "design problem file")
    r = _Reader(file)
    check_keys(data, _TOP_KEYS, file=file)
    if "model" not in data:
        raise r.error("model", MISSING, "the path of a model TOML file")
    model = r.path(data["model"], "model")
    variables = _variables(r, data)
    load_cases = _load_cases(r, data)
    objectives = _objectives(r, data, [c.name for c in load_cases])
    constraints = _constraints(r, r.section(data, "constraints"))
    search = GlobalSearch(**r.read(r.section(data, "global_search"), GlobalSearch, "global_search"))
    gradient = _gradient(r, r.section(data, "gradient"))
    initial = _initial(r, data, variables)
    section = None
    if "tdb_mode_damping" in data:
        section = TdbModeDamping(**r.read(r.section(data, "tdb_mode_damping"), TdbModeDamping,
                                          "tdb_mode_damping"))
    from .robust import read_robust
    from .split import read_split
    split = read_split(r, r.section(data, "split_controllers"))
    robust = read_robust(r, data["robust"]) if "robust" in data else None
    from .sensors import read_accelerometers
    sensors = read_accelerometers(r, r.section(data, "accelerometers"))
    return Problem(file, model, tuple(variables), tuple(load_cases), tuple(objectives),
                   constraints, search, gradient, initial, section, split, robust, sensors)


def _variables(r: _Reader, data: dict) -> list[Variable]:
    """[[variables]]: unique names, lower < upper, positive bounds on a log scale; section
    variables need the [tdb_mode_damping] table; the clearance ratio stays inside (0, 1)."""
    out: list[Variable] = []
    for t, p in r.tables(data, "variables"):
        v = r.read(t, Variable, p)
        name, lower, upper = v["name"], v["lower"], v["upper"]
        if name in {variable.name for variable in out}:
            raise r.error(f"{p}.name", name, "a variable not already listed")
        if not upper > lower:
            raise r.error(f"{p}.upper", t["upper"], f"a value above lower ({lower})")
        if v["scale"] == "log" and not lower > 0:
            raise r.error(f"{p}.lower", t["lower"], "a positive bound (log scale)")
        if name.startswith(SECTION_PREFIX):
            if "tdb_mode_damping" not in data:
                raise r.error(f"{p}.name", name, "a [tdb_mode_damping] table switching the section on")
            if name.removeprefix(SECTION_PREFIX) not in SECTION_FIELDS:
                raise r.error(f"{p}.name", name,
                              f"one of {', '.join(SECTION_PREFIX + f for f in SECTION_FIELDS)}")
        if is_clearance_ratio(name):
            if not (0 < lower and upper < 1):
                raise r.error(f"{p}.lower", t["lower"],
                              "clearance-ratio bounds inside (0, 1): TDB clearance below the air gap")
            if any(is_clearance_ratio(other.name) and (name == CLEARANCE_RATIO) != (
                    other.name == CLEARANCE_RATIO) for other in out):
                raise r.error(f"{p}.name", name, f"either {CLEARANCE_RATIO} (every TDB) or "
                              f"{CLEARANCE_RATIO}.NAME per TDB, not both")
        out.append(Variable(**v))
    return out


_WINDOW_KEYS = ("window", "windows", "shock_windows", "gradient_window")


def _load_cases(r: _Reader, data: dict) -> list[LoadCase]:
    """[[load_cases]]: a unique name, an existing scenario, the scoring windows inside
    [start, end] (:func:`_windows`) and the gradient window inside (0, end] (s)."""
    out: list[LoadCase] = []
    for t, p in r.tables(data, "load_cases"):
        v = r.read(t, LoadCase, p, skip=_WINDOW_KEYS, exclude=("windows", "gradient_window"))
        if v["name"] in {case.name for case in out}:
            raise r.error(f"{p}.name", v["name"], "a unique load-case name")
        v["scenario"] = r.path(v["scenario"], f"{p}.scenario")
        end = v["end"]
        v["windows"] = _windows(r, t, p, v["scenario"], end, v.get("settle"))
        if "gradient_window" in t:
            gw = t["gradient_window"]
            v["gradient_window"] = r.pair(gw, _TIMES, f"{p}.gradient_window", "[start, end] times")
            if not 0 < v["gradient_window"][0] < v["gradient_window"][1] <= end + 1e-12:
                raise r.error(f"{p}.gradient_window", gw, f"0 < start < end <= {end} s")
        out.append(LoadCase(**v))
    return out


def _windows(r: _Reader, t: dict, p: str, scenario: Path, end: float, settle) -> tuple:
    """The scoring windows ((t0, t1), ...) s of a load case: ``window`` (one pair, default
    [settle or 0, end]), ``windows`` (a list of pairs) or ``shock_windows`` (a length: one
    window from each shock start of the scenario's shock trains); sorted, not overlapping,
    inside [0, end], the first starting at or after ``settle``."""
    given = [key for key in ("window", "windows", "shock_windows") if key in t]
    if len(given) > 1:
        raise r.error(f"{p}.{given[1]}", t[given[1]], f"one of window, windows, shock_windows "
                      f"(the case already has {given[0]})")
    key = given[0] if given else "window"
    field = f"{p}.{key}"
    if key == "shock_windows":
        length = r.value(t[key], Spec("time", bound=POSITIVE), field)
        starts = [s for s in shock_starts(scenario) if s < end]
        if not starts:
            raise r.error(field, t[key], f"a scenario with shocks before end = {end} s")
        windows = [(s, min(s + length, end)) for s in starts]
    elif key == "windows":
        raw = t[key]
        if not isinstance(raw, list) or not raw:
            raise r.error(field, raw, "a list of [start, end] times")
        windows = [r.pair(w, _TIMES, field, "a list of [start, end] times") for w in raw]
    else:
        raw = t.get(key, [settle or 0.0, end])
        windows = [r.pair(raw, _TIMES, field, "[start, end] times")]
    windows.sort()
    low = 0.0 if settle is None else settle
    for k, (t0, t1) in enumerate(windows):
        if not (low <= t0 < t1 <= end + 1e-12):
            raise r.error(field, t.get(key), f"{low:g} s <= start < end <= {end} s"
                          + (" (settle)" if settle else "") + " for each window")
        if k and t0 < windows[k - 1][1]:
            raise r.error(field, t.get(key), "windows that do not overlap")
    return tuple(windows)


def shock_starts(scenario_file) -> list[float]:
    """Start times (s) of every pulse of the scenario's shock trains, sorted: start_time +
    k period, k = 0 .. count - 1, with the scenario's [overrides] of those fields."""
    from onboard.codegen.base_motion import ShockTrain
    from onboard.simulate.scenario import load_scenario
    scenario = load_scenario(scenario_file)
    values = scenario.parameter_values()
    starts = []
    for item in scenario.base_motion.items:
        if isinstance(item, ShockTrain):
            first = values.get(f"{item.name}.start_time", item.start_time)
            period = values.get(f"{item.name}.period", item.period)
            starts += [first + k * period for k in range(item.count)]
    return sorted(starts)


def _objectives(r: _Reader, data: dict, case_names: list[str]) -> list[Objective]:
    """[[objectives]]: a kind, one of the load cases, the target its kind needs (a TDB, a
    station) and a reference defaulting by kind."""
    out = []
    for t, p in r.tables(data, "objectives"):
        kind = r.value(t.get("kind", MISSING), specs_of(Objective)["kind"], f"{p}.kind")
        v = r.read(t, Objective, p, skip=("tdb", "station"))
        if v["load_case"] not in case_names:
            raise r.error(f"{p}.load_case", v["load_case"],
                          f"a load case of the file ({', '.join(case_names)})")
        target = None
        if kind in _TARGETS:
            key, words = _TARGETS[kind]
            target = t.get(key)
            if not isinstance(target, str):
                raise r.error(f"{p}.{key}", target if key in t else MISSING, words)
        v.setdefault("reference", _REFERENCES[kind])
        out.append(Objective(target=target, **v))
    return out


def _constraints(r: _Reader, c: dict) -> Constraints:
    """[constraints]: the speed grid (rad/s), the switches, the sensitivity grid (Hz)."""
    switches = ("current_saturation", "amb_load_capacity", "tdb_static_capacity")
    specs = dict(specs_of(Constraints), speed_points=Spec("integer", 5, minimum=1))
    v = r.read(c, specs, "constraints", skip=("speeds", "sensitivity_frequencies", "report"))
    speeds = c.get("speeds", ["0 rpm", "0 rpm"])
    s0, s1 = r.pair(speeds, _SPEED, "constraints.speeds",
                    "[lowest, highest] speeds, e.g. ['0 rpm', '9500 rpm']")
    if s1 < s0:
        raise r.error("constraints.speeds", speeds, "lowest <= highest")
    points = v["speed_points"]
    grid = tuple(s0 + (s1 - s0) * i / max(points - 1, 1) for i in range(points)) if s1 > s0 else (s0,)
    extra = c.get("report", [])
    if not isinstance(extra, list) or not all(isinstance(n, str) for n in extra):
        raise r.error("constraints.report", extra,
                      "a list of constraint names computed but not enforced, e.g. "
                      "['current_saturation.shock']")
    reported = [key for key in switches if v[key] == "report"] + extra
    freq = c.get("sensitivity_frequencies", [1.0, 5000.0, 1200])
    if not (isinstance(freq, list) and len(freq) == 3 and isinstance(freq[2], int) and freq[2] >= 10):
        raise r.error("constraints.sensitivity_frequencies", freq, "[lowest Hz, highest Hz, points >= 10]")
    f0, f1 = r.pair(freq[:2], _FREQUENCY, "constraints.sensitivity_frequencies", "")
    if not 0 < f0 < f1:
        raise r.error("constraints.sensitivity_frequencies", freq, "0 < lowest < highest")
    zeta, peak = v["min_damping_ratio"], v["max_sensitivity"]
    return Constraints(grid, None if zeta is False else float(zeta),
                       None if peak is False else float(peak),
                       *(v[key] is not False for key in switches), v["current_range"],
                       (f0, f1, freq[2]), tuple(reported))


def _gradient(r: _Reader, d: dict) -> Gradient:
    v = r.read(d, Gradient, "gradient")
    if v["surrogate"] == "p_norm" and v["sharpness"] < 1:
        raise r.error("gradient.sharpness", d.get("sharpness"), "p >= 1 for a p-norm")
    return Gradient(**v)


def _initial(r: _Reader, data: dict, variables: list[Variable]) -> dict:
    """[initial]: variable = start value (base SI), inside the variable's bounds."""
    raw = data.get("initial", {})
    if not isinstance(raw, dict):
        raise r.error("initial", raw, "an [initial] table of variable = value")
    by_name = {v.name: v for v in variables}
    initial = {}
    for name, value in raw.items():
        if name not in by_name:
            raise r.error(f"initial.{name}", value, "a variable of the problem")
        number = r.value(value, specs_of(Variable)["lower"], f"initial.{name}")
        v = by_name[name]
        if not v.lower <= number <= v.upper:
            raise r.error(f"initial.{name}", value, f"a value within [{v.lower}, {v.upper}]")
        initial[name] = number
    return initial
