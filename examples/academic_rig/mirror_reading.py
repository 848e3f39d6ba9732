"""Mirrored reading of the academic rig: the disc at one-third of the TDB span from the DE.

The seed's text (4.1.1) puts the disc "at two-thirds of the bearing span from the DE side" and
the committed model.toml follows it; the seed's result tables (4.8, 4.10, the drop of 4.2.2)
have the DE moving more and loaded more, as a rotor whose disc is on the side the tables call
DE would. This script measures that reading without touching the committed files: it builds,
in a temporary directory, variants of model.toml whose rotor body is mirrored about its
mid-length (y -> L - y, L = 645 mm: shaft sections reversed; disc, unbalance, lamination
stacks, AMBs, TDBs and sensors mirrored, so that the station called DE takes the mirror of
the committed NDE one), while what the seed gives per side by name stays with its name
(Table 4.6 clearances and misalignments, DE 108 um / 8 / 20 um, NDE 98 um / -11 / 21 um, and
every other [tdb.*] field, the controller, the electromagnets). Variants:

* ``hub_mirrored``: the pure mirror, the DE coupling hub mirrored too (to the NDE extremity,
  y = L): the same body, so mass and Table 4.1 are the committed ones;
* ``hub_at_de``: the coupling hub kept at the DE extremity (y = 0), where the motor is;
* ``tdb_by_name``: the pure mirror with the TDBs left at the committed DE / NDE positions
  (60.0 / 601.479 mm, both on the mirrored 34.8 mm journals): a side check of how much the
  drop line owes to the TDB stations, which were identified under the literal reading.

For the committed model and each variant it prints the mass, the centre of mass, Table 4.1's
worst error, the lever-rule resting loads, the controller requirements of tune_pid.py
(stability 0 - 12 600 rpm every 600 rpm, peak |S| at 0 and 12 600 rpm) and the linear 0.1 G /
20 Hz standstill response at the sensors, then runs the fast study (``onboard report``) in a
copy of the rig directory (model.toml + scenarios/, which refer to ../model.toml) and prints
the 12 acceptance lines. Reports go to ``--out`` (default: a temporary directory).

Run time (2 cores, OMP_NUM_THREADS=1): 20 - 40 s per model for the study; the
default four models took 1 min 42 s - 1 min 55 s wall (measured, two runs), plus a few
seconds of linear checks; ``--no-study`` skips the studies. No test covers this script.

Usage::

    OMP_NUM_THREADS=1 python3 examples/academic_rig/mirror_reading.py [--out DIR] [--no-study]
        [--variants committed,hub_mirrored,hub_at_de]
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import sys
import tempfile
import time
import tomllib
from pathlib import Path

if __name__ == "__main__":          # run as a script: one thread (the machine is shared);
    os.environ.setdefault("OMP_NUM_THREADS", "1")      # imported: leave the
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # environment of the caller alone

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

MODEL_FILE = HERE / "model.toml"
VARIANTS = ("committed", "hub_mirrored", "hub_at_de", "tdb_by_name")
OTHER = {"DE": "NDE", "NDE": "DE"}


def _mm(text: str) -> float:
    value, unit = text.split()
    assert unit == "mm", text
    return float(value)


def _section_toml(sec, y0):
    y1 = y0 + _mm(sec["length"])
    return (f'[[shaft.sections]]   # y = {y0:.2f} .. {y1:.2f} mm (mirrored)\n'
            f'outer_diameter = "{sec["outer_diameter"]}"\n'
            f'inner_diameter = "{sec["inner_diameter"]}"\n'
            f'length = "{sec["length"]}"\n'
            f'elements = {sec["elements"]}\n'
            f'material = "{sec["material"]}"\n'), y1


def mirrored_text(text: str, hub: str, tdb: str = "mirrored") -> str:
    """model.toml text of the mirrored body; ``hub`` = "mirrored" (y = L) or "de" (y = 0);
    ``tdb`` = "mirrored" (TDB stations mirrored with the body) or "by_name" (the committed
    DE / NDE TDB positions kept, on the mirrored journals)."""
    data = tomllib.loads(text)
    sections = data["shaft"]["sections"]
    start = _mm(data["shaft"]["start"])
    length = sum(_mm(s["length"]) for s in sections)
    L = start + length

    def m(y):                                  # mirror of a coordinate, mm
        return start + L - y

    disc = data["discs"]["disc"]
    hub_table = data["discs"]["coupling_hub"]
    stacks = data["added_masses"]
    out = [("# GEOMETRY_BEGIN (mirrored about the mid-length by examples/academic_rig/"
            "mirror_reading.py; not committed)\n")]
    y = start
    for sec in reversed(sections):
        chunk, y = _section_toml(sec, y)
        out.append(chunk + "\n")
    out.append(f'[discs.disc]                 # mirrored\nposition = "{m(_mm(disc["position"])):.4f} mm"\n'
               f'outer_diameter = "{disc["outer_diameter"]}"\ninner_diameter = "{disc["inner_diameter"]}"\n'
               f'thickness = "{disc["thickness"]}"\nmaterial = "{disc["material"]}"\n\n')
    hub_y = m(_mm(hub_table["position"])) if hub == "mirrored" else start
    out.append(f'[discs.coupling_hub]          # hub {hub}\nposition = "{hub_y:.4f} mm"\n'
               f'mass = "{hub_table["mass"]}"\ndiametral_inertia = "{hub_table["diametral_inertia"]}"\n'
               f'polar_inertia = "{hub_table["polar_inertia"]}"\n\n')
    for name in ("DE", "NDE"):                 # the DE-named stack takes the NDE one's mirror
        s = stacks[f"{OTHER[name]}_lamination_stack"]
        out.append(f'[added_masses.{name}_lamination_stack]    # mirrored\n'
                   f'start = "{m(_mm(s["end"])):.4f} mm"\nend = "{m(_mm(s["start"])):.4f} mm"\n'
                   f'outer_diameter = "{s["outer_diameter"]}"\ninner_diameter = "{s["inner_diameter"]}"\n'
                   f'material = "{s["material"]}"\n\n')
    u = data["unbalances"]["disc"]
    out.append(f'[unbalances.disc]            # mirrored with the disc\n'
               f'position = "{m(_mm(u["position"])):.4f} mm"\nmass_radius = "{u["mass_radius"]}"\n'
               f'phase = "{u["phase"]}"\n\n')
    for name in ("DE", "NDE"):
        s = data["sensors"][OTHER[name]]
        out.append(f'[sensors.{name}]                # mirror of the committed {OTHER[name]} sensor\n'
                   f'position = "{m(_mm(s["position"])):.4f} mm"\n\n')
    out.append("# GEOMETRY_END")
    new = re.sub(r"# GEOMETRY_BEGIN.*?# GEOMETRY_END", lambda _: "".join(out), text, flags=re.DOTALL)

    # AMB and TDB positions: the station called DE takes the mirror of the committed NDE one;
    # everything else in [ambs.*] and [tdb.*] (Table 4.6 clearances, misalignments) keeps its name
    positions = {f"{kind}.{name}": m(_mm(data[kind][OTHER[name]]["position"]))
                 for kind in ("ambs", "tdb") for name in ("DE", "NDE")
                 if kind == "ambs" or tdb == "mirrored"}
    lines, table = [], None
    for line in new.splitlines(keepends=True):
        head = re.match(r"\s*\[+([^\]]+)\]+", line)
        if head:
            table = head.group(1).strip()
        if table in positions and re.match(r'position\s*=', line):
            line = f'position = "{positions[table]:.4f} mm"   # mirrored\n'
        lines.append(line)
    return (f"# VARIANT (examples/academic_rig/mirror_reading.py): rotor body mirrored about its "
            f"mid-length, coupling hub {hub}, TDB stations {tdb}; per-side seed data kept by "
            f"name. Not committed.\n"
            + "".join(lines))


def build(variant: str, root: Path) -> Path:
    """A rig directory (model.toml + scenarios/) of ``variant`` under ``root``."""
    rig = root / variant
    if rig.exists():
        shutil.rmtree(rig)
    rig.mkdir(parents=True)
    text = MODEL_FILE.read_text()
    if variant != "committed":
        text = mirrored_text(text, "de" if variant == "hub_at_de" else "mirrored",
                             "by_name" if variant == "tdb_by_name" else "mirrored")
    (rig / "model.toml").write_text(text)
    shutil.copytree(HERE / "scenarios", rig / "scenarios")
    return rig


def bending_nodes(model, stiffness: float = 8e5) -> dict:
    """Axial positions (m) of the sign changes of the 0 rpm vertical mode shapes of bending
    1 - 4 on ``stiffness`` at the AMB planes (the Table 4.1 set-up of onboard.validation)."""
    import scipy.linalg

    from onboard.codegen.assembly import assemble_model

    stations = [s.position for s in model.sensors] + [a.position for a in model.ambs]
    rotor = assemble_model(model, extra_positions=stations)
    M, K = rotor.matrices["M"], rotor.matrices["K_e"].copy()
    for amb in model.ambs:
        T = rotor.interpolation(amb.position)
        K += stiffness * (np.outer(T[0], T[0]) + np.outer(T[1], T[1]))
    _, phi = scipy.linalg.eigh(K, M, subset_by_index=[0, 15])
    w_modes = [k for k in range(16) if np.linalg.norm(phi[1::4, k]) > np.linalg.norm(phi[0::4, k])]
    y = np.asarray(rotor.node_positions)
    out = {}
    for j, name in enumerate(("bending 1", "bending 2", "bending 3", "bending 4")):
        shape = phi[1::4, w_modes[j + 2]]
        out[name] = [float(y[i] + (y[i + 1] - y[i]) * shape[i] / (shape[i] - shape[i + 1]))
                     for i in range(len(y) - 1) if shape[i] * shape[i + 1] < 0]
    return out


def linear_checks(model_file: Path) -> dict:
    """Mass, Table 4.1, lever rule, controller requirements, linear 0.1 G response."""
    import rig_plant
    import tune_pid

    from onboard.codegen.model import load_model
    from onboard.validation import SEED, lever_rule_loads, table_4_1

    model = load_model(str(model_file))
    table, rotor = table_4_1(model)
    errors = {mode: [v / r - 1.0 for v, r in zip(table[mode], seeds)]
              for mode, seeds in SEED["table_4_1"].items()}
    lever = lever_rule_loads(model, rotor)
    rig = rig_plant.linear_rig(model)
    controller = tune_pid.controller_of(tune_pid.file_design(model))
    metrics = tune_pid.metrics(rig, controller)
    stations = {"sensor DE": model.sensor("DE").position, "sensor NDE": model.sensor("NDE").position}
    response = tune_pid.harmonic_response(rig, controller, 20.0, 0.1 * 9.80665, 0.0, stations)
    tdb = {name: float(rig_plant.to_si_length(t["position"])) for name, t in model.tdb_tables.items()}
    disc = next(d for d in model.discs if d.name == "disc").position
    return dict(mass=float(rotor.total_mass), centre=lever["centre_of_mass"], table=table,
                errors=errors, worst=max(abs(e) for v in errors.values() for e in v),
                lever={k: lever[k] for k in model.tdb_tables}, metrics=metrics,
                response=response, tdb=tdb, disc=disc,
                sensors={k: float(v) for k, v in stations.items()},
                ambs=[float(a.position) for a in model.ambs], nodes=bending_nodes(model))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", help="directory of the variants and their reports (default: temporary)")
    parser.add_argument("--no-study", action="store_true", help="linear checks only")
    parser.add_argument("--variants", default=",".join(VARIANTS))
    args = parser.parse_args(argv)
    root = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="mirror_reading_"))
    root.mkdir(parents=True, exist_ok=True)
    print(f"working directory: {root}")
    summary = {}
    for variant in args.variants.split(","):
        t0 = time.perf_counter()
        rig = build(variant, root)
        c = linear_checks(rig / "model.toml")
        m = c["metrics"]
        print(f"\n== {variant} ({rig / 'model.toml'})")
        print(f"mass {c['mass']:.4f} kg, centre of mass {1e3 * c['centre']:.1f} mm from the DE extremity; "
              f"disc {1e3 * c['disc']:.1f} mm; TDBs " + ", ".join(f"{k} {1e3 * v:.3f} mm" for k, v in c["tdb"].items())
              + "; sensors " + ", ".join(f"{k} {1e3 * v:.1f} mm" for k, v in c["sensors"].items())
              + "; AMBs " + ", ".join(f"{1e3 * v:.1f} mm" for v in c["ambs"]))
        span = c["tdb"]["NDE"] - c["tdb"]["DE"]
        print(f"disc at {(c['disc'] - c['tdb']['DE']) / span:.4f} of the TDB span from the DE TDB")
        print(f"Table 4.1 worst error {100 * c['worst']:.2f} %")
        for mode, vals in c["table"].items():
            print(f"  {mode:10s} " + " / ".join(f"{v:.1f} ({100 * e:+.1f} %)"
                                               for v, e in zip(vals, c["errors"][mode])))
        amb = dict(zip(("DE", "NDE"), c["ambs"]))
        for mode, ys in c["nodes"].items():
            between = [side for side in ("DE", "NDE") if any(
                min(amb[side], c["sensors"][f"sensor {side}"]) < v < max(amb[side], c["sensors"][f"sensor {side}"])
                for v in ys)]
            print(f"  {mode} nodes (mm): " + ", ".join(f"{1e3 * v:.1f}" for v in ys)
                  + f"; between sensor and AMB at: {', '.join(between) or 'none'}")
        print("lever rule (N): " + ", ".join(f"{k} {v:.1f}" for k, v in c["lever"].items()))
        print(f"controller: max Re 0 - 12 600 rpm {m['abscissa']:.3g} 1/s, min zeta rigid "
              f"{m['rigid_zeta']:.3f}, other {m['bending_zeta']:.4f}, peak |S| {m['s_peak']:.2f} at 0 / 12 600 rpm")
        print("linear 0.1 G 20 Hz standstill (um): " + ", ".join(
            f"{k} {1e6 * v:.1f}" for k, v in c["response"].items()))
        rows = None
        if not args.no_study:
            from onboard.validation import acceptance, run_study, write_report
            results = run_study(rig, full=False, progress=False)
            path = write_report(results, root / f"report_{variant}")
            rows = acceptance(results)
            print(f"report: {path} ({len(results.runs)} runs, {results.total_wall_time:.0f} s)")
            for r in rows:
                print(f"  {r['verdict']:4s} {r['criterion']}: {r['onboard']}")
        summary[variant] = (c, rows)
        print(f"{variant}: {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
