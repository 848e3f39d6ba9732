"""The right-hand-side builder (codegen.rhs) and the force elements (codegen.forces,
codegen.linear_bearing, codegen.amb_element): layouts, parameters, speed profile, unbalance
and gravity loads, station outputs, Jacobian, AMB shutdown and saturation."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from onboard.errors import InputError
from onboard.codegen.forces import Context, StationMotion
from onboard.codegen.linear_bearing import LinearBearing
from onboard.codegen.model import load_model
from onboard.codegen.rhs import build_system, speed_profile
from onboard.codegen.stations import interpolation_matrix

MODELS = Path(__file__).resolve().parents[1] / "examples" / "models"


def jeffcott(**changes):
    return dataclasses.replace(load_model(MODELS / "jeffcott_rotor.toml"), **changes)


@pytest.fixture(scope="module")
def amb_system():
    return build_system(load_model(MODELS / "benchmark_amb_rotor.toml"))


def output(system, name, t, x, p):
    names = [spec.name for spec in system.output_layout]
    return np.array(system.outputs(t, x, [], p)[names.index(name)]).ravel()


def physical_force(system, t, x, p):
    """Generalised FE force M psi q'' (all modes kept: psi is square and psi^T M psi = I, so
    this inverts psi^T F exactly)."""
    n = system.n_modes
    q_ddot = np.array(system.rhs(t, x, [], p)).ravel()[n:2 * n]
    return system.assembled.matrices["M"] @ system.basis.modes @ q_ddot


def test_layouts_and_parameter_defaults(amb_system):
    s = amb_system
    n = s.n_modes
    assert n == 10
    # each of the 4 lines: PID (2) + lead-lag (2) + low-pass (2) + amplifier (1) = 7 states
    assert s.nx == 2 * n + 4 * 7 + 1
    assert s.state_names[:2] == ["q.0", "q.1"] and s.state_names[-1] == "spin_angle"
    assert "DE.DE_45.control_current" in s.state_names
    p = s.parameter_vector()
    assert p[s.parameter_index("controllers.augmented_pid.proportional_gain")] == 6850.0
    assert p[s.parameter_index("ambs.DE.bias_current")] == 1.0
    assert p[s.parameter_index("reduction.damping_ratio")] == 0.002
    assert p[s.parameter_index("unbalances.disc.mass_radius")] == pytest.approx(32e-6)
    assert p[s.parameter_index("gravity")] == pytest.approx(9.80665)
    q = s.parameter_vector({"speed": 100.0})
    assert q[s.parameter_index("speed_final")] == 100.0  # constant speed
    with pytest.raises(InputError) as error:
        s.parameter_vector({"controllers.augmented_pid.proportional_gian": 1.0})
    assert "\n" not in str(error.value)
    with pytest.raises(InputError):
        s.parameter_vector({"speed": float("nan")})


def test_structure_key_ignores_values_but_not_structure():
    # values that only enter p leave the key alone; the number of modes and the modal basis
    # (computed at build time from the bearings' default stiffness) are structure
    model = jeffcott()
    a = build_system(model, n_modes=8)
    b = build_system(model.with_parameters({"linear_bearings.left.damping_x": 30.0,
                                            "unbalances.disc.mass_radius": 1e-4}), n_modes=8)
    c = build_system(model, n_modes=6)
    d = build_system(model.with_parameters({"linear_bearings.left.stiffness_x": 2e5}),
                     n_modes=8)
    assert a.structure_key == b.structure_key
    assert len({a.structure_key, c.structure_key, d.structure_key}) == 3


def test_speed_profile_ramp_and_clip():
    # oracle: Omega = clip(Omega0 + r t, Omega0, Omega_f), dOmega/dt = r inside, 0 outside
    for t, expected, rate in ((0.5, 10.0 + 4.0 * 0.5, 4.0), (3.0, 20.0, 0.0)):
        omega, omega_dot = speed_profile(t, 10.0, 20.0, 4.0)
        assert float(omega) == pytest.approx(expected, rel=1e-15)
        assert float(omega_dot) == rate
    omega, omega_dot = speed_profile(1.0, 20.0, 5.0, -10.0)  # run-down
    assert float(omega) == 10.0 and float(omega_dot) == -10.0
    omega, omega_dot = speed_profile(1.0, 10.0, 20.0, 4.0, 2.0)  # before a delayed start
    assert float(omega) == 10.0 and float(omega_dot) == 0.0
    omega, omega_dot = speed_profile(2.5, 10.0, 20.0, 4.0, 2.0)
    assert float(omega) == pytest.approx(12.0) and float(omega_dot) == 4.0


def test_unbalance_force_is_centrifugal_plus_tangential():
    # oracle (first principles): the unbalance m r at angle a = psi + eta from +z towards +x
    # (positive rotation about +y) sits at r (sin a, cos a); its inertial force -m (r'') is
    # m r Omega^2 (sin a, cos a) - m r Omega_dot (cos a, -sin a). Summed over the u and w
    # DOFs of the full FE force vector. Tolerance 1e-9 relative.
    model = jeffcott(linear_bearings=(), gravity=False)
    system = build_system(model)
    mr, eta = 3e-5, 0.4
    psi, t = 1.1, 0.25
    omega0, rate = 200.0, 80.0
    p = system.parameter_vector({"unbalances.disc.mass_radius": mr,
                                 "unbalances.disc.phase": eta, "speed": omega0,
                                 "speed_final": 1e4, "speed_ramp_rate": rate})
    omega = omega0 + rate * t
    F = physical_force(system, t, system.initial_state(spin_angle=psi), p)
    a = psi + eta
    fx = mr * omega**2 * math.sin(a) - mr * rate * math.cos(a)
    fz = mr * omega**2 * math.cos(a) + mr * rate * math.sin(a)
    assert F[0::4].sum() == pytest.approx(fx, rel=1e-9)
    assert F[1::4].sum() == pytest.approx(fz, rel=1e-9)
    # and the spin angle advances at Omega(t)
    assert np.array(system.rhs(t, system.initial_state(), [], p)).ravel()[-1] == \
        pytest.approx(omega, rel=1e-15)
    assert output(system, "speed", t, system.initial_state(), p)[0] == pytest.approx(omega)


def test_gravity_load_is_the_rotor_weight():
    # oracle: total vertical force -m g with m = rho A L + m_disc (closed form)
    system = build_system(jeffcott(linear_bearings=(), unbalances=()))
    p = system.parameter_vector()
    F = physical_force(system, 0.0, system.initial_state(), p)
    m = 7850 * math.pi / 4 * 0.025**2 * 0.5 + 5.0
    assert F[1::4].sum() == pytest.approx(-m * 9.80665, rel=1e-12)
    assert abs(F[0::4].sum()) < 1e-12


def test_station_displacement_is_the_hermite_interpolation_of_the_fe_field(amb_system):
    # oracle: T(y) psi q with T from codegen.stations, for a random modal state
    s = amb_system
    rng = np.random.default_rng(7)
    x = s.initial_state(q=rng.normal(size=s.n_modes) * 1e-6)
    d = output(s, "displacement", 0.0, x, s.parameter_vector()).reshape(-1, 2)
    field = s.basis.modes @ x[:s.n_modes]
    for k, station in enumerate(s.output_layout[0].coords["station"]):
        T = interpolation_matrix(s.assembled.node_positions, s.stations[station])
        np.testing.assert_allclose(d[k], (T @ field)[:2], rtol=1e-12, atol=1e-18)


def test_jacobian_matches_finite_differences(amb_system):
    # oracle: central differences of the rhs (nonlinear AMB law, all states perturbed).
    # Tolerance 1e-5 of each column's scale (truncation error of the difference).
    s = amb_system
    rng = np.random.default_rng(2)
    x = s.initial_state(q=rng.normal(size=s.n_modes) * 2e-6)
    p = s.parameter_vector({"speed": 900.0})
    J = np.array(s.jacobian(0.01, x, [], p))
    for j in rng.choice(s.nx - 1, size=8, replace=False):
        h = 1e-9 if j < 2 * s.n_modes else 1e-7
        e = np.zeros(s.nx)
        e[j] = h
        column = (np.array(s.rhs(0.01, x + e, [], p)) - np.array(s.rhs(0.01, x - e, [], p))
                  ).ravel() / (2 * h)
        scale = max(np.max(np.abs(column)), 1e-12)
        assert np.max(np.abs(J[:, j] - column)) < 1e-5 * scale


def test_linear_bearing_element_cross_coupling():
    # oracle: the matrix law of the module docstring evaluated by hand
    b = LinearBearing("B", 0.0, 1e5, 2e5, 10.0, 20.0, stiffness_xz=3e4, stiffness_zx=-4e4,
                      damping_xz=1.0, damping_zx=2.0)
    motion = StationMotion(1e-5, -2e-5, 0, 0, 1e-3, 3e-3, 0, 0)
    params = {prm.name: prm.default for prm in b.parameters()}
    result = b.evaluate(Context(0.0, 0.0, 0.0, 0.0, None, {"B": motion}, [], params))
    f = result.forces["B"]
    assert f.fx == pytest.approx(-(1e5 * 1e-5 + 3e4 * -2e-5 + 10 * 1e-3 + 1.0 * 3e-3))
    assert f.fz == pytest.approx(-(-4e4 * 1e-5 + 2e5 * -2e-5 + 2.0 * 1e-3 + 20 * 3e-3))
    with pytest.raises(InputError):
        LinearBearing("B", 0.0, -1.0, 1.0)


def test_amb_shutdown_cuts_or_decays_the_coil_currents(amb_system):
    # oracle: all coil currents are 0 after the shutdown time with no decay, and
    # I0 exp(-(t - t_off)/tau) with a decay time tau (control current zero here)
    s = amb_system
    x = s.initial_state()
    p = s.parameter_vector({"ambs.DE.shutdown_time": 0.1})
    before = output(s, "coil_current", 0.09, x, p)
    after = output(s, "coil_current", 0.11, x, p)
    lines = s.output_layout[[o.name for o in s.output_layout].index("coil_current")]
    de = np.array([name.startswith("DE") for name in lines.coords["action_line"]])
    np.testing.assert_allclose(before, 1.0)
    np.testing.assert_allclose(after.reshape(-1, 2)[de], 0.0)
    np.testing.assert_allclose(after.reshape(-1, 2)[~de], 1.0)
    p = s.parameter_vector({"ambs.DE.shutdown_time": 0.1, "ambs.DE.shutdown_decay": 0.02})
    decayed = output(s, "coil_current", 0.12, x, p).reshape(-1, 2)[de]
    np.testing.assert_allclose(decayed, math.exp(-1.0), rtol=1e-12)
    force = output(s, "amb_force", 0.11, s.initial_state(q=np.full(s.n_modes, 1e-6)),
                   s.parameter_vector({"ambs.DE.shutdown_time": 0.1}))
    assert np.all(force[de] == 0.0) and np.all(force[~de] != 0.0)


def test_amb_coil_current_saturation(amb_system):
    # oracle: coil currents I0 -+ i_c clipped to the model's [0, 3] A
    s = amb_system
    x = s.initial_state()
    for name in s.state_names:
        if name.endswith("control_current"):
            x[s.state_index(name)] = 2.5  # I0 - 2.5 = -1.5 -> 0; I0 + 2.5 = 3.5 -> 3
    coils = output(s, "coil_current", 0.0, x, s.parameter_vector()).reshape(-1, 2)
    np.testing.assert_allclose(coils, [[0.0, 3.0]] * 4)


def test_nonlinear_amb_force_equals_linear_to_first_order():
    # oracle: eq. 2.18 is the first-order Taylor expansion of eq. 2.17, and eq. 2.17 is odd
    # in (x, i_c) together (swap the magnets), so the relative deviation is of second order:
    # it must shrink 4 times when the state is halved (and be small).
    model = load_model(MODELS / "benchmark_amb_rotor.toml")
    linear_model = dataclasses.replace(model, ambs=tuple(
        dataclasses.replace(a, force_law="linear") for a in model.ambs))
    nl, lin = build_system(model), build_system(linear_model)
    errors = []
    for scale in (1e-6, 5e-7):
        x = nl.initial_state(q=np.linspace(1, 2, nl.n_modes) * scale)
        for name in nl.state_names:
            if name.endswith("control_current"):
                x[nl.state_index(name)] = 1e3 * scale
        f_nl = output(nl, "amb_force", 0.0, x, nl.parameter_vector())
        f_l = output(lin, "amb_force", 0.0, x, lin.parameter_vector())
        errors.append(np.max(np.abs(f_nl / f_l - 1)))
    assert errors[0] < 1e-2
    assert errors[1] == pytest.approx(errors[0] / 4, rel=0.05)


def test_initial_state_from_station_displacements():
    # oracle: the least-squares modal fit reproduces prescribed station displacements when
    # there are more modes than constraints (here 8 modes, 2 stations x 2 axes)
    system = build_system(jeffcott(), n_modes=8)
    wanted = {"left": (1e-5, -2e-5), "right": (3e-6, 4e-6)}
    x = system.initial_state(displacement=wanted, spin_angle=0.7)
    d = output(system, "displacement", 0.0, x, system.parameter_vector()).reshape(-1, 2)
    stations = system.output_layout[0].coords["station"]
    for name, value in wanted.items():
        np.testing.assert_allclose(d[stations.index(name)], value, rtol=1e-9, atol=1e-16)
    assert x[-1] == 0.7
    with pytest.raises(InputError):
        system.initial_state(displacement={"nowhere": (0.0, 0.0)})


def test_bad_elements_give_one_line_input_errors():
    model = jeffcott()
    cases = [
        # a bearing beyond the shaft end
        dict(extra_elements=[LinearBearing("far", 0.9, 1e5, 1e5)]),
        # two elements with the same name
        dict(extra_elements=[LinearBearing("left", 0.1, 1e5, 1e5)]),
        # a shared (absolute) parameter declared twice with different defaults
        dict(extra_elements=[LinearBearing("a", 0.1, 1e5, 1e5, prefix=""),
                             LinearBearing("b", 0.2, 2e5, 1e5, prefix="")]),
    ]
    for options in cases:
        with pytest.raises(InputError) as error:
            build_system(model, n_modes=6, **options)
        message = str(error.value)
        assert "\n" not in message and "expected" in message
        assert message.startswith(str(model.file))


def _linear_amb_model(**amb_changes):
    model = load_model(MODELS / "benchmark_amb_rotor.toml")
    return dataclasses.replace(model, ambs=tuple(
        dataclasses.replace(a, force_law="linear", **amb_changes) for a in model.ambs))


@pytest.mark.parametrize("variant", ["nonlinear", "linear", "linear_delay", "jeffcott"])
def test_every_parameter_in_p_is_read(variant, amb_system):
    # an entry of p that changes nothing would be a silent default: every entry must appear
    # in the rhs or outputs expressions (casadi.symvar), and no name may appear twice (the
    # controller's filter fields once each, e.g. filters.0.zero_frequency, never also a
    # filters.0.frequency of the model file's spelling)
    system = {"nonlinear": lambda: amb_system,
              "linear": lambda: build_system(_linear_amb_model()),
              "linear_delay": lambda: build_system(_linear_amb_model(
                  sampling_delay=1e-4, delay_pade_order=1)),
              "jeffcott": lambda: build_system(jeffcott(), n_modes=6)}[variant]()
    names = system.parameter_names
    assert len(names) == len(set(names))
    assert set(names) == set(system.parameters_read())
    amb_names = [n for n in names if n.startswith("ambs.DE.")]
    if variant == "nonlinear":
        # eq. 2.17 takes the coil currents: no weight current, no delay without a Pade order
        assert "ambs.DE.weight_current" not in amb_names
        assert "ambs.DE.sampling_delay" not in amb_names
        assert system.model_values["ambs.DE.weight_current"] == 0.0
    if variant == "linear":
        assert "ambs.DE.weight_current" in amb_names  # k_x of eq. 2.20 reads I_W
    if variant == "linear_delay":
        assert "ambs.DE.sampling_delay" in amb_names
    if variant != "jeffcott":
        filters = [n for n in names if ".filters." in n]
        fields = {n.split(".filters.")[1] for n in filters}
        assert fields == {"0.zero_frequency", "0.pole_frequency", "0.zero_damping",
                          "0.pole_damping", "1.frequency", "1.damping_ratio"}


def test_weight_current_of_linear_law_enters_negative_stiffness():
    # oracle (eq. 2.20): k_x is proportional to I0^2 + I_W^2, so with I_W = I0 the negative
    # stiffness doubles: the force at a displaced rotor with zero control current doubles
    system = build_system(_linear_amb_model())
    x = system.initial_state(q=np.full(system.n_modes, 1e-6))
    f0 = output(system, "amb_force", 0.0, x, system.parameter_vector())
    f1 = output(system, "amb_force", 0.0, x, system.parameter_vector(
        {"ambs.DE.weight_current": 1.0, "ambs.NDE.weight_current": 1.0}))
    np.testing.assert_allclose(f1, 2.0 * f0, rtol=1e-12)
    assert np.max(np.abs(f0)) > 0


def test_run_system_refuses_an_override_that_changes_nothing():
    # a custom element that declares a parameter and never reads it: overriding it must be
    # an error (one line), while the default value passes
    from onboard.codegen.forces import Parameter
    from onboard.simulate.run import run_system

    class Idle(LinearBearing):
        def parameters(self):
            return super().parameters() + [Parameter("unused", 1.0, "1")]

    system = build_system(jeffcott(gravity=False),
                          extra_elements=[Idle("idle", 0.1, 1e5, 1e5)], n_modes=4)
    assert "idle.unused" in system.parameter_names
    assert "idle.unused" not in system.parameters_read()
    run_system(system, [0.0, 1e-4], parameters={"idle.unused": 1.0})
    with pytest.raises(InputError) as error:
        run_system(system, [0.0, 1e-4], parameters={"idle.unused": 2.0})
    assert "idle.unused" in str(error.value) and "\n" not in str(error.value)


def test_axial_tension_coefficient_is_gravity_minus_the_full_axial_acceleration():
    # oracle (first principles, written here with numpy cross products): the axial
    # acceleration of the base origin expressed in R is the y component of
    # a_O = r'' + 2 w x r' + w' x r + w x (w x r) (r, r', r'' the translation of O and its
    # rates in R, w the base angular velocity in R); the axial line load of the tension
    # family is mu (g_y - a_Oy), and the rhs multiplies the family (per unit a_Oy - g_y)
    # by -(g_y - a_Oy). Random kinematics, relative 1e-12.
    from onboard.codegen.rhs import GEOMETRIC_COEFFICIENTS, KINEMATIC_NAMES
    rng = np.random.default_rng(3)
    for _ in range(5):
        r, r_dot, r_ddot, w, w_dot = (rng.normal(size=3) for _ in range(5))
        g = rng.normal(size=3)
        a_o = r_ddot + 2 * np.cross(w, r_dot) + np.cross(w_dot, r) + np.cross(w, np.cross(w, r))
        values = dict(zip(KINEMATIC_NAMES, (*r, *r_dot, *r_ddot, *w, *w_dot, 100.0, 0.0, 0.3,
                                            *g)))
        coefficient = GEOMETRIC_COEFFICIENTS["axial_acceleration"](values)
        assert float(coefficient) == pytest.approx(a_o[1] - g[1], rel=1e-12)
        rotation = GEOMETRIC_COEFFICIENTS["rotation"](values)
        assert float(rotation) == pytest.approx(w[0] ** 2 + w[2] ** 2, rel=1e-12)
