"""Parametrised geometry of the academic rig rotor (seed 4.1.1), shared by the scripts.

Everything the seed gives is fixed here; the few quantities it does not give are the
arguments of :func:`build`, fitted by ``reconstruct_geometry.py``. Units: SI (m, kg).

Layout, DE extremity at y = 0, NDE extremity at y = 0.645 m (seed: length 645 mm)::

    | DE end (150.5 mm)            | central part 25 mm x 344 mm        | NDE end (150.5 mm)           |
    | journal | 50 mm main (bore)  |           disc at 2/3 span         | 50 mm main (bore) | journal  |

Assumptions (the reasons are in docs/academic_rig_reconstruction.md):
- steel: E = 210 GPa, nu = 0.3, rho = 7850 kg/m^3 ("standard steel", not given in the seed);
- the two ends are identical (identical AMBs and TDBs on both sides) and share the
  remaining length equally: (645 - 344) / 2 = 150.5 mm each;
- TDB journal: the TDB (d_m 45.5 mm, D 4.7 mm, width 10 mm) is taken as a 35 mm bore
  bearing (inner raceway 45.5 - 4.7 = 40.8 mm leaves a 2.9 mm inner ring, the section of
  the SKF 619/35 series of width 10 mm); the journal diameter is the bore minus twice the
  100 um nominal radial clearance: 34.8 mm;
- the journal sits at the free extremity of each end, TDB centred 10 mm from the
  extremity... the journal length is a fit parameter (>= the 10 mm TDB width);
- the ends have a 50 mm "main diameter" and an axial bore (the three parts are bolted
  together: the bore is the seat of the assembly) whose diameter is a fit parameter;
- the AMB rotor lamination stacks are modelled as added rigid rings (mass and inertias,
  no bending stiffness: insulated laminations carry no bending moment) between 50 mm
  and the stator bore 50 + 2 x 0.432 mm? No: the stacks are the 50 mm part itself; see
  ``lamination_core_diameter``: under the stack only a core of that diameter is elastic,
  the ring from it to 50 mm is lumped mass;
- the disc (120 mm x 25 mm, bore 25 mm) is a rigid disc at 2/3 of the AMB span from the
  DE AMB (seed 4.1.1); the 25 mm shaft runs through it.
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
END_MAIN_DIAMETER = 0.050       # m
END_LENGTH = (ROTOR_LENGTH - CENTRAL_LENGTH) / 2.0   # 0.1505 m, assumption: equal ends
ELEMENT_COUNT = 41              # seed 4.1.1
TARGET_MASS = 6.5               # kg
TDB_WIDTH = 0.010               # m, seed 4.1.3
TDB_BORE = 0.035                # m, assumption (see module docstring)
TDB_NOMINAL_CLEARANCE = 100e-6  # m
JOURNAL_DIAMETER = TDB_BORE - 2.0 * TDB_NOMINAL_CLEARANCE   # 34.8 mm
AMB_POLE_AREA = 233e-6          # m^2, Table 4.2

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


@dataclass
class Geometry:
    """A meshed rotor: elements, rigid rings/discs and the stations (all SI)."""

    elements: list            # (y_left, length, outer_diameter, inner_diameter)
    discs: list               # (name, y, mass, diametral_inertia, polar_inertia)
    stations: dict            # name -> y (m): amb_DE, amb_NDE, sensor_DE, ..., tdb_DE, ...
    parameters: dict = field(default_factory=dict)

    @property
    def mass(self) -> float:
        shaft = sum(DENSITY * np.pi / 4 * (do**2 - di**2) * L for (_, L, do, di) in self.elements)
        return shaft + sum(d[2] for d in self.discs)


def ring(mass_density, inner_diameter, outer_diameter, length):
    """Mass (kg), diametral and polar inertia (kg m^2) of a rigid ring about its centre."""
    ri, ro = inner_diameter / 2.0, outer_diameter / 2.0
    m = mass_density * np.pi * (ro**2 - ri**2) * length
    Ip = 0.5 * m * (ro**2 + ri**2)
    Id = m * (3.0 * (ro**2 + ri**2) + length**2) / 12.0
    return m, Id, Ip


def build(amb_offset, journal_length, end_bore, lamination_length, lamination_core_diameter,
          sensor_offset=0.025, element_count=ELEMENT_COUNT, disc_as_section=False,
          spigot_length=0.0, disc_fraction=2.0 / 3.0, disc_reference="amb"):
    """Meshed rotor for one set of the unknown dimensions (m).

    amb_offset : distance from each rotor extremity to the AMB (stack) centre.
    journal_length : length of the 34.8 mm TDB journal at each extremity.
    end_bore : diameter of the axial bore of the 50 mm part of each end.
    lamination_length : axial length of each AMB rotor stack, centred on the AMB.
    lamination_core_diameter : elastic core diameter under the stack; the ring from it
        to the 50 mm main diameter is lumped mass without stiffness.
    sensor_offset : sensor distance from the AMB centre, towards the rotor middle
        (positive) -- non-collocated sensors (seed 4.1.2).
    """
    L = ROTOR_LENGTH
    y_de_amb = amb_offset
    y_nde_amb = L - amb_offset
    span = y_nde_amb - y_de_amb
    y_tdb_de = journal_length / 2.0          # TDB centred on its journal
    if disc_reference == "amb":
        y_disc = y_de_amb + disc_fraction * span
    else:                                    # fraction of the TDB span
        y_disc = y_tdb_de + disc_fraction * (L - 2.0 * y_tdb_de)
    stations = {
        "tdb_DE": y_tdb_de,
        "amb_DE": y_de_amb,
        "sensor_DE": y_de_amb + sensor_offset,
        "disc": y_disc,
        "sensor_NDE": y_nde_amb - sensor_offset,
        "amb_NDE": y_nde_amb,
        "tdb_NDE": L - y_tdb_de,
    }
    h = lamination_length / 2.0
    # section boundaries and properties: list of (y0, y1, outer, inner, lumped_ring?)
    sections = []

    end_length = END_LENGTH + spigot_length
    y_disc0, y_disc1 = y_disc - DISC_THICKNESS / 2.0, y_disc + DISC_THICKNESS / 2.0

    def section_at(y):
        """(outer, inner, lumped lamination?) of the section at y; priorities resolve overlaps."""
        x = min(y, L - y)                      # distance from the nearer extremity
        y_amb = y_de_amb if y < L / 2 else y_nde_amb
        if x >= end_length:                    # central part
            if disc_as_section and y_disc0 <= y <= y_disc1:
                return (DISC_DIAMETER, 0.0, False)
            return (CENTRAL_DIAMETER, 0.0, False)
        if x < journal_length:
            return (JOURNAL_DIAMETER, min(end_bore, JOURNAL_DIAMETER - 0.004), False)
        if abs(y - y_amb) < h:
            core = lamination_core_diameter
            return (core, min(end_bore, core - 0.004), True)
        if x >= END_LENGTH:                    # spigot of the central part inside the end
            return (END_MAIN_DIAMETER, 0.0, False)
        return (END_MAIN_DIAMETER, end_bore, False)

    cuts = sorted(set(round(v, 12) for v in [
        0.0, L, journal_length, L - journal_length, y_de_amb - h, y_de_amb + h,
        y_nde_amb - h, y_nde_amb + h, END_LENGTH, L - END_LENGTH, end_length, L - end_length]
        + ([y_disc0, y_disc1] if disc_as_section else []) if 0.0 <= v <= L))
    sections = []
    for y0, y1 in zip(cuts[:-1], cuts[1:]):
        if y1 - y0 > 1e-9:
            sections.append((y0, y1) + section_at(0.5 * (y0 + y1)))
    sections = sorted([s for s in sections if s[1] - s[0] > 1e-9], key=lambda s: s[0])
    for s, t in zip(sections[:-1], sections[1:]):
        if abs(s[1] - t[0]) > 1e-9:
            raise ValueError(f"sections not contiguous: {s} {t}")

    # mesh: mandatory nodes at every section boundary and station (merged when closer
    # than 1 mm), then each interval gets a share of the element count proportional to
    # its length (largest remainder), at least one element each
    raw = sorted([v for s in sections for v in (s[0], s[1])] + list(stations.values()))
    must = [raw[0]]
    for v in raw[1:]:
        if v - must[-1] > 1e-3:
            must.append(v)
    if L - must[-1] <= 1e-3:
        must[-1] = L
    else:
        must.append(L)
    gaps = np.diff(must)
    if len(gaps) > element_count:
        raise ValueError(f"{len(gaps)} mandatory elements exceed {element_count}")
    share = np.maximum(1, np.floor(gaps / gaps.sum() * element_count)).astype(int)
    while share.sum() < element_count:
        share[int(np.argmax(gaps / share))] += 1
    while share.sum() > element_count:
        i = int(np.argmin(np.where(share > 1, gaps / share, np.inf)))
        share[i] -= 1
    nodes = []
    for y0, gap, n in zip(must[:-1], gaps, share):
        nodes += list(y0 + gap * np.arange(n) / n)
    nodes.append(L)
    # stations snap onto the mesh (they were mandatory nodes up to the 1 mm merge)
    for key, y in stations.items():
        stations[key] = float(nodes[int(np.argmin(np.abs(np.array(nodes) - y)))])
    y_disc = stations["disc"]
    elements = []
    discs = []
    for y0, y1 in zip(nodes[:-1], nodes[1:]):
        mid = 0.5 * (y0 + y1)
        sec = next(s for s in sections if s[0] - 1e-12 <= mid <= s[1] + 1e-12)
        elements.append((y0, y1 - y0, sec[2], sec[3]))
        if sec[4]:
            # lamination ring over this element, lumped half at each node
            m, Id, Ip = ring(DENSITY, sec[2], END_MAIN_DIAMETER, y1 - y0)
            # diametral inertia about each node: parallel axis for the half-rings
            d = (y1 - y0) / 4.0
            for y in (y0, y1):
                discs.append(("lamination", y, m / 2, Id / 2 + m / 2 * d * d, Ip / 2))
    if not disc_as_section:
        dm, dId, dIp = ring(DENSITY, CENTRAL_DIAMETER, DISC_DIAMETER, DISC_THICKNESS)
        discs.append(("disc", y_disc, dm, dId, dIp))
    g = Geometry(elements, discs, stations)
    g.parameters = dict(amb_offset=amb_offset, journal_length=journal_length, end_bore=end_bore,
                        lamination_length=lamination_length,
                        lamination_core_diameter=lamination_core_diameter,
                        sensor_offset=sensor_offset)
    return g
