"""TOML model file -> :class:`codegen.model.schema.Model` (validated, SI units).

Layout of a model file (every table is optional unless marked; names are table keys)::

    name = "benchmark"            # required
    gravity = true                # default true (along -z of the base)
    [reduction]                   modes, damping_ratio          (eq. 2.5)
    [materials.NAME]              density, young_modulus, shear_modulus | poisson_ratio
    [shaft]                       start (y of the first node); required
    [[shaft.sections]]            outer_diameter, inner_diameter, length, elements, material,
                                  shear_coefficient (default: Cowper's value for a tube)
    [discs.NAME]                  position and either mass, diametral_inertia, polar_inertia
                                  or outer_diameter, inner_diameter, thickness, material
    [added_masses.NAME]           start, end (or position) and either mass (+ inertias) or
                                  outer_diameter, inner_diameter, material (uniform tube)
    [unbalances.NAME]             position, mass_radius, phase
    [sensors.NAME]                position
    [electromagnets.NAME]         pole_angle, pole_area, turns, air_gap,
                                  relative_permeability, iron_path_length
    [ambs.NAME]                   position, sensor, electromagnet (name or inline table),
                                  bias_current, current_limits = [min, max],
                                  amplifier_bandwidth, force_law, sampling_delay,
                                  delay_pade_order, weight_current
    [[ambs.NAME.action_lines]]    name, angle (from vertical), controller
    [controllers.NAME]            proportional_gain, integral_gain, derivative_gain,
                                  derivative_filter_frequency, base_acceleration_gain (A s^2/m, 0)
    [[controllers.NAME.filters]]  kind and its fields (see schema.Filter)
    [linear_bearings.NAME]        position, stiffness | stiffness_x + stiffness_z,
                                  damping | damping_x + damping_z
    [tdb.NAME]                    kept raw in Model.tdb_tables, validated by codegen.tdb

Any error is one line: ``InputError(file, field, value, expected)``.
"""

from __future__ import annotations

import hashlib
import math
import tomllib
from pathlib import Path
from types import MappingProxyType

from onboard.codegen.errors import InputError
from onboard.codegen.model import schema
from onboard.codegen.units import to_si

MISSING = "<missing>"
_POSITION_TOLERANCE = 1e-9  # m: positions this far outside the shaft are rounding, not errors


class _Reader:
    """Typed access to TOML tables that names the file and the dotted field on error."""

    def __init__(self, file: str):
        self.file = file

    def error(self, field: str, value, expected: str) -> InputError:
        return InputError(self.file, field, value, expected)

    def keys(self, table: dict, allowed: tuple[str, ...], path: str) -> None:
        for key in table:
            if key not in allowed:
                where = f"{path}.{key}" if path else key
                raise self.error(where, table[key], "a known key, one of: " + ", ".join(allowed))

    def table(self, parent: dict, key: str, path: str, required: bool = False) -> dict:
        where = f"{path}.{key}" if path else key
        if key not in parent:
            if required:
                raise self.error(where, MISSING, "a table")
            return {}
        value = parent[key]
        if not isinstance(value, dict):
            raise self.error(where, value, "a table")
        return value

    def quantity(self, table: dict, key: str, kind: str, path: str, *, default=None,
                 positive: bool = False, nonnegative: bool = False) -> float:
        where = f"{path}.{key}"
        if key not in table:
            if default is None:
                raise self.error(where, MISSING, f"a value ({schema_kind_words(kind)})")
            return float(default)
        value = to_si(table[key], kind, file=self.file, field=where)
        if positive and not value > 0.0:
            raise self.error(where, table[key], f"a positive value ({schema_kind_words(kind)})")
        if nonnegative and value < 0.0:
            raise self.error(where, table[key], f"a non-negative value ({schema_kind_words(kind)})")
        return value

    def integer(self, table: dict, key: str, path: str, *, default=None, minimum: int = 1) -> int:
        where = f"{path}.{key}"
        if key not in table:
            if default is None:
                raise self.error(where, MISSING, f"an integer >= {minimum}")
            return int(default)
        value = table[key]
        if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
            raise self.error(where, value, f"an integer >= {minimum}")
        return value

    def string(self, table: dict, key: str, path: str, *, default=None,
               choices: tuple[str, ...] | None = None) -> str:
        where = f"{path}.{key}"
        if key not in table:
            if default is None:
                raise self.error(where, MISSING, "a string" + (
                    f", one of: {', '.join(choices)}" if choices else ""))
            return default
        value = table[key]
        if not isinstance(value, str) or (choices and value not in choices):
            raise self.error(where, value, "a string" + (
                f", one of: {', '.join(choices)}" if choices else ""))
        return value

    def boolean(self, table: dict, key: str, path: str, default: bool) -> bool:
        if key not in table:
            return default
        value = table[key]
        if not isinstance(value, bool):
            raise self.error(f"{path}.{key}" if path else key, value, "true or false")
        return value

    def named_tables(self, parent: dict, key: str) -> list[tuple[str, dict, str]]:
        """[(name, table, dotted path)] of the sub-tables of ``parent[key]``."""
        out = []
        for name, table in self.table(parent, key, "").items():
            path = f"{key}.{name}"
            if not isinstance(table, dict):
                raise self.error(path, table, "a table")
            out.append((name, table, path))
        return out


def schema_kind_words(kind: str) -> str:
    from onboard.codegen.units import KINDS

    return KINDS[kind][1]


def cowper_shear_coefficient(poisson_ratio: float, inner_over_outer: float) -> float:
    """Timoshenko shear coefficient of a circular tube, Cowper (1966), J. Appl. Mech. 33,
    Table 1: k = 6 (1 + nu) (1 + m^2)^2 / ((7 + 6 nu) (1 + m^2)^2 + (20 + 12 nu) m^2),
    m = inner / outer diameter; solid shaft (m = 0): 6 (1 + nu) / (7 + 6 nu)."""
    m2 = inner_over_outer**2
    nu = poisson_ratio
    return 6.0 * (1.0 + nu) * (1.0 + m2) ** 2 / (
        (7.0 + 6.0 * nu) * (1.0 + m2) ** 2 + (20.0 + 12.0 * nu) * m2)


def tube_mass_and_inertias(density, outer_diameter, inner_diameter, length):
    """Rigid uniform tube: mass (kg), diametral and polar inertias about its centre (kg m^2).
    m = rho pi (D^2 - d^2) L / 4, I_p = m (D^2 + d^2) / 8, I_d = I_p / 2 + m L^2 / 12."""
    mass = density * math.pi * (outer_diameter**2 - inner_diameter**2) * length / 4.0
    polar = mass * (outer_diameter**2 + inner_diameter**2) / 8.0
    diametral = 0.5 * polar + mass * length**2 / 12.0
    return mass, diametral, polar


TOP_KEYS = ("name", "description", "gravity", "reduction", "materials", "shaft", "discs",
            "added_masses", "unbalances", "sensors", "electromagnets", "ambs", "controllers",
            "linear_bearings", "tdb")


def load_model(path) -> schema.Model:
    """Read, validate and convert the TOML model file at ``path`` (see the module docstring)."""
    path = Path(path)
    file = str(path)
    try:
        raw_bytes = path.read_bytes()
    except OSError as exc:
        raise InputError(file, "<file>", str(path), f"a readable model file ({exc.strerror})") from None
    try:
        data = tomllib.loads(raw_bytes.decode("utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(file, "<syntax>", str(exc), "valid TOML") from None
    return model_from_dict(data, file=file, file_hash=hashlib.sha256(raw_bytes).hexdigest())


def model_from_dict(data: dict, *, file: str | None = None, file_hash: str = "") -> schema.Model:
    """Validate the parsed TOML ``data`` of a model file and build the Model."""
    r = _Reader(file)
    r.keys(data, TOP_KEYS, "")
    name = r.string(data, "name", "").strip() if "name" in data else None
    if not name:
        raise r.error("name", data.get("name", MISSING), "a non-empty model name")
    gravity = r.boolean(data, "gravity", "", True)

    materials = _materials(r, data)
    shaft = _shaft(r, data, materials)

    def inside(value: float, field: str, raw) -> None:
        if not (shaft.start - _POSITION_TOLERANCE <= value <= shaft.end + _POSITION_TOLERANCE):
            raise r.error(field, raw, f"a position on the shaft, between {shaft.start:g} m "
                          f"and {shaft.end:g} m")

    def position(table, path, key="position"):
        value = r.quantity(table, key, "length", path)
        inside(value, f"{path}.{key}", table[key])
        return value

    discs = tuple(_disc(r, name_, t, p, materials, position) for name_, t, p in r.named_tables(data, "discs"))
    added = tuple(_added_mass(r, name_, t, p, materials, position)
                  for name_, t, p in r.named_tables(data, "added_masses"))
    unbalances = []
    for uname, t, p in r.named_tables(data, "unbalances"):
        r.keys(t, ("position", "mass_radius", "phase"), p)
        unbalances.append(schema.Unbalance(
            name=uname, position=position(t, p),
            mass_radius=r.quantity(t, "mass_radius", "mass_radius", p, nonnegative=True),
            phase=r.quantity(t, "phase", "angle", p, default=0.0)))
    sensors = []
    for sname, t, p in r.named_tables(data, "sensors"):
        r.keys(t, ("position",), p)
        sensors.append(schema.Sensor(name=sname, position=position(t, p)))
    controllers = _controllers(r, data)
    electromagnets = {ename: _electromagnet(r, t, p)
                      for ename, t, p in r.named_tables(data, "electromagnets")}
    ambs = tuple(_amb(r, aname, t, p, position, electromagnets, controllers,
                      {s.name for s in sensors}) for aname, t, p in r.named_tables(data, "ambs"))
    bearings = tuple(_linear_bearing(r, bname, t, p, position)
                     for bname, t, p in r.named_tables(data, "linear_bearings"))
    tdb_tables = {tname: MappingProxyType(dict(t)) for tname, t, p in r.named_tables(data, "tdb")}
    _check_tdbs(r, tdb_tables, ambs, inside)
    reduction = _reduction(r, data, shaft)

    used = {line.controller for amb in ambs for line in amb.action_lines}
    for cname in controllers:
        if cname not in used:
            raise r.error(f"controllers.{cname}", cname,
                          "a controller used by an action line (ambs.NAME.action_lines.controller)")

    return schema.Model(
        name=name, file=file, file_hash=file_hash, materials=MappingProxyType(materials),
        shaft=shaft, discs=discs, added_masses=added, unbalances=tuple(unbalances),
        sensors=tuple(sensors), ambs=ambs, controllers=MappingProxyType(controllers),
        linear_bearings=bearings, tdb_tables=MappingProxyType(tdb_tables), reduction=reduction,
        gravity=gravity)


def _check_tdbs(r: _Reader, tables, ambs, inside) -> None:
    """Validate the ``[tdb.NAME]`` tables at load time (codegen.tdb.config, one-line errors
    for every scenario that uses the model, not only the TDB kinds) and check the geometry
    that makes a touchdown bearing a touchdown bearing: it sits on the shaft, and the rotor
    meets it before it meets an electromagnet. The radial travel to contact at the TDB,
    clearance + |misalignment| (m), must be smaller than the smallest nominal air gap g0 of
    the AMBs (eq. 2.17). Comparing at different axial stations ignores the tilt of the
    rotor; a TDB clearance of about half the air gap is the usual design rule, so a
    margin this crude is still a necessary condition."""
    if not tables:
        return
    from onboard.codegen.tdb.config import parse_tdb

    gaps = [(amb.electromagnet.air_gap, amb.name) for amb in ambs]
    for name, table in tables.items():
        config = parse_tdb(name, table, r.file)
        where = f"tdb.{name}"
        inside(config.position, f"{where}.position", table.get("position"))
        if not gaps:
            continue
        gap, amb_name = min(gaps)
        travel = config["clearance"] + math.hypot(config.values.get("misalignment_x", 0.0),
                                                  config.values.get("misalignment_z", 0.0))
        if not travel < gap:
            raise r.error(f"{where}.clearance", table.get("clearance"),
                          f"a clearance (+ misalignment, {travel * 1e6:.4g} um) smaller than "
                          f"the AMB air gap ({amb_name}: {gap * 1e6:.4g} um), so the rotor "
                          "lands on the TDB before it touches a pole")


def _materials(r: _Reader, data: dict) -> dict[str, schema.Material]:
    materials = {}
    for mname, t, p in r.named_tables(data, "materials"):
        r.keys(t, ("density", "young_modulus", "shear_modulus", "poisson_ratio"), p)
        density = r.quantity(t, "density", "density", p, positive=True)
        young = r.quantity(t, "young_modulus", "modulus", p, positive=True)
        if ("shear_modulus" in t) == ("poisson_ratio" in t):
            raise r.error(f"{p}.shear_modulus", t.get("shear_modulus", MISSING),
                          "exactly one of shear_modulus and poisson_ratio")
        if "shear_modulus" in t:
            shear = r.quantity(t, "shear_modulus", "modulus", p, positive=True)
        else:
            nu = r.quantity(t, "poisson_ratio", "dimensionless", p)
            if not -1.0 < nu < 0.5:
                raise r.error(f"{p}.poisson_ratio", t["poisson_ratio"], "a Poisson ratio in (-1, 0.5)")
            shear = young / (2.0 * (1.0 + nu))
        materials[mname] = schema.Material(mname, density, young, shear)
    return materials


def _material_ref(r, t, p, materials, key="material") -> schema.Material:
    mname = r.string(t, key, p)
    if mname not in materials:
        raise r.error(f"{p}.{key}", mname, "the name of a [materials.NAME] table"
                      + (f", one of: {', '.join(materials)}" if materials else " (none defined)"))
    return materials[mname]


def _shaft(r: _Reader, data: dict, materials) -> schema.Shaft:
    t = r.table(data, "shaft", "", required=True)
    r.keys(t, ("start", "sections"), "shaft")
    start = r.quantity(t, "start", "length", "shaft", default=0.0)
    raw_sections = t.get("sections", MISSING)
    if not isinstance(raw_sections, list) or not raw_sections:
        raise r.error("shaft.sections", raw_sections, "a non-empty array of [[shaft.sections]] tables")
    sections = []
    for i, s in enumerate(raw_sections):
        p = f"shaft.sections[{i}]"
        if not isinstance(s, dict):
            raise r.error(p, s, "a table")
        r.keys(s, ("outer_diameter", "inner_diameter", "length", "elements", "material",
                   "shear_coefficient"), p)
        outer = r.quantity(s, "outer_diameter", "length", p, positive=True)
        inner = r.quantity(s, "inner_diameter", "length", p, default=0.0, nonnegative=True)
        if inner >= outer:
            raise r.error(f"{p}.inner_diameter", s["inner_diameter"],
                          f"an inner diameter below the outer diameter {outer:g} m")
        length = r.quantity(s, "length", "length", p, positive=True)
        elements = r.integer(s, "elements", p)
        material = _material_ref(r, s, p, materials)
        if "shear_coefficient" in s:
            shear = r.quantity(s, "shear_coefficient", "dimensionless", p, positive=True)
        else:
            shear = cowper_shear_coefficient(material.poisson_ratio, inner / outer)
        sections.append(schema.ShaftSection(outer, inner, length, elements, material.name, shear))
    return schema.Shaft(tuple(sections), start)


def _disc(r, name, t, p, materials, position) -> schema.Disc:
    r.keys(t, ("position", "mass", "diametral_inertia", "polar_inertia", "outer_diameter",
               "inner_diameter", "thickness", "material"), p)
    y = position(t, p)
    if "mass" in t:
        mass = r.quantity(t, "mass", "mass", p, positive=True)
        diametral = r.quantity(t, "diametral_inertia", "inertia", p, default=0.0, nonnegative=True)
        polar = r.quantity(t, "polar_inertia", "inertia", p, default=0.0, nonnegative=True)
    else:
        outer = r.quantity(t, "outer_diameter", "length", p, positive=True)
        inner = r.quantity(t, "inner_diameter", "length", p, default=0.0, nonnegative=True)
        if inner >= outer:
            raise r.error(f"{p}.inner_diameter", t["inner_diameter"],
                          f"an inner diameter below the outer diameter {outer:g} m")
        thickness = r.quantity(t, "thickness", "length", p, positive=True)
        material = _material_ref(r, t, p, materials)
        mass, diametral, polar = tube_mass_and_inertias(material.density, outer, inner, thickness)
    return schema.Disc(name, y, mass, diametral, polar)


def _added_mass(r, name, t, p, materials, position) -> schema.AddedMass:
    r.keys(t, ("position", "start", "end", "mass", "diametral_inertia", "polar_inertia",
               "outer_diameter", "inner_diameter", "material"), p)
    if "position" in t:
        if "start" in t or "end" in t:
            raise r.error(f"{p}.position", t["position"], "either position or start and end, not both")
        start = end = position(t, p)
    else:
        start = position(t, p, "start")
        end = position(t, p, "end")
        if end < start:
            raise r.error(f"{p}.end", t["end"], f"an end position not before start = {start:g} m")
    if "mass" in t:
        mass = r.quantity(t, "mass", "mass", p, positive=True)
        diametral = r.quantity(t, "diametral_inertia", "inertia", p, default=0.0, nonnegative=True)
        polar = r.quantity(t, "polar_inertia", "inertia", p, default=0.0, nonnegative=True)
    else:
        if end <= start:
            raise r.error(f"{p}.mass", MISSING, "a mass, or a span (start < end) with diameters and material")
        outer = r.quantity(t, "outer_diameter", "length", p, positive=True)
        inner = r.quantity(t, "inner_diameter", "length", p, default=0.0, nonnegative=True)
        if inner >= outer:
            raise r.error(f"{p}.inner_diameter", t["inner_diameter"],
                          f"an inner diameter below the outer diameter {outer:g} m")
        material = _material_ref(r, t, p, materials)
        mass, diametral, polar = tube_mass_and_inertias(material.density, outer, inner, end - start)
    return schema.AddedMass(name, start, end, mass, diametral, polar)


def _electromagnet(r, t, p) -> schema.Electromagnet:
    r.keys(t, ("pole_angle", "pole_area", "turns", "air_gap", "relative_permeability",
               "iron_path_length", "vacuum_permeability"), p)
    pole_angle = r.quantity(t, "pole_angle", "angle", p)
    if not 0.0 <= pole_angle < 0.5 * math.pi:
        raise r.error(f"{p}.pole_angle", t["pole_angle"], "a pole angle in [0, 90) deg")
    return schema.Electromagnet(
        pole_angle=pole_angle,
        pole_area=r.quantity(t, "pole_area", "area", p, positive=True),
        turns=r.integer(t, "turns", p),
        air_gap=r.quantity(t, "air_gap", "length", p, positive=True),
        relative_permeability=r.quantity(t, "relative_permeability", "dimensionless", p, positive=True),
        iron_path_length=r.quantity(t, "iron_path_length", "length", p, nonnegative=True),
        vacuum_permeability=r.quantity(t, "vacuum_permeability", "permeability", p,
                                       default=4e-7 * math.pi, positive=True))


def _amb(r, name, t, p, position, electromagnets, controllers, sensor_names) -> schema.AMB:
    r.keys(t, ("position", "sensor", "electromagnet", "bias_current", "current_limits",
               "amplifier_bandwidth", "force_law", "sampling_delay", "delay_pade_order",
               "weight_current", "action_lines"), p)
    y = position(t, p)
    sensor = r.string(t, "sensor", p)
    if sensor not in sensor_names:
        raise r.error(f"{p}.sensor", sensor, "the name of a [sensors.NAME] table"
                      + (f", one of: {', '.join(sorted(sensor_names))}" if sensor_names else " (none defined)"))
    magnet = t.get("electromagnet", MISSING)
    if isinstance(magnet, str):
        if magnet not in electromagnets:
            raise r.error(f"{p}.electromagnet", magnet, "the name of an [electromagnets.NAME] table"
                          " or an inline table")
        electromagnet = electromagnets[magnet]
    elif isinstance(magnet, dict):
        electromagnet = _electromagnet(r, magnet, f"{p}.electromagnet")
    else:
        raise r.error(f"{p}.electromagnet", magnet, "an electromagnet name or table")
    bias = r.quantity(t, "bias_current", "current", p, positive=True)
    limits = t.get("current_limits", MISSING)
    if not isinstance(limits, list) or len(limits) != 2:
        raise r.error(f"{p}.current_limits", limits, "[min, max] coil currents, e.g. ['0 A', '3 A']")
    low = to_si(limits[0], "current", file=r.file, field=f"{p}.current_limits[0]")
    high = to_si(limits[1], "current", file=r.file, field=f"{p}.current_limits[1]")
    if not low <= bias < high or low >= high:
        raise r.error(f"{p}.current_limits", limits,
                      f"min <= bias current ({bias:g} A) < max")
    bandwidth = r.quantity(t, "amplifier_bandwidth", "frequency", p, positive=True)
    law = r.string(t, "force_law", p, choices=schema.FORCE_LAWS)
    delay = r.quantity(t, "sampling_delay", "time", p, default=0.0, nonnegative=True)
    order = r.integer(t, "delay_pade_order", p, default=2 if delay > 0 else 0, minimum=0)
    if delay > 0 and order == 0:
        raise r.error(f"{p}.delay_pade_order", 0, "an order >= 1 when sampling_delay > 0")
    weight = r.quantity(t, "weight_current", "current", p, default=0.0)
    raw_lines = t.get("action_lines", MISSING)
    if not isinstance(raw_lines, list) or not raw_lines:
        raise r.error(f"{p}.action_lines", raw_lines, "a non-empty array of [[ambs.NAME.action_lines]]")
    lines = []
    for i, line in enumerate(raw_lines):
        lp = f"{p}.action_lines[{i}]"
        if not isinstance(line, dict):
            raise r.error(lp, line, "a table")
        r.keys(line, ("name", "angle", "controller"), lp)
        controller = r.string(line, "controller", lp)
        if controller not in controllers:
            raise r.error(f"{lp}.controller", controller, "the name of a [controllers.NAME] table"
                          + (f", one of: {', '.join(controllers)}" if controllers else " (none defined)"))
        lines.append(schema.ActionLine(
            name=r.string(line, "name", lp, default=f"{name}_{i}"),
            angle=r.quantity(line, "angle", "angle", lp), controller=controller))
    return schema.AMB(name=name, position=y, sensor=sensor, action_lines=tuple(lines),
                      electromagnet=electromagnet, force_law=law, bias_current=bias,
                      current_min=low, current_max=high, amplifier_bandwidth=bandwidth,
                      sampling_delay=delay, delay_pade_order=order, weight_current=weight)


_FILTER_FIELDS = {
    "low_pass": ("order", "frequency", "damping_ratio"),
    "first_order_lag": ("zero_frequency", "pole_frequency"),
    "lead_lag": ("zero_frequency", "pole_frequency", "zero_damping", "pole_damping"),
    "notch": ("frequency", "damping_ratio", "depth_damping"),
    "transfer_function": ("numerator", "denominator"),
}


def _filter(r, t, p) -> schema.Filter:
    kind = r.string(t, "kind", p, choices=schema.FILTER_KINDS)
    r.keys(t, ("kind",) + _FILTER_FIELDS[kind], p)
    if kind == "low_pass":
        order = r.integer(t, "order", p, default=1)
        if order not in (1, 2):
            raise r.error(f"{p}.order", order, "1 or 2")
        return schema.Filter(kind, order=order,
                             frequency=r.quantity(t, "frequency", "frequency", p, positive=True),
                             damping_ratio=r.quantity(t, "damping_ratio", "dimensionless", p,
                                                      default=(math.sqrt(0.5) if order == 2 else 0.0),
                                                      positive=order == 2))
    if kind == "first_order_lag":
        return schema.Filter(kind, zero_frequency=r.quantity(t, "zero_frequency", "frequency", p, positive=True),
                             pole_frequency=r.quantity(t, "pole_frequency", "frequency", p, positive=True))
    if kind == "lead_lag":
        return schema.Filter(kind, zero_frequency=r.quantity(t, "zero_frequency", "frequency", p, positive=True),
                             pole_frequency=r.quantity(t, "pole_frequency", "frequency", p, positive=True),
                             zero_damping=r.quantity(t, "zero_damping", "dimensionless", p, positive=True),
                             pole_damping=r.quantity(t, "pole_damping", "dimensionless", p, positive=True))
    if kind == "notch":
        return schema.Filter(kind, frequency=r.quantity(t, "frequency", "frequency", p, positive=True),
                             damping_ratio=r.quantity(t, "damping_ratio", "dimensionless", p, positive=True),
                             depth_damping=r.quantity(t, "depth_damping", "dimensionless", p,
                                                      default=0.0, nonnegative=True))
    coefficients = {}
    for key in ("numerator", "denominator"):
        value = t.get(key, MISSING)
        if (not isinstance(value, list) or not value
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                           for v in value)):
            raise r.error(f"{p}.{key}", value, "a non-empty array of finite numbers (descending powers of s)")
        coefficients[key] = tuple(float(v) for v in value)
    den = coefficients["denominator"]
    if den[0] == 0.0 or len(coefficients["numerator"]) > len(den):
        raise r.error(f"{p}.denominator", list(den),
                      "a proper transfer function: leading coefficient non-zero, degree >= numerator's")
    return schema.Filter(kind, numerator=coefficients["numerator"], denominator=den)


def _controllers(r, data) -> dict[str, schema.Controller]:
    out = {}
    for cname, t, p in r.named_tables(data, "controllers"):
        r.keys(t, ("proportional_gain", "integral_gain", "derivative_gain",
                   "derivative_filter_frequency", "filters", "base_acceleration_gain"), p)
        raw_filters = t.get("filters", [])
        if not isinstance(raw_filters, list):
            raise r.error(f"{p}.filters", raw_filters, "an array of [[controllers.NAME.filters]] tables")
        filters = []
        for i, f in enumerate(raw_filters):
            fp = f"{p}.filters[{i}]"
            if not isinstance(f, dict):
                raise r.error(fp, f, "a table")
            filters.append(_filter(r, f, fp))
        out[cname] = schema.Controller(
            name=cname,
            proportional_gain=r.quantity(t, "proportional_gain", "proportional_gain", p),
            integral_gain=r.quantity(t, "integral_gain", "integral_gain", p, default=0.0),
            derivative_gain=r.quantity(t, "derivative_gain", "derivative_gain", p, default=0.0),
            derivative_filter_frequency=r.quantity(t, "derivative_filter_frequency", "frequency", p,
                                                   positive=True),
            filters=tuple(filters),
            base_acceleration_gain=r.quantity(t, "base_acceleration_gain", "feedforward_gain", p,
                                              default=0.0),
            base_acceleration_feedforward="base_acceleration_gain" in t)
    return out


def _linear_bearing(r, name, t, p, position) -> schema.LinearBearing:
    r.keys(t, ("position", "stiffness", "stiffness_x", "stiffness_z", "damping", "damping_x",
               "damping_z"), p)
    y = position(t, p)
    values = {}
    for quantity, kind in (("stiffness", "stiffness"), ("damping", "damping")):
        if quantity in t:
            if f"{quantity}_x" in t or f"{quantity}_z" in t:
                raise r.error(f"{p}.{quantity}", t[quantity],
                              f"either {quantity} or {quantity}_x and {quantity}_z, not both")
            value = r.quantity(t, quantity, kind, p, nonnegative=True)
            values[f"{quantity}_x"] = values[f"{quantity}_z"] = value
        else:
            default = None if quantity == "stiffness" else 0.0
            for axis in ("x", "z"):
                values[f"{quantity}_{axis}"] = r.quantity(t, f"{quantity}_{axis}", kind, p,
                                                          default=default, nonnegative=True)
    return schema.LinearBearing(name=name, position=y, **values)


def _reduction(r, data, shaft) -> schema.ModalReduction | None:
    if "reduction" not in data:
        return None
    t = r.table(data, "reduction", "")
    r.keys(t, ("modes", "damping_ratio"), "reduction")
    dofs = 4 * (shaft.element_count + 1)
    modes = r.integer(t, "modes", "reduction")
    if modes > dofs:
        raise r.error("reduction.modes", modes, f"at most the {dofs} DOFs of the mesh")
    damping = r.quantity(t, "damping_ratio", "dimensionless", "reduction", default=0.0, nonnegative=True)
    if damping >= 1.0:
        raise r.error("reduction.damping_ratio", t["damping_ratio"], "a modal damping ratio in [0, 1)")
    return schema.ModalReduction(modes, damping)
