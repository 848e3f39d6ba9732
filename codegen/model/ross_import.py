"""A rotor saved by ROSS's ``Rotor.save`` (ROSS 2.x and 3.x, .toml or .json) -> the text of an
onboard model file (see :mod:`codegen.model.load` for that layout).

ROSS (Rotordynamic Open Source Software, petrobras/ross) writes one table per element,
named ``<Class>_<tag>``, with the element's constructor arguments, next to ``ross_version``
and a ``[parameters]`` table. Both majors use the same element tables; 3.x adds the rotor's
proportional damping (``parameters.default_damping_ratio``, ``alpha``, ``beta``) and the
bearings' ``interpolation`` key. ROSS is not needed to read them.

Axes
----
ROSS's shaft axis is z, its lateral axes x and y (gravity along -y in its static analysis);
onboard's spin axis is y, lateral x (horizontal) and z (vertical, up). So ROSS z -> onboard y
(the axial positions: node positions from 0 at ROSS's node 0), ROSS x -> onboard x and
ROSS y -> onboard z: ``kxx, cxx -> stiffness_x, damping_x`` and ``kyy, cyy -> stiffness_z,
damping_z``. ROSS's axial and torsional DOFs (z, theta) have no counterpart: without axial
force or torque they decouple from the lateral motion, so the axial coefficients ``kzz,
czz`` of a bearing are dropped (and said so in the output).

Mapping
-------
- ``ShaftElement`` (node n to n + 1, length L, diameters idl/odl on the left and idr/odr on
  the right, ``material``): consecutive cylindrical elements with the same length, diameters,
  material and shear coefficient become one ``[[shaft.sections]]`` of that many elements, so
  the onboard mesh has ROSS's nodes. Both use the Timoshenko beam with ROSS's shear
  coefficient written out as ``shear_coefficient``: Cowper (1966)
  k = 6 (1 + nu) (1 + r^2)^2 / ((1 + r^2)^2 (7 + 6 nu) + r^2 (20 + 12 nu)), or Hutchinson
  (2001) k = 6 (1 + nu) (1 + r^2)^2 / ((1 + r^2)^2 (7 + 12 nu + 4 nu^2)
  + 4 r^2 (5 + 6 nu + 2 nu^2)) when ``shear_method_calc = "hutchinson"``, with r the ratio of
  the mean inner to the mean outer diameter and nu = E / (2 G) - 1.
  A tapered element (idl != idr or odl != odr) is an approximation here: onboard's sections
  are cylindrical, so it is cut into ``taper_pieces`` equal cylindrical sections whose
  diameters are the linear taper's at each piece's mid-length (docs/ross_import.md gives the
  measured frequency effect).
- ``[...].material`` (name, rho, E, G_s) -> ``[materials.NAME]`` (density, young_modulus,
  shear_modulus).
- ``DiskElement`` (n, m, Id, Ip) -> ``[discs.NAME]`` at node n (mass, diametral_inertia,
  polar_inertia).
- ``BearingElement`` (n, kxx, kyy, cxx, cyy) -> ``[linear_bearings.NAME]`` at node n.

Refused, each with one line ``InputError(file, field, value, expected)`` naming the element:
speed-dependent bearing coefficients (onboard's linear bearings have no coefficient tables),
cross-coupled or added-mass bearing coefficients (the model file takes direct terms only),
bearings linked to a support node (``n_link``) and ``PointMass`` (in ROSS a point mass is a
node of its own off the shaft, reached through such a link; onboard's bearings connect the
rotor to the base), shaft elements without shear, rotary inertia or gyroscopic terms, with
axial force, torque or proportional damping, elements in parallel on one node pair, the
rotor's proportional damping, other element classes and other ROSS majors.
"""

from __future__ import annotations

import json
import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

from onboard.errors import InputError

MAJORS = (2, 3)
TAPER_PIECES = 8  # cylindrical sections per tapered ROSS element
_CROSS = ("kxy", "kyx", "cxy", "cyx", "mxx", "myy", "mxy", "myx")
_DIRECT = (("kxx", "stiffness_x", "N/m"), ("kyy", "stiffness_z", "N/m"),
           ("cxx", "damping_x", "N s/m"), ("cyy", "damping_z", "N s/m"))
_AXIAL = ("kzz", "czz", "mzz")


@dataclass(frozen=True)
class _Piece:
    """One cylindrical onboard element: length (m), diameters (m), material, shear
    coefficient, the ROSS element it comes from (table name and number n) and, for a piece
    of a tapered element, which piece ("3/8"; empty for a cylindrical element)."""

    length: float
    outer: float
    inner: float
    material: str
    shear: float
    origin: str
    n: int
    piece: str = ""


def read_ross_file(path) -> dict:
    """The parsed tables of a ROSS rotor file (.json by its suffix, else TOML)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(str(path), "<file>", str(path),
                         f"a readable ROSS rotor file ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise InputError(str(path), "<file>", str(path), "a UTF-8 text file") from None
    try:
        return json.loads(text) if path.suffix.lower() == ".json" else tomllib.loads(text)
    except (ValueError, tomllib.TOMLDecodeError) as exc:
        raise InputError(str(path), "<syntax>", str(exc),
                         "a file written by ROSS's Rotor.save (TOML or JSON)") from None


def import_ross(path, out=None, *, name: str | None = None,
                taper_pieces: int = TAPER_PIECES) -> str:
    """Read the ROSS rotor file at ``path`` and return the onboard model file text; write it
    to ``out`` too when given. The text is checked by loading it (codegen.model.load)."""
    from onboard.codegen.model.load import model_from_dict

    path = Path(path)
    text = ross_to_model_text(read_ross_file(path), file=str(path), source=path.name,
                              name=name or _key(path.stem), taper_pieces=taper_pieces)
    model_from_dict(tomllib.loads(text), file=str(out or path))
    if out is not None:
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        Path(out).write_text(text, encoding="utf-8")
    return text


def ross_to_model_text(data: dict, *, file=None, source: str = "<ross>",
                       name: str = "ross_rotor", taper_pieces: int = TAPER_PIECES) -> str:
    """Onboard model file text of the parsed ROSS rotor ``data`` (see the module docstring);
    ``file`` names the input in errors, ``source`` in the output's comments."""
    version = _version(data, file)
    _check_rotor_parameters(data, file)
    groups = _classify(data, file)
    if groups["PointMass"]:
        key, table = groups["PointMass"][0]
        raise InputError(file, f"{key}.n", table.get("n"),
                         "no PointMass: in ROSS it is a support node off the shaft (reached "
                         "through a bearing's n_link), onboard's bearings connect rotor and base")
    if not groups["ShaftElement"]:
        raise InputError(file, "ShaftElement_*", "<missing>", "at least one ShaftElement table")
    if isinstance(taper_pieces, bool) or not isinstance(taper_pieces, int) or taper_pieces < 1:
        raise InputError(file, "taper_pieces", taper_pieces, "an integer >= 1")
    materials, pieces, nodes = _shaft(groups["ShaftElement"], file, taper_pieces)
    discs = [_disc(key, table, nodes, file) for key, table in groups["DiskElement"]]
    bearings = [_bearing(key, table, nodes, file) for key, table in groups["BearingElement"]]
    lines = [f"# Imported from {source}, saved by ROSS {version} (Rotor.save), by onboard "
             "import-ross.",
             "# Axes: ROSS's shaft axis z is onboard's y (positions from ROSS's node 0);",
             "# ROSS x -> onboard x (horizontal), ROSS y -> onboard z (vertical).",
             f"name = {_string(name)}",
             "gravity = true  # along -z, ROSS's -y", ""]
    lines += _materials_text(materials)
    lines += _shaft_text(pieces)
    for disc in _unique_names(discs, file, "DiskElement"):
        lines += disc
    for bearing in _unique_names(bearings, file, "BearingElement"):
        lines += bearing
    return "\n".join(lines).rstrip() + "\n"


def _version(data: dict, file) -> str:
    version = data.get("ross_version", "<missing>")
    try:
        major = int(str(version).split(".")[0])
    except ValueError:
        major = None
    if major not in MAJORS:
        raise InputError(file, "ross_version", version,
                         "a file saved by ROSS 2.x or 3.x (Rotor.save)")
    return str(version)


def _check_rotor_parameters(data: dict, file) -> None:
    """ROSS 3.x's rotor damping C = alpha M + beta K (+ a default modal damping ratio) has no
    model-file counterpart: refuse it unless zero."""
    parameters = data.get("parameters", {})
    if not isinstance(parameters, dict):
        raise InputError(file, "parameters", parameters, "a table")
    for key in ("default_damping_ratio", "alpha", "beta"):
        value = parameters.get(key, 0.0)
        if value not in (0, None):
            raise InputError(file, f"parameters.{key}", value,
                             "0: onboard model files have no proportional rotor damping")


def _classify(data: dict, file) -> dict[str, list[tuple[str, dict]]]:
    """Element tables by class (the text of the table name before the first '_')."""
    groups = {kind: [] for kind in ("ShaftElement", "DiskElement", "BearingElement", "PointMass")}
    for key, table in data.items():
        if key in ("ross_version", "parameters") or key.startswith("_"):
            continue
        kind = key.split("_")[0]
        if kind not in groups or not isinstance(table, dict):
            raise InputError(file, key, kind, "a ShaftElement, DiskElement, BearingElement or "
                             "PointMass table (other ROSS elements are not imported)")
        groups[kind].append((key, table))
    return groups


def _number(table: dict, key: str, where: str, file, *, minimum: float | None = 0.0,
            positive: bool = False, default=None) -> float:
    value = table.get(key, default)
    if (isinstance(value, bool) or not isinstance(value, (int, float))
            or not math.isfinite(value) or (positive and value <= 0.0)
            or (minimum is not None and value < minimum)):
        words = ("a positive number" if positive else
                 "a number" if minimum is None else f"a number >= {minimum:g}")
        raise InputError(file, f"{where}.{key}", "<missing>" if value is None else value,
                         words + " (SI)")
    return float(value)


def _node(table: dict, where: str, nodes, file) -> int:
    n = table.get("n")
    if isinstance(n, bool) or not isinstance(n, int) or not 0 <= n < len(nodes):
        raise InputError(file, f"{where}.n", "<missing>" if n is None else n,
                         f"a shaft node number, 0 to {len(nodes) - 1}")
    return n


def _shear_coefficient(method: str, ratio: float, nu: float, where: str, file) -> float:
    """ROSS's shear coefficient for inner/outer diameter ratio ``ratio`` (module docstring)."""
    r2 = ratio * ratio
    r12 = (1.0 + r2) ** 2
    if method == "cowper":
        return 6.0 * r12 * (1.0 + nu) / (r12 * (7.0 + 6.0 * nu) + r2 * (20.0 + 12.0 * nu))
    if method == "hutchinson":
        return 6.0 * r12 * (1.0 + nu) / (r12 * (7.0 + 12.0 * nu + 4.0 * nu**2)
                                         + 4.0 * r2 * (5.0 + 6.0 * nu + 2.0 * nu**2))
    raise InputError(file, f"{where}.shear_method_calc", method, "'cowper' or 'hutchinson'")


def _material(table: dict, where: str, file) -> tuple[str, float, float, float]:
    """(name, density kg/m^3, E Pa, G Pa) of a shaft element's material table."""
    material = table.get("material")
    where = f"{where}.material"
    if not isinstance(material, dict):
        raise InputError(file, where, material, "a material table (name, rho, E, G_s)")
    name = material.get("name")
    if not isinstance(name, str) or not name.strip():
        raise InputError(file, f"{where}.name", name, "a material name")
    rho = _number(material, "rho", where, file, positive=True)
    young = _number(material, "E", where, file, positive=True)
    if "G_s" in material:
        shear = _number(material, "G_s", where, file, positive=True)
    else:
        nu = _number(material, "Poisson", where, file, minimum=None)
        shear = young / (2.0 * (1.0 + nu))
    return name, rho, young, shear


def _check_flags(table: dict, where: str, file) -> None:
    """Refuse the ROSS shaft options onboard's element does not have."""
    for key in ("shear_effects", "rotary_inertia", "gyroscopic"):
        if table.get(key, True) is not True:
            raise InputError(file, f"{where}.{key}", table[key],
                             "true: onboard's shaft element always has shear, rotary inertia "
                             "and gyroscopic terms")
    for key in ("axial_force", "torque", "alpha", "beta"):
        value = table.get(key, 0)
        if value != 0:
            raise InputError(file, f"{where}.{key}", value,
                             "0: onboard's shaft element has no axial preload, torque or "
                             "proportional damping")


def _shaft_element(key: str, table: dict, file, taper_pieces: int):
    """(material, pieces) of one ROSS ShaftElement table."""
    _check_flags(table, key, file)
    length = _number(table, "L", key, file, positive=True)
    odl = _number(table, "odl", key, file, positive=True)
    idl = _number(table, "idl", key, file)
    odr = _number(table, "odr", key, file, positive=True, default=odl)
    idr = _number(table, "idr", key, file, default=idl)
    for inner, outer, side in ((idl, odl, "idl"), (idr, odr, "idr")):
        if inner >= outer:
            raise InputError(file, f"{key}.{side}", inner,
                             f"an inner diameter below the outer diameter {outer!r} m")
    material = _material(table, key, file)
    nu = material[2] / (2.0 * material[3]) - 1.0
    method = table.get("shear_method_calc", "cowper")
    tapered = odl != odr or idl != idr
    count = taper_pieces if tapered else 1
    pieces = []
    for j in range(count):
        t = (j + 0.5) / count
        outer, inner = odl + t * (odr - odl), idl + t * (idr - idl)
        ratio = inner / outer if tapered else 0.5 * (idl + idr) / (0.5 * (odl + odr))
        pieces.append(_Piece(length / count, outer, inner, material[0],
                             _shear_coefficient(method, ratio, nu, key, file), key,
                             table["n"], f"{j + 1}/{count}" if tapered else ""))
    return material, pieces


def _shaft(elements, file, taper_pieces: int):
    """Materials {name: (rho, E, G)}, cylindrical pieces in axial order and the ROSS node
    positions (m, from 0) of the shaft elements."""
    by_node = {}
    for key, table in elements:
        n = table.get("n")
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise InputError(file, f"{key}.n", "<missing>" if n is None else n,
                             "an element number >= 0")
        if n in by_node:
            raise InputError(file, f"{key}.n", n, f"one shaft element per node pair "
                             f"({by_node[n][0]} is on nodes {n}, {n + 1} too)")
        by_node[n] = (key, table)
    if sorted(by_node) != list(range(len(by_node))):
        missing = min(set(range(len(by_node) + 1)) - set(by_node))
        raise InputError(file, "ShaftElement_*.n", sorted(by_node),
                         f"consecutive element numbers from 0 (none on nodes {missing}, "
                         f"{missing + 1})")
    materials, pieces, nodes = {}, [], [0.0]
    for n in range(len(by_node)):
        key, table = by_node[n]
        (mname, *properties), element_pieces = _shaft_element(key, table, file, taper_pieces)
        if materials.setdefault(mname, tuple(properties)) != tuple(properties):
            raise InputError(file, f"{key}.material.name", mname,
                             "one set of properties per material name")
        pieces += element_pieces
        nodes.append(nodes[-1] + sum(p.length for p in element_pieces))
    return materials, pieces, nodes


def _disc(key: str, table: dict, nodes, file) -> tuple[str, list[str]]:
    n = _node(table, key, nodes, file)
    values = [_number(table, k, key, file, positive=(k == "m")) for k in ("m", "Id", "Ip")]
    return _name(table, key), [
        f"[discs.{{name}}]  # {key} at ROSS node {n}",
        f"position = {_quantity(nodes[n], 'm')}",
        f"mass = {_quantity(values[0], 'kg')}",
        f"diametral_inertia = {_quantity(values[1], 'kg m^2')}  # Id",
        f"polar_inertia = {_quantity(values[2], 'kg m^2')}  # Ip", ""]


def _coefficient(table: dict, coefficient: str, where: str, file) -> float:
    """The one value of a bearing coefficient (a number, or a table over ``frequency`` whose
    entries are all equal)."""
    value = table.get(coefficient, 0.0)
    values = value if isinstance(value, list) else [value]
    if not values or any(isinstance(v, bool) or not isinstance(v, (int, float))
                         or not math.isfinite(v) for v in values):
        raise InputError(file, f"{where}.{coefficient}", value, "a number or an array of numbers")
    if any(v != values[0] for v in values):
        raise InputError(file, f"{where}.{coefficient}", value,
                         "a coefficient independent of speed (onboard's linear bearings have "
                         "no speed-dependent tables)")
    return float(values[0])


def _bearing(key: str, table: dict, nodes, file) -> tuple[str, list[str]]:
    n = _node(table, key, nodes, file)
    if table.get("n_link") is not None:
        raise InputError(file, f"{key}.n_link", table["n_link"],
                         "no n_link: onboard's linear bearings connect the rotor to the base")
    for coefficient in _CROSS:
        if _coefficient(table, coefficient, key, file) != 0.0:
            raise InputError(file, f"{key}.{coefficient}", table[coefficient],
                             "0: the model file takes direct stiffness and damping only "
                             "(kxx, kyy, cxx, cyy)")
    lines = [f"[linear_bearings.{{name}}]  # {key} at ROSS node {n}",
             f"position = {_quantity(nodes[n], 'm')}"]
    for ross_key, onboard_key, unit in _DIRECT:
        value = _coefficient(table, ross_key, key, file)
        if value < 0.0:
            raise InputError(file, f"{key}.{ross_key}", table[ross_key],
                             "a non-negative direct coefficient")
        lines.append(f"{onboard_key} = {_quantity(value, unit)}  # {ross_key}")
    axial = {k: _coefficient(table, k, key, file) for k in _AXIAL}
    if any(axial.values()):
        lines.append("# axial " + ", ".join(f"{k} = {v!r}" for k, v in axial.items())
                     + " not imported: onboard has no axial DOF")
    return _name(table, key), lines + [""]


def _materials_text(materials: dict) -> list[str]:
    lines = []
    for mname, (rho, young, shear) in materials.items():
        lines += [f"[materials.{_key(mname)}]  # ROSS material {mname!r}",
                  f"density = {_quantity(rho, 'kg/m^3')}",
                  f"young_modulus = {_quantity(young, 'Pa')}",
                  f"shear_modulus = {_quantity(shear, 'Pa')}  # G_s", ""]
    return lines


def _shaft_text(pieces) -> list[str]:
    """[[shaft.sections]]: runs of equal consecutive pieces, with the elements they came from."""
    lines = ["[shaft]", "start = \"0 m\"  # ROSS node 0",
             "element = \"timoshenko\"  # ROSS's shaft element (Nelson 1980): shear in every matrix", ""]
    runs = []
    for piece in pieces:
        same = (piece.length, piece.outer, piece.inner, piece.material, piece.shear)
        if runs and not piece.piece and not runs[-1][0].piece and runs[-1][1] == same:
            runs[-1][2].append(piece)
        else:
            runs.append((piece, same, [piece]))
    for first, _, run in runs:
        what = (f"cylindrical piece {first.piece} (mid-length diameters) of tapered "
                f"{first.origin}" if first.piece else
                f"ROSS ShaftElement n = {first.n}" + (f" to {run[-1].n}" if len(run) > 1 else "")
                + f" (nodes {first.n} to {run[-1].n + 1})")
        lines += [f"[[shaft.sections]]  # {what}",
                  f"outer_diameter = {_quantity(first.outer, 'm')}",
                  f"inner_diameter = {_quantity(first.inner, 'm')}",
                  f"length = {_quantity(first.length * len(run), 'm')}",
                  f"elements = {len(run)}",
                  f"material = {_string(_key(first.material))}",
                  f"shear_coefficient = {first.shear!r}  # ROSS's formula", ""]
    return lines


def _name(table: dict, key: str) -> str:
    tag = table.get("tag")
    return _key(tag if isinstance(tag, str) and tag.strip() else key.partition("_")[2] or key)


def _unique_names(items, file, kind: str):
    """Fill each item's table name, refusing two ROSS elements that map to one name."""
    seen = set()
    for name, lines in items:
        if name in seen:
            raise InputError(file, f"{kind}_*.tag", name, "distinct element tags")
        seen.add(name)
        yield [lines[0].replace("{name}", name)] + lines[1:]


def _key(text: str) -> str:
    """A bare TOML key from a ROSS name: other characters than letters, digits, '_' and '-'
    become '_'."""
    return re.sub(r"[^A-Za-z0-9_-]", "_", str(text).strip()) or "_"


def _string(text: str) -> str:
    return json.dumps(str(text))


def _quantity(value: float, unit: str) -> str:
    return f"\"{value!r} {unit}\""
