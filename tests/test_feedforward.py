"""Base-acceleration feedforward of codegen.amb_element (controller field
``base_acceleration_gain`` K_ff, A s^2/m) against a closed form.

Rigid rotor on two linear AMBs, base acceleration a(t) = a0 sin(w t) along z. In the base
frame the rotor's relative motion q obeys m q'' = sum of AMB forces - m a (inertial load);
each line adds k_i H(jw) K_ff (a . e) along e (H = 1/(1 + jw/w_b) the amplifier), and the two
orthogonal lines of an AMB sum (a . e) e to a. For a symmetric rotor each AMB carries m/2, so

    K_ff = alpha (m/2) / k_i        (negative: the seed's k_i < 0, codegen.amb)

leaves the inertial forcing -m a (1 - alpha H(jw)); by linearity every relative displacement
is scaled by |1 - alpha H(jw)| whatever the controller. The rotor: the benchmark model's
AMBs, sensors and controller on a uniform 32 mm steel shaft (symmetric about mid-span, m from
rho pi d^2 L / 4, no disc, no added masses), Young's modulus x1000 so that its bending modes
(> 5 kHz) leave the 4 kept modes rigid, gravity off. The steady-state response is the exact
harmonic solution (jw I - A) X = b of the built right-hand side (affine in x: A by columns,
b from the right-hand side at x = 0 at the sine's crest).
"""

import math
from pathlib import Path
import tomllib

import casadi
import numpy as np
import pytest

from onboard.codegen import amb
from onboard.codegen.base_motion import BaseMotion, Sine
from onboard.codegen.model.load import model_from_dict
from onboard.codegen.rhs import build_system

MODELS = Path(__file__).resolve().parents[1] / "examples" / "models"
DIAMETER, LENGTH, DENSITY = 0.032, 0.645, 7850.0


def rigid_symmetric_data(gain) -> dict:
    """Model-file data of the rigid symmetric rotor (benchmark AMBs and controller on a
    stiffened uniform shaft, gravity off, linear law) with feedforward gain ``gain``."""
    data = tomllib.loads((MODELS / "benchmark_amb_rotor.toml").read_text())
    data["gravity"] = False
    data["reduction"]["modes"] = 4
    data["materials"]["steel"]["young_modulus"] = "210000 GPa"
    data["shaft"]["sections"] = [{"outer_diameter": "32 mm", "length": "645 mm",
                                  "elements": 20, "material": "steel"}]
    for key in ("discs", "added_masses", "unbalances"):
        data.pop(key, None)
    data["sensors"]["NDE"]["position"] = f"{645 - 120.4} mm"
    data["ambs"]["NDE"]["position"] = f"{645 - 75.25} mm"
    for name in ("DE", "NDE"):
        data["ambs"][name]["force_law"] = "linear"
    data["controllers"]["augmented_pid"]["base_acceleration_gain"] = gain
    return data


def rigid_symmetric_model(gain):
    return model_from_dict(rigid_symmetric_data(gain))


def steady_amplitude(gain, frequency, acceleration=1.0):
    """|relative z displacement| (m) at the DE sensor under a0 sin(w t) along z0."""
    model = rigid_symmetric_model(gain)
    motion = BaseMotion((Sine("shake", "z0", acceleration, frequency),))
    system = build_system(model, base_motion=motion)
    p = np.asarray(system.parameter_vector({}), float)
    n = system.nx
    mapped = system.rhs.map(n + 1)
    columns = np.hstack([np.zeros((n, 1)), np.eye(n)])
    values = np.array(mapped(np.zeros((1, n + 1)), columns, casadi.DM(0, n + 1),
                             np.repeat(p[:, None], n + 1, axis=1)))
    a_matrix = values[:, 1:] - values[:, :1]
    crest = 0.25 / frequency
    forcing = np.array(system.rhs(crest, np.zeros(n), casadi.DM(0, 1), p)).ravel()
    omega = 2 * math.pi * frequency
    phasor = np.linalg.solve(1j * omega * np.eye(n) - a_matrix, forcing)  # of sin(w t)
    x = casadi.SX.sym("x", n)
    out = system.outputs(0.0, x, casadi.SX(system.nu, 1), p)
    names = [spec.name for spec in system.output_layout]
    displacement = out[names.index("displacement")]
    c_matrix = np.array(casadi.Function("c", [x], [casadi.jacobian(displacement, x)])(0))
    coords = system.output_layout[names.index("displacement")].coords
    response = c_matrix @ phasor
    return np.abs(response), coords, model


def test_gain_is_read_from_p_and_default_zero_changes_nothing():
    """The gain is an entry of p that the right-hand side reads (one build serves a sweep),
    default 0 (off),
    and a non-zero p entry changes the forcing under base acceleration."""
    model = rigid_symmetric_model(0.0)
    motion = BaseMotion((Sine("shake", "z0", 1.0, 20.0),))
    system = build_system(model, base_motion=motion)
    name = "controllers.augmented_pid.base_acceleration_gain"
    assert name in system.parameter_names and name in system.parameters_read()
    p0 = system.parameter_vector({})
    assert p0[system.parameter_index(name)] == 0.0
    x = np.linspace(-1e-6, 1e-6, system.nx)
    crest = 0.25 / 20.0
    default = np.array(system.rhs(crest, x, casadi.DM(0, 1), p0)).ravel()
    changed = np.array(system.rhs(crest, x, casadi.DM(0, 1),
                                  system.parameter_vector({name: -0.02}))).ravel()
    assert not np.allclose(default, changed, rtol=0, atol=1e-12)


@pytest.mark.parametrize("alpha, frequency", [(1.0, 20.0), (0.5, 20.0), (1.0, 100.0)])
def test_cancelling_gain_reduces_displacement_by_predicted_factor(alpha, frequency):
    """Ratio with / without feedforward = |1 - alpha H(jw)|, H the amplifier (2 kHz).
    Tolerance 1e-3 relative: the stiffened shaft's bending (first bending mode above 5 kHz,
    its quasi-static share ~ (f_rigid / f_bending)^2 ~ 1e-4) makes the rotor rigid only
    approximately; a wrong sign of K_ff would give |1 + alpha H| ~ 2, a wrong m_share 2x off
    a ratio ~0.5 at alpha = 1."""
    model = rigid_symmetric_model(0.0)
    bias = model.ambs[0].bias_current
    current_stiffness = amb.current_stiffness(model.ambs[0].electromagnet, bias)
    mass = DENSITY * math.pi / 4 * DIAMETER**2 * LENGTH
    gain = alpha * 0.5 * mass / current_stiffness
    off, coords, _ = steady_amplitude(0.0, frequency)
    on, _, _ = steady_amplitude(gain, frequency)
    bandwidth = model.ambs[0].amplifier_bandwidth
    amplifier = 1.0 / (1.0 + 1j * frequency / bandwidth)
    predicted = abs(1.0 - alpha * amplifier)
    significant = off > 1e-3 * off.max()
    ratio = on[significant] / off[significant]
    print(f"alpha {alpha} f {frequency} Hz: K_ff {gain:.4e} A s^2/m, m {mass:.4f} kg, "
          f"k_i {current_stiffness:.2f} N/A, ratio {ratio.min():.6f}..{ratio.max():.6f}, "
          f"predicted {predicted:.6f}")
    assert gain < 0.0
    assert ratio == pytest.approx(np.full(ratio.shape, predicted), rel=1e-3)


def test_absent_field_means_no_feedforward_and_no_p_entry():
    """A model file without base_acceleration_gain has no feedforward: the gain is neither
    in p nor in Model.parameters() (an entry that changes nothing would be a silent default);
    giving the field, even 0, switches the structure on."""
    from onboard.codegen.model import load_model
    model = load_model(MODELS / "benchmark_amb_rotor.toml")
    controller = model.controllers["augmented_pid"]
    assert not controller.base_acceleration_feedforward
    name = "controllers.augmented_pid.base_acceleration_gain"
    assert name not in model.parameters()
    assert name not in build_system(model).parameter_names
    on = rigid_symmetric_model(0.0)
    assert on.controllers["augmented_pid"].base_acceleration_feedforward
    assert name in on.parameters()
