"""Hypothesis strategies that break the valid example files in realistic ways.

Each strategy starts from a parsed example (``tomllib``) and applies ONE mutation, returning
``(data, Mutation)``. ``Mutation.must_fail`` says whether the result is certainly invalid,
and ``Mutation.field`` (when not None) the dotted field the one-line error must name; a
mutation that may leave a valid file (deleting an optional key, dropping a unit, scaling a
value) has ``must_fail = False`` and is only held to "exit 0, or one clear line and exit 2".

Generic mutations (any leaf of any table): delete, wrong type, wrong unit, unit dropped,
sign flipped or zero, NaN / infinity, scaled by 1e-6 ... 1e6, text after the unit. Targeted physics mutations of
model files: a TDB clearance not below the AMB air gap, a station (sensor, AMB, disc,
unbalance, TDB) off the shaft, a proportional gain that leaves the levitated rotor unstable.
CSV mutations of accelerograms: empty, header only, rows swapped / repeated (time not
increasing), jittered (non-uniform), NaN / inf / text cells, short rows, bad units.
"""

from __future__ import annotations

import copy
import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

from hypothesis import strategies as st

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "examples"

#: fields that must be > 0 wherever they appear (last component of the dotted path); a
#: zero or negative value there is an input error, never a valid file (iron_path_length = 0
#: is an ideal iron path, valid: listed here by the first version of this file, the fuzz
#: itself found the mistake)
POSITIVE_KEYS = frozenset({
    "density", "young_modulus", "shear_modulus", "outer_diameter", "length", "elements",
    "thickness", "mass", "pole_area", "turns", "air_gap", "relative_permeability",
    "amplifier_bandwidth", "derivative_filter_frequency", "duration",
    "output_step", "clearance", "rotor_radius", "modes", "zero_frequency", "pole_frequency",
    "step", "max_step", "ball_diameter", "balls", "race_modulus",
    "ball_modulus", "count", "period",
})

#: mutations that a field holding a number or a quantity can never accept
WRONG_TYPES = (True, [], [1, 2], {"x": 1}, "", "abc", "1 mm + 2", "--1 m")

#: text after a quantity's unit (pint would evaluate "25 mm 2" as 50 mm): never a quantity
TRAILING = ("{old} 2", "{old} * 2", "{old} + {old}", "{old} x", "{old} -1", "{old}/2",
            "{old} # note", "{old}, {old}")

#: units of distinct dimensions, and one that does not exist
OTHER_UNITS = ("kg", "s", "A", "N", "m^3", "K", "V", "mol", "kg m^2", "N/m", "Pa s",
               "furlong_per_fortnightz")

_QUANTITY = re.compile(r"^\s*(?P<number>[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?)\s*(?P<unit>[^\d\s].*?)\s*$")


@dataclass(frozen=True)
class Mutation:
    kind: str
    path: tuple
    must_fail: bool
    field: str | None = None   # dotted field the error line must name (prefix match)
    detail: str = ""

    def __str__(self):
        return f"{self.kind} at {dotted(self.path)} ({self.detail})"


def dotted(path) -> str:
    out = ""
    for key in path:
        out += f"[{key}]" if isinstance(key, int) else (f".{key}" if out else str(key))
    return out


def load(path: Path) -> dict:
    return tomllib.loads(Path(path).read_text())


# ------------------------------------------------------------------------ tree helpers
def leaves(data, prefix=()):
    """Paths of every leaf value (scalars, and scalar elements of arrays)."""
    out = []
    items = data.items() if isinstance(data, dict) else enumerate(data)
    for key, value in items:
        path = prefix + (key,)
        if isinstance(value, (dict, list)) and value:
            out += leaves(value, path)
        else:
            out.append(path)
    return out


def nodes(data, prefix=()):
    """Paths of every key, leaf or table (what a deletion can remove)."""
    out = []
    if isinstance(data, dict):
        for key, value in data.items():
            out.append(prefix + (key,))
            if isinstance(value, (dict, list)):
                out += nodes(value, prefix + (key,))
    elif isinstance(data, list):
        for index, value in enumerate(data):
            if isinstance(value, dict):
                out += nodes(value, prefix + (index,))
    return out


def get(data, path):
    for key in path:
        data = data[key]
    return data


def put(data, path, value):
    get(data, path[:-1])[path[-1]] = value


def remove(data, path):
    parent = get(data, path[:-1])
    del parent[path[-1]]


def is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def quantity_parts(value):
    """(magnitude, unit) of a "number unit" string, else None."""
    if not isinstance(value, str):
        return None
    match = _QUANTITY.match(value)
    return (float(match["number"]), match["unit"]) if match else None


def is_quantity(value) -> bool:
    return is_number(value) or quantity_parts(value) is not None


def _last_key(path):
    keys = [k for k in path if isinstance(k, str)]
    return keys[-1] if keys else ""


def _checked(path) -> bool:
    """False for leaves the loaders take as free text."""
    return _last_key(path) not in ("description",)


def _same_dimension(unit_a: str, unit_b: str) -> bool:
    from onboard.codegen.units import _PINT
    registry = _PINT.registry
    try:
        a = registry.Quantity(1, unit_a.replace("G", "standard_gravity") if unit_a == "G" else unit_a)
        b = registry.Quantity(1, unit_b)
        return a.dimensionality == b.dimensionality
    except Exception:
        return False


# ------------------------------------------------------------------------ generic mutations
@st.composite
def generic_mutation(draw, data: dict, protect=()):
    """One generic mutation of a parsed TOML file (module docstring). ``protect``: top
    keys left alone (e.g. the scenario's model path, rewritten by the test)."""
    data = copy.deepcopy(data)
    kind = draw(st.sampled_from(("delete", "wrong_type", "wrong_unit", "drop_unit", "sign",
                                 "nonfinite", "scale", "trailing_text")))
    if kind == "delete":
        paths = [p for p in nodes(data) if p[0] not in protect]
        path = draw(st.sampled_from(paths))
        remove(data, path)
        return data, Mutation(kind, path, False)
    candidates = [p for p in leaves(data) if p[0] not in protect]
    quantities = [p for p in candidates if is_quantity(get(data, p))]
    if kind == "wrong_type":
        path = draw(st.sampled_from(candidates))
        old = get(data, path)
        new = draw(st.sampled_from(WRONG_TYPES))
        put(data, path, new)
        must = is_quantity(old) and _checked(path)
        return data, Mutation(kind, path, must, dotted(path) if must else None, f"{old!r} -> {new!r}")
    with_unit = [p for p in quantities if quantity_parts(get(data, p))]
    if kind == "trailing_text" and with_unit:
        path = draw(st.sampled_from(with_unit))
        old = get(data, path)
        new = draw(st.sampled_from(TRAILING)).format(old=old)
        put(data, path, new)
        must = _checked(path)
        return data, Mutation(kind, path, must, dotted(path) if must else None, f"{old!r} -> {new!r}")
    if kind in ("wrong_unit", "drop_unit") and with_unit:
        path = draw(st.sampled_from(with_unit))
        old = get(data, path)
        number, unit = quantity_parts(old)
        if kind == "drop_unit":
            new = draw(st.sampled_from((number, f"{number!r}")))
            put(data, path, new)
            return data, Mutation(kind, path, False, None, f"{old!r} -> {new!r}")
        choices = [u for u in OTHER_UNITS if not _same_dimension(unit, u)]
        new_unit = draw(st.sampled_from(choices))
        new = f"{number!r} {new_unit}"
        put(data, path, new)
        must = _checked(path)
        return data, Mutation(kind, path, must, dotted(path) if must else None, f"{old!r} -> {new!r}")
    if not quantities:
        return data, Mutation("none", (), False)
    path = draw(st.sampled_from(quantities))
    old = get(data, path)
    parts = quantity_parts(old)
    number, unit = (float(old), None) if parts is None else parts

    def written(value):
        if unit is None:
            return int(value) if isinstance(old, int) and math.isfinite(value) and value == int(value) else value
        return f"{value!r} {unit}"

    if kind == "sign":
        value = draw(st.sampled_from((0.0, -abs(number) if number else -1.0)))
        put(data, path, written(value))
        # pitch_diameter: positive in a [ball_bearing] table, 0 = "no resistance torque" in
        # the [tdb] table itself (codegen/tdb/config.py)
        positive = _last_key(path) in POSITIVE_KEYS or (
            _last_key(path) == "pitch_diameter" and "ball_bearing" in path)
        must = positive and _checked(path) and not isinstance(path[-1], int)
        return data, Mutation(kind, path, must, dotted(path) if must else None,
                              f"{old!r} -> {get(data, path)!r}")
    if kind == "nonfinite":
        value = draw(st.sampled_from((math.nan, math.inf, -math.inf)))
        new = value if unit is None and draw(st.booleans()) else (
            f"{value} {unit}" if unit else f"{value}")
        put(data, path, new)
        must = _checked(path)
        return data, Mutation(kind, path, must, dotted(path) if must else None, f"{old!r} -> {new!r}")
    if isinstance(old, int):
        # integers are counts (elements, modes, turns, balls): x 1e3 would make a valid but
        # huge mesh that takes minutes to build, which tests the machine, not the loader
        factor = draw(st.sampled_from((1e-6, 1e-3)))
    else:
        factor = draw(st.sampled_from((1e-6, 1e-3, 1e3, 1e6)))
    put(data, path, written(number * factor))
    return data, Mutation("scale", path, False, None, f"{old!r} x {factor:g}")


# ------------------------------------------------------------------------ physics mutations
def _si(value, kind):
    from onboard.codegen.units import to_si
    return to_si(value, kind)


def _electromagnet(data, amb):
    magnet = amb["electromagnet"]
    return data["electromagnets"][magnet] if isinstance(magnet, str) else magnet


def _shaft_span(data):
    start = _si(data["shaft"].get("start", 0.0), "length")
    length = sum(_si(s["length"], "length") for s in data["shaft"]["sections"])
    return start, start + length


def physics_targets(data) -> list[str]:
    targets = ["station_off_shaft"]
    if data.get("ambs") and data.get("tdb"):
        targets.append("tdb_clearance")
    if data.get("ambs") and data.get("controllers"):
        targets.append("unstable_controller")
    return targets


@st.composite
def physics_mutation(draw, data: dict):
    """One targeted physics mutation of a model file (module docstring); always must_fail."""
    data = copy.deepcopy(data)
    target = draw(st.sampled_from(physics_targets(data)))
    if target == "tdb_clearance":
        gap = min(_si(_electromagnet(data, amb)["air_gap"], "length") for amb in data["ambs"].values())
        name = draw(st.sampled_from(sorted(data["tdb"])))
        factor = draw(st.floats(1.0, 4.0))
        value = f"{gap * factor * 1e6!r} um"
        data["tdb"][name]["clearance"] = value
        return data, Mutation(target, ("tdb", name, "clearance"), True, f"tdb.{name}.clearance",
                              f"{value} vs air gap {gap * 1e6:g} um")
    if target == "station_off_shaft":
        tables = [(section, name) for section in ("sensors", "ambs", "discs", "unbalances", "tdb",
                                                  "linear_bearings")
                  for name in sorted(data.get(section, {})) if "position" in data[section][name]]
        section, name = draw(st.sampled_from(tables))
        start, end = _shaft_span(data)
        distance = draw(st.floats(1e-6, 1.0))
        value = end + distance if draw(st.booleans()) else start - distance
        text = f"{value * 1e3!r} mm"
        data[section][name]["position"] = text
        return data, Mutation(target, (section, name, "position"), True,
                              f"{section}.{name}.position", f"{text} outside [{start:g}, {end:g}] m")
    # unstable controller: without integral action the static stiffness of a bearing is
    # -k_i K_P G(0) - k_x with G(0) = 1 the DC gain of the low-pass / lead-lag / notch
    # filters; it is negative when K_P < k_x / |k_i|, and k_x / |k_i| = I0 / (g0 + L / (2 mu_r))
    # for the differential pair of eq. 2.17 - 2.19 (ratio of the two derivatives of
    # I^2 / (L / mu_r + 2 g)^2). With K_P below half the smallest such ratio at every AMB the
    # static stiffness matrix is negative definite: the constant term of the characteristic
    # polynomial changes sign, a real positive eigenvalue (static divergence). The integral
    # gain is set to zero: with it, the filters' phase lead near DC adds K_I (tau_zero -
    # tau_pole) to the effective K_P (the academic rig's 20 Hz lead adds ~3800 A/m), so K_P
    # alone decides nothing (found by the full fuzz run, which had K_P alone)
    bound = math.inf
    for amb in data["ambs"].values():
        magnet = _electromagnet(data, amb)
        gap = _si(magnet["air_gap"], "length")
        iron = _si(magnet.get("iron_path_length", 0.0), "length")
        mu = float(magnet.get("relative_permeability", math.inf))
        bias = _si(amb["bias_current"], "current")
        bound = min(bound, bias / (gap + iron / (2.0 * mu)))
    name = draw(st.sampled_from(sorted(data["controllers"])))
    gain = draw(st.floats(-3.0 * bound, 0.5 * bound))
    value = f"{gain!r} A/m"
    for controller in data["controllers"].values():   # all lines: every AMB is negative
        controller["proportional_gain"] = value
        controller["integral_gain"] = 0.0
    return data, Mutation(target, ("controllers", name, "proportional_gain"), True, "controllers",
                          f"K_P = {value}, k_x/|k_i| = {bound:g} A/m")


# ------------------------------------------------------------------------ accelerograms
def small_record(rows: int = 40) -> list[str]:
    """The first ``rows`` data lines of the synthetic accelerogram (header kept)."""
    lines = (EXAMPLES / "scenarios" / "records" / "synthetic_quake.csv").read_text().splitlines()
    return lines[: rows + 1]


@st.composite
def csv_mutation(draw, lines: list[str]):
    """A broken accelerogram (module docstring): (text, description); always must fail."""
    lines = list(lines)
    kind = draw(st.sampled_from(("empty", "header_only", "no_header", "swap_rows", "repeat_row",
                                 "jitter", "bad_cell", "short_row", "bad_unit", "bad_channel",
                                 "no_brackets", "one_row", "time_not_first")))
    n = len(lines) - 1
    if kind == "empty":
        return draw(st.sampled_from(("", "\n", "   \n\n"))), kind
    if kind == "header_only":
        return lines[0] + "\n", kind
    if kind == "no_header":
        return "\n".join(lines[1:]) + "\n", kind
    if kind == "one_row":
        return "\n".join(lines[:2]) + "\n", kind
    if kind == "swap_rows":
        i = draw(st.integers(1, n - 1))
        lines[i], lines[i + 1] = lines[i + 1], lines[i]
        return "\n".join(lines) + "\n", f"{kind} {i}"
    if kind == "repeat_row":
        i = draw(st.integers(1, n))
        lines.insert(i, lines[i])
        return "\n".join(lines) + "\n", f"{kind} {i}"
    if kind == "jitter":
        i = draw(st.integers(2, n - 1))
        cells = lines[i].split(",")
        step = float(lines[2].split(",")[0]) - float(lines[1].split(",")[0])
        cells[0] = repr(float(cells[0]) + draw(st.sampled_from((0.3, -0.3, 0.05))) * step)
        lines[i] = ",".join(cells)
        return "\n".join(lines) + "\n", f"{kind} {i}"
    if kind == "bad_cell":
        i = draw(st.integers(1, n))
        cells = lines[i].split(",")
        j = draw(st.integers(0, len(cells) - 1))
        cells[j] = draw(st.sampled_from(("nan", "inf", "-inf", "abc", "", "1,,2"[1:2], "1e999")))
        lines[i] = ",".join(cells)
        return "\n".join(lines) + "\n", f"{kind} {i},{j}"
    if kind == "short_row":
        i = draw(st.integers(1, n))
        lines[i] = ",".join(lines[i].split(",")[:-1])
        return "\n".join(lines) + "\n", f"{kind} {i}"
    header = [c.strip() for c in lines[0].split(",")]
    j = draw(st.integers(1, len(header) - 1))
    label = header[j].split("[")[0].strip()
    if kind == "bad_unit":
        header[j] = f"{label} [{draw(st.sampled_from(('kg', 's', 'mm', 'rpm', 'blorp', '')))}]"
    elif kind == "bad_channel":
        header[j] = f"{draw(st.sampled_from(('y9_ddot', 'z0', 'accel', 'time')))} [G]"
    elif kind == "no_brackets":
        header[j] = label
    else:
        header[0], header[j] = header[j], header[0]
    lines[0] = ", ".join(header)
    return "\n".join(lines) + "\n", f"{kind} column {j + 1}"
