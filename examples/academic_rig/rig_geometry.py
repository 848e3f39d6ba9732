"""Parametrised geometry of the academic rig rotor (seed 4.1.1), shared by the scripts.

Everything the seed gives is fixed here; the few quantities it does not give are the
arguments of :func:`build`, fitted by ``reconstruct_geometry.py``. Units: SI (m, kg).

Layout, DE extremity at y = 0, NDE extremity at y = 0.645 m (seed: length 645 mm)::

    | DE end (150.5 mm)              | central part 25 mm x 344 mm   | NDE end (150.5 mm)            |
    | journal | 50 mm | stack | 50 mm |        disc                   | 50 mm | stack | 50 mm | journal|

Assumptions (reasons in docs/academic_rig_reconstruction.md):
- steel: E = 210 GPa, nu = 0.3, rho = 7850 kg/m^3 ("standard steel"; not in the seed);
- the two ends are identical (identical AMBs and TDBs, seed 4.1.2) and share the remaining
  length equally: (645 - 344) / 2 = 150.5 mm each; the central part carries the disc;
- TDB journal: the TDB (d_m 45.5 mm, D 4.7 mm, width 10 mm, Table 4.4) is taken as a
  35 mm bore bearing (inner raceway 45.5 - 4.7 = 40.8 mm leaves a 2.9 mm inner ring, the
  section of the 10 mm wide 619/35 series); the journal diameter is the bore minus twice the
  100 um nominal radial clearance: 34.8 mm. The journal runs from the extremity over
  ``journal_length`` and the TDB is centred on it;
- the 50 mm "main diameter" parts have an axial bore (the three parts are bolted together:
  a bore for the tie bolt/spigot) of diameter ``end_bore``;
- AMB rotor lamination stacks: under each stack only a core of ``lamination_core_diameter``
  is elastic; the laminated ring from the core to 50 mm is an added mass without stiffness
  (insulated sheets carry no bending moment), in the model file an ``added_masses`` item;
- the disc (120 mm x 25 mm, 25 mm bore) is a rigid disc on the 25 mm shaft; its centre is at
  ``disc_fraction`` of a bearing span from the DE bearing. The seed says "two-thirds of the
  bearing span from the DE side"; the rotor has two bearing pairs (AMBs and TDBs) and the
  reconstruction uses the TDB span (see the document for the comparison of both readings).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# --- what the seed gives (4.1.1, Tables 4.1 to 4.4) --------------------------------------
ROTOR_LENGTH = 0.645            # m
CENTRAL_DIAMETER = 0.025        # m
CENTRAL_LENGTH = 0.344          # m
DISC_DIAMETER = 0.120           # m
DISC_THICKNESS = 0.025          # m
DISC_BORE = CENTRAL_DIAMETER    # m, the central shaft runs through the disc
END_MAIN_DIAMETER = 0.050       # m
END_LENGTH = (ROTOR_LENGTH - CENTRAL_LENGTH) / 2.0   # 0.1505 m, assumption: equal ends
ELEMENT_COUNT = 41              # seed 4.1.1
TARGET_MASS = 6.5               # kg
TDB_WIDTH = 0.010               # m, seed 4.1.3
TDB_BORE = 0.035                # m, assumption (module docstring)
TDB_NOMINAL_CLEARANCE = 100e-6  # m, seed 4.1.3
JOURNAL_DIAMETER = TDB_BORE - 2.0 * TDB_NOMINAL_CLEARANCE   # 34.8 mm
TDB_MARGIN = 0.002              # m, journal left free on each side of the 10 mm TDB (assumption)
#: DE coupling hub (assumption: half of a flexible jaw/elastomer coupling for the 500 W motor
#: of seed 4.1.1 on the rotor's DE end): steel, 56 mm outside, 16 mm bore (the tie bolt),
#: its length follows from the mass; it overhangs the DE extremity (centre at -length/2)
HUB_OUTER_DIAMETER = 0.056      # m
HUB_BORE = 0.016                # m
HUB_MASS_BOUNDS = (0.1, 0.6)    # kg, brief of issue 5: a 500 W coupling half on a <= 50 mm end

# --- material: "standard steel" (assumption, not in the seed) ------------------------------
DENSITY = 7850.0                # kg/m^3
YOUNG_MODULUS = 2.1e11          # Pa
POISSON = 0.3
SHEAR_MODULUS = YOUNG_MODULUS / (2.0 * (1.0 + POISSON))

# Table 4.1 (Hz): mode -> (0 rpm, 15 000 rpm backward, 15 000 rpm forward)
TABLE_4_1 = {
    "rigid 1": (75.0, 75.0, 75.0),
    "rigid 2": (92.0, 89.0, 94.0),
    "bending 1": (203.0, 194.0, 213.0),
    "bending 2": (581.0, 563.0, 598.0),
    "bending 3": (1142.0, 1036.0, 1260.0),
    "bending 4": (2103.0, 2088.0, 2119.0),
}
TABLE_SPEED = 15000.0 * 2.0 * np.pi / 60.0   # rad/s
TABLE_BEARING_STIFFNESS = 8e5                # N/m, seed 4.1.1


def shear_coefficient(inner_diameter: float, outer_diameter: float, poisson: float = POISSON):
    """Cowper's shear coefficient of a circular tube (the model loader's default)."""
    m = inner_diameter / outer_diameter
    a = (1.0 + m * m) ** 2
    return 6.0 * (1.0 + poisson) * a / ((7.0 + 6.0 * poisson) * a + (20.0 + 12.0 * poisson) * m * m)


def ring(inner_diameter, outer_diameter, length, density=DENSITY):
    """Mass (kg), diametral and polar inertia (kg m^2) of a rigid ring about its centre."""
    ri, ro = inner_diameter / 2.0, outer_diameter / 2.0
    m = density * np.pi * (ro**2 - ri**2) * length
    polar = 0.5 * m * (ro**2 + ri**2)
    diametral = m * (3.0 * (ro**2 + ri**2) + length**2) / 12.0
    return m, diametral, polar


def coupling_hub(mass):
    """The DE coupling hub as a rigid disc at the DE extremity (y = 0): steel ring
    HUB_OUTER_DIAMETER x HUB_BORE, length from ``mass`` (kg); its centre overhangs the node by
    half its length, so the diametral inertia (kg m^2) about the node carries the parallel-axis
    term m (length/2)^2 (the hub's static moment about the node is neglected: it moves the
    centre of mass by m length/2 / 6.5 kg, under 1.6 mm for 0.6 kg)."""
    area = np.pi / 4.0 * (HUB_OUTER_DIAMETER**2 - HUB_BORE**2)
    length = mass / (DENSITY * area)
    m, diametral, polar = ring(HUB_BORE, HUB_OUTER_DIAMETER, length)
    return dict(name="coupling_hub", position=0.0, mass=m,
                diametral_inertia=diametral + m * (length / 2.0) ** 2, polar_inertia=polar,
                length=length)


@dataclass
class Layout:
    """A meshed rotor in the terms of the model file (all SI).

    sections : dicts outer_diameter, inner_diameter, length, elements (consecutive from y=0)
    discs, added_masses : dicts as in ``codegen.assembly.assemble``
    stations : name -> y (m) on FE nodes: tdb_DE, amb_DE, sensor_DE, disc, ... NDE
    lamination : the (core, outer) diameters of the stacks, for the independent FE
    """

    sections: list
    discs: list
    added_masses: list
    stations: dict
    parameters: dict = field(default_factory=dict)

    @property
    def node_positions(self) -> np.ndarray:
        y = [0.0]
        for s in self.sections:
            for _ in range(s["elements"]):
                y.append(y[-1] + s["length"] / s["elements"])
        return np.array(y)

    @property
    def mass(self) -> float:
        shaft = sum(DENSITY * np.pi / 4 * (s["outer_diameter"]**2 - s["inner_diameter"]**2)
                    * s["length"] for s in self.sections)
        return shaft + sum(d["mass"] for d in self.discs) + sum(a["mass"] for a in self.added_masses)

    def project_sections(self):
        """Sections with the material data, as ``codegen.assembly.assemble`` takes them."""
        return [dict(s, density=DENSITY, young_modulus=YOUNG_MODULUS, shear_modulus=SHEAR_MODULUS,
                     shear_coefficient=shear_coefficient(s["inner_diameter"], s["outer_diameter"]))
                for s in self.sections]

    def independent_elements(self):
        """Element tuples for ``independent_fe.assemble``: the stacks as distributed mass."""
        out = []
        y = 0.0
        for s in self.sections:
            h = s["length"] / s["elements"]
            for _ in range(s["elements"]):
                extra_m = extra_i = 0.0
                mid = y + h / 2
                for a in self.added_masses:
                    if a["start"] - 1e-12 <= mid <= a["end"] + 1e-12:
                        ri, ro = a["inner_diameter"] / 2, a["outer_diameter"] / 2
                        extra_m = DENSITY * np.pi * (ro**2 - ri**2)
                        extra_i = extra_m * (ro**2 + ri**2) / 4.0
                out.append((y, h, s["outer_diameter"], s["inner_diameter"], extra_m, extra_i))
                y += h
        return out


def build(amb_offset, journal_length, end_bore, lamination_length, lamination_core_diameter,
          spigot_length=0.0, sensor_offset=(0.030, -0.060), disc_fraction=2.0 / 3.0,
          disc_reference="tdb", element_count=ELEMENT_COUNT, disc_as_section=False,
          end_asymmetry=0.0, journal_length_nde=None, tdb_side=("outboard", "outboard"),
          tdb_fraction=(0.5, 0.5), hub_mass=0.0):
    """Meshed rotor for one set of the unknown dimensions (m).

    amb_offset : distance from each rotor extremity to the AMB (stack) centre.
    journal_length : length of the 34.8 mm TDB journal at each extremity (TDB centred on it).
    end_bore : diameter of the axial bore of the 50 mm parts of the ends.
    lamination_length : axial length of each AMB rotor stack, centred on the AMB.
    lamination_core_diameter : elastic core diameter under the stack.
    end_asymmetry : the DE end is 150.5 mm + this, the NDE end 150.5 mm - this (m).
    spigot_length : depth by which the central part (344 mm long in all, seed 4.1.1) enters
        each end (bolted assembly): the ends reach 150.5 mm + spigot_length from the
        extremities, solid 50 mm over the spigot, and the free 25 mm span is 344 mm - 2 x it.
    sensor_offset : (DE, NDE) sensor distances from the AMB centres, positive towards the
        rotor middle (non-collocated sensors, seed 4.1.2); they enter Table 4.1 only through
        the mesh (the sensor planes are FE nodes).
    disc_fraction, disc_reference : disc centre at that fraction of the "tdb" or "amb" span.
    journal_length_nde : length of the NDE journal (None: ``journal_length``, both ends alike).
    tdb_side : ("outboard" | "inboard") per end (DE, NDE): where the 34.8 mm journal of that
        end is. "outboard": from the rotor extremity inwards (seed Figure 2.1, the generic
        layout); "inboard": against the end's inboard face, where the central part is bolted
        on (the TDB inner ring is slid on from that face before assembly). A 35 mm bore
        cannot pass a 50 mm part, so a journal in the middle of an end is not admitted.
    tdb_fraction : (DE, NDE) position of the TDB centre along its journal, 0 .. 1 between
        the two places where the 10 mm wide TDB keeps a 2 mm journal margin on both sides
        (:data:`TDB_MARGIN`); 0.5 centres it (the former layout).
    hub_mass : mass (kg) of the DE coupling hub (half of the flexible coupling to the 500 W
        motor, seed 4.1.1), a rigid steel disc at the DE extremity (:func:`coupling_hub`);
        0: none.
    """
    jl = {"DE": journal_length,
          "NDE": journal_length if journal_length_nde is None else journal_length_nde}
    end_len = {"DE": END_LENGTH + end_asymmetry, "NDE": END_LENGTH - end_asymmetry}
    journal = {}                  # end -> (x0, x1): distances from that end's extremity
    x_tdb = {}
    for k, end in enumerate(("DE", "NDE")):
        if tdb_side[k] == "outboard":
            x0 = 0.0
        elif tdb_side[k] == "inboard":
            x0 = end_len[end] - jl[end]
        else:
            raise ValueError(f"tdb_side {tdb_side[k]!r}: 'outboard' or 'inboard'")
        journal[end] = (x0, x0 + jl[end])
        free = max(jl[end] - TDB_WIDTH - 2.0 * TDB_MARGIN, 0.0)
        x_tdb[end] = x0 + TDB_MARGIN + TDB_WIDTH / 2.0 + tdb_fraction[k] * free
    L = ROTOR_LENGTH
    y_de_amb, y_nde_amb = amb_offset, L - amb_offset
    y_tdb_de, y_tdb_nde = x_tdb["DE"], L - x_tdb["NDE"]
    if disc_reference == "amb":
        y_disc = y_de_amb + disc_fraction * (y_nde_amb - y_de_amb)
    elif disc_reference == "tdb":
        y_disc = y_tdb_de + disc_fraction * (y_tdb_nde - y_tdb_de)
    else:
        raise ValueError(disc_reference)
    stations = {"tdb_DE": y_tdb_de, "amb_DE": y_de_amb, "sensor_DE": y_de_amb + sensor_offset[0],
                "disc": y_disc, "sensor_NDE": y_nde_amb - sensor_offset[1], "amb_NDE": y_nde_amb,
                "tdb_NDE": y_tdb_nde}
    h = lamination_length / 2.0
    stacks = [(y_de_amb - h, y_de_amb + h), (y_nde_amb - h, y_nde_amb + h)]

    def section_at(y):
        """(outer, inner) diameters of the elastic section at y; priorities: journal,
        stack core, 50 mm part, central part."""
        x = min(y, L - y)
        end = "DE" if y < L / 2 else "NDE"
        end_here = end_len[end]
        if x >= end_here + spigot_length:
            if disc_as_section and abs(y - y_disc) < DISC_THICKNESS / 2.0:
                return (DISC_DIAMETER, 0.0)
            return (CENTRAL_DIAMETER, 0.0)
        if x >= end_here:                         # spigot of the central part in the end
            return (END_MAIN_DIAMETER, 0.0)
        if journal[end][0] <= x < journal[end][1]:
            return (JOURNAL_DIAMETER, min(end_bore, JOURNAL_DIAMETER - 0.004))
        if any(a <= y <= b for a, b in stacks):
            return (lamination_core_diameter, min(end_bore, lamination_core_diameter - 0.004))
        return (END_MAIN_DIAMETER, end_bore)

    # mandatory nodes: section changes, stack ends, stations (merged when closer than 1 mm)
    end_de, end_nde = END_LENGTH + end_asymmetry, END_LENGTH - end_asymmetry
    raw = [0.0, L, journal["DE"][0], journal["DE"][1], L - journal["NDE"][0],
           L - journal["NDE"][1], end_de, L - end_nde,
           end_de + spigot_length, L - end_nde - spigot_length]
    raw += [v for st in stacks for v in st] + list(stations.values())
    if disc_as_section:
        raw += [y_disc - DISC_THICKNESS / 2.0, y_disc + DISC_THICKNESS / 2.0]
    raw = sorted(v for v in raw if 0.0 <= v <= L)
    must = [raw[0]]
    for v in raw[1:]:
        if v - must[-1] > 1e-3:
            must.append(v)
    must[-1] = L if L - must[-1] <= 1e-3 else must[-1]
    if must[-1] != L:
        must.append(L)
    gaps = np.diff(must)
    if len(gaps) > element_count:
        raise ValueError(f"{len(gaps)} mandatory intervals exceed {element_count} elements")
    # element share of each interval proportional to its length (at least one)
    share = np.maximum(1, np.floor(gaps / gaps.sum() * element_count)).astype(int)
    while share.sum() < element_count:
        share[int(np.argmax(gaps / share))] += 1
    while share.sum() > element_count:
        share[int(np.argmin(np.where(share > 1, gaps / share, np.inf)))] -= 1
    sections = []
    for y0, gap, n in zip(must[:-1], gaps, share):
        outer, inner = section_at(y0 + 0.5 * gap)
        sections.append(dict(outer_diameter=float(outer), inner_diameter=float(max(inner, 0.0)),
                             length=float(gap), elements=int(n)))
    # stations onto the nearest node
    nodes = [0.0]
    for s in sections:
        nodes += list(nodes[-1] + s["length"] * np.arange(1, s["elements"] + 1) / s["elements"])
    nodes = np.array(nodes)
    for key, y in stations.items():
        stations[key] = float(nodes[int(np.argmin(np.abs(nodes - y)))])
    # stack ends snap too (they are mandatory nodes up to the 1 mm merge)
    added = []
    for name, (a, b) in zip(("DE_lamination_stack", "NDE_lamination_stack"), stacks):
        a = float(nodes[int(np.argmin(np.abs(nodes - a)))])
        b = float(nodes[int(np.argmin(np.abs(nodes - b)))])
        m, Id, Ip = ring(lamination_core_diameter, END_MAIN_DIAMETER, b - a)
        added.append(dict(name=name, start=a, end=b, mass=m, diametral_inertia=Id,
                          polar_inertia=Ip, inner_diameter=lamination_core_diameter,
                          outer_diameter=END_MAIN_DIAMETER))
    dm, dId, dIp = ring(DISC_BORE, DISC_DIAMETER, DISC_THICKNESS)
    discs = [] if disc_as_section else [dict(name="disc", position=stations["disc"], mass=dm,
                                             diametral_inertia=dId, polar_inertia=dIp)]
    if hub_mass > 0.0:
        discs.append(coupling_hub(hub_mass))
    layout = Layout(sections, discs, added, stations)
    layout.journals = {end: (journal[end][0], journal[end][1]) if end == "DE"
                       else (L - journal[end][1], L - journal[end][0]) for end in journal}
    layout.parameters = dict(amb_offset=amb_offset, journal_length=journal_length,
                             journal_length_nde=jl["NDE"], tdb_side=tuple(tdb_side),
                             tdb_fraction=tuple(tdb_fraction), hub_mass=hub_mass,
                             end_asymmetry=end_asymmetry,
                             end_bore=end_bore, lamination_length=lamination_length,
                             lamination_core_diameter=lamination_core_diameter,
                             spigot_length=spigot_length, sensor_offset=sensor_offset, disc_fraction=disc_fraction,
                             disc_reference=disc_reference)
    return layout
