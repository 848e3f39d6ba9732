"""The tongues of examples/stability_map_tongues.toml against independent computations.

The example: a lightly damped rotor (examples/models/lightly_damped_rotor.toml) at 3 000 rpm
under a harmonic base rotation about the lateral axis x, omega_x(t) = a cos(2 pi f t).

Oracles:
- closed form (parametric resonance, e.g. Nayfeh & Mook, Nonlinear Oscillations, ch. 5):
  omega_x enters the linearised equations only as omega_x^2 = a^2 (1 + cos 4 pi f t) / 2
  (seed eq. 2.4), a stiffness modulated at 2 f about its mean; modes i, j of the MEAN system
  are pumped at 2 f = (f_i + f_j) / k. For k = 1 and the translation pair (backward f_B,
  forward f_F) the tongues are centred on f_B, (f_B + f_F) / 2 and f_F of the mean system,
  i.e. the engine's Jacobian at the constant base rate omega_x = a / sqrt(2) (its square is
  the mean a^2 / 2), without the Floquet code.
- a direct transient of the linearised time-periodic system x' = A(t) x with A(t) the
  engine's own Jacobian (codegen.rhs through CasADi, not the quadratic polynomial of
  design.base_rotation), integrated by CVODES (reltol 1e-11), not by the Magnus map of
  design.floquet: the growth rate is the least-squares slope of log |x| over the last half of
  thousands of base periods, on both sides of the tongue's edge.
"""

from pathlib import Path

import casadi
import numpy as np
import pytest
from scipy.optimize import brentq
from threadpoolctl import threadpool_limits

from onboard.design import floquet, stability_map
from onboard.design.base_rotation import (AMPLITUDE, FREQUENCY, NAME, HarmonicBaseRotation,
                                          QuadraticBaseRotation, periodic_state_matrix)
from onboard.design.study import load

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SPEC = EXAMPLES / "stability_map_tongues.toml"


class Tongue:
    """The example's linearised system, its Floquet map point and its engine Jacobian."""

    def __init__(self):
        spec = stability_map.load_spec(SPEC)
        assert spec.axis == "x" and spec.method == "magnus4"
        _, self.system, linearizer = load(spec.model, base_motion=HarmonicBaseRotation("x"))
        self.lin = linearizer.linearise(spec.overrides, speed=spec.speed)
        sampler = QuadraticBaseRotation(self.system, linearizer, self.lin)
        self.monodromy = floquet.Monodromy(sampler, steps=spec.steps, method="magnus4")
        self.jacobian = periodic_state_matrix(self.system, linearizer, self.lin)
        self.p0 = np.asarray(self.lin.parameters, float).copy()

    def rate(self, f, a):
        """Floquet growth rate f ln|mu| (1/s), as the map computes it."""
        with threadpool_limits(1):   # tiny matrices: BLAS threads only cost time
            return float(np.log(self.monodromy.largest_multiplier(1.0 / f, [f, a])) * f)

    def p(self, f, a):
        p = self.p0.copy()
        index = self.system.parameter_index
        p[index(AMPLITUDE)], p[index(FREQUENCY)] = a, f
        p[index(f"{NAME}.phase")], p[index(f"{NAME}.start_time")] = 0.0, 0.0
        return p

    def mean_system_frequencies(self, a):
        """Damped natural frequencies (Hz, ascending) of the engine's Jacobian at the
        constant base rate a / sqrt(2) (at t = 0 the Sine's rate is its amplitude, its
        derivative 0)."""
        lam = np.linalg.eigvals(np.array(self.jacobian(0.0, self.p(1.0, a / np.sqrt(2)))))
        return np.sort(lam.imag[lam.imag > 0]) / (2 * np.pi)

    def transient_rate(self, f, a, periods=8000):
        """Growth rate (1/s) of a transient x' = A(t) x from a generic start: CVODES
        integrates one base period for the n unit vectors (the period's flow map, exact by
        linearity), the transient is carried period by period (A has period 1/f, so x after k
        periods is that map applied k times) and log|x| is fitted by least squares over the
        last half."""
        n = self.lin.n
        x = casadi.SX.sym("x", n)
        t = casadi.SX.sym("t")
        p = casadi.SX.sym("p", self.system.np)
        flow = casadi.integrator("base_period", "cvodes",
                                 {"x": x, "t": t, "p": p,
                                  "ode": casadi.mtimes(self.jacobian(t, p), x)},
                                 0.0, 1.0 / f, {"abstol": 1e-13, "reltol": 1e-11})
        phi = np.array(flow(x0=casadi.DM.eye(n), p=casadi.repmat(self.p(f, a), 1, n))["xf"])
        state = np.random.default_rng(7).standard_normal(n)
        log_norm, total = np.empty(periods), 0.0
        for k in range(periods):
            state = phi @ state
            norm = np.linalg.norm(state)
            total += np.log(norm)
            state /= norm
            log_norm[k] = total
        times = np.arange(1, periods + 1) / f
        late = times >= times[-1] / 2
        return float(np.polyfit(times[late], log_norm[late], 1)[0])


def continuous_rate(tongue, f, a, duration=800.0):
    """Growth rate (1/s) of ONE continuous CVODES integration (Adams, reltol 1e-11) of
    x' = A(t) x over ``duration`` s from the same generic start, sampled once per base
    period, least-squares slope of log|x| over the last half (no periodicity argument)."""
    n = tongue.lin.n
    x = casadi.SX.sym("x", n)
    t = casadi.SX.sym("t")
    p = casadi.SX.sym("p", tongue.system.np)
    times = np.arange(1, int(duration * f) + 1) / f
    run = casadi.integrator("transient", "cvodes",
                            {"x": x, "t": t, "p": p,
                             "ode": casadi.mtimes(tongue.jacobian(t, p), x)},
                            0.0, times, {"abstol": 1e-13, "reltol": 1e-11,
                                         "linear_multistep_method": "adams",
                                         "max_num_steps": 10**6})
    start = np.random.default_rng(7).standard_normal(n)
    states = np.array(run(x0=start, p=tongue.p(f, a))["xf"])
    late = times >= times[-1] / 2
    return float(np.polyfit(times[late], np.log(np.linalg.norm(states[:, late], axis=0)),
                            1)[0])


@pytest.fixture(scope="module")
def tongue():
    return Tongue()


def _unstable_intervals(tongue, frequencies, a):
    rates = np.array([tongue.rate(f, a) for f in frequencies])
    unstable = rates > 0
    starts = np.flatnonzero(np.diff(unstable.astype(int)) == 1) + 1
    stops = np.flatnonzero(np.diff(unstable.astype(int)) == -1)
    return [(frequencies[i], frequencies[j]) for i, j in zip(starts, stops)]


def test_principal_tongues_sit_at_the_closed_form_frequencies(tongue):
    # a = 6 rad/s, just above the tips (4.3-5.6 rad/s): three narrow tongues near 11.4 Hz
    a = 6.0
    step = 0.001
    frequencies = np.arange(11.40, 11.52 + step / 2, step)
    intervals = _unstable_intervals(tongue, frequencies, a)
    assert len(intervals) == 3, intervals
    f_b, f_f = tongue.mean_system_frequencies(a)[:2]
    expected = [f_b, (f_b + f_f) / 2, f_f]     # 2 f = 2 f_B, f_B + f_F, 2 f_F (k = 1)
    # measured: centres within 0.01 % (1.1 mHz) of the closed form; tolerance 2.5 mHz =
    # 2.5 grid steps: the interval ends are grid points (+- 1 step on the centre) and the
    # tongues lean (the O(eps^2) shift, eps = a^2 / (2 w^2) = 3.5e-4, is far smaller)
    for (low, high), centre in zip(intervals, expected):
        assert (low + high) / 2 == pytest.approx(centre, abs=2.5 * step)
    # without the mean softening the closed form misses by ~12 mHz: the check is sharp
    f_b0 = tongue.mean_system_frequencies(0.0)[0]
    assert abs((intervals[0][0] + intervals[0][1]) / 2 - f_b0) > 4 * 2.5 * step


def test_tongue_edge_against_a_direct_transient(tongue):
    # the tip of the backward-whirl tongue: the threshold amplitude at the tongue's centre,
    # the mean system's f_B at that same amplitude (two fixed-point passes: the mean
    # softening moves f_B by 1e-4 between a = 4.5 and the threshold)
    threshold = 4.5
    for _ in range(2):
        f_b = tongue.mean_system_frequencies(threshold)[0]
        threshold = brentq(lambda a: tongue.rate(f_b, a), 2.0, 5.0, xtol=1e-6)
    # the closed form of the damped Mathieu tip, g a^2 / (2 w^2) = 4 zeta, with g = 1/2
    # (circular whirl, half of the motion vertical): a = w sqrt(16 zeta) = 4.7 rad/s; the
    # mode is not a pure translation (the off-centre disc tilts, the shaft bends,
    # K_bm^{wx^2} has rotary and geometric parts): 15 % (measured 4.33 rad/s, 8 % low)
    lam = np.linalg.eigvals(tongue.lin.state_matrix)
    slow = lam[np.argmin(np.abs(lam.imag - 2 * np.pi * f_b))]
    zeta = -slow.real / abs(slow)
    print(f"tip {f_b:.5f} Hz, threshold {threshold:.4f} rad/s, closed form "
          f"{abs(slow) * np.sqrt(16 * zeta):.4f}")
    assert threshold == pytest.approx(abs(slow) * np.sqrt(16 * zeta), rel=0.15)
    inside, outside = 1.1 * threshold, 0.9 * threshold
    floquet_in, floquet_out = tongue.rate(f_b, inside), tongue.rate(f_b, outside)
    assert floquet_in > 0 > floquet_out
    transient_in = tongue.transient_rate(f_b, inside)
    transient_out = tongue.transient_rate(f_b, outside)
    print(f"inside {floquet_in:+.7f} {transient_in:+.7f}, outside {floquet_out:+.7f} "
          f"{transient_out:+.7f} 1/s (Floquet, transient)")
    assert transient_in > 0 > transient_out          # the sign changes across the edge
    # tolerance 2e-5 1/s (0.3-0.7 % of the rates; measured 1.1e-6 and 1.7e-6): CVODES at
    # reltol 1e-11 gives the flow map to ~1e-10 (rate error ~f x 1e-10); the Magnus map
    # with 32 steps differs from 256 steps by ~1e-6 1/s; the second multiplier is 0.9980
    # (inside) and 0.9989 (outside) of the first per period, so before the fit over the
    # last 4 000 periods it has decayed by e^-7.8 and e^-4.6 (a 400 s run, e^-2.6, was
    # 2.2e-5 off outside: the start's share of the second multiplier is ~2 %)
    assert transient_in == pytest.approx(floquet_in, abs=2e-5)
    assert transient_out == pytest.approx(floquet_out, abs=2e-5)


def test_plain_progress_lines_per_block_of_rows(capsys):
    lines = stability_map.ProgressLines(total=12, row=3, lines=2)
    for _ in range(4):
        lines.update(3)
    err = capsys.readouterr().err.splitlines()
    # 12 points, about 2 lines: every 6 points (two rows of 3)
    assert [e.split(":")[1].split()[0] for e in err] == ["6/12", "12/12"]
    assert all(e.startswith("onboard stability-map: ") for e in err)


def test_example_spec_small_grid_plot_has_boundary_and_angle_line(tmp_path):
    from onboard.errors import InputError

    spec = stability_map.load_spec(SPEC)
    assert spec.angle_limit == pytest.approx(np.radians(4.0), rel=1e-12)
    # a 3 x 2 corner of the map across the principal tongue at a = 12 rad/s
    spec.frequencies = np.array([11.0, 11.37, 12.0])
    spec.amplitudes = np.array([2.0, 12.0])
    data = stability_map.run(spec, scheduler="serial", progress=False)
    assert data.attrs["angle_limit_rad"] == pytest.approx(np.radians(4.0))
    unstable = data["unstable"].values
    assert unstable[1, 1] and not unstable[:, 0].any() and not unstable[2].any()
    figure = stability_map.plot(data)
    labels = [t.get_text() for t in figure.axes[0].get_legend().get_texts()]
    assert any("|mu| = 1" in label for label in labels)
    assert any("4 deg" in label for label in labels)
    bad = tmp_path / "bad.toml"
    bad.write_text(SPEC.read_text().replace('angle_limit = "4 deg"', 'angle_limit = "-4 deg"')
                   .replace('"models/', f'"{(EXAMPLES / "models").as_posix()}/'))
    with pytest.raises(InputError, match="angle_limit"):
        stability_map.load_spec(bad)


def test_command_writes_progress_lines_when_not_on_a_terminal(tmp_path):
    import contextlib
    import io

    from onboard.cli import main

    spec = tmp_path / "small.toml"
    text = SPEC.read_text().replace('"models/', f'"{(EXAMPLES / "models").as_posix()}/')
    text = text.replace('points = 241', 'points = 4').replace('points = 29', 'points = 3')
    spec.write_text(text)
    out, err = io.StringIO(), io.StringIO()   # stderr not a terminal: plain lines
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["stability-map", str(spec), "--scheduler", "serial"])
    assert code == 0, err.getvalue()
    lines = err.getvalue().splitlines()
    assert lines[0] == "onboard stability-map: 12 points (base rotation map)"
    progress = [line for line in lines if "/12 points (" in line]
    # 12 points in rows of 3, about 20 lines asked: one line per row (serial: per point)
    assert [line.split()[2] for line in progress] == ["3/12", "6/12", "9/12", "12/12"]
    assert "points done in" in lines[-1] and "\r" not in err.getvalue()


@pytest.mark.slow
def test_tongue_edge_against_one_continuous_transient(tongue):
    # the same two points as test_tongue_edge_against_a_direct_transient, one CVODES run
    # each over 800 s (9 150 base periods), no period-by-period argument; the second
    # multiplier (0.9989 of the first per period outside) has decayed by e^-5.3 when the
    # fit starts at 400 s: tolerance 2e-5 1/s as above (over 400 s instead, fitted from
    # 200 s, e^-2.6: 2.2e-5 off outside, the contamination of a too short run)
    threshold = 4.5
    for _ in range(2):
        f_b = tongue.mean_system_frequencies(threshold)[0]
        threshold = brentq(lambda a: tongue.rate(f_b, a), 2.0, 5.0, xtol=1e-6)
    for factor in (1.1, 0.9):
        a = factor * threshold
        measured, floquet_rate = continuous_rate(tongue, f_b, a), tongue.rate(f_b, a)
        print(f"a = {a:.4f} rad/s: Floquet {floquet_rate:+.7f}, transient {measured:+.7f} 1/s")
        assert measured == pytest.approx(floquet_rate, abs=2e-5)
        assert np.sign(measured) == np.sign(factor - 1.0)
