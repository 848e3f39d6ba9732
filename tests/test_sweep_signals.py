"""A signal that arrives while the main process is inside a CasADi call is recorded and
honoured at the next safe point (simulate.interrupt), never lost nor turned into another
exception: the serial sweep (the tuning run's global search with ``--scheduler serial``) and
IPOPT's iteration callback (the tuning run's gradient solve).

Oracle: CasADi itself. A ``KeyboardInterrupt`` raised inside a ``casadi.Callback`` called
from a ``casadi.Function`` comes out of the call as ``RuntimeError`` (measured with CasADi
3.6: "Error in Function::call for 'F' [MXFunction] ... KeyboardInterrupt"), which a sweep
point catches as a failed point; a handler that raises therefore loses the interrupt. The
signal is sent with ``os.kill(os.getpid(), ...)`` from inside the callback, which delivers
it before ``kill`` returns (POSIX, signal not blocked): deterministic, no timing."""

from __future__ import annotations

import os
import signal

import casadi
import numpy as np
import pytest

from onboard.design import sweep
from onboard.simulate import interrupt

KILL_AT = 3.0


class _SignalInside(casadi.Callback):
    """y = 2 x, and SIGTERM to this process when x == KILL_AT (inside the CasADi call)."""

    def __init__(self):
        casadi.Callback.__init__(self)
        self.construct("signal_inside", {})

    def get_n_in(self):
        return 1

    def get_n_out(self):
        return 1

    def eval(self, arg):
        if float(arg[0]) == KILL_AT:
            os.kill(os.getpid(), signal.SIGTERM)
        return [2.0 * arg[0]]


_FUNCTION = {}


def _casadi_point(x):
    """2 x + 1 through a CasADi Function whose callback signals at x == KILL_AT."""
    if "f" not in _FUNCTION:
        callback = _SignalInside()
        s = casadi.MX.sym("x")
        _FUNCTION["f"] = (casadi.Function("F", [s], [callback(s) + 1.0]), callback)
    return float(_FUNCTION["f"][0](x))


def test_signal_inside_a_casadi_call_stops_a_serial_sweep(tmp_path):
    """Old behaviour (the sweep's handler raised KeyboardInterrupt): point 3 failed with
    "RuntimeError: ... KeyboardInterrupt" and the sweep completed all 8 points."""
    out = tmp_path / "s.nc"
    x = np.arange(8.0)
    before = signal.getsignal(signal.SIGTERM)
    with pytest.raises(KeyboardInterrupt):
        sweep.run_sweep(_casadi_point, grid={"x": x}, scheduler="serial", output=out,
                        progress=False, checkpoint_seconds=0.0)
    data = sweep.read(out)
    assert data.attrs["status"] == "partial"
    # points before the signalled one are done with the closed form (exact: small integers);
    # the signalled point is not done (its run may have been cut short), nor any later one
    np.testing.assert_array_equal(data["done"].values, x < KILL_AT)
    np.testing.assert_array_equal(data["value"].values[x < KILL_AT], 2.0 * x[x < KILL_AT] + 1.0)
    assert np.all(np.isnan(data["value"].values[x >= KILL_AT]))
    assert (data["error"].values == "").all()
    assert signal.getsignal(signal.SIGTERM) == before      # the handler is restored

    resumed = sweep.run_sweep(_casadi_point, grid={"x": x[x != KILL_AT]}, scheduler="serial",
                              progress=False)
    np.testing.assert_array_equal(resumed["value"].values, 2.0 * x[x != KILL_AT] + 1.0)


def test_raising_and_shielded_regions():
    """In a ``raising`` region (a wait for workers) the signal raises and is recorded; a
    pending request raises on entry; in a ``shielded`` region (a write) even a second
    Ctrl-C is only recorded, and outside both the signal is only recorded."""
    with interrupt.stop_requests():
        with pytest.raises(KeyboardInterrupt), interrupt.raising():
            os.kill(os.getpid(), signal.SIGTERM)
        assert interrupt.requested_signal() == signal.SIGTERM
        with pytest.raises(KeyboardInterrupt), interrupt.raising():
            raise AssertionError("not reached: the pending request raises on entry")
        with interrupt.shielded():
            os.kill(os.getpid(), signal.SIGINT)      # a second Ctrl-C: recorded only
        assert interrupt.requested_signal() == signal.SIGTERM   # the first one is kept
    with interrupt.stop_requests():
        os.kill(os.getpid(), signal.SIGTERM)          # outside both: recorded only
        assert interrupt.requested()
        with pytest.raises(KeyboardInterrupt):
            interrupt.check()


def test_request_pending_in_an_enclosing_block_stops_a_sweep_before_its_first_point():
    """A tuning run's request that arrived between two generations (in scipy's code) stops
    the next generation's sweep before any point is evaluated."""
    calls = []
    with interrupt.stop_requests():
        os.kill(os.getpid(), signal.SIGTERM)
        with pytest.raises(KeyboardInterrupt):
            sweep.run_sweep(lambda x: calls.append(x) or x, grid={"x": [1.0, 2.0]},
                            scheduler="serial", progress=False)
        assert interrupt.requested()          # still pending for the enclosing loop
    assert calls == []
    with interrupt.stop_requests():           # no request: the same sweep runs both points
        sweep.run_sweep(lambda x: calls.append(x) or x, grid={"x": [1.0, 2.0]},
                        scheduler="serial", progress=False)
    assert calls == [1.0, 2.0]


SIGNAL_AT_CALL = 60     # of the constraint callback: a few IPOPT iterations in


def _nlp(iteration_callback=None):
    """Rosenbrock in 2 variables with an inequality through a Python callback (finite
    differences, 3 calls per Jacobian) that signals at its SIGNAL_AT_CALL-th evaluation,
    inside IPOPT's C++ loop."""

    class _Constraint(casadi.Callback):
        def __init__(self):
            casadi.Callback.__init__(self)
            self.calls = 0
            self.construct("constraint", {"enable_fd": True})

        def get_n_in(self):
            return 1

        def get_n_out(self):
            return 1

        def get_sparsity_in(self, i):
            return casadi.Sparsity.dense(2, 1)

        def get_sparsity_out(self, i):
            return casadi.Sparsity.dense(1, 1)

        def eval(self, arg):
            self.calls += 1
            if self.calls == SIGNAL_AT_CALL:
                os.kill(os.getpid(), signal.SIGTERM)
            x = np.asarray(arg[0]).ravel()
            return [casadi.DM([x[0] + x[1]])]

    constraint = _Constraint()
    z = casadi.MX.sym("z", 2)
    options = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
               "ipopt.hessian_approximation": "limited-memory", "ipopt.max_iter": 200}
    if iteration_callback is not None:
        # nlpsol keeps no Python reference to it: the caller holds it (a collected Callback
        # fails in IPOPT's intermediate callback, which IPOPT also ends as User_Requested_Stop)
        options["iteration_callback"] = iteration_callback
    solver = casadi.nlpsol("rosenbrock", "ipopt", {
        "x": z, "f": (1 - z[0]) ** 2 + 100 * (z[1] - z[0] ** 2) ** 2, "g": constraint(z)},
        options)
    return solver, constraint


def test_ipopt_stops_at_the_first_iteration_after_a_recorded_signal():
    """With the tuning run's iteration callback, a signal inside an IPOPT callback ends the
    solve as User_Requested_Stop at the first iteration callback after the signal (the
    callback's answers are 0 until the signal, then one 1), with the request still pending
    and no exception, long before the unsignalled solve ends. Old behaviour (the handler
    raised KeyboardInterrupt): CasADi reported NonIpopt_Exception_Thrown."""
    from onboard.design.optimise.tune import StopWhenRequested

    class Recording(StopWhenRequested):
        def __init__(self, n):
            self.answers = []
            super().__init__(n)

        def eval(self, arg):
            answer = super().eval(arg)
            self.answers.append((answer[0], constraint_calls()))
            return answer

    stop = Recording(2)
    with interrupt.stop_requests():
        solver, constraint = _nlp(stop)

        def constraint_calls():
            return constraint.calls
        solver(x0=[-1.2, 1.0], lbg=-10.0, ubg=10.0)
        assert interrupt.requested()
        stats = solver.stats()
    assert stats["return_status"] == "User_Requested_Stop"
    flags = [flag for flag, _ in stop.answers]
    assert flags == [0] * (len(flags) - 1) + [1] and len(flags) >= 2
    # every answer before the last came before the signal, the last one after it
    assert all(calls < SIGNAL_AT_CALL for _, calls in stop.answers[:-1])
    assert stop.answers[-1][1] >= SIGNAL_AT_CALL
    # the same problem without a signal (outside a stop_requests block SIGTERM would kill, so
    # the counter is moved past the signalling call): converges after more iterations
    free_solver, free_constraint = _nlp(None)
    free_constraint.calls = -10 ** 9
    free_solver(x0=[-1.2, 1.0], lbg=-10.0, ubg=10.0)
    free = free_solver.stats()
    assert free["return_status"] == "Solve_Succeeded"
    assert stats["iter_count"] < free["iter_count"]


def _rig_problem(tmp_path, tail: str):
    from tune_problems import objective, rig_problem, shock_case, variable

    path = tmp_path / "problem.toml"
    path.write_text(rig_problem(
        variable("controllers.augmented_pid.proportional_gain", "1900 A/m", "4000 A/m", "log"),
        variable("tdb_clearance_ratio", 0.2, 0.5),
        shock_case(),
        objective("peak_contact_load", "100 N", tdb="DE"),
        '[constraints]\nspeeds = ["9500 rpm", "9500 rpm"]\nspeed_points = 1\n' + tail))
    return path


def _partial_outputs(out):
    import csv
    import json

    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is True and summary["partial"] is True
    assert (out / "report.md").read_text().splitlines()[2].startswith("**PARTIAL")
    assert (out / "model_tuned.toml").exists()
    with (out / "iterations.csv").open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    return summary, rows


@pytest.mark.long
def test_signal_inside_a_casadi_call_of_the_global_search_ends_the_tune_partial(tmp_path,
                                                                                monkeypatch):
    """``onboard tune --scheduler serial``: SIGTERM from inside a CasADi call of the second
    point of the first generation. The run exits 130 with the log, the best design so far
    (the baseline: no generation finished) and the PARTIAL report. Old behaviour: the point
    was logged as failed (merit 1e12) and the run went on to exit 0. About 3 s."""
    from onboard.design.optimise import global_search
    from onboard.cli import main

    real = global_search.evaluate_point
    calls = []

    def signalling_point(problem_file, **unit):
        calls.append(unit)
        if len(calls) == 2:
            _casadi_point(KILL_AT)          # SIGTERM inside a casadi.Function call
        return real(problem_file, **unit)

    monkeypatch.setattr(global_search, "evaluate_point", signalling_point)
    problem = _rig_problem(tmp_path, "[global_search]\nseed = 7\npopulation = 3\n"
                                     "generations = 0\n")
    out = tmp_path / "out"
    before = signal.getsignal(signal.SIGTERM)
    code = main(["tune", str(problem), "--out", str(out), "--scheduler", "serial",
                 "--no-gradient", "--no-figures"])
    assert code == 130
    assert signal.getsignal(signal.SIGTERM) == before
    assert len(calls) == 2                  # stopped after the signalled point
    summary, rows = _partial_outputs(out)
    assert [r["solver"] for r in rows] == ["baseline"]
    assert summary["tuned"]["solver"] == "baseline" and summary["evaluations"] == 1


@pytest.mark.slow
def test_signal_inside_ipopt_ends_the_tune_partial(tmp_path, monkeypatch):
    """``onboard tune --no-global``: SIGTERM inside IPOPT's first intermediate callback ends
    the gradient solve at that iteration (User_Requested_Stop), and the run exits 130 with
    the log, the best design so far (the baseline) and the PARTIAL report. About 25 s."""
    from onboard.design.optimise import tune as tune_module
    from onboard.cli import main

    answers = []

    class Signalling(tune_module.StopWhenRequested):
        def eval(self, arg):
            if not answers:
                os.kill(os.getpid(), signal.SIGTERM)
            answer = super().eval(arg)
            answers.append(answer[0])
            return answer

    monkeypatch.setattr(tune_module, "StopWhenRequested", Signalling)
    problem = _rig_problem(tmp_path, "[gradient]\nsharpness = 200.0\niterations = 3\n")
    out = tmp_path / "out"
    code = main(["tune", str(problem), "--out", str(out), "--no-global", "--no-figures"])
    assert code == 130
    assert answers == [1]                   # IPOPT stopped at the first callback
    summary, rows = _partial_outputs(out)
    assert [r["solver"] for r in rows] == ["baseline"]
    assert "gradient" not in summary["solvers"]
