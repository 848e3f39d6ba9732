"""Make the ROSS fixture files of tests/test_ross_import.py (run with ROSS installed, e.g.
``/work/ross3/bin/python tests/data/ross/make_fixtures.py``; the tests never import it).

Each rotor is built with ROSS's own classes and written with ``Rotor.save`` to
``<name>.toml``; ``<name>.json`` next to it holds ROSS's natural frequencies wn (rad/s) of
``rotor.run_modal(speed)`` at each speed of ``SPEEDS`` (rad/s), its lateral modes only
(``wn``), the same for the rotor on a mesh refined ``REFINE`` times (``wn_refined``: each
shaft element cut in equal parts, tapers interpolated linearly) and for the rotor with
``shear_effects = false`` on every shaft element (``wn_without_shear``).
ROSS 2.x and 3.x nodes carry 6 DOFs (x, y, z, alpha, beta, theta; z is the shaft axis);
without axial force or torque the axial (z) and torsional (theta) motions decouple from the
lateral ones, so a mode is lateral when its x, y, alpha, beta components carry all but
1e-6 of its displacement norm. The version major (2 or 3) is part of every file name.
"""

from __future__ import annotations

import copy
import json
import sys
import tempfile
from pathlib import Path

import numpy as np
import ross as rs
import toml

HERE = Path(__file__).resolve().parent
MAJOR = int(rs.__version__.split(".")[0])
SPEEDS = (0.0, 500.0)  # rad/s
MODES = 40  # eigenpairs asked of ROSS (about half come back: the positive-whirl half)
REFINE = 8  # sub-elements per shaft element of the refined mesh


def steel():
    return rs.Material(name="Steel", rho=7810.0, E=211e9, G_s=81.2e9)


def titanium():
    return rs.Material(name="Titanium", rho=4430.0, E=114e9, Poisson=0.33)


def example():
    """ROSS's own rotor_example(): 6 equal solid elements, 2 disks, 2 anisotropic bearings."""
    return rs.rotor_example()


def stepped_hollow():
    """Stepped shaft of solid and hollow sections in two materials, three disks (two from
    geometry) and two damped anisotropic bearings."""
    st, ti = steel(), titanium()
    layout = ([(0.05, 0.0, 0.06, st)] * 2 + [(0.08, 0.03, 0.09, st)] * 4
              + [(0.1, 0.04, 0.12, ti)] * 3 + [(0.08, 0.03, 0.09, st)] * 4
              + [(0.05, 0.0, 0.06, st)] * 2)
    shaft = [rs.ShaftElement(L=L, idl=i, odl=o, material=m, n=k)
             for k, (L, i, o, m) in enumerate(layout)]
    disks = [rs.DiskElement.from_geometry(n=4, material=st, width=0.05, i_d=0.09, o_d=0.30),
             rs.DiskElement(n=8, m=25.0, Id=0.20, Ip=0.38),
             rs.DiskElement.from_geometry(n=12, material=st, width=0.04, i_d=0.09, o_d=0.25)]
    bearings = [rs.BearingElement(n=1, kxx=6e7, kyy=4e7, cxx=2e3, cyy=1.5e3),
                rs.BearingElement(n=14, kxx=6e7, kyy=4e7, cxx=2e3, cyy=1.5e3)]
    return rs.Rotor(shaft, disks, bearings)


def tapered():
    """A shaft with two conical elements between a thin and a thick solid section."""
    st = steel()
    layout = [(0.1, 0.0, 0.0, 0.04, 0.04)] * 3 + [(0.1, 0.0, 0.0, 0.04, 0.07),
                                                   (0.1, 0.0, 0.0, 0.07, 0.04)]
    layout = layout[:3] + [layout[3]] + [(0.1, 0.0, 0.0, 0.07, 0.07)] * 2 + [layout[4]] + layout[:3]
    shaft = [rs.ShaftElement(L=L, idl=il, idr=ir, odl=ol, odr=orr, material=st, n=k)
             for k, (L, il, ir, ol, orr) in enumerate(layout)]
    disks = [rs.DiskElement(n=5, m=15.0, Id=0.06, Ip=0.11)]
    bearings = [rs.BearingElement(n=0, kxx=2e7, cxx=0.0),
                rs.BearingElement(n=len(layout), kxx=2e7, cxx=0.0)]
    return rs.Rotor(shaft, disks, bearings)


def simply_supported():
    """A 90 mm x 1 m solid steel shaft in 10 elements on 1e13 N/m end supports (rotations
    free): its refined frequencies approach the Timoshenko beam's closed form."""
    shaft = [rs.ShaftElement(L=0.1, idl=0.0, odl=0.09, material=steel(), n=k) for k in range(10)]
    bearings = [rs.BearingElement(n=n, kxx=1e13, cxx=0.0) for n in (0, 10)]
    return rs.Rotor(shaft, [], bearings)


def speed_dependent():
    """rotor_example's shaft and disks on bearings whose coefficients vary with speed."""
    base = rs.rotor_example()
    frequency = [0.0, 500.0, 1000.0]
    bearings = [rs.BearingElement(n=n, kxx=[1e6, 1.5e6, 2e6], cxx=[0.0, 0.0, 0.0],
                                  frequency=frequency) for n in (0, 6)]
    return rs.Rotor(base.shaft_elements, base.disk_elements, bearings)


def cross_coupled():
    """rotor_example's shaft and disks on bearings with cross-coupled stiffness."""
    base = rs.rotor_example()
    bearings = [rs.BearingElement(n=n, kxx=1e6, kyy=1e6, kxy=2e5, kyx=-2e5, cxx=0.0)
                for n in (0, 6)]
    return rs.Rotor(base.shaft_elements, base.disk_elements, bearings)


def support_mass():
    """rotor_example's shaft and disks, one bearing linked to a support point mass (ROSS's
    PointMass is a node of its own, off the shaft, reached through a bearing's n_link)."""
    base = rs.rotor_example()
    bearings = [rs.BearingElement(n=0, kxx=1e6, cxx=0.0),
                rs.BearingElement(n=6, kxx=1e6, cxx=0.0, n_link=7),
                rs.BearingElement(n=7, kxx=1e7, cxx=0.0)]
    return rs.Rotor(base.shaft_elements, base.disk_elements, bearings,
                    point_mass_elements=[rs.PointMass(n=7, m=2.0)])


def lateral_frequencies(rotor, speed):
    """ROSS's wn (rad/s) of its lateral modes at ``speed`` (rad/s), ascending."""
    modal = rotor.run_modal(speed=speed, num_modes=MODES)
    n_dof = rotor.number_dof * len(rotor.nodes)
    wn = np.asarray(modal.wn)
    shapes = np.asarray(modal.evectors)[:n_dof, :wn.size]  # columns in the order of wn
    per_node = shapes.reshape(len(rotor.nodes), rotor.number_dof, -1)
    lateral = np.linalg.norm(per_node[:, [0, 1, 3, 4], :], axis=(0, 1))
    total = np.linalg.norm(per_node, axis=(0, 1))
    keep = lateral >= (1.0 - 1e-6) * total
    return sorted(float(w) for w in wn[keep])


def refined(data: dict, k: int) -> dict:
    """The saved rotor ``data`` with each shaft element cut into ``k`` (tapered: linearly
    interpolated diameters) and every node number n renumbered k n."""
    out = {}
    for key, table in data.items():
        if not key.startswith("ShaftElement_"):
            table = copy.deepcopy(table)
            if isinstance(table, dict) and "n" in table:
                table["n"] = k * table["n"]
            out[key] = table
            continue
        for j in range(k):
            piece = copy.deepcopy(table)
            a, b = j / k, (j + 1) / k
            for side, t in (("l", a), ("r", b)):
                for d in ("id", "od"):
                    piece[d + side] = table[d + "l"] + t * (table[d + "r"] - table[d + "l"])
            piece["L"] = table["L"] / k
            piece["n"] = k * table["n"] + j
            piece["tag"] = f"{table['tag']}.{j}"
            out[f"ShaftElement_{piece['tag']}"] = piece
    return out


def without_shear(data: dict) -> dict:
    """The saved rotor ``data`` with shear_effects = false on every shaft element."""
    out = copy.deepcopy(data)
    for key, table in out.items():
        if key.startswith("ShaftElement_"):
            table["shear_effects"] = False
    return out


def frequencies_of(data: dict) -> dict:
    """ROSS's lateral wn (rad/s) at SPEEDS of the rotor saved as ``data``."""
    with tempfile.TemporaryDirectory() as folder:
        file = Path(folder) / "rotor.toml"
        file.write_text(toml.dumps(data))
        rotor = rs.Rotor.load(file)
    return {f"{s:g}": lateral_frequencies(rotor, s) for s in SPEEDS}


FIXTURES = {"example": (example, True), "stepped_hollow": (stepped_hollow, True),
            "tapered": (tapered, True), "simply_supported": (simply_supported, True),
            "speed_dependent": (speed_dependent, False),
            "cross_coupled": (cross_coupled, False), "support_mass": (support_mass, False)}


def main(names) -> None:
    for name in names or FIXTURES:
        build, with_modes = FIXTURES[name]
        rotor = build()
        stem = f"ross{MAJOR}_{name}"
        toml_file = HERE / f"{stem}.toml"
        toml_file.unlink(missing_ok=True)  # Rotor.save adds to an existing file
        rotor.save(toml_file)
        if with_modes:
            saved = toml.loads(toml_file.read_text())
            record = {"ross_version": rs.__version__, "source": f"{stem}.toml",
                      "units": "rad/s", "wn": {f"{s:g}": lateral_frequencies(rotor, s)
                                               for s in SPEEDS},
                      "refine": REFINE, "wn_refined": frequencies_of(refined(saved, REFINE)),
                      "wn_without_shear": frequencies_of(without_shear(saved))}
            (HERE / f"{stem}.json").write_text(json.dumps(record, indent=1) + "\n")
        print(stem, "written")


if __name__ == "__main__":
    main(sys.argv[1:])
