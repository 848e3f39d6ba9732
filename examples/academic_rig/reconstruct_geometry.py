"""Reconstruct the academic rig's rotor geometry from its mass and Table 4.1 (seed 4.1.1).

The seed gives the rotor's mass (6.5 kg), length (645 mm), central part (25 mm x 344 mm),
disc (120 mm x 25 mm), "50 mm main diameter" ends with lamination stacks, 41 Timoshenko
elements and, with 8e5 N/m direct stiffness at the AMBs, the frequencies of Table 4.1
(0 rpm; backward/forward at 15 000 rpm). It does not give the bearing span, the AMB, TDB and
sensor positions or the steps of the ends. This script fits the five unknown dimensions of
``rig_geometry.build`` (AMB offset from the extremity, TDB journal length, bore of the 50 mm
parts, stack length, stack core diameter) by bounded least squares on

    r = [1.5 (m - 6.5 kg) / 6.5 kg,  f_i / f_i,seed - 1 (18 frequencies)],

then refines it towards the minimax (see :func:`fit`), with the project's FE (``codegen.assembly`` + ``derivation.elements``); in the loop the
eigenproblem is solved on the 40 lowest non-rotating modes (pseudo-modal, eq. 2.5; the
final check uses the full model and ``design.modal``). The mass residual is weighted 1.5 so
that the 2 % mass tolerance counts like a 3 % frequency miss. Bounded: at most 100 model
evaluations (0.15 s each), under a minute of one core.

Usage::

    python3 examples/academic_rig/reconstruct_geometry.py            # fit + report
    python3 examples/academic_rig/reconstruct_geometry.py --compare  # also the AMB-span reading
    python3 examples/academic_rig/reconstruct_geometry.py --toml     # print the [shaft] tables
"""

from __future__ import annotations

import argparse
import os
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")        # the machine is shared
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import scipy.linalg  # noqa: E402
from scipy.optimize import least_squares  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rig_geometry as rg  # noqa: E402
import rig_modes  # noqa: E402

#: name, lower bound, upper bound, start (m); bounds are what fits in a 150.5 mm end
PARAMETERS = (
    ("amb_offset", 0.040, 0.140, 0.10),
    ("journal_length", 0.012, 0.100, 0.03),
    ("end_bore", 0.0, 0.030, 0.020),
    ("lamination_length", 0.015, 0.060, 0.030),
    ("lamination_core_diameter", 0.030, 0.046, 0.036),
    ("end_asymmetry", -0.030, 0.030, 0.010),
)

#: weight of the relative mass error against the relative frequency errors: 1.5 makes the
#: 2 % mass tolerance count like a 3 % frequency miss
MASS_WEIGHT = 1.5

#: the fitted result committed in model.toml (rounded to 0.1 mm; printed by this script)
FITTED = dict(amb_offset=0.1200, journal_length=0.0703, end_bore=0.0167,
              lamination_length=0.0206, lamination_core_diameter=0.0301, end_asymmetry=0.0201,
              sensor_offset=(0.030, -0.060))

TABLE = np.array(list(rg.TABLE_4_1.values()))
TARGET_0 = TABLE[:, 0]
TARGET_1 = np.column_stack([TABLE[:, 1], TABLE[:, 2]]).ravel()


def reduced_frequencies(rotor, bearing, spin_speed, count=12, kept=40):
    """Lowest whirl frequencies (Hz) on the ``kept`` lowest non-rotating modes."""
    K = rotor.matrices["K_e"] + bearing
    w2, phi = scipy.linalg.eigh(K, rotor.matrices["M"], subset_by_index=[0, kept - 1])
    G = phi.T @ rotor.matrices["C_g"] @ phi * spin_speed
    A = np.block([[np.zeros((kept, kept)), np.eye(kept)], [-np.diag(w2), -G]])
    lam = scipy.linalg.eigvals(A)
    return np.sort(lam.imag[lam.imag > 1e-6])[:count] / (2 * np.pi)


#: sensors (DE, NDE): DE 30 mm inboard of its AMB (on the 50 mm part), NDE 60 mm outboard
#: (between AMB and TDB; inboard of the NDE AMB is the 25 mm central part): the NDE nodes of
#: bending modes 3 and 4 then lie between sensor and actuator (seed 4.1.1). The sensor
#: planes are mesh nodes, so they take part in the fit.
SENSOR_OFFSET = (0.030, -0.060)


def layout_of(x, **options):
    options.setdefault("sensor_offset", SENSOR_OFFSET)
    return rg.build(**dict(zip([p[0] for p in PARAMETERS], x)), **options)


def residuals(x, **options):
    layout = layout_of(x, **options)
    rotor = rig_modes.project_rotor(layout)
    Kb = rig_modes.bearing_stiffness(rotor, [layout.stations["amb_DE"], layout.stations["amb_NDE"]],
                                     rg.TABLE_BEARING_STIFFNESS)
    f0 = reduced_frequencies(rotor, Kb, 0.0)[::2]
    f1 = reduced_frequencies(rotor, Kb, rg.TABLE_SPEED)
    params = dict(zip([p[0] for p in PARAMETERS], x))
    # the stack must sit between the journal and the central part: penalty if not
    h = params["lamination_length"] / 2
    overlap = max(0.0, params["journal_length"] - (params["amb_offset"] - h))
    shorter_end = rg.END_LENGTH - abs(params.get("end_asymmetry", 0.0))
    overlap += max(0.0, params["amb_offset"] + h - shorter_end)
    return np.concatenate([[MASS_WEIGHT * (rotor.total_mass - rg.TARGET_MASS) / rg.TARGET_MASS],
                           f0 / TARGET_0 - 1.0, f1 / TARGET_1 - 1.0, [100.0 * overlap]])


def minimax_residuals(x, **options):
    """r_i (|r_i| / 3 %)^3: least squares on these minimise sum r^8, close to max |r_i|."""
    r = residuals(x, **options)
    return r * (np.abs(r) / 0.03) ** 3


def fit(start=None, **options):
    """Least squares from ``start``, then the minimax refinement (the acceptance is on the
    worst frequency, and plain least squares leaves one frequency at 3.4 - 3.8 %)."""
    lower = [p[1] for p in PARAMETERS]
    upper = [p[2] for p in PARAMETERS]
    x0 = [p[3] for p in PARAMETERS] if start is None else start
    t = time.time()
    sol = least_squares(residuals, x0, bounds=(lower, upper), diff_step=1e-3, max_nfev=60,
                        kwargs=options)
    sol = least_squares(minimax_residuals, sol.x, bounds=(lower, upper), diff_step=1e-3,
                        max_nfev=40, kwargs=options)
    return sol, time.time() - t


def mode_nodes(layout, mode_index, stiffness=rg.TABLE_BEARING_STIFFNESS):
    """Axial positions (m) where the 0 rpm planar mode shape w(y) changes sign."""
    rotor = rig_modes.project_rotor(layout)
    Kb = rig_modes.bearing_stiffness(rotor, [layout.stations["amb_DE"], layout.stations["amb_NDE"]],
                                     stiffness)
    K = rotor.matrices["K_e"] + Kb
    w2, phi = scipy.linalg.eigh(K, rotor.matrices["M"], subset_by_index=[0, 15])
    # the planes are uncoupled at rest: take the w-plane member of each pair
    w_modes = [k for k in range(16) if np.linalg.norm(phi[1::4, k]) > np.linalg.norm(phi[0::4, k])]
    shape = phi[1::4, w_modes[mode_index]]
    y = rotor.node_positions
    out = []
    for i in range(len(y) - 1):
        if shape[i] == 0.0 or shape[i] * shape[i + 1] < 0:
            out.append(y[i] + (y[i + 1] - y[i]) * shape[i] / (shape[i] - shape[i + 1]))
    return np.array(out), np.sqrt(w2[w_modes[mode_index]]) / (2 * np.pi)


def report(layout, label):
    f0, _, rotor = rig_modes.project_frequencies(layout, 0.0)
    f1, fw, _ = rig_modes.project_frequencies(layout, rg.TABLE_SPEED)
    print(f"\n{label}: mass {rotor.total_mass:.3f} kg "
          f"({100 * (rotor.total_mass / rg.TARGET_MASS - 1):+.2f} % of 6.5 kg)")
    print(f"{'mode':10s} {'0 rpm':>16s} {'15 krpm bw':>16s} {'15 krpm fw':>16s}   (onboard / seed Hz, error %)")
    worst = 0.0
    for k, (mode, seed) in enumerate(rg.TABLE_4_1.items()):
        got = (f0[2 * k], f1[2 * k], f1[2 * k + 1])
        err = [100 * (g / s - 1) for g, s in zip(got, seed)]
        worst = max(worst, max(abs(e) for e in err))
        cells = " ".join(f"{g:7.1f}/{s:<5.0f}{e:+5.1f}" for g, s, e in zip(got, seed, err))
        print(f"{mode:10s} {cells}")
    flags = "".join("F" if v else "B" for v in fw)
    print(f"worst error {worst:.2f} %; whirl at 15 krpm (lowest first): {flags}")
    return worst


def _part(section, layout):
    d = section["outer_diameter"]
    if abs(d - rg.JOURNAL_DIAMETER) < 1e-9:
        return "TDB journal (34.8 mm, bored)"
    if abs(d - layout.parameters["lamination_core_diameter"]) < 1e-9:
        return "core under the lamination stack (bored)"
    if abs(d - rg.END_MAIN_DIAMETER) < 1e-9:
        return "50 mm main diameter (bored)"
    return "central part 25 mm"


def toml_tables(layout):
    """The [[shaft.sections]] tables of model.toml (as committed), then the stack tables and
    the stations as comments."""
    lines = []
    y = 0.0
    for s in layout.sections:
        y1 = y + s["length"]
        lines += [f"[[shaft.sections]]   # y = {1e3 * y:.2f} .. {1e3 * y1:.2f} mm: {_part(s, layout)}",
                  f'outer_diameter = "{1e3 * s["outer_diameter"]:.2f} mm"',
                  f'inner_diameter = "{1e3 * s["inner_diameter"]:.2f} mm"',
                  f'length = "{1e3 * s["length"]:.4f} mm"',
                  f"elements = {s['elements']}", 'material = "steel"', ""]
        y = y1
    for a in layout.added_masses:
        lines += [f"[added_masses.{a['name']}]",
                  f'start = "{1e3 * a["start"]:.4f} mm"', f'end = "{1e3 * a["end"]:.4f} mm"',
                  f'outer_diameter = "{1e3 * a["outer_diameter"]:.2f} mm"',
                  f'inner_diameter = "{1e3 * a["inner_diameter"]:.2f} mm"',
                  'material = "steel"', ""]
    for k, v in layout.stations.items():
        lines.append(f"# station {k}: {1e3 * v:.4f} mm")
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--compare", action="store_true",
                        help="also fit with the disc at 2/3 of the AMB span")
    parser.add_argument("--toml", action="store_true", help="print the model.toml tables")
    parser.add_argument("--no-fit", action="store_true", help="only report the committed fit")
    args = parser.parse_args(argv)
    names = [p[0] for p in PARAMETERS]
    if not args.no_fit:
        sol, seconds = fit(disc_reference="tdb")
        print(f"fit (disc at 2/3 of the TDB span): {sol.nfev} evaluations, {seconds:.1f} s")
        for n, v in zip(names, sol.x):
            print(f"  {n:26s} {1e3 * v:8.2f} mm")
        report(layout_of(sol.x, disc_reference="tdb"), "fitted")
        if args.compare:
            sol2, seconds = fit(disc_reference="amb")
            print(f"\nfit (disc at 2/3 of the AMB span): {sol2.nfev} evaluations, {seconds:.1f} s")
            for n, v in zip(names, sol2.x):
                print(f"  {n:26s} {1e3 * v:8.2f} mm")
            report(layout_of(sol2.x, disc_reference="amb"), "AMB-span reading")
    layout = rg.build(**FITTED)
    report(layout, "committed (FITTED, rounded)")
    for k, mode in ((2, "bending 1"), (3, "bending 2"), (4, "bending 3"), (5, "bending 4")):
        nodes, f = mode_nodes(layout, k)
        print(f"{mode} ({f:.0f} Hz) nodes at y = " + ", ".join(f"{1e3 * v:.1f}" for v in nodes) + " mm")
    print("stations: " + ", ".join(f"{k} {1e3 * v:.1f} mm" for k, v in layout.stations.items()))
    if args.toml:
        print(toml_tables(layout))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
