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

if __name__ == "__main__":          # run as a script: one thread (the machine is shared);
    os.environ.setdefault("OMP_NUM_THREADS", "1")      # imported (tests): leave the
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # environment of the caller alone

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


def _section_tables(layout):
    """The [[shaft.sections]] tables of ``layout`` (lines of TOML, lengths in mm)."""
    lines, y = [], 0.0
    for s in layout.sections:
        y1 = y + s["length"]
        lines += [f"[[shaft.sections]]   # y = {1e3 * y:.2f} .. {1e3 * y1:.2f} mm: {_part(s, layout)}",
                  f'outer_diameter = "{1e3 * s["outer_diameter"]:.2f} mm"',
                  f'inner_diameter = "{1e3 * s["inner_diameter"]:.2f} mm"',
                  f'length = "{1e3 * s["length"]:.4f} mm"',
                  f"elements = {s['elements']}", 'material = "steel"', ""]
        y = y1
    return lines


def toml_tables(layout):
    """The [[shaft.sections]] tables of model.toml (as committed), then the stack tables and
    the stations as comments."""
    lines = _section_tables(layout)
    for a in layout.added_masses:
        lines += [f"[added_masses.{a['name']}]",
                  f'start = "{1e3 * a["start"]:.4f} mm"', f'end = "{1e3 * a["end"]:.4f} mm"',
                  f'outer_diameter = "{1e3 * a["outer_diameter"]:.2f} mm"',
                  f'inner_diameter = "{1e3 * a["inner_diameter"]:.2f} mm"',
                  'material = "steel"', ""]
    for k, v in layout.stations.items():
        lines.append(f"# station {k}: {1e3 * v:.4f} mm")
    return "\n".join(lines)


# ------------------------------------------------------------------ refit (issue 5)
#: The refit's free variables: the six dimensions above plus the DE coupling hub, separate
#: journal lengths, the TDB positions along their journals and the DE sensor offset
#: (name, lower, upper, start; m, kg, -). The NDE sensor stays 60 mm outboard of its AMB
#: (the seed's nodes of bending 3 and 4 between sensor and actuator).
REFIT_PARAMETERS = (
    ("amb_offset", 0.040, 0.140, 0.120),
    ("journal_length", 0.014, 0.100, 0.0703),
    ("journal_length_nde", 0.014, 0.100, 0.0703),
    ("end_bore", 0.0, 0.030, 0.0167),
    ("lamination_length", 0.015, 0.060, 0.0206),
    ("lamination_core_diameter", 0.030, 0.046, 0.0301),
    ("end_asymmetry", -0.040, 0.040, 0.0201),
    ("hub_mass", rg.HUB_MASS_BOUNDS[0], rg.HUB_MASS_BOUNDS[1], 0.3),
    ("tdb_fraction_de", 0.0, 1.0, 0.5),
    ("tdb_fraction_nde", 0.0, 1.0, 0.5),
    ("sensor_offset_de", 0.015, 0.045, 0.030),
)
REFIT_NAMES = tuple(p[0] for p in REFIT_PARAMETERS)
#: weight of the lever-rule residual (DE share of the weight - 1/2). Table 4.1 is the hard
#: target: with 0.6 or 0.3 the fit stopped at 3.2 - 3.3 % (issue 5 log in
#: docs/academic_rig_reconstruction.md); 0.1 (a 30 % share error counts like a 3 % miss)
#: still brought the resting loads within 10 %
COM_WEIGHT = 0.1
#: weight of the log residual of the linear 0.1 G standstill DE response (seed Table 4.8
#: numerical, 18 um at the DE sensor); the NDE one (10 um) was dropped: with it the fit
#: stopped above 3 % on Table 4.1 and the split did not move (the response follows the
#: mass distribution and the identical controllers). 0.02: a soft target
SPLIT_WEIGHT = 0.02
SPLIT_TARGET = (18e-6, 10e-6)        # m, seed Table 4.8 numerical rows at 0.1 G, DE / NDE
#: clearances between parts sharing the end (assumptions): a sensor target needs 10 mm of
#: free journal/body, so sensor and TDB centres are at least 5 + 5 + 2 mm apart
SENSOR_TDB_GAP = 0.012


def refit_layout(x, sides):
    v = dict(zip(REFIT_NAMES, x))
    return rg.build(amb_offset=v["amb_offset"], journal_length=v["journal_length"],
                    journal_length_nde=v["journal_length_nde"], end_bore=v["end_bore"],
                    lamination_length=v["lamination_length"],
                    lamination_core_diameter=v["lamination_core_diameter"],
                    end_asymmetry=v["end_asymmetry"], hub_mass=v["hub_mass"], tdb_side=sides,
                    tdb_fraction=(v["tdb_fraction_de"], v["tdb_fraction_nde"]),
                    sensor_offset=(v["sensor_offset_de"], SENSOR_OFFSET[1]))


def centre_of_mass(rotor):
    """Mass (kg) and centre of mass y (m) from the FE mass matrix (first moment of the heave
    mode, the same as validation.lever_rule_loads)."""
    n = rotor.n_dof
    heave, pitch = np.zeros(n), np.zeros(n)
    for node, y in enumerate(rotor.node_positions):
        d = rotor.nodal_dofs(node)
        heave[d[1]], pitch[d[1]], pitch[d[2]] = 1.0, y, 1.0
    M = rotor.matrices["M"]
    m = float(heave @ M @ heave)
    return m, float(heave @ M @ pitch) / m


class BearingLaw:
    """The file's AMB law at one frequency: f_z = k_x z_amb + k_i A(jw) C(jw) z_sensor
    (eq. 2.18 with the first-order amplifier and the controller of ``model_file``; with the
    45 / 135 deg lines and identical controllers the vertical plane sees one such line)."""

    def __init__(self, model_file, frequency=20.0, controller=None):
        from onboard.codegen import amb as amb_laws
        from onboard.codegen.controller import transfer_function
        from onboard.codegen.model import load_model

        model = load_model(model_file)
        amb = model.ambs[0]
        line = model.action_lines[0][1]
        controller = controller or model.controllers[line.controller]
        s = 2j * np.pi * frequency
        c = complex(transfer_function(controller)(s))
        wa = 2.0 * np.pi * amb.amplifier_bandwidth
        self.frequency = frequency
        self.k_x = float(amb_laws.negative_stiffness(amb.electromagnet, amb.bias_current))
        self.k_i = float(amb_laws.current_stiffness(amb.electromagnet, amb.bias_current))
        self.gain = self.k_i * wa / (s + wa) * c          # N/m, current path
        self.damping_ratio = model.reduction.damping_ratio if model.reduction else 0.0


def standstill_response(rotor, layout, law, acceleration=0.1 * 9.80665):
    """Linear vertical response amplitude (m) at the two sensor planes to a vertical base
    acceleration (m/s^2) at ``law.frequency``, rotor at rest, no contact, no gravity: the full
    FE rotor with the AMB law of :class:`BearingLaw` (seed eq. 2.4: base load -M r_z a).
    Structural damping is left out (0.2 %, negligible beside the controller's at 20 Hz)."""
    w = 2.0 * np.pi * law.frequency
    Z = (rotor.matrices["K_e"] - w * w * rotor.matrices["M"]).astype(complex)
    for side in ("DE", "NDE"):
        ta = rotor.interpolation(layout.stations[f"amb_{side}"])[1]
        ts = rotor.interpolation(layout.stations[f"sensor_{side}"])[1]
        Z -= law.k_x * np.outer(ta, ta) + law.gain * np.outer(ta, ts)
    r = np.zeros(rotor.n_dof)
    r[1::4] = 1.0
    q = np.linalg.solve(Z, -rotor.matrices["M"] @ r * acceleration)
    return tuple(abs(rotor.interpolation(layout.stations[f"sensor_{s}"])[1] @ q)
                 for s in ("DE", "NDE"))


def refit_penalty(layout):
    """Physical admissibility (m; 0 when admissible): stacks clear of the journals and
    inside their ends, sensors clear of the TDBs and stacks, hub inside its bounds."""
    p = layout.parameters
    st = layout.stations
    h = p["lamination_length"] / 2.0
    pen = 0.0
    for side in ("DE", "NDE"):
        a, b = st[f"amb_{side}"] - h, st[f"amb_{side}"] + h
        j0, j1 = layout.journals[side]
        pen += max(0.0, min(b, j1) - max(a, j0))             # stack on the journal
        pen += max(0.0, SENSOR_TDB_GAP - abs(st[f"sensor_{side}"] - st[f"tdb_{side}"]))
        pen += max(0.0, h + 0.005 - abs(st[f"sensor_{side}"] - st[f"amb_{side}"]))
    end_de = rg.END_LENGTH + p["end_asymmetry"]
    end_nde = rg.END_LENGTH - p["end_asymmetry"]
    # a stack may reach 0.5 mm past the end's face (a chamfer; below the 0.1 mm rounding of
    # the file's dimensions this is no constraint the fit should fight)
    pen += max(0.0, st["amb_DE"] + h - end_de - 5e-4)
    pen += max(0.0, rg.ROTOR_LENGTH - end_nde - (st["amb_NDE"] - h) - 5e-4)
    return pen


def refit_residuals(x, sides, law):
    layout = refit_layout(x, sides)
    rotor = rig_modes.project_rotor(layout)
    Kb = rig_modes.bearing_stiffness(rotor, [layout.stations["amb_DE"], layout.stations["amb_NDE"]],
                                     rg.TABLE_BEARING_STIFFNESS)
    f0 = reduced_frequencies(rotor, Kb, 0.0)[::2]
    f1 = reduced_frequencies(rotor, Kb, rg.TABLE_SPEED)
    m, y_cg = centre_of_mass(rotor)
    a, b = layout.stations["tdb_DE"], layout.stations["tdb_NDE"]
    share_de = (b - y_cg) / (b - a)
    de, nde = standstill_response(rotor, layout, law)
    return np.concatenate([
        [MASS_WEIGHT * (m - rg.TARGET_MASS) / rg.TARGET_MASS],
        f0 / TARGET_0 - 1.0, f1 / TARGET_1 - 1.0,
        [COM_WEIGHT * (share_de - 0.5)],
        [SPLIT_WEIGHT * np.log(de / SPLIT_TARGET[0])],
        [100.0 * refit_penalty(layout)]])


def refit(sides, law, start=None, nfev=(30, 20), fixed=None):
    """Least squares then the minimax refinement (as :func:`fit`) on the refit residuals,
    with the TDB journals on ``sides`` and the variables of ``fixed`` (name -> value) held;
    deterministic (fixed start, finite differences). Returns (full x, nfev, seconds)."""
    fixed = fixed or {}
    free = [k for k, n in enumerate(REFIT_NAMES) if n not in fixed]
    full = np.array([fixed.get(p[0], p[3]) for p in REFIT_PARAMETERS], dtype=float)
    if start is not None:
        full[free] = np.asarray(start, dtype=float)[free]
    lower = np.array([REFIT_PARAMETERS[k][1] for k in free])
    upper = np.array([REFIT_PARAMETERS[k][2] for k in free])

    def expand(z):
        x = full.copy()
        x[free] = z
        return x

    def plain(z):
        return refit_residuals(expand(z), sides, law)

    def minimax(z):
        r = plain(z)
        return r * (np.abs(r) / 0.03) ** 3

    t = time.time()
    z0 = np.clip(full[free], lower, upper)
    sol = least_squares(plain, z0, bounds=(lower, upper), diff_step=1e-3, max_nfev=nfev[0])
    nf = sol.nfev
    sol = least_squares(minimax, sol.x, bounds=(lower, upper), diff_step=1e-3, max_nfev=nfev[1])
    return expand(sol.x), nf + sol.nfev, time.time() - t


def refit_summary(x, sides, law):
    layout = refit_layout(x, sides)
    rotor = rig_modes.project_rotor(layout)
    r = refit_residuals(x, sides, law)
    m, y_cg = centre_of_mass(rotor)
    a, b = layout.stations["tdb_DE"], layout.stations["tdb_NDE"]
    de, nde = standstill_response(rotor, layout, law)
    g = 9.80665
    return dict(worst_frequency=float(np.max(np.abs(r[1:19]))), mass=m, centre=y_cg,
                rest_de=m * g * (b - y_cg) / (b - a), rest_nde=m * g * (y_cg - a) / (b - a),
                response_de=de, response_nde=nde, penalty=refit_penalty(layout),
                stations=dict(layout.stations), journals=dict(layout.journals))


def geometry_toml(layout):
    """The geometry tables of model.toml for ``layout`` (shaft sections, disc, coupling hub,
    lamination stacks, unbalance on the disc, sensors), between GEOMETRY markers."""
    lines = ["# GEOMETRY_BEGIN (written by examples/academic_rig/reconstruct_geometry.py --write)"]
    lines += _section_tables(layout)
    disc = layout.stations["disc"]
    lines += ["[discs.disc]                 # seed 4.1.1; the 25 mm shaft runs through it",
              f'position = "{1e3 * disc:.4f} mm"', 'outer_diameter = "120 mm"',
              'inner_diameter = "25 mm"', 'thickness = "25 mm"', 'material = "steel"', ""]
    for d in layout.discs:
        if d["name"] == "coupling_hub":
            lines += [f"[discs.coupling_hub]          # DE half of the flexible coupling (assumption): steel "
                      f"{1e3 * rg.HUB_OUTER_DIAMETER:.0f} x {1e3 * rg.HUB_BORE:.0f} mm, "
                      f"{1e3 * d['length']:.1f} mm long, overhanging",
                      'position = "0 mm"', f'mass = "{d["mass"]:.4f} kg"',
                      f'diametral_inertia = "{d["diametral_inertia"]:.4e} kg m^2"   # about the node',
                      f'polar_inertia = "{d["polar_inertia"]:.4e} kg m^2"', ""]
    for a in layout.added_masses:
        lines += [f"[added_masses.{a['name']}]    # laminated ring, mass without stiffness",
                  f'start = "{1e3 * a["start"]:.4f} mm"', f'end = "{1e3 * a["end"]:.4f} mm"',
                  f'outer_diameter = "{1e3 * a["outer_diameter"]:.2f} mm"',
                  f'inner_diameter = "{1e3 * a["inner_diameter"]:.2f} mm"',
                  'material = "steel"', ""]
    lines += ["[unbalances.disc]            # seed 4.3: 32 g mm at 0 deg in every base-motion test",
              f'position = "{1e3 * disc:.4f} mm"     # (the 17 g mm run-up of 4.2.1 is a scenario override)',
              'mass_radius = "32 g mm"', 'phase = "0 deg"', "",
              "[sensors.DE]                 # inboard of the DE AMB (assumption, see the header)",
              f'position = "{1e3 * layout.stations["sensor_DE"]:.4f} mm"', "",
              "[sensors.NDE]                # 60 mm outboard of the NDE AMB",
              f'position = "{1e3 * layout.stations["sensor_NDE"]:.4f} mm"',
              "# GEOMETRY_END"]
    return "\n".join(lines)


def write_model(layout, path):
    """Put ``layout`` into the model file at ``path``: the GEOMETRY block and the AMB and TDB
    positions (the rest of the file, controller and TDB data, is kept)."""
    import re
    text = open(path).read()
    text = re.sub(r"# GEOMETRY_BEGIN.*?# GEOMETRY_END", lambda _: geometry_toml(layout), text,
                  flags=re.S)
    for table, station in (("ambs.DE", "amb_DE"), ("ambs.NDE", "amb_NDE"),
                           ("tdb.DE", "tdb_DE"), ("tdb.NDE", "tdb_NDE")):
        text, n = re.subn(r"(\[" + re.escape(table) + r"\]\s*\nposition = )\"[^\"]*\"",
                          lambda m: m.group(1) + f'"{1e3 * layout.stations[station]:.4f} mm"', text)
        if n != 1:
            raise ValueError(f"{path}: [{table}] position not found")
    open(path, "w").write(text)


#: start of the refit: the former fit (FITTED) with the lightest hub
REFIT_START = (0.12, 0.0703, 0.0703, 0.0167, 0.0206, 0.0301, 0.0201, 0.15, 0.5, 0.5, 0.03)
#: identification of the DE TDB position (the one transient target): TDB centre distance
#: (m) from the DE extremity, the TDB at the inboard end of its outboard journal
#: (journal = distance + 7 mm). Scanned: 60, 70, 77, 90 mm (docs); committed 60 mm
IDENTIFY_DISTANCES = (0.060, 0.070, 0.077, 0.090)
TDB_DE_DISTANCE = 0.060
SIDES = ("outboard", "outboard")

#: the refitted geometry committed in model.toml (refit at TDB_DE_DISTANCE, rounded to
#: 0.1 mm, 1 g, 0.001; printed by --refit)
REFITTED = dict(amb_offset=0.1155, journal_length=0.067, journal_length_nde=0.0759,
                end_bore=0.0188, lamination_length=0.0193, lamination_core_diameter=0.0322,
                end_asymmetry=0.0259, hub_mass=0.105, tdb_fraction_de=1.0,
                tdb_fraction_nde=0.59, sensor_offset_de=0.0166)


def refitted_layout(values=REFITTED):
    return refit_layout([values[n] for n in REFIT_NAMES], SIDES)


def identification_fixed(distance):
    return dict(journal_length=distance + TDB_MARGIN_TOTAL, tdb_fraction_de=1.0)


#: the TDB at the inboard end of its journal: journal = TDB centre + 5 mm + 2 mm margin
TDB_MARGIN_TOTAL = rg.TDB_WIDTH / 2.0 + rg.TDB_MARGIN


def run_refit(law, distance=TDB_DE_DISTANCE):
    """The two-stage refit (deterministic): all variables free from REFIT_START, then with
    the DE TDB at ``distance`` from the extremity. Returns (x, evaluations, seconds)."""
    x1, n1, t1 = refit(SIDES, law, start=REFIT_START, nfev=(80, 100))
    x2, n2, t2 = refit(SIDES, law, start=x1, nfev=(80, 100), fixed=identification_fixed(distance))
    return x2, n1 + n2, t1 + t2, x1


def drop_peak(layout, scratch):
    """Drop at rest (scenarios/drop_at_rest.toml, 0.01 ms output as in onboard report) with
    ``layout`` written into a copy of this directory in ``scratch``: run_metrics dict."""
    import shutil

    from onboard.validation import Run, run_metrics, simulate_run
    here = os.path.dirname(os.path.abspath(__file__))
    shutil.copytree(here, scratch, dirs_exist_ok=True,
                    ignore=shutil.ignore_patterns("__pycache__", "out"))
    write_model(layout, os.path.join(scratch, "model.toml"))
    ds, _, _ = simulate_run(Run("drop_at_rest", "drop", "drop_at_rest.toml", output_step=1e-5,
                                start_time=0.9), scratch)
    return run_metrics(ds, 0.9)


def print_refit(x, law, label):
    s = refit_summary(x, SIDES, law)
    print(f"{label}: " + ", ".join(f"{n} {v:.4g}" for n, v in zip(REFIT_NAMES, x)))
    print(f"  worst Table 4.1 error {100 * s['worst_frequency']:.2f} %, mass {s['mass']:.3f} kg, "
          f"centre of mass {1e3 * s['centre']:.1f} mm, lever rule {s['rest_de']:.1f} / "
          f"{s['rest_nde']:.1f} N, linear 0.1 G response {1e6 * s['response_de']:.1f} / "
          f"{1e6 * s['response_nde']:.1f} um (seed 18 / 10)")
    print("  stations: " + ", ".join(f"{k} {1e3 * v:.1f}" for k, v in s["stations"].items()) + " mm")
    return s


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--compare", action="store_true",
                        help="also fit with the disc at 2/3 of the AMB span")
    parser.add_argument("--toml", action="store_true", help="print the model.toml tables")
    parser.add_argument("--no-fit", action="store_true", help="only report the committed fit")
    parser.add_argument("--refit", action="store_true",
                        help="issue 5 refit (hub, TDB positions, sensor, centre of mass)")
    parser.add_argument("--identify", action="store_true",
                        help="also scan the DE TDB position with the drop transient (~3 min)")
    parser.add_argument("--write", action="store_true", help="write REFITTED into model.toml")
    args = parser.parse_args(argv)
    here = os.path.dirname(os.path.abspath(__file__))
    if args.refit or args.identify or args.write:
        import tune_pid
        # the refit's 20 Hz law: the controller before the refit (tune_pid.FORMER_DESIGN), so
        # that the geometry does not depend on the PID redesigned on it afterwards
        law = BearingLaw(os.path.join(here, "model.toml"),
                         controller=tune_pid.controller_of(tune_pid.FORMER_DESIGN))
        if args.refit:
            x, n, t, x_free = run_refit(law)
            print(f"refit: {n} evaluations, {t:.0f} s")
            print_refit(x_free, law, "all free")
            print_refit(x, law, f"DE TDB at {1e3 * TDB_DE_DISTANCE:.0f} mm")
        if args.identify:
            import tempfile
            with tempfile.TemporaryDirectory() as tmp:
                x1, _, _ = refit(SIDES, law, start=REFIT_START, nfev=(80, 100))
                for d in IDENTIFY_DISTANCES:
                    x, _, _ = refit(SIDES, law, start=x1, nfev=(80, 100), fixed=identification_fixed(d))
                    print_refit(x, law, f"DE TDB at {1e3 * d:.0f} mm")
                    m = drop_peak(refit_layout(x, SIDES), os.path.join(tmp, f"d{1e3 * d:.0f}"))
                    print(f"  drop at rest: peak {m['peak_load_DE']:.1f} / {m['peak_load_NDE']:.1f} N, "
                          f"resting {m['resting_load_DE']:.1f} / {m['resting_load_NDE']:.1f} N")
        layout = refitted_layout()
        report(layout, "committed (REFITTED, rounded)")
        print_refit([REFITTED[k] for k in REFIT_NAMES], law, "committed")
        for k, mode in ((2, "bending 1"), (3, "bending 2"), (4, "bending 3"), (5, "bending 4")):
            nodes, f = mode_nodes(layout, k)
            print(f"{mode} ({f:.0f} Hz) nodes at y = " + ", ".join(f"{1e3 * v:.1f}" for v in nodes) + " mm")
        if args.write:
            write_model(layout, os.path.join(here, "model.toml"))
            print("written to model.toml")
        return 0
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
