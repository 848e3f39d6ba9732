"""simulate.integrate: compiled driver against closed forms, scipy and itself."""

from __future__ import annotations

import math

import casadi
import numpy as np
import pytest
import scipy.integrate
import scipy.linalg

from onboard.codegen import compile as cg
from onboard.simulate.integrate import Integrator, SolverSettings, integrate


@pytest.fixture(autouse=True)
def private_cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("ONBOARD_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "cache"))
    monkeypatch.delenv("ONBOARD_NO_COMPILER", raising=False)


def linear_system(a_matrix, name="linear"):
    """xdot = A(p) x with A given numerically, parameters unused except a scale p[0]."""
    n = a_matrix.shape[0]
    t, x, u, p = (casadi.SX.sym("t"), casadi.SX.sym("x", n), casadi.SX.sym("u", 0),
                  casadi.SX.sym("p", 1))
    rhs = casadi.Function(name, [t, x, u, p], [p[0] * casadi.mtimes(casadi.DM(a_matrix), x)],
                          ["t", "x", "u", "p"], ["xdot"])
    return rhs


def oscillator():
    t, x, u, p = (casadi.SX.sym("t"), casadi.SX.sym("x", 2), casadi.SX.sym("u", 0),
                  casadi.SX.sym("p", 1))
    rhs = casadi.Function("osc", [t, x, u, p], [casadi.vertcat(x[1], -p[0] * x[0])],
                          ["t", "x", "u", "p"], ["xdot"])
    out = casadi.Function("osc_out", [t, x, u, p], [0.5 * x[1] ** 2 + 0.5 * p[0] * x[0] ** 2],
                          ["t", "x", "u", "p"], ["energy"])
    return cg.compile_system(rhs, out, "test-oscillator")


OMEGA = 2 * math.pi * 50.0  # 50 Hz, typical of a rotor's rigid modes


def test_harmonic_oscillator_dopri5_closed_form():
    """x = cos(w t): with rtol = 1e-9 per step the global error after 10 periods stays
    below 1e-7 of the amplitude (100 rtol: local errors add up over ~1e3 steps, partly
    cancelling); the energy (an output) is conserved to the same order."""
    system, library = oscillator()
    t = np.linspace(0.0, 0.2, 2001)
    sol = integrate(system, library, t, [1.0, 0.0], [OMEGA ** 2],
                    SolverSettings(rtol=1e-9, atol=1e-12), chunk_outputs=137)
    assert sol.status == "completed" and sol.n_steps > 0
    np.testing.assert_allclose(sol.x[:, 0], np.cos(OMEGA * t), atol=1e-7)
    np.testing.assert_allclose(sol.x[:, 1], -OMEGA * np.sin(OMEGA * t), atol=1e-7 * OMEGA)
    np.testing.assert_allclose(sol.y[:, 0], 0.5 * OMEGA ** 2, rtol=2e-7)


def test_linear_two_dof_against_matrix_exponential():
    """Damped 2-DOF spring-mass chain: x(t) = expm(A t) x0 exactly. rtol 1e-8 -> 1e-6
    relative to the initial amplitude (100 rtol, same reasoning as above)."""
    m1, m2, k1, k2, c1, c2 = 2.0, 1.0, 4e5, 2e5, 20.0, 10.0
    mass = np.diag([m1, m2])
    stiffness = np.array([[k1 + k2, -k2], [-k2, k2]])
    damping = np.array([[c1 + c2, -c2], [-c2, c2]])
    a = np.block([[np.zeros((2, 2)), np.eye(2)],
                  [-np.linalg.solve(mass, stiffness), -np.linalg.solve(mass, damping)]])
    system, library = cg.compile_system(linear_system(a, "two_dof"), None, "test-2dof",
                                       jacobian=True)
    x0 = np.array([1e-4, -5e-5, 0.0, 0.0])
    t = np.linspace(0, 0.1, 501)
    for method, settings, tol in [
        ("dopri5", SolverSettings(rtol=1e-8, atol=1e-14), 1e-6),
        # RK4 at 5 us: error ~ (w h)^4 w T / 120 with w ~ 700 rad/s: ~1e-9, tolerance 1e-7
        ("rk4", SolverSettings(method="rk4", step=5e-6), 1e-7),
        ("rk5", SolverSettings(method="rk5", step=5e-6), 1e-7),
        # CVODES (BDF) local error control, order <= 5 but variable: looser 1e-4
        ("cvodes", SolverSettings(method="cvodes", rtol=1e-8, atol=1e-14), 1e-4),
    ]:
        sol = integrate(system, library, t, x0, [1.0], settings)
        exact = np.array([scipy.linalg.expm(a * ti) @ x0 for ti in t])
        assert sol.status == "completed", method
        err = np.max(np.abs(sol.x[:, :2] - exact[:, :2])) / np.max(np.abs(x0))
        assert err < tol, (method, err)


def test_rk4_and_rk5_convergence_order():
    """Error ratio at h and h/2 on the oscillator: 2^4 for RK4, 2^5 for RK5 (order from
    log2, accepted within 0.3: the asymptotic regime is reached for w h = 0.05 .. 0.1)."""
    system, library = oscillator()
    t = np.array([0.0, 0.02, 0.04])  # two periods
    for method, order in [("rk4", 4), ("rk5", 5)]:
        errors = []
        for step in (2e-4, 1e-4):
            sol = integrate(system, library, t, [1.0, 0.0], [OMEGA ** 2],
                            SolverSettings(method=method, step=step))
            # state error in the energy norm: phase (velocity here) and amplitude errors
            errors.append(math.hypot(sol.x[-1, 0] - math.cos(OMEGA * t[-1]),
                                     (sol.x[-1, 1] + OMEGA * math.sin(OMEGA * t[-1])) / OMEGA))
        measured = math.log2(errors[0] / errors[1])
        assert abs(measured - order) < 0.3, (method, measured)


def _blowup():
    """rhs of x0' = -x0, x1' = x1^2 (x1(0) = 1 blows up at t = 1)."""
    t, x, u, p = (casadi.SX.sym("t"), casadi.SX.sym("x", 2), casadi.SX.sym("u", 0),
                  casadi.SX.sym("p", 0))
    return casadi.Function("blowup", [t, x, u, p], [casadi.vertcat(-x[0], x[1] ** 2)],
                           ["t", "x", "u", "p"], ["xdot"])


def test_divergence_reports_time_and_component():
    """x0' = -x0, x1' = x1^2 with x1(0) = 1 blows up at t = 1; with |x| limit L the run stops
    at x1 = L, i.e. t = 1 - 1/L; the dense check is per step, so within one step."""
    rhs = _blowup()
    system, library = cg.compile_system(rhs, None, "test-blowup")
    times = np.linspace(0, 2, 201)
    limit = 1e4
    for method in ("dopri5", "rk4"):
        settings = SolverSettings(method=method, rtol=1e-8, atol=1e-10, step=1e-6,
                                  state_limit=limit)
        sol = integrate(system, library, times, [1.0, 1.0], [], settings,
                        state_names=["decaying", "exploding"])
        assert sol.status == "diverged", method
        assert sol.bad_component == 1
        assert "exploding" in sol.message and "t = " in sol.message
        assert sol.t_bad == pytest.approx(1 - 1 / limit, abs=2e-5)
        assert sol.t[-1] < sol.t_bad  # the outputs before the blow-up are kept
        np.testing.assert_allclose(sol.x[:, 1], 1 / (1 - sol.t), rtol=1e-5)
    # without a limit: the step size collapses or the state becomes infinite near t = 1
    sol = integrate(system, library, times, [1.0, 1.0], [],
                    SolverSettings(rtol=1e-8, atol=1e-10, h_min=1e-12))
    assert sol.status == "diverged" and sol.bad_component == 1
    assert sol.t_bad == pytest.approx(1.0, abs=1e-3)


def test_chunked_equals_one_shot():
    """The driver state (step size, error memory, last step's stages) survives between
    chunks, so chunked and one-shot runs take the very same steps: equal to round-off."""
    system, library = oscillator()
    t = np.linspace(0, 0.05, 1001)
    for settings in (SolverSettings(rtol=1e-7, atol=1e-10),
                     SolverSettings(method="rk4", step=1e-5)):
        one = integrate(system, library, t, [1.0, 0.0], [OMEGA ** 2], settings,
                        chunk_outputs=len(t))
        many = integrate(system, library, t, [1.0, 0.0], [OMEGA ** 2], settings,
                         chunk_outputs=7)
        np.testing.assert_array_equal(one.x, many.x)
        assert one.n_steps == many.n_steps


def test_run_adaptive_chunks_equal_fixed_chunks():
    """Integrator.run sizes chunks by wall time; the driver state survives between chunks,
    so the adaptive schedule (here from a 1 ms first chunk) gives the fixed one's numbers
    exactly."""
    system, library = oscillator()
    t = np.linspace(0, 0.2, 4001)
    settings = SolverSettings(rtol=1e-7, atol=1e-10)
    fixed = integrate(system, library, t, [1.0, 0.0], [OMEGA ** 2], settings)
    adaptive = Integrator(system, library, settings, 0.0, [1.0, 0.0], [OMEGA ** 2]).run(
        t, chunk_wall_time=1e-4, first_chunk_duration=1e-3)
    assert adaptive.status == "completed" and adaptive.stats["chunks"] > 1
    np.testing.assert_array_equal(adaptive.x, fixed.x)
    np.testing.assert_array_equal(adaptive.y, fixed.y)
    assert adaptive.n_steps == fixed.n_steps


def test_run_stops_at_a_stop_request(monkeypatch):
    """A stop request (SIGINT / SIGTERM, recorded by simulate.interrupt) ends the run after
    the chunk in flight: status "partial", the outputs computed so far kept."""
    from onboard.simulate import interrupt

    system, library = oscillator()
    t = np.linspace(0, 0.05, 1001)
    monkeypatch.setattr(interrupt, "requested", lambda: True)
    sol = integrate(system, library, t, [1.0, 0.0], [OMEGA ** 2], chunk_outputs=100)
    assert sol.status == "partial" and "interrupted" in sol.message
    np.testing.assert_array_equal(sol.t, t[:100])


def test_van_der_pol_against_scipy():
    """mu = 1 limit cycle, 10 s: DOP5(4) at rtol 1e-9 vs scipy DOP853 at rtol 1e-12;
    agreement 1e-6 (the sensitivity of the limit cycle phase amplifies local errors ~10x)."""
    mu = 1.0
    t, x, u, p = (casadi.SX.sym("t"), casadi.SX.sym("x", 2), casadi.SX.sym("u", 0),
                  casadi.SX.sym("p", 1))
    rhs = casadi.Function("vdp", [t, x, u, p],
                          [casadi.vertcat(x[1], p[0] * (1 - x[0] ** 2) * x[1] - x[0])],
                          ["t", "x", "u", "p"], ["xdot"])
    system, library = cg.compile_system(rhs, None, "test-vdp")
    times = np.linspace(0, 10, 101)
    sol = integrate(system, library, times, [2.0, 0.0], [mu], SolverSettings(rtol=1e-9, atol=1e-12))
    ref = scipy.integrate.solve_ivp(lambda _, y: [y[1], mu * (1 - y[0] ** 2) * y[1] - y[0]],
                                    (0, 10), [2.0, 0.0], method="DOP853", rtol=1e-12,
                                    atol=1e-14, t_eval=times)
    np.testing.assert_allclose(sol.x, ref.y.T, atol=1e-6)


def test_stiff_linear_system_cvodes_and_dopri5():
    """Eigenvalues -1 and -1e5 (stiffness ratio 1e5): CVODES needs far fewer steps than
    the explicit method and both match expm within 1e-6 of the amplitude."""
    a = np.array([[-1.0, 0.0], [1e5 - 1.0, -1e5]])
    system, library = cg.compile_system(linear_system(a, "stiff"), None, "test-stiff",
                                       jacobian=True)
    times = np.linspace(0, 2.0, 21)
    x0 = np.array([1.0, 0.0])
    exact = np.array([scipy.linalg.expm(a * ti) @ x0 for ti in times])
    explicit = integrate(system, library, times, x0, [1.0], SolverSettings(rtol=1e-8, atol=1e-12))
    implicit = integrate(system, library, times, x0, [1.0],
                         SolverSettings(method="cvodes", rtol=1e-8, atol=1e-12))
    np.testing.assert_allclose(explicit.x, exact, atol=1e-6)
    np.testing.assert_allclose(implicit.x, exact, atol=1e-6)
    assert implicit.n_steps * 10 < explicit.n_steps


def test_input_table_interpolated_linearly():
    """x' = u(t), u piecewise linear through a table: with RK4 steps that land on the table
    points the integral of a piecewise linear function is exact to round-off (1e-12)."""
    t, x, u, p = (casadi.SX.sym("t"), casadi.SX.sym("x", 1), casadi.SX.sym("u", 1),
                  casadi.SX.sym("p", 0))
    rhs = casadi.Function("integrator", [t, x, u, p], [u], ["t", "x", "u", "p"], ["xdot"])
    out = casadi.Function("integrator_out", [t, x, u, p], [u], ["t", "x", "u", "p"], ["input"])
    system, library = cg.compile_system(rhs, out, "test-table")
    t_table = np.array([0.0, 0.1, 0.2, 0.3])
    u_table = np.array([[0.0], [2.0], [-1.0], [0.5]])
    times = np.linspace(0, 0.4, 41)
    sol = integrate(system, library, times, [0.0], [], SolverSettings(method="rk4", step=0.01),
                    u_table=(t_table, u_table))
    expected_u = np.interp(times, t_table, u_table[:, 0])
    integral = scipy.integrate.cumulative_trapezoid(expected_u, times, initial=0.0)
    np.testing.assert_allclose(sol.y[:, 0], expected_u, atol=1e-12)
    np.testing.assert_allclose(sol.x[:, 0], integral, atol=1e-12)


def test_fallback_fixed_steps_match_the_compiled_driver():
    """rk4 / rk5 without a compiler take the C driver's steps (same tableau, same rule for
    the step): same step count, equal to 1e-10 (round-off of a different summation order
    over 200 steps)."""
    system, library = oscillator()
    t = np.linspace(0, 0.02, 51)
    for method in ("rk4", "rk5"):
        settings = SolverSettings(method=method, step=1e-4)
        compiled = integrate(system, library, t, [1.0, 0.0], [OMEGA ** 2], settings)
        fallback = integrate(system, None, t, [1.0, 0.0], [OMEGA ** 2], settings)
        assert fallback.n_steps == compiled.n_steps
        np.testing.assert_allclose(fallback.x, compiled.x, atol=1e-10 * OMEGA)


def test_fallback_dopri5_against_closed_form_and_compiled():
    """Without a compiler dopri5 is scipy's RK45: the same Dormand-Prince 5(4) pair under
    scipy's step control (not the driver's PI controller), so other steps. At rtol 1e-9 over
    four periods both stay within 1e-8 of the amplitude (10 rtol; measured 7.5e-10 for the
    fallback, 2.0e-10 compiled) of x = cos(w t), hence within 2e-8 of each other."""
    system, library = oscillator()
    t = np.linspace(0, 0.02, 51)
    settings = SolverSettings(rtol=1e-9, atol=1e-12)
    compiled = integrate(system, library, t, [1.0, 0.0], [OMEGA ** 2], settings)
    fallback = integrate(system, None, t, [1.0, 0.0], [OMEGA ** 2], settings)
    assert fallback.status == "completed" and fallback.n_steps > 0
    for sol in (compiled, fallback):
        np.testing.assert_allclose(sol.x[:, 0], np.cos(OMEGA * t), rtol=0, atol=1e-8)
        np.testing.assert_allclose(sol.x[:, 1], -OMEGA * np.sin(OMEGA * t), rtol=0,
                                   atol=1e-8 * OMEGA)
    np.testing.assert_allclose(fallback.x[:, 0], compiled.x[:, 0], rtol=0, atol=2e-8)
    np.testing.assert_allclose(fallback.y[:, 0], compiled.y[:, 0], rtol=2e-8)


def test_fallback_divergence_reports_time_and_component():
    """The blow-up of test_divergence_reports_time_and_component without a compiler: the
    state limit L stops dopri5 (scipy's RK45) within 2e-5 of t = 1 - 1/L, and rk5 at
    step 1 ms within one step of it; the message names the state."""
    rhs = _blowup()
    system, _ = cg.compile_system(rhs, None, "test-blowup")
    times = np.linspace(0, 2, 201)
    limit = 1e4
    for method, within in (("dopri5", 2e-5), ("rk5", 1e-3)):
        settings = SolverSettings(method=method, rtol=1e-8, atol=1e-10, step=1e-3,
                                  state_limit=limit)
        sol = integrate(system, None, times, [1.0, 1.0], [], settings,
                        state_names=["decaying", "exploding"])
        assert sol.status == "diverged" and sol.bad_component == 1, method
        assert "exploding" in sol.message and "beyond its limit" in sol.message
        assert 0 <= sol.t_bad - (1 - 1 / limit) <= within, method
        assert sol.t[-1] < sol.t_bad
        np.testing.assert_allclose(sol.x[:, 1], 1 / (1 - sol.t), rtol=1e-5)


def test_no_compiler_path_warns_and_integrates(monkeypatch):
    monkeypatch.setenv("ONBOARD_NO_COMPILER", "1")
    monkeypatch.setattr(cg, "_warned_fallback", False)
    t, x, u, p = (casadi.SX.sym("t"), casadi.SX.sym("x", 1), casadi.SX.sym("u", 0),
                  casadi.SX.sym("p", 1))
    rhs = casadi.Function("decay", [t, x, u, p], [-p[0] * x], ["t", "x", "u", "p"], ["xdot"])
    with pytest.warns(RuntimeWarning):
        system, library = cg.compile_system(rhs, None, "test-nocc")
    assert not library.compiled
    times = np.linspace(0, 1, 11)
    sol = integrate(system, library, times, [1.0], [3.0], SolverSettings(rtol=1e-9, atol=1e-12))
    np.testing.assert_allclose(sol.x[:, 0], np.exp(-3 * times), rtol=1e-7)


def test_bad_inputs_raise_input_error():
    from onboard.errors import InputError
    system, library = oscillator()
    with pytest.raises(InputError):
        SolverSettings(method="euler")
    with pytest.raises(InputError):
        Integrator(system, library, SolverSettings(), 0.0, [1.0], [1.0])
    integ = Integrator(system, library, SolverSettings(), 0.0, [1.0, 0.0], [1.0])
    integ.advance([0.0, 0.1])
    with pytest.raises(InputError):
        integ.advance([0.05])


@pytest.mark.slow
def test_benchmark_shock_peak_amb_force_against_rk4_1us():
    """The benchmark's accuracy target: the 40-element AMB rotor at 9500 rpm under 3 G half-sine
    shocks; DOP5(4) at rtol 1e-4 gives the peak AMB force within 1 % of fixed-step RK4 at
    1 us (the reference's own error is O(h^4), ~1e-8 relative at 1 us)."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
    import bench_shock

    _, system, _ = bench_shock.build(0.6)
    functions, library = cg.compile_system(system.rhs, system.outputs, system.structure_key)
    p = system.parameter_vector({"speed": 9500 * 2 * math.pi / 60})
    t = np.arange(0.0, 0.6 + 0.5e-4, 1e-4)
    names = [spec.name for spec in system.output_layout]
    sizes = [spec.size for spec in system.output_layout]
    start = int(np.sum(sizes[:names.index("amb_force")]))
    stop = start + sizes[names.index("amb_force")]
    ref = integrate(functions, library, t, system.state_initial, p,
                    SolverSettings(method="rk4", step=1e-6))
    fast = integrate(functions, library, t, system.state_initial, p,
                     SolverSettings(rtol=1e-4, atol=1e-8))
    assert ref.status == fast.status == "completed"
    window = t >= 0.3
    peak_ref = np.max(np.abs(ref.y[window, start:stop]))
    peak_fast = np.max(np.abs(fast.y[window, start:stop]))
    assert peak_ref > 50.0  # the shocks load the AMBs well beyond the rotor weight share
    assert abs(peak_fast - peak_ref) <= 0.01 * peak_ref


def test_python_fallback_interpolates_inputs_like_the_driver():
    """Same input rule in both drivers (linear, held outside the table): x' = u(t) - x."""
    t, x, u, p = (casadi.SX.sym("t"), casadi.SX.sym("x", 1), casadi.SX.sym("u", 2),
                  casadi.SX.sym("p", 0))
    rhs = casadi.Function("driven", [t, x, u, p], [u[0] - x + 0.5 * u[1]],
                          ["t", "x", "u", "p"], ["xdot"])
    system, library = cg.compile_system(rhs, None, "test-driven")
    table = (np.array([0.05, 0.1, 0.3]), np.array([[1.0, 0.0], [-1.0, 2.0], [0.5, -1.0]]))
    times = np.linspace(0, 0.5, 26)
    settings = SolverSettings(rtol=1e-9, atol=1e-12)
    compiled = integrate(system, library, times, [0.0], [], settings, u_table=table)
    fallback = integrate(system, None, times, [0.0], [], settings, u_table=table)
    np.testing.assert_allclose(fallback.x, compiled.x, atol=1e-12)
    # and both equal the exact solution of x' = g(t) - x for the piecewise-linear g,
    # integrated here with scipy at tight tolerance (1e-8: the kinks of g limit the step rule)
    g = lambda s: np.interp(s, table[0], table[1][:, 0]) + 0.5 * np.interp(s, table[0], table[1][:, 1])
    ref = scipy.integrate.solve_ivp(lambda s, y: [g(s) - y[0]], (0, 0.5), [0.0], t_eval=times,
                                    rtol=1e-12, atol=1e-14, max_step=1e-3)
    np.testing.assert_allclose(compiled.x[:, 0], ref.y[0], atol=1e-8)


def test_per_state_absolute_tolerance():
    """atol per state: [a, a, a] is the scalar a exactly; a loose atol on a tiny, fast state
    (amplitude 2e-7, forced at 5000 rad/s, where only atol controls its error) saves steps
    while the oscillator keeps its closed-form accuracy (cos w t within 1e-6 at rtol 1e-8)."""
    t, x, u, p = (casadi.SX.sym("t"), casadi.SX.sym("x", 3), casadi.SX.sym("u", 0),
                  casadi.SX.sym("p", 1))
    rhs = casadi.Function("mixed", [t, x, u, p],
                          [casadi.vertcat(x[1], -p[0] * x[0], -50.0 * x[2] + 1e-3 * casadi.cos(5000 * t))],
                          ["t", "x", "u", "p"], ["xdot"])
    system, library = cg.compile_system(rhs, None, "test-atol")
    times = np.linspace(0, 0.1, 201)
    w2 = (2 * math.pi * 20) ** 2
    scalar = integrate(system, library, times, [1, 0, 0], [w2], SolverSettings(rtol=1e-8, atol=1e-14))
    same = integrate(system, library, times, [1, 0, 0], [w2],
                     SolverSettings(rtol=1e-8, atol=[1e-14, 1e-14, 1e-14]))
    np.testing.assert_array_equal(scalar.x, same.x)
    loose = integrate(system, library, times, [1, 0, 0], [w2],
                      SolverSettings(rtol=1e-8, atol=[1e-14, 1e-14, 1e-3]))
    assert loose.n_steps < scalar.n_steps
    np.testing.assert_allclose(loose.x[:, 0], np.cos(math.sqrt(w2) * times), atol=1e-6)
    with pytest.raises(Exception):
        SolverSettings(atol=[1e-9, -1.0])
