"""Linearisation of the engine's closed loop against the analytic rigid rotor on linear AMBs.

Model (written below, built by codegen): a short thick steel cylinder (50 mm x 200 mm) made
1e5 times stiffer than steel so that it moves as a rigid body: the poles' shift from the
rigid-body values scales as 1/E, measured 3e-6 (relative) at 1e4 times and 3e-8 at 1e6 times;
at 1e5 times it is ~3e-7, hence the 1e-5 tolerances below. Two identical AMBs at its ends with
collocated sensors, the linear law (eq. 2.18) and a PD (K_I = 0) with a filtered derivative.

Each AMB has two orthogonal action lines (45 and 135 deg), so its force on the rotor is
isotropic: F = (k_i A(s) C(s) + k_x) r = -H(s) r, with C(s) = K_P + K_D s / (1 + s / w_d) and
A(s) = 1 / (1 + s / w_a). With the bearings at +-a from the centre of mass:
    translation (x and z):  m s^2 + 2 H(s) = 0
    tilt (both planes):     Id s^2 + 2 a^2 H(s) = 0,   Id = m (L^2 / 12 + R^2 / 4)
Multiplying by (1 + s/w_d)(1 + s/w_a) gives two quartics: 16 closed-loop poles. The four
integrator states (K_I = 0) stay at s = 0.
"""

import math

import numpy as np
import pytest
from conftest import RIG_ELECTROMAGNET, steel_shaft

from onboard.codegen.model.load import load_model
from onboard.codegen.rhs import build_system
from onboard.design import sensitivity as sn
from onboard.simulate.linearise import Linearizer
from onboard.design.modal import modal_analysis

KP, KD, FD, FA = 7000.0, 4.0, 3000.0, 2000.0   # A/m, A s/m, Hz, Hz


def _linear_amb(side: str, position: str) -> str:
    """One AMB with the linear force law and two PD action lines at 45 and 135 deg."""
    return f"""
[ambs.{side}]
position = "{position}"
sensor = "{side}"
electromagnet = "rig"
bias_current = "1 A"
current_limits = ["0 A", "3 A"]
amplifier_bandwidth = "{FA} Hz"
force_law = "linear"
[[ambs.{side}.action_lines]]
name = "{side}_45"
angle = "45 deg"
controller = "pd"
[[ambs.{side}.action_lines]]
name = "{side}_135"
angle = "135 deg"
controller = "pd"
"""


MODEL = """
name = "rigid_rotor_on_linear_ambs"
gravity = GRAVITY

""" + steel_shaft("50 mm", "200 mm", 4, material="stiff_steel", young_modulus="2.1e16 Pa") \
    + """
[sensors.left]
position = "0 mm"
[sensors.right]
position = "200 mm"

[electromagnets.rig]
""" + RIG_ELECTROMAGNET + _linear_amb("left", "0 mm") + _linear_amb("right", "200 mm") + f"""
[controllers.pd]
proportional_gain = "{KP} A/m"
integral_gain = "INTEGRAL A/(m s)"
derivative_gain = "{KD} A s/m"
derivative_filter_frequency = "{FD} Hz"
"""

MASS = 7850 * math.pi / 4 * 0.05**2 * 0.2
DIAMETRAL = MASS * (0.2**2 / 12 + 0.025**2 / 4)
HALF_SPAN = 0.1


def build(tmp_path, gravity=False, integral=0.0):
    path = tmp_path / "model.toml"
    path.write_text(MODEL.replace("GRAVITY", "true" if gravity else "false")
                    .replace("INTEGRAL", repr(integral)))
    return build_system(load_model(path))


def analytic_poles(k_i, k_x):
    wd, wa = 2 * math.pi * FD, 2 * math.pi * FA
    fd, fa = np.array([1 / wd, 1.0]), np.array([1 / wa, 1.0])
    # H (1 + s/wd)(1 + s/wa) = -k_i (K_P (1 + s/wd) + K_D s) - k_x (1 + s/wd)(1 + s/wa)
    h = np.polysub(-k_i * np.polyadd(KP * fd, [KD, 0.0]), k_x * np.polymul(fd, fa))
    poles = []
    for inertia, arm in ((MASS, 1.0), (DIAMETRAL, HALF_SPAN)):
        char = np.polyadd(np.polymul([inertia, 0.0, 0.0], np.polymul(fd, fa)), 2 * arm**2 * h)
        poles += list(np.roots(char))
    return np.array(poles)


def test_closed_loop_poles_of_the_rigid_rotor_on_linear_ambs(tmp_path):
    system = build(tmp_path)
    lin = Linearizer(system).linearise(speed=0.0)
    assert lin.residual < 1e-9
    from onboard.codegen import amb
    magnet = load_model(tmp_path / "model.toml").ambs[0].electromagnet
    k_i = float(amb.current_stiffness(magnet, 1.0))
    k_x = float(amb.negative_stiffness(magnet, 1.0, 0.0))
    expected = analytic_poles(k_i, k_x)
    lam = np.linalg.eigvals(lin.state_matrix)
    # each analytic pole appears twice (x and z planes); match by nearest eigenvalue
    for pole in expected:
        distance = np.abs(lam - pole)
        assert np.sum(distance < 1e-5 * abs(pole)) == 2, (pole, np.sort(distance)[:3])
    # the remaining poles: four integrators at 0 and flexible modes far above 100 kHz
    rest = lam[[np.min(np.abs(lam[k] - expected)) > 1e-5 * abs(lam[k]) for k in range(len(lam))]]
    assert np.sum(np.abs(rest) < 1e-6) == 4
    assert np.all((np.abs(rest) < 1e-6) | (np.abs(rest) > 2 * np.pi * 1e5))
    assert len(lin.lines) == 4


def test_loop_breaking_pair_reproduces_the_transfer_function_sensitivity(tmp_path):
    # With the right bearing's lines and the other left line closed, opening line left_45:
    # translation and tilt couple. Independent route: the same loop built with
    # design.sensitivity.close_loop from the rigid-body plant written by hand, where the
    # open line's controller is removed and its disturbance input is explicit.
    system = build(tmp_path)
    lin = Linearizer(system).linearise(speed=0.0)
    from onboard.codegen import amb
    magnet = load_model(tmp_path / "model.toml").ambs[0].electromagnet
    k_i = float(amb.current_stiffness(magnet, 1.0))
    k_x = float(amb.negative_stiffness(magnet, 1.0, 0.0))
    # rigid body in one plane along the 45 deg line direction e: by symmetry of the two
    # orthogonal lines, the 45 deg lines of both bearings form a planar (translation y_c,
    # tilt) system decoupled from the 135 deg lines. Coordinates: displacement along e at
    # the left (yl) and right (yr) bearings: y_c = (yl + yr)/2, tilt = (yr - yl)/(2a).
    # m y_c'' = f_l + f_r ; Id tilt'' = a (f_r - f_l); f = k_i i + k_x y.
    # states (yl, yr, yl', yr'): M_b = T^T diag(m, Id) T with T = [[1/2, 1/2], [-1/2a, 1/2a]]
    t = np.array([[0.5, 0.5], [-0.5 / HALF_SPAN, 0.5 / HALF_SPAN]])
    m_b = t.T @ np.diag([MASS, DIAMETRAL]) @ t
    m_inv = np.linalg.inv(m_b)
    a_p = np.block([[np.zeros((2, 2)), np.eye(2)], [m_inv * k_x, np.zeros((2, 2))]])
    b_p = np.vstack([np.zeros((2, 2)), m_inv * k_i])
    c_p = np.hstack([np.eye(2), np.zeros((2, 2))])
    # controller C(s) = K_P + K_D s/(1 + s/wd) = (K_P + K_D wd) - K_D wd^2 / (s + wd);
    # amplifier A(s) = wa / (s + wa); both lines closed -> S of line 0 from close_loop
    wd, wa = 2 * math.pi * FD, 2 * math.pi * FA
    ac = -wd * np.eye(2)
    bc = np.eye(2)
    cc = -KD * wd**2 * np.eye(2)
    dc = (KP + KD * wd) * np.eye(2)
    amp = (-wa * np.eye(2), wa * np.eye(2), np.eye(2))
    a_cl, b_cl, c_cl = sn.close_loop(a_p, b_p, c_p, ac, bc, cc, dc, amplifier=amp)
    f = np.geomspace(1.0, 5000.0, 120)
    s = 2j * np.pi * f
    hand = sn.sensitivity_closed_loop(s, a_cl, b_cl[:, 0], c_cl[0])
    j = lin.lines.index("left.left_45")
    engine = sn.sensitivity_closed_loop(s, lin.state_matrix, lin.disturbance_inputs[:, j],
                                        lin.measured_rows[j])
    # rigid-body idealisation vs the (very stiff) FE rotor: 1e-5 (module docstring)
    np.testing.assert_allclose(engine, hand, rtol=1e-5)


def test_levitated_equilibrium_under_gravity(tmp_path):
    # Gravity on and an integral action: the sensors return to zero and each line carries
    # the static current that balances the weight. Per bearing m g / 2 upwards from two lines
    # at 45 and 135 deg (e = (sin b, cos b)): f_45 = -f_135 = m g / (2 sqrt 2), so with the
    # linear law at zero displacement i_45 = m g / (2 sqrt 2 k_i) = -i_135.
    system = build(tmp_path, gravity=True, integral=2.0e5)
    lin = Linearizer(system).linearise(speed=0.0)
    from onboard.codegen import amb
    model = load_model(tmp_path / "model.toml")
    k_i = float(amb.current_stiffness(model.ambs[0].electromagnet, 1.0))
    g = model.gravity_acceleration
    expected = MASS * g / (2 * math.sqrt(2) * k_i)
    for line, current in lin.static_currents.items():
        sign = 1.0 if line.endswith("_45") else -1.0
        assert current == pytest.approx(sign * expected, rel=1e-6), line
    displacement = np.array(system.outputs(0.0, lin.equilibrium, np.zeros(system.nu),
                                           lin.parameters)[0]).ravel()
    assert np.max(np.abs(displacement)) < 1e-12   # m: the integrators centre the rotor
    modes = modal_analysis(lin.state_matrix, lin.x_rows, lin.z_rows)
    assert not modes.unstable.any()


def test_linear_contact_stiffness_adds_the_coupled_rotor_tdb_modes(tmp_path):
    # A rotor resting in contact with its TDBs (seed 4.4.2), linearised: an isotropic contact
    # stiffness k at both bearing planes adds 2 k to the translation and 2 a^2 k to the tilt:
    #   translation: m s^2 + 2 (H(s) + k) = 0,  tilt: Id s^2 + 2 a^2 (H(s) + k) = 0
    system = build(tmp_path)
    from onboard.codegen import amb
    magnet = load_model(tmp_path / "model.toml").ambs[0].electromagnet
    k_i = float(amb.current_stiffness(magnet, 1.0))
    k_x = float(amb.negative_stiffness(magnet, 1.0, 0.0))
    contact = 2.0e6   # N/m, of the order of a ball-bearing TDB's radial stiffness
    lin = Linearizer(system).linearise(speed=0.0, contact_stiffness={"amb.left": contact,
                                                                      "amb.right": contact})
    # k adds to H: replace k_x by k_x - k in the analytic polynomial (H = ... - k_x (...))
    expected = analytic_poles(k_i, k_x - contact)
    lam = np.linalg.eigvals(lin.state_matrix)
    for pole in expected:
        assert np.sum(np.abs(lam - pole) < 1e-5 * abs(pole)) == 2, pole
