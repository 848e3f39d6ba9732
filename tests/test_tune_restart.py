"""Shock windows run from the settled state (design.optimise.restart) against the full shock
train, the restart times' unbalance phase, the one-line errors of the field, and the pruned
|S| peak search of the linear screen against refining every candidate."""

import math

import numpy as np
import pytest
from tune_problems import RIG_SHOCK, ROOT, shock_problem_file

from onboard.errors import InputError
from onboard.design.optimise.problem import load_problem
from onboard.design.optimise.restart import source_times

DROP = ROOT / "examples/academic_rig/scenarios/drop_at_rest.toml"


_problem = shock_problem_file


@pytest.mark.parametrize("rpm,period", [(9500.0, 1.0), (7300.0, 0.7), (12000.0, 1.3)])
def test_restart_times_have_the_trains_phase(rpm, period):
    """u_k = a_k - m P lies in (a_1 - P, a_1] and Omega u_k = Omega a_k modulo 2 pi (the
    unbalance phase of the train at shock k; exact arithmetic up to 1e-9 rad)."""
    omega = rpm * 2 * math.pi / 60
    P = 2 * math.pi / omega
    windows = [(1.0 + k * period, 1.08 + k * period) for k in range(10)]
    for (a, _), u in zip(windows[1:], source_times(windows, P)):
        assert 1.0 - P < u <= 1.0 + 1e-12
        turn = (omega * a - omega * u) / (2 * math.pi)
        assert abs(turn - round(turn)) * 2 * math.pi < 1e-9


def test_settled_state_windows_match_the_full_train(tmp_path):
    """Shocks 1 and 2 of the 3.1 G train (80 ms windows, 0.6 s settle) scored from the settled
    state against the whole train (0.4 - 2.08 s): window 1 is the same run (equal to 1e-9);
    window 2 leaves out the 0.92 s of decay after shock 1 and the TDB race speed it left
    (45 - 78 rad/s), measured 0.03 % on the committed controller; tolerance 0.2 % on every
    per-window peak, and the same for the objectives and the transient constraints."""
    from onboard.design.optimise.evaluate import Evaluator
    from onboard.design.optimise.objectives import window_samples
    from onboard.design.optimise.restart import run_windows

    case = 'end = "2.1 s"\nshock_windows = "80 ms"\nsettle = "0.6 s"\n'
    train = Evaluator(load_problem(_problem(tmp_path, case)), linear=False)
    restart = Evaluator(load_problem(_problem(tmp_path, case + 'windows_from = "settled_state"\n',
                                              name="restart.toml")), linear=False)
    values = train.baseline
    shock = restart.problem.load_cases[0]
    full = train.simulate("shock", values)
    loads = np.asarray(full.dataset["contact_force_normal"].values)
    runs = run_windows(restart, shock, values)
    assert [w for w, _ in runs] == list(shock.windows) and len(runs) == 2
    for k, (window, run) in enumerate(runs):
        expected = loads[window_samples(full.t, [window])[0]].max(axis=0)
        got = np.asarray(run.dataset["contact_force_normal"].values)[
            window_samples(run.t, [window])[0]].max(axis=0)
        assert expected.min() > 100.0          # real contacts in both windows
        np.testing.assert_allclose(got, expected, rtol=1e-9 if k == 0 else 2e-3)
    (o_train, g_train, _), (o_rest, g_rest, _) = train.transient(values), restart.transient(values)
    for key in o_train:
        assert o_rest[key] == pytest.approx(o_train[key], rel=2e-3)
    for key in g_train:
        assert 1 + g_rest[key] == pytest.approx(1 + g_train[key], rel=2e-3)


@pytest.mark.parametrize("case,scenario", [
    ('end = "2.2 s"\nwindows = [["0.99 s", "1.08 s"], ["1.99 s", "2.08 s"]]\nsettle = "0.3 s"\n'
     'windows_from = "settled_state"\n', RIG_SHOCK),           # a window before its shock
    ('end = "1.2 s"\nwindow = ["0.99 s", "1.2 s"]\nwindows_from = "settled_state"\n', DROP),
])
def test_unrestartable_cases_are_one_line(tmp_path, case, scenario):
    from onboard.design.optimise.evaluate import Evaluator
    with pytest.raises(InputError) as info:
        Evaluator(load_problem(_problem(tmp_path, case, scenario)), linear=False)
    assert info.value.field == "load_cases.shock.windows_from" and "\n" not in str(info.value)


def test_windows_from_is_a_declared_choice(tmp_path):
    with pytest.raises(InputError) as info:
        load_problem(_problem(tmp_path, 'end = "1.1 s"\nshock_windows = "80 ms"\n'
                              'windows_from = "restart"\n'))
    assert info.value.field == "load_cases.0.windows_from" and "\n" not in str(info.value)


def test_study_settle_outlasts_the_slowest_mode():
    """examples/pid_redesign.toml: the committed controller's slowest closed-loop mode at the
    shock speed (spectral abscissa, measured -8.4 1/s) decays below 1 % over the settle."""
    from onboard.design.optimise.constraints import spectral_summary
    from onboard.design.optimise.evaluate import Evaluator

    problem = load_problem(ROOT / "examples/pid_redesign.toml")
    case = problem.load_cases[0]
    ev = Evaluator(problem)
    lin = ev.linear["linearizer"].linearise({}, speed=9500 * 2 * math.pi / 60)
    abscissa = spectral_summary(lin.state_matrix)["spectral_abscissa"]
    assert -12.0 < abscissa < -5.0
    assert case.windows_from == "settled_state"
    assert math.exp(abscissa * case.settle) < 0.01


def _refine_all(modal, frequencies):
    """The former ModalSensitivity.peaks: every candidate of every line refined."""
    f, mag, starts = modal.candidate_grid(frequencies)
    return [max((modal._refine(f, mag, k, j) for k in {int(np.argmax(mag[:, j]))} |
                 {int(k) for k in starts}), key=lambda p: p[0]) for j in range(mag.shape[1])]


def test_pruned_peak_search_equals_refining_every_candidate():
    """The linear screen's |S| peaks (pruned by interval upper bounds) are bit for bit those
    of refining every candidate, on six designs of the study's box at its five speeds; each
    bound is above |S| sampled densely (200 points) over its interval."""
    from onboard.design.optimise.constraints import ModalSensitivity
    from onboard.design.optimise.evaluate import Evaluator

    problem = load_problem(ROOT / "examples/pid_redesign.toml")
    ev = Evaluator(problem)
    f0, f1, n = problem.constraints.sensitivity_frequencies
    grid = np.geomspace(f0, f1, n)
    rng = np.random.default_rng(7)
    designs = [ev.baseline] + [problem.physical(z) for z in rng.random((5, len(problem.variables)))]
    for values in designs:
        for lin in ev.linearisations(values):
            modal = ModalSensitivity(lin.state_matrix, lin.disturbance_inputs, lin.measured_rows)
            assert modal.peaks(grid) == _refine_all(modal, grid)
        f = np.unique(np.concatenate([grid, modal.eigenvalues.imag[modal.eigenvalues.imag > 0]
                                      / (2 * np.pi)]))
        f = f[(f > f0) & (f < f1)]
        mag = modal(f)
        candidates = list(range(1, f.size - 1, 37))
        for j in range(mag.shape[1]):
            bounds = modal.interval_bounds(f, mag, candidates, j)
            for k, bound in zip(candidates, bounds):
                dense = modal(np.geomspace(f[k - 1], f[k + 1], 200))[:, j]
                assert dense.max() <= bound


def test_bounded_minimum_is_scipys_step_for_step():
    """design.optimise.bounded_minimum against scipy's minimize_scalar(method="bounded") on
    the screen's own refinement functions (|S| of the rig's lines between grid points) and on
    a parabola, a cusp and a monotone function: the same x and f(x), bit for bit."""
    from scipy.optimize import minimize_scalar

    from onboard.design.optimise.bounded_minimum import bounded_minimum
    from onboard.design.optimise.constraints import ModalSensitivity
    from onboard.design.optimise.evaluate import Evaluator

    problem = load_problem(ROOT / "examples/pid_redesign.toml")
    ev = Evaluator(problem)
    lin = ev.linearisations(ev.baseline)[0]
    modal = ModalSensitivity(lin.state_matrix, lin.disturbance_inputs, lin.measured_rows)
    cases = [(lambda x: (x - 0.3) ** 2, -1.0, 2.0, 1e-5), (lambda x: abs(x - 0.7) ** 0.5, 0.0, 1.0, 1e-10),
             (lambda x: x, 0.0, 1.0, 1e-8)]
    for centre in (96.0, 250.0, 570.0, 1500.0):
        for j in range(4):
            cases.append((lambda lf, j=j: -float(modal(np.exp(lf))[0, j]),
                          np.log(centre / 1.01), np.log(centre * 1.01), 1e-10))
    for func, lo, hi, xatol in cases:
        expected = minimize_scalar(func, bounds=(lo, hi), method="bounded", options={"xatol": xatol})
        x, fun = bounded_minimum(func, lo, hi, xatol=xatol)
        assert (x, fun) == (expected.x, expected.fun)
