"""Figures of the model file without a simulation: Table 4.1 (whirl frequencies of the FE
rotor), Table 4.3 (linearised AMB), the lever-rule TDB loads and the drop's hand calculation.
"""

from __future__ import annotations

import math

import numpy as np

from .seed import G, RPM, SEED


def table_4_1(model, stiffness: float = 8e5, speed_rpm: float = 15000.0):
    """Whirl frequencies (Hz) of the full FE rotor on ``stiffness`` (N/m, x and z) at the AMB
    planes, at 0 rpm and ``speed_rpm``: {mode: (f0, backward, forward)} in Table 4.1 order.
    Undamped, gyroscopic matrix times the spin speed (seed 4.1.1)."""
    from onboard.codegen.assembly import assemble_model
    from onboard.design.modal import modal_analysis

    stations = [s.position for s in model.sensors] + [a.position for a in model.ambs]
    rotor = assemble_model(model, extra_positions=stations)
    M, G_, K = rotor.matrices["M"], rotor.matrices["C_g"], rotor.matrices["K_e"].copy()
    for amb in model.ambs:
        T = rotor.interpolation(amb.position)
        K += stiffness * (np.outer(T[0], T[0]) + np.outer(T[1], T[1]))
    n = rotor.n_dof
    Minv = np.linalg.inv(M)
    rows = [rotor.interpolation(y) for y in rotor.node_positions]
    x_rows = np.hstack([np.array([r[0] for r in rows]), np.zeros((len(rows), n))])
    z_rows = np.hstack([np.array([r[1] for r in rows]), np.zeros((len(rows), n))])

    def frequencies(speed):
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ (speed * G_)]])
        modes = modal_analysis(A, x_rows, z_rows)
        keep = modes.frequencies > 1.0
        return modes.frequencies[keep][:12]

    f0, f1 = frequencies(0.0), frequencies(speed_rpm * RPM)
    names = list(SEED["table_4_1"])
    return {name: (float(f0[2 * k]), float(f1[2 * k]), float(f1[2 * k + 1]))
            for k, name in enumerate(names)}, rotor


def lever_rule_loads(model, rotor) -> dict:
    """Static TDB loads (N) of the rigid rotor on its two TDBs: the weight m g shared by the
    lever rule about the centre of mass (first moment of the FE mass matrix)."""
    n = rotor.n_dof
    heave = np.zeros(n)
    pitch = np.zeros(n)
    for node, y in enumerate(rotor.node_positions):
        dofs = rotor.nodal_dofs(node)
        heave[dofs[1]] = 1.0
        pitch[dofs[1]] = y
        pitch[dofs[2]] = 1.0          # theta = dw/dy of w = y
    M = rotor.matrices["M"]
    mass = float(heave @ M @ heave)
    centre = float(heave @ M @ pitch) / mass
    tdbs = model.tdb_tables
    names = list(tdbs)
    from onboard.codegen.units import to_si
    y = {name: to_si(tdbs[name]["position"], "length") for name in names}
    a, b = names[0], names[1]
    span = y[b] - y[a]
    weight = mass * (model.gravity_acceleration if model.gravity else G)
    return {"mass": mass, "centre_of_mass": centre,
            a: weight * (y[b] - centre) / span, b: weight * (centre - y[a]) / span}


def drop_hand_calculation(model, rotor=None) -> dict:
    """Peak TDB load of the drop at rest by an energy balance (undamped, closed form,
    :func:`codegen.tdb.normal_laws.drop_peak_force`) for a rigid rotor whose weight each TDB
    carries by the lever rule, from the levitated centre (z = 0 at the TDB) to the bottom of
    the misaligned clearance (eq. 3.5 with the file's k_rd, k_brg, delta_rd)."""
    from onboard.codegen.tdb.config import parse_tdb
    from onboard.codegen.tdb.normal_laws import drop_peak_force

    if rotor is None:
        _, rotor = table_4_1(model)
    lever = lever_rule_loads(model, rotor)
    g = model.gravity_acceleration if model.gravity else G
    out = {}
    for name, table in model.tdb_tables.items():
        c = parse_tdb(name, table)
        mx, mz = c["misalignment_x"], c["misalignment_z"]
        # lowest point of the clearance circle reachable by a vertical fall from (0, 0)
        height = math.sqrt(max(c["clearance"] ** 2 - mx * mx, 0.0)) - mz
        mass = lever[name] / g
        out[name] = {"mass": mass, "drop_height": height,
                     "peak": drop_peak_force(mass, height, c["ribbon_stiffness"],
                                             c["bearing_stiffness"], c["ribbon_crushing"], g)}
    return out


def static_figures(model_file) -> dict:
    from onboard.codegen import amb as amb_laws
    from onboard.codegen.model import load_model

    model = load_model(model_file)
    table, rotor = table_4_1(model)
    ambs = model.ambs
    return {"table_4_1": table, "rotor_mass": float(rotor.total_mass),
            "current_stiffness": float(amb_laws.current_stiffness(ambs[0].electromagnet,
                                                                  ambs[0].bias_current)),
            "negative_stiffness": float(amb_laws.negative_stiffness(ambs[0].electromagnet,
                                                                    ambs[0].bias_current)),
            "lever_rule": lever_rule_loads(model, rotor),
            "drop_hand": drop_hand_calculation(model, rotor)}
