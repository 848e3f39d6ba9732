"""Energy conservation of the reduced rotor with damping, control and base motion off.

Oracle: for M q'' + Omega C_g q' + K q = 0 with C_g skew-symmetric (gyroscopic) and Omega
constant, E = 1/2 q'^T M q' + 1/2 q^T K q is constant (dE/dt = -Omega q'^T C_g q' = 0). Here
M = M_psi, K = K_psi (shaft) plus the linear bearings' 1/2 k (x^2 + z^2) at their stations.
"""

import dataclasses
from pathlib import Path

import casadi
import numpy as np
import pytest

from onboard.codegen.model import load_model
from onboard.codegen.rhs import build_system

MODELS = Path(__file__).resolve().parents[1] / "examples" / "models"
SPEED = 1000.0  # rad/s, gyroscopic coupling on (disc polar inertia 6.25e-3 kg m^2)


def conservative_jeffcott():
    model = load_model(MODELS / "jeffcott_rotor.toml")
    bearings = tuple(dataclasses.replace(b, damping_x=0.0, damping_z=0.0)
                     for b in model.linear_bearings)
    return dataclasses.replace(model, unbalances=(), gravity=False, linear_bearings=bearings,
                               reduction=None)


def energy(system, states, p):
    n = system.n_modes
    q, v = states[:n], states[n:2 * n]
    kinetic = 0.5 * np.einsum("it,ij,jt->t", v, system.basis.mass, v)
    strain = 0.5 * np.einsum("it,ij,jt->t", q, system.basis.stiffness, q)
    springs = 0.0
    for element in system.elements:
        name = element.stations()[0].name
        rows = system.station_rows[name]
        k_x = p[system.parameter_index(f"linear_bearings.{element.name}.stiffness_x")]
        k_z = p[system.parameter_index(f"linear_bearings.{element.name}.stiffness_z")]
        springs = springs + 0.5 * (k_x * (rows[0] @ q) ** 2 + k_z * (rows[1] @ q) ** 2)
    return kinetic + strain + springs


def run(duration, samples, reltol=1e-12):
    system = build_system(conservative_jeffcott(), n_modes=12)
    p = system.parameter_vector({"speed": SPEED})
    rng = np.random.default_rng(11)
    x0 = system.initial_state(q=rng.normal(size=12) * 1e-4 / np.arange(1, 13) ** 2,
                              q_dot=rng.normal(size=12) * 1e-2 / np.arange(1, 13))
    t = casadi.SX.sym("t")
    x = casadi.SX.sym("x", system.nx)
    integrator = casadi.integrator(
        "F", "cvodes", {"t": t, "x": x, "ode": system.rhs(t, x, casadi.SX(0, 1), p)}, 0.0,
        list(np.linspace(0.0, duration, samples)),
        {"abstol": 1e-2 * reltol, "reltol": reltol, "linear_multistep_method": "adams",
         "nonlinear_solver_iteration": "functional", "max_num_steps": 10**7})
    states = np.array(integrator(x0=x0)["xf"])
    e = energy(system, np.hstack([x0[:, None], states]), p)
    return e, system


def test_energy_is_conserved_short_run():
    # 0.2 s, five periods of the first mode (25.7 Hz) and ~700 of the 12th; Adams at
    # reltol 1e-12: drift measured 7.6e-9; tolerance 1e-7 of the initial energy
    e, system = run(0.2, 21)
    assert system.basis.matrices["C_g"].any()  # the gyroscopic term is really there
    assert np.max(np.abs(e / e[0] - 1)) < 1e-7


@pytest.mark.slow
def test_energy_is_conserved_long_run():
    # 20 s (500 periods of the first mode, ~38 000 of the 12th at 1.9 kHz): tolerance 1e-6
    # (integrator drift only). Adams at reltol 1e-12 drifts linearly, 1.7e-5 over 20 s
    # (measured 17 Dec 2026; dE/dt of the right-hand side itself is 1e-11 of E per second,
    # round-off); at reltol 1e-13 the drift is 1.7e-9 over 4 s, so 20 s stay far below 1e-6.
    e, _ = run(20.0, 41, reltol=1e-13)
    assert np.max(np.abs(e / e[0] - 1)) < 1e-6
