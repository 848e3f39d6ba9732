"""Four-DOF TDB model (seed 3.2.1) carrying a rigid mass under gravity.

Oracles: static equilibrium of the chain rotor / Hunt-Crossley / inner race / ball bearing /
outer race / ribbon (and housing contact once crushed) in closed form; force balance with
the Dahl ribbon; the sign of every contact force over the drop.
"""

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import brentq

from onboard.codegen.tdb import four_dof as fd
from onboard.codegen.tdb.config import parse_tdb
from onboard.codegen.tdb.dahl import envelopes

G = 9.80665
TABLE = {
    "position": 0.0, "law": "four_dof", "clearance": "100 um", "misalignment_x": "8 um",
    "misalignment_z": "20 um", "rotor_radius": "12.5 mm", "inertia": "1.4e-5 kg m^2",
    "contact_stiffness": 1e10, "restitution": 0.5, "impact_velocity": "50 mm/s",
    "inner_race_mass": "30 g", "outer_race_mass": "50 g", "bearing_stiffness": "6.1e7 N/m",
    "bearing_damping": "610 N s/m", "ribbon_stiffness": "3e6 N/m", "ribbon_damping": "1e3 N s/m",
    "ribbon_crushing": "20 um", "friction_coefficient": 0.2,
}


def _simulate(table, mass, t_end, n_out=400):
    cfg = parse_tdb("DE", table)
    n_race = len(fd.STATES) + (2 if cfg.ribbon_model == "dahl" else 0)
    s = ca.SX.sym("s", 4 + n_race + 1)
    p = dict(cfg.values)
    r = fd.four_dof(s[0], s[1], s[2], s[3], 0.0, s[-1], [s[4 + i] for i in range(n_race)], p,
                    friction_law=cfg.friction_law, ribbon_model=cfg.ribbon_model,
                    bearing_model=cfg.bearing_model, gravity_x=0.0, gravity_z=-G)
    fx, fz = r["force"]
    ode = ca.vertcat(s[2], s[3], fx / mass, fz / mass - G, *r["state_rates"],
                     r["race_acceleration"])
    x0 = np.zeros(s.shape[0])
    x0[[4, 8]] = p["misalignment_x"]      # races centred on the housing
    x0[[5, 9]] = p["misalignment_z"]
    x0[0], x0[1] = p["misalignment_x"], p["misalignment_z"]
    grid = np.linspace(0.0, t_end, n_out)[1:]
    F = ca.integrator("drop", "cvodes", {"x": s, "ode": ode}, 0.0, grid,
                      {"abstol": 1e-12, "reltol": 1e-9, "max_num_steps": 500000})
    xs = np.array(F(x0=x0)["xf"])
    signals = ca.Function("sig", [s], [r["normal_force"], r["housing_force"], *r["ribbon_force"]])
    fn, fh, rx, rz = (np.array(v).ravel() for v in signals.map(xs.shape[1])(xs))
    return cfg, grid, xs, fn, fh, rz


def test_static_chain_without_crushing():
    """Rotor 3.25 kg: z_or = h_z - W_all/k_rd, z_ir = z_or - (W + m_ir g)/k_brg,
    z_rotor = z_ir - delta_0 - (W/k_c)^(2/3), x all at h_x. Tolerance 0.5 % of each
    deflection (the last 0.1 s of a damped drop, mean)."""
    mass = 3.25
    cfg, t, xs, fn, fh, rz = _simulate(TABLE, mass, 0.6)
    p = cfg.values
    w, m_i, m_o = mass * G, p["inner_race_mass"], p["outer_race_mass"]
    z_or = p["misalignment_z"] - (w + (m_i + m_o) * G) / p["ribbon_stiffness"]
    z_ir = z_or - (w + m_i * G) / p["bearing_stiffness"]
    z_r = z_ir - p["clearance"] - (w / p["contact_stiffness"]) ** (2 / 3)
    tail = t > 0.5
    mean = xs[:, tail].mean(axis=1)
    assert np.ptp(xs[1, tail]) < 1e-8
    assert mean[9] - p["misalignment_z"] == pytest.approx(z_or - p["misalignment_z"], rel=5e-3)
    assert mean[5] - mean[9] == pytest.approx(z_ir - z_or, rel=5e-3)
    assert mean[1] - mean[5] == pytest.approx(z_r - z_ir, rel=5e-3)
    assert np.allclose(mean[[0, 4, 8]], p["misalignment_x"], atol=1e-9)
    assert fn[tail].mean() == pytest.approx(w, rel=1e-3)
    # the first impact (0.044 m/s) does crush the ribbon, as on the rig (seed 4.2.2: "the
    # peaks ... are related to the complete crushing of the ribbon"); at rest it is not
    assert np.max(fh) > 0.0
    assert np.max(fh[tail]) == 0.0
    assert np.min(fn) >= 0.0


def test_static_chain_with_crushed_ribbon():
    """Rotor 25 kg (245 N): the ribbon (k_rd u < 60 N at delta_rd) is crushed and the outer
    race rests on the housing: k_rd u + k_h (u - delta_rd)^(3/2) = W_all, solved by brentq.
    Tolerance 0.5 % on u."""
    mass = 25.0
    cfg, t, xs, fn, fh, rz = _simulate(TABLE, mass, 0.6)
    p = cfg.values
    w_all = (mass + p["inner_race_mass"] + p["outer_race_mass"]) * G
    u = brentq(lambda u: p["ribbon_stiffness"] * u + p["housing_stiffness"]
               * max(u - p["ribbon_crushing"], 0.0) ** 1.5 - w_all, 0.0, 1e-3, xtol=1e-15)
    tail = t > 0.5
    assert p["misalignment_z"] - xs[9, tail].mean() == pytest.approx(u, rel=5e-3)
    assert fh[tail].mean() == pytest.approx(w_all - p["ribbon_stiffness"] * u, rel=5e-3)
    assert min(np.min(fn), np.min(fh)) >= 0.0


def test_dahl_ribbon_carries_the_weight_inside_its_envelopes():
    """With the generalised Dahl ribbon, at rest the ribbon force balances the weight of
    rotor and races (0.5 %) and lies between h_l and h_u at the outer race deflection."""
    table = dict(TABLE, ribbon_model="dahl", dahl_slip_threshold=10.0, dahl_beta=1e6,
                 dahl_slip_stiffness=2e6)
    mass = 3.25
    cfg, t, xs, fn, fh, rz = _simulate(table, mass, 0.6)
    p = cfg.values
    tail = t > 0.5
    w_all = (mass + p["inner_race_mass"] + p["outer_race_mass"]) * G
    assert rz[tail].mean() == pytest.approx(w_all, rel=5e-3)   # upward on the outer race
    u = xs[9, tail].mean() - p["misalignment_z"]
    upper, lower = envelopes(u, p["dahl_slip_threshold"], p["dahl_slip_stiffness"])
    f_rd = -rz[tail].mean()       # ribbon state force (rz = -f_rd on the outer race)
    assert float(lower) - 1e-6 <= f_rd <= float(upper) + 1e-6
    assert np.min(fn) >= 0.0


def test_static_chain_with_hertzian_ball_bearing():
    """bearing_model = 'hertz': the races' relative deflection is ((W + m_ir g)/K_b)^(2/3)
    (eq. 2.49, zero clearance) with K_b of the rig's TDB (Guay); 0.5 %."""
    from onboard.codegen.tdb.ball_bearing import ACADEMIC_RIG_TDB
    k_b = ACADEMIC_RIG_TDB.bearing_constant("guay")
    table = {k: v for k, v in TABLE.items() if k not in ("bearing_stiffness",)}
    table.update(bearing_model="hertz", bearing_constant=k_b)
    mass = 3.25
    cfg, t, xs, fn, fh, rz = _simulate(table, mass, 0.6)
    p = cfg.values
    tail = t > 0.5
    expected = ((mass * G + p["inner_race_mass"] * G) / k_b) ** (2 / 3)
    assert xs[9, tail].mean() - xs[5, tail].mean() == pytest.approx(expected, rel=5e-3)
    assert fn[tail].mean() == pytest.approx(mass * G, rel=1e-3)
