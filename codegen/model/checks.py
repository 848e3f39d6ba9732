"""Physical checks of a model file that no single field's declaration can make (issue 17
item 7): they compare fields of different tables. Each failure is the one-line
``InputError(file, field, value, expected)`` naming the field to change.

- the shaft's element count against the ``shaft_elements`` cap (:mod:`codegen.limits`);
- action-line names are unique over the whole model: they name the outputs (currents,
  forces) and the p entries of every line, so two lines called ``DE_45`` on two AMBs gave
  the outputs ``[DE_45, DE_135, DE_45, NDE_135]``, and twice in one AMB the assembly failed
  with a bare "singular values..." message;
- a TDB's inner race (bore) radius R_ir (codegen/tdb/config.py ``inner_race_radius``,
  default ``rotor_radius + clearance``) must be larger than the shaft's outer radius at the
  TDB's position: the ring sits around the steel. The radius at a position is that of the
  section holding it, the larger of the two at a section boundary (a shoulder). A sleeve
  makes the rotor larger than the shaft there, never smaller, so this is a necessary
  condition.
"""

from __future__ import annotations

from onboard.errors import InputError

from ..limits import check_count

#: two axial positions closer than this (m) are the same station (a section boundary)
_BOUNDARY_TOLERANCE = 1e-9


def check_parts(file, shaft, ambs, tdb_tables) -> None:
    """The checks of the module docstring on the parts read by codegen/model/load.py."""
    check_count("shaft_elements", shaft.element_count, file=file,
                field="shaft.sections.elements", shown=f"{shaft.element_count} in all")
    check_action_line_names(file, ambs)
    if tdb_tables:
        check_tdb_radii(file, shaft, tdb_tables)


def check_action_line_names(file, ambs) -> None:
    """Every action line's name once in the model (module docstring)."""
    seen: dict[str, str] = {}
    for amb in ambs:
        for index, line in enumerate(amb.action_lines):
            where = f"ambs.{amb.name}.action_lines[{index}].name"
            if line.name in seen:
                raise InputError(file, where, line.name,
                                 f"a name no other action line has (also {seen[line.name]}): "
                                 "it names the line's outputs and parameters")
            seen[line.name] = where


def shaft_outer_radius(shaft, position: float) -> float:
    """Outer radius (m) of the shaft at the axial ``position`` (m): that of the section
    holding it, the larger one at a boundary between two sections."""
    radius = 0.0
    start = shaft.start
    for section in shaft.sections:
        end = start + section.length
        if start - _BOUNDARY_TOLERANCE <= position <= end + _BOUNDARY_TOLERANCE:
            radius = max(radius, section.outer_diameter / 2.0)
        start = end
    return radius


def check_tdb_radii(file, shaft, tdb_tables) -> None:
    """Each TDB's inner race radius larger than the shaft's outer radius at the TDB
    (module docstring)."""
    from onboard.codegen.tdb.config import parse_tdb

    for name, table in tdb_tables.items():
        config = parse_tdb(name, table, file)
        race = config["inner_race_radius"]
        steel = shaft_outer_radius(shaft, config.position)
        if not race > steel:
            field = "inner_race_radius" if "inner_race_radius" in table else "rotor_radius"
            raise InputError(file, f"tdb.{name}.{field}", table.get(field),
                             f"an inner race radius ({race * 1e3:.6g} mm) larger than the "
                             f"shaft's outer radius at the TDB ({steel * 1e3:.6g} mm at "
                             f"y = {config.position * 1e3:.6g} mm): the ring sits around the shaft")
