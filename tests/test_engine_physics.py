"""Physics of the engine (codegen.rhs + assembly + reduction + force elements) against closed
forms: Euler-Bernoulli frequencies, base-excited rigid rotor, rotating-base whirl, constant
base acceleration vs gravity, AMB negative stiffness and PID dynamic stiffness.

Time responses use CasADi's CVODES on the SX right-hand side (the compiled driver of part B
is tested in its own files); tolerances are stated in each test.
"""

import dataclasses
import math
from pathlib import Path

import casadi
import numpy as np
import pytest

from onboard.codegen.base_motion import BaseMotion, Constant, Sine
from onboard.codegen.model import load_model
from onboard.codegen.model.load import model_from_dict
from onboard.codegen.model.schema import Unbalance
from onboard.codegen.rhs import build_system

MODELS = Path(__file__).resolve().parents[1] / "examples" / "models"


# ---- helpers --------------------------------------------------------------------------------
def harmonic_base(axis="z0"):
    """Part A's base motion: a sine of the base acceleration on one translation."""
    return BaseMotion((Sine("shake", axis, 0.0, 1.0),))


def constant_base():
    """Part A's constant items: base accelerations along x and z, base rate omega_y."""
    return BaseMotion((Constant("ax", "x0", 0.0), Constant("az", "z0", 0.0),
                       Constant("turn", "omega_y", 0.0)))


def simulate(system, p, x0, times):
    """States at ``times`` (n_x, n_t) by CVODES with tight tolerances."""
    t = casadi.SX.sym("t")
    x = casadi.SX.sym("x", system.nx)
    ps = casadi.SX.sym("p", system.np)
    ode = system.rhs(t, x, casadi.SX(0, 1), ps)
    integrator = casadi.integrator("F", "cvodes", {"t": t, "x": x, "p": ps, "ode": ode},
                                   0.0, list(times),
                                   {"abstol": 1e-13, "reltol": 1e-10, "max_num_steps": 200000})
    return np.array(integrator(x0=x0, p=p)["xf"])


def outputs_at(system, name, times, states, p):
    """Output ``name`` at every time, (n_t, size), one vectorised call."""
    index = [spec.name for spec in system.output_layout].index(name)
    mapped = system.outputs.map(len(times))
    values = mapped(np.asarray(times)[None, :], states, casadi.DM(0, len(times)),
                    np.repeat(np.asarray(p)[:, None], len(times), axis=1))
    return np.array(values[index]).T


def affine_jacobian(system, p):
    """d xdot / dx of a right-hand side that is affine in x (linear bearings, no AMB
    nonlinearity): columns rhs(e_i) - rhs(0), exact for such systems and much faster than
    the symbolic Jacobian of a model with hundreds of states."""
    n = system.nx
    mapped = system.rhs.map(n + 1)
    X = np.hstack([np.zeros((n, 1)), np.eye(n)])
    values = np.array(mapped(np.zeros((1, n + 1)), X, casadi.DM(0, n + 1),
                             np.repeat(np.asarray(p)[:, None], n + 1, axis=1)))
    return values[:, 1:] - values[:, :1]


def harmonic_amplitude(times, signal, omega):
    """Least-squares amplitude of the omega component (with an offset) of ``signal``."""
    A = np.column_stack([np.cos(omega * times), np.sin(omega * times), np.ones_like(times)])
    coefficients = np.linalg.lstsq(A, signal, rcond=None)[0]
    return math.hypot(coefficients[0], coefficients[1])


def shaken_amplitude(system, a, omega, times, stations, settled):
    """Amplitude (m) at omega (rad/s) of the mean vertical displacement w of two output
    ``stations`` relative to the base, under the harmonic base acceleration of
    ``harmonic_base`` with amplitude ``a`` (m/s^2); fitted over ``times >= settled`` (s),
    after the transient (CVODES from the initial state). Returns (amplitude, the
    displacement outputs (n_t, 2 n_stations: u, w per station), the mean w (n_t))."""
    p = system.parameter_vector({"shake.amplitude": a, "shake.frequency": omega / (2 * math.pi)})
    states = simulate(system, p, system.initial_state(), times)
    d = outputs_at(system, "displacement", times, states, p)
    names = system.output_layout[0].coords["station"]
    w = 0.5 * (d[:, 2 * names.index(stations[0]) + 1] + d[:, 2 * names.index(stations[1]) + 1])
    window = times >= settled
    return harmonic_amplitude(times[window], w[window], omega), d, w


def rotor_mass(d, length, density=7850.0):
    return density * math.pi / 4 * d**2 * length


# ---- tests ----------------------------------------------------------------------------------
def test_simply_supported_shaft_matches_euler_bernoulli():
    # oracle: f_n = (n pi / L)^2 sqrt(E I / (rho A)) / (2 pi), n = 1, 2, 3. The model is a
    # 1 m x 10 mm steel shaft, 20 Timoshenko elements, on 1e10 N/m end springs (see the
    # model file). Tolerance 0.5 % (issue 3); shear and rotary inertia lower f_n: measured
    # -0.012 %, -0.048 %, -0.105 % for n = 1, 2, 3.
    model = load_model(MODELS / "simply_supported_shaft.toml")
    system = build_system(model)
    p = system.parameter_vector()
    eigenvalues = np.linalg.eigvals(affine_jacobian(system, p))
    frequencies = np.sort(np.abs(eigenvalues.imag[eigenvalues.imag > 1e-3])) / (2 * math.pi)
    d, L, E, rho = 0.01, 1.0, 210e9, 7850.0
    I, A = math.pi * d**4 / 64, math.pi * d**2 / 4
    for n in (1, 2, 3):
        exact = (n * math.pi / L) ** 2 * math.sqrt(E * I / (rho * A)) / (2 * math.pi)
        # every frequency appears twice (x and z planes)
        assert frequencies[2 * (n - 1)] == pytest.approx(exact, rel=5e-3)
        assert frequencies[2 * (n - 1) + 1] == pytest.approx(exact, rel=5e-3)


def test_rigid_rotor_on_springs_under_harmonic_vertical_base_acceleration():
    # oracle: relative displacement amplitude m a / |2k - m w^2 + i 2c w| (two springs k, c,
    # rigid rotor). Tolerance 1 % (issue 3). Measured +0.22 %: the 50 x 200 mm cylinder's
    # own bending/shear compliance (its translation mode is at 128.05 Hz, the rigid value
    # sqrt(2k/m) is 128.19 Hz). Transient (decay rate 65 1/s) is below 1e-4 after 0.15 s,
    # the fit window starts at 0.16 s.
    model = load_model(MODELS / "rigid_rotor_on_springs.toml")
    # 8 modes: the 4 rigid-body modes on the springs and the first bending pair (5.8 kHz);
    # the truncated modes change the quasi-static response by < (128 Hz / 5.8 kHz)^2
    system = build_system(model, base_motion=harmonic_base("z0"), n_modes=8)
    m = rotor_mass(0.05, 0.2)
    k, c = 1e6, 200.0
    omega = 2 * math.pi * 90.0
    a = 2.0
    measured, z, middle = shaken_amplitude(system, a, omega, np.linspace(0.0, 0.26, 2601),
                                           ("left", "right"), settled=0.16)
    expected = m * a / abs(2 * k - m * omega**2 + 1j * 2 * c * omega)
    assert measured == pytest.approx(expected, rel=1e-2)
    # and no horizontal motion from a vertical excitation (isotropic springs): round-off
    assert np.max(np.abs(z[:, 0])) < 1e-9 * np.max(np.abs(middle))


def _jeffcott(polar_inertia=0.0):
    model = load_model(MODELS / "jeffcott_rotor.toml")
    discs = tuple(dataclasses.replace(d, polar_inertia=polar_inertia) for d in model.discs)
    return dataclasses.replace(model, discs=discs, unbalances=(), gravity=False)


def _frequencies(system, p):
    eigenvalues = np.linalg.eigvals(affine_jacobian(system, p))
    return np.sort(eigenvalues.imag[eigenvalues.imag > 1e-6])


def test_jeffcott_on_base_turning_about_the_spin_axis_whirls_at_omega_n_pm_omega_y():
    # oracle: seen from a frame turning at omega_y about the rotor axis, an isotropic,
    # non-gyroscopic rotor's mode at omega_n appears at omega_n - omega_y and
    # omega_n + omega_y (Coriolis C_bm_wy and centrifugal K_bm_wy2 terms together; without
    # the centrifugal term one would get sqrt(omega_n^2 + omega_y^2) -+ omega_y). The disc's
    # polar inertia is set to zero (non-gyroscopic); the spin speed Omega relative to the
    # base is zero. Tolerance 0.5 % (issue 3); measured 6e-7 (residual shaft rotary
    # inertia).
    system = build_system(_jeffcott(), base_motion=constant_base())
    at_rest = _frequencies(system, system.parameter_vector())
    omega_n = at_rest[0]
    assert at_rest[1] == pytest.approx(omega_n, rel=1e-9)  # isotropic: a double mode
    omega_y = 0.2 * omega_n
    turning = _frequencies(system, system.parameter_vector({"turn.value": omega_y}))
    low = turning[np.argmin(np.abs(turning - (omega_n - omega_y)))]
    high = turning[np.argmin(np.abs(turning - (omega_n + omega_y)))]
    assert low == pytest.approx(omega_n - omega_y, rel=5e-3)
    assert high == pytest.approx(omega_n + omega_y, rel=5e-3)
    # the naive Coriolis-only shift would be off by omega_y^2 / (2 omega_n) ~ 2 % here
    assert abs(low - (math.sqrt(omega_n**2 + omega_y**2) - omega_y)) > 0.01 * omega_n


def _static_displacement(system, p):
    """Static equilibrium of the (affine) rotor: solve J x = -rhs(0) on (q, q_dot)."""
    n2 = 2 * system.n_modes
    x0 = system.initial_state()
    J = affine_jacobian(system, p)[:n2, :n2]
    f0 = np.array(system.rhs(0.0, x0, [], p)).ravel()[:n2]
    x = x0.copy()
    x[:n2] = np.linalg.solve(J, -f0)
    index = [spec.name for spec in system.output_layout].index("displacement")
    return np.array(system.outputs(0.0, x, [], p)[index]).ravel()


def test_constant_base_acceleration_deflects_like_gravity():
    # oracle: m a / (2 k) for the rigid rotor on two springs, the relative displacement
    # opposite to the base acceleration; gravity g along -z gives -m g / (2 k), the same as
    # a base accelerating upwards at g (equivalence of inertial and gravitational forces).
    # Tolerance 0.5 % (issue 3). At the bearing stations statics makes it exact even for the
    # flexible rotor (each spring carries half the uniform load): measured 2e-13.
    model = load_model(MODELS / "rigid_rotor_on_springs.toml")
    system = build_system(model, base_motion=constant_base())
    m, k, a = rotor_mass(0.05, 0.2), 1e6, 3.0
    up = _static_displacement(system, system.parameter_vector({"az.value": a}))
    sideways = _static_displacement(system, system.parameter_vector({"ax.value": a}))
    gravity = _static_displacement(system, system.parameter_vector({"gravity": a}))
    expected = -m * a / (2 * k)
    for station in range(2):
        assert up[2 * station + 1] == pytest.approx(expected, rel=5e-3)
        assert sideways[2 * station] == pytest.approx(expected, rel=5e-3)
        assert gravity[2 * station + 1] == pytest.approx(expected, rel=5e-3)
        assert abs(up[2 * station]) < 1e-12 and abs(sideways[2 * station + 1]) < 1e-12
    np.testing.assert_allclose(up, gravity, rtol=1e-9, atol=1e-15)


# ---- AMBs -----------------------------------------------------------------------------------
MU0 = 4e-7 * math.pi
S, N_TURNS, G0, MU_R, L_IRON, ALPHA, I0 = 233e-6, 138, 0.432e-3, 5000.0, 0.114, math.pi / 8, 1.0


def seed_negative_stiffness():
    """Eq. 2.20 written out here (I_W = 0), N/m."""
    return 32 * math.cos(ALPHA) ** 2 * MU0 * S * N_TURNS**2 / (L_IRON / MU_R + 2 * G0) ** 3 * I0**2


def seed_current_stiffness():
    """Eq. 2.19 written out here, N/A."""
    return -16 * math.cos(ALPHA) * MU0 * S * N_TURNS**2 / (L_IRON / MU_R + 2 * G0) ** 2 * I0


def amb_rotor(force_law="linear", kp=0.0, ki=0.0, kd=0.0, derivative_corner="5 kHz",
              bandwidth="2 kHz", **amb_fields):
    """Rigid 50 mm x 200 mm steel rotor on two AMBs at its ends (seed Table 4.2 magnets),
    sensors 10 mm inboard of the actuators, action lines at 45 and 135 deg."""
    line = lambda n, ang: {"name": n, "angle": ang, "controller": "pid"}
    amb = lambda pos, sensor, names: {
        "position": pos, "sensor": sensor, "electromagnet": "rig", "bias_current": "1 A",
        "current_limits": ["-100 A", "100 A"], "amplifier_bandwidth": bandwidth,
        "force_law": force_law, "action_lines": [line(names[0], "45 deg"),
                                                 line(names[1], "135 deg")], **amb_fields}
    data = {
        "name": "rigid_amb_rotor", "gravity": False,
        "materials": {"steel": {"density": "7850 kg/m^3", "young_modulus": "210 GPa",
                                "poisson_ratio": 0.3}},
        "shaft": {"sections": [{"outer_diameter": "50 mm", "length": "200 mm", "elements": 4,
                                "material": "steel"}]},
        "sensors": {"A": {"position": "10 mm"}, "B": {"position": "190 mm"}},
        "electromagnets": {"rig": {"pole_angle": "22.5 deg", "pole_area": "233e-6 m^2",
                                   "turns": 138, "air_gap": "0.432 mm",
                                   "relative_permeability": 5000,
                                   "iron_path_length": "114 mm"}},
        "ambs": {"A": amb("0 mm", "A", ("A_45", "A_135")),
                 "B": amb("200 mm", "B", ("B_45", "B_135"))},
        "controllers": {"pid": {"proportional_gain": f"{kp} A/m",
                                "integral_gain": f"{ki} A/(m s)",
                                "derivative_gain": f"{kd} A s/m",
                                "derivative_filter_frequency": derivative_corner}},
    }
    return model_from_dict(data)


def _translation_state(system, z):
    """Initial state: rigid vertical translation z (m) of the whole rotor, at rest."""
    assembled, basis = system.assembled, system.basis
    shape = np.zeros(assembled.n_dof)
    shape[1::4] = z
    q = basis.modes.T @ assembled.matrices["M"] @ shape  # psi^T M psi = I: exact projection
    return system.initial_state(q=q)


def test_seed_table_4_2_gives_the_issue_stiffnesses():
    # oracle: issue 3 / seed 4.1.2: -104.8 N/A and 2.18e5 N/m (printed to 4 and 3 digits)
    assert seed_current_stiffness() == pytest.approx(-104.8, abs=0.05)
    assert seed_negative_stiffness() == pytest.approx(2.18e5, rel=5e-3)


@pytest.mark.parametrize("force_law", ["linear", "nonlinear"])
def test_amb_with_controller_off_diverges_at_the_negative_stiffness_rate(force_law):
    # oracle: with zero gains each AMB is the isotropic negative stiffness k_x (two lines at
    # 45/135 deg: k_x (e1 e1^T + e2 e2^T) = k_x I), so a rigid translation z0 grows as
    # z0 cosh(lambda t), lambda = sqrt(2 k_x / m), k_x of eq. 2.20 (computed above).
    # Tolerance 2 % (issue 3); measured +0.036 % for both laws (the nonlinear law differs at
    # O((2 x cos a / l)^2) ~ 1e-6 here).
    system = build_system(amb_rotor(force_law))
    m = rotor_mass(0.05, 0.2)
    rate = math.sqrt(2 * seed_negative_stiffness() / m)
    z0 = 1e-7
    times = np.linspace(0.0, 0.012, 13)
    states = simulate(system, system.parameter_vector(), _translation_state(system, z0), times)
    d = outputs_at(system, "displacement", times, states, system.parameter_vector())
    stations = system.output_layout[0].coords["station"]
    z = 0.5 * (d[:, 2 * stations.index("amb.A") + 1] + d[:, 2 * stations.index("amb.B") + 1])
    # sign in the time domain: an upward offset runs away upwards, monotonically
    assert np.all(np.diff(z) > 0) and z[-1] > 20 * z0  # cosh(4.5) = 45
    measured = np.arccosh(z[-1] / z0) / times[-1]
    assert measured == pytest.approx(rate, rel=2e-2)
    # the AMB force along each line has the sign of the displacement along it (f = +k_x x)
    force = outputs_at(system, "amb_force", times, states, system.parameter_vector())
    along = outputs_at(system, "amb_displacement", times, states, system.parameter_vector())
    assert np.all(force[1:] * along[1:] > 0)


def test_positive_gain_restores():
    # sign oracle: i_c = K_P x with k_i < 0 gives f = (k_i K_P + k_x) x along each line,
    # restoring when -k_i K_P > k_x. An upward offset z must be pushed down: along each line
    # the force has the sign opposite to the line displacement, and the vertical resultant
    # is -(2 of them) (-k_i K_P - k_x) z (two lines, cos^2 45 + cos^2 135 = 1).
    kp = 2 * seed_negative_stiffness() / -seed_current_stiffness()  # twice the k_x balance
    system = build_system(amb_rotor("nonlinear", kp=kp))
    p = system.parameter_vector()
    z = 1e-5
    x0 = _translation_state(system, z)
    # amplifiers at their steady state i_c = K_P (sensor displacement along the line)
    for name in system.state_names:
        if name.endswith("control_current"):
            angle = math.radians(45.0 if "_45." in name else 135.0)
            x0[system.state_index(name)] = kp * z * math.cos(angle)
    names = [s.name for s in system.output_layout]
    out = system.outputs(0.0, x0, [], p)
    force = np.array(out[names.index("amb_force")]).ravel()
    along = np.array(out[names.index("amb_displacement")]).ravel()
    assert np.all(force * along < 0)
    lines = system.output_layout[names.index("amb_force")].coords["action_line"]
    cosines = np.array([math.cos(math.radians(45.0 if l.endswith("_45") else 135.0))
                        for l in lines])
    vertical = float(np.sum(force * cosines))
    expected = 2 * (seed_current_stiffness() * kp + seed_negative_stiffness()) * z
    # nonlinear law: relative corrections O((2 x cos a / l)^2, (i_c / I0)^2) ~ 1e-3 here
    assert vertical == pytest.approx(expected, rel=3e-3)


def test_linear_amb_pid_time_response_matches_frequency_domain_prediction():
    # oracle: for a rigid translation under base acceleration a sin(w t), the relative
    # amplitude is m a / |K(w) - m w^2|, with the dynamic stiffness of the two AMBs
    # K(w) = 2 [-k_i G(jw) H(jw) - k_x] (two lines at +-45 deg add up to one isotropic
    # line), G(s) = K_P + K_I/s + K_D s/(1 + s/w_d) written out here, H the first-order
    # amplifier 1/(1 + s/w_b); Re K is the equivalent stiffness, Im K / w the damping.
    # Tolerance 1 % (issue 3); measured 4e-7. Transients (slowest closed-loop pole -47 1/s)
    # are below 1e-6 after 0.3 s, the fit window is [0.45, 0.55] s.
    kp = (5e5 + seed_negative_stiffness()) / -seed_current_stiffness()
    kd, ki = 5.0, kp * 2 * math.pi * 5.0
    fd, fb = 1500.0, 2000.0
    # 4 modes: the rigid-body modes on the AMBs. With the bending modes (5 kHz and up, no
    # modal damping) this non-collocated loop is unstable by spillover (growth 43 1/s of
    # the first bending pair, found while writing this test), which is physics, not the
    # subject here.
    system = build_system(amb_rotor("linear", kp=kp, ki=ki, kd=kd,
                                    derivative_corner=f"{fd} Hz", bandwidth=f"{fb} Hz"),
                          base_motion=harmonic_base("z0"), n_modes=4)
    omega, a = 2 * math.pi * 50.0, 1.0
    measured = _pid_amplitude(system, omega, a)
    s = 1j * omega
    G = kp + ki / s + kd * s / (1 + s / (2 * math.pi * fd))
    H = 1 / (1 + s / (2 * math.pi * fb))
    K = 2 * (-seed_current_stiffness() * G * H - seed_negative_stiffness())
    m = rotor_mass(0.05, 0.2)
    expected = m * a / abs(K - m * omega**2)
    assert measured == pytest.approx(expected, rel=1e-2)


def _pid_amplitude(system, omega, a=1.0):
    """Steady vertical amplitude (m) at the two AMBs of amb_rotor under a shake of a m/s^2."""
    return shaken_amplitude(system, a, omega, np.linspace(0.0, 0.55, 2201),
                            ("amb.A", "amb.B"), settled=0.45)[0]


def test_sampling_delay_enters_as_its_pade_approximant():
    # oracle: with sampling_delay T and delay_pade_order 1 the controller is G(s) times the
    # [1/1] Pade approximant (1 - s T/2) / (1 + s T/2) (written out here), so the predicted
    # amplitude near the rigid-mode resonance (90 Hz, where damping matters) uses
    # K(w) = 2 [-k_i G P H - k_x]. Tolerance 1 % (measured 0.18 %, the cylinder's own
    # compliance amplified near resonance); the no-delay prediction differs by 35 %, so the
    # test sees whether the delay is there (asserted > 3 %).
    kp = (5e5 + seed_negative_stiffness()) / -seed_current_stiffness()
    kd, ki, fd, fb, delay = 5.0, kp * 2 * math.pi * 5.0, 1500.0, 2000.0, 2e-4
    system = build_system(amb_rotor("linear", kp=kp, ki=ki, kd=kd,
                                    derivative_corner=f"{fd} Hz", bandwidth=f"{fb} Hz",
                                    sampling_delay=f"{delay} s", delay_pade_order=1),
                          base_motion=harmonic_base("z0"), n_modes=4)
    omega = 2 * math.pi * 90.0
    measured = _pid_amplitude(system, omega)
    s = 1j * omega
    G = kp + ki / s + kd * s / (1 + s / (2 * math.pi * fd))
    H = 1 / (1 + s / (2 * math.pi * fb))
    P = (1 - s * delay / 2) / (1 + s * delay / 2)
    m = rotor_mass(0.05, 0.2)
    predicted = [m / abs(2 * (-seed_current_stiffness() * G * H * extra
                              - seed_negative_stiffness()) - m * omega**2)
                 for extra in (P, 1.0)]
    assert measured == pytest.approx(predicted[0], rel=1e-2)
    assert abs(predicted[1] / predicted[0] - 1) > 0.03


def _shifted(model, dy: float):
    """The model with its shaft and linear bearings moved by dy (m) along y (a model whose
    shaft starts at y = 0 and has length -2 dy is then centred on the base origin O)."""
    shaft = dataclasses.replace(model.shaft, start=model.shaft.start + dy)
    bearings = tuple(dataclasses.replace(b, position=b.position + dy)
                     for b in model.linear_bearings)
    return dataclasses.replace(model, shaft=shaft, linear_bearings=bearings)


def test_spinning_rotor_on_a_pitching_base_carries_the_gyroscopic_moment():
    # oracle (Euler's law in the Galilean frame): a rotor spinning at Omega about y on a base
    # turning at constant omega_x has angular momentum I_p Omega y-hat turning with the base,
    # d H / dt = omega_x x-hat x I_p Omega y-hat = I_p Omega omega_x z-hat, so the bearings
    # must apply the moment I_p Omega omega_x about z: the rotor tilts statically by
    # phi = -I_p Omega omega_x / k_phi about z, k_phi = 2 k (L/2)^2 for two springs at the
    # ends. Rotor centred on O (no centrifugal translation), I_p = m r^2 / 2 of the
    # 50 mm cylinder. Tolerance 1 %; measured 1.2e-7 (a pure couple does not bend the
    # cylinder much; the omega_x^2 terms are m omega_x^2 / k ~ 1e-6).
    model = load_model(MODELS / "rigid_rotor_on_springs.toml")
    model = _shifted(model, -0.1)
    base = BaseMotion((Constant("pitch", "omega_x", 0.0),))
    system = build_system(model, base_motion=base)
    speed, omega_x, k = 1000.0, 0.5, 1e6
    p = system.parameter_vector({"speed": speed, "pitch.value": omega_x})
    d = _static_displacement(system, p).reshape(-1, 2)
    stations = system.output_layout[0].coords["station"]
    u_left, u_right = d[stations.index("left"), 0], d[stations.index("right"), 0]
    tilt = -(u_right - u_left) / 0.2                      # phi = -du/dy
    polar = rotor_mass(0.05, 0.2) * 0.025**2 / 2
    expected = -polar * speed * omega_x / (2 * k * 0.1**2)
    assert tilt == pytest.approx(expected, rel=1e-2)
    # no vertical tilt or translation from this moment
    assert np.max(np.abs(d[:, 1])) < 1e-3 * abs(u_left)


def test_unbalance_response_of_rigid_rotor_is_a_forward_circular_orbit():
    # oracle: an unbalance m_u r at mid-span of the symmetric rigid rotor on two isotropic
    # springs excites only the translation: |x| = |z| = m_u r Omega^2 / |2k - m Omega^2
    # + i 2c Omega|, a circular orbit whirling forward (x follows z by a quarter turn in
    # the sense of rotation z -> x). Tolerance 1 %; measured +0.34 % on both axes (the
    # cylinder's own compliance, closer to resonance here than in the base-excitation
    # test); transients decay below 1e-4 in the 0.16 s before the fit.
    model = load_model(MODELS / "rigid_rotor_on_springs.toml")
    model = dataclasses.replace(model, unbalances=(Unbalance("mid", 0.1, 1e-5, 0.3),))
    system = build_system(model, n_modes=8)
    speed = 600.0
    p = system.parameter_vector({"speed": speed})
    times = np.linspace(0.0, 0.26, 2601)
    states = simulate(system, p, system.initial_state(), times)
    d = outputs_at(system, "displacement", times, states, p)
    stations = system.output_layout[0].coords["station"]
    x = 0.5 * (d[:, 2 * stations.index("left")] + d[:, 2 * stations.index("right")])
    z = 0.5 * (d[:, 2 * stations.index("left") + 1] + d[:, 2 * stations.index("right") + 1])
    window = times >= 0.16
    m, k, c = rotor_mass(0.05, 0.2), 1e6, 200.0
    expected = 1e-5 * speed**2 / abs(2 * k - m * speed**2 + 1j * 2 * c * speed)
    for signal in (x, z):
        amplitude = harmonic_amplitude(times[window], signal[window], speed)
        assert amplitude == pytest.approx(expected, rel=1e-2)
    # forward whirl: the orbit's angle atan2(x, z) increases with time (z -> x)
    angle = np.unwrap(np.arctan2(x[window], z[window]))
    assert np.all(np.diff(angle) > 0)
    assert (angle[-1] - angle[0]) / (times[window][-1] - times[window][0]) == \
        pytest.approx(speed, rel=1e-3)


def test_rotor_falls_freely_after_amb_shutdown():
    # oracle: with both AMBs shut down (all coil currents 0, no force) and no touchdown
    # bearing, the rotor falls freely relative to the base: z(t) = -g (t - t_off)^2 / 2 at
    # every station for t > t_off, x = 0. All modes are kept, so the rigid translation is in
    # the basis. Tolerance 1e-6 of the fall (integrator accuracy). The AMBs (P controller)
    # are shut down at t_off = 0, so their controller states do not matter.
    model = dataclasses.replace(amb_rotor("linear", kp=3e4), gravity=True)
    system = build_system(model)
    t_off = 0.0
    p = system.parameter_vector({"ambs.A.shutdown_time": t_off, "ambs.B.shutdown_time": t_off})
    times = np.linspace(0.0, 0.02, 11)
    states = simulate(system, p, system.initial_state(), times)
    d = outputs_at(system, "displacement", times, states, p).reshape(len(times), -1, 2)
    fall = -9.80665 * times**2 / 2
    for k in range(d.shape[1]):
        np.testing.assert_allclose(d[:, k, 1], fall, rtol=0, atol=1e-6 * abs(fall[-1]))
        np.testing.assert_allclose(d[:, k, 0], 0.0, atol=1e-12)
    force = outputs_at(system, "amb_force", times, states, p)
    assert np.all(force[1:] == 0.0)


def test_base_rotation_stiffens_by_centrifugal_tension_and_softens_the_rotating_plane():
    # oracle: the simply supported 1 m x 10 mm shaft, centred on O, on a base turning at
    # omega about x. (1) The x-plane (u, along the rotation axis) only feels the
    # centrifugal tension N(y) = rho A omega^2 (L^2/4 - y^2)/2 (thrust at the centre):
    # Rayleigh's quotient with the unperturbed mode w = cos(pi y/L) gives
    # w_u^2 = w_EB^2 + int N (w')^2 / (rho A int w^2), accurate to second order in the
    # (10 %) perturbation. (2) The z-plane also feels the centrifugal softening
    # -rho A omega^2 w, uniform like the mass: w_z^2 = w_u^2 - omega^2 (up to the tiny
    # rotary inertia). Tolerances: 0.5 % on w_u, 1e-3 on w_u^2 - w_z^2 relative to omega^2;
    # measured: tension adds 5.6 % to w^2, w_u within 5.6e-5 of Rayleigh, the difference
    # within 1.2e-4.
    model = load_model(MODELS / "simply_supported_shaft.toml")
    model = _shifted(model, -0.5)
    system = build_system(model, base_motion=BaseMotion((Constant("spin", "omega_x", 0.0),)))
    omega = 40.0
    rest = _frequencies(system, system.parameter_vector())
    turning = _frequencies(system, system.parameter_vector({"spin.value": omega}))
    d, L, rho = 0.01, 1.0, 7850.0
    area = math.pi * d**2 / 4
    k = math.pi / L
    y = np.linspace(-L / 2, L / 2, 20001)
    tension = rho * area * omega**2 * (L**2 / 4 - y**2) / 2
    added = np.trapezoid(tension * (k * np.sin(k * y)) ** 2, y) / (rho * area * L / 2)
    w_z, w_u = turning[0], turning[1]
    assert added > 0.05 * rest[0] ** 2  # a real stiffening, not round-off
    assert w_u == pytest.approx(math.sqrt(rest[0] ** 2 + added), rel=5e-3)
    assert (w_u**2 - w_z**2) == pytest.approx(omega**2, rel=1e-3)


def test_gravity_turns_with_a_rolling_base_when_asked():
    # oracle (Galilean frame): the support turns about the horizontal rotor axis y through
    # the bearing centres, the springs are isotropic, so in the Galilean frame the rotor
    # simply hangs at m g / (2k) below the axis; seen from the base this offset turns at
    # -omega_y: d_R = (m / 2k) g_R(t) with g_R = g (sin omega_y t, -cos omega_y t) in
    # (x, z). Corrections: the springs' damping on the relative velocity tilts the offset by
    # c_total omega_y / (2k) = 4e-4 rad and the centrifugal term changes it by
    # m omega_y^2 / 2k ~ 6e-6. Tolerance 2e-3 of the offset; measured 4.0e-4 (the damping
    # tilt). With the seed's fixed-in-R gravity (the default) the offset stays vertical
    # instead (measured 6e-6).
    model = dataclasses.replace(load_model(MODELS / "rigid_rotor_on_springs.toml"),
                                gravity=True)
    base = BaseMotion((Constant("roll", "omega_y", 0.0),))
    omega_y = 2.0
    m, k, g = rotor_mass(0.05, 0.2), 1e6, 9.80665
    times = np.linspace(0.0, 1.0, 11)
    offsets = {}
    for follows in (True, False):
        system = build_system(model, base_motion=base, n_modes=8, gravity_follows_base=follows)
        p = system.parameter_vector({"roll.value": omega_y})
        states = simulate(system, p, system.initial_state(), times)
        d = outputs_at(system, "displacement", times, states, p)
        stations = system.output_layout[0].coords["station"]
        offsets[follows] = 0.5 * (d[:, 2 * stations.index("left"):2 * stations.index("left") + 2]
                                  + d[:, 2 * stations.index("right"):
                                      2 * stations.index("right") + 2])
        if follows:
            gravity = outputs_at(system, "gravity", times, states, p)
            np.testing.assert_allclose(gravity[:, 0], g * np.sin(omega_y * times), atol=1e-9)
            np.testing.assert_allclose(gravity[:, 2], -g * np.cos(omega_y * times), atol=1e-9)
    late = times >= 0.3  # transients (decay 65 1/s) are gone
    scale = m * g / (2 * k)
    expected = scale * np.column_stack([np.sin(omega_y * times), -np.cos(omega_y * times)])
    np.testing.assert_allclose(offsets[True][late], expected[late], rtol=0, atol=2e-3 * scale)
    fixed = scale * np.column_stack([np.zeros_like(times), -np.ones_like(times)])
    np.testing.assert_allclose(offsets[False][late], fixed[late], rtol=0, atol=2e-3 * scale)
