"""Constraint screening on the academic rig (design.optimise.screen): a design that the
linear model shows unstable is rejected before any transient is run.

Oracle for "unstable": the eigenvalues of the closed-loop state matrix, computed here
directly (numpy.linalg.eigvals of Evaluator.linearisations' state matrix at 9500 rpm), not
through the screen: a proportional gain of 100 A/m (the baseline's is 1950 A/m) does not
overcome the AMB's negative stiffness, max Re(lambda) > 0. The spy replaces the
evaluator's ``transient`` and counts its calls: zero for the unstable design, one for the
baseline (so the spy can see a call)."""

from __future__ import annotations

import numpy as np
import pytest

from onboard.design.optimise.feasible_search import assess
from onboard.design.optimise.global_search import (baseline_values, evaluate_point,
                                                   evaluator_for)
from onboard.design.optimise.problem import load_problem
from onboard.design.optimise.screen import RigSearchFunctions, STABILITY, assess_design
from tune_problems import objective, rig_problem, shock_case, variable

GAIN = "controllers.augmented_pid.proportional_gain"


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    path = tmp_path_factory.mktemp("screen") / "problem.toml"
    path.write_text(rig_problem(
        variable(GAIN, "50 A/m", "4000 A/m", "log"),
        variable("tdb_clearance_ratio", 0.2, 0.5),
        shock_case(),
        objective("peak_contact_load", "100 N", tdb="DE"),
        '[constraints]\nspeeds = ["9500 rpm", "9500 rpm"]\nspeed_points = 1\n'
        'current_saturation = "report"\n'))
    problem = load_problem(path)
    evaluator = evaluator_for(str(problem.file))
    base = baseline_values(problem)
    base["tdb_clearance_ratio"] = min(max(base["tdb_clearance_ratio"], 0.2), 0.5)
    return problem, evaluator, base


class Spy:
    def __init__(self, real):
        self.real, self.calls = real, 0

    def __call__(self, values):
        self.calls += 1
        return self.real(values)


def _max_real_eigenvalue(evaluator, values) -> float:
    (linearisation,) = evaluator.linearisations(values)
    return float(np.max(np.linalg.eigvals(linearisation.state_matrix).real))


def test_unstable_design_is_screened_before_any_transient(rig, monkeypatch):
    problem, evaluator, base = rig
    unstable = dict(base, **{GAIN: 100.0})
    assert _max_real_eigenvalue(evaluator, unstable) > 0          # independent check
    assert _max_real_eigenvalue(evaluator, base) < 0
    spy = Spy(evaluator.transient)
    monkeypatch.setattr(evaluator, "transient", spy)

    row = assess_design(evaluator, unstable)
    assert row["screened"] == 1.0 and np.isnan(row["objective"])
    assert row[f"g.{STABILITY}"] == pytest.approx(_max_real_eigenvalue(evaluator, unstable))
    assert row[f"g.{STABILITY}"] > 0
    assert spy.calls == 0

    functions = RigSearchFunctions(problem, evaluator)
    z = np.array(problem.unit(unstable))
    assert assess(functions, z).screened and spy.calls == 0
    # the same through the sweep point function the search runs (serial: this process)
    (screened,) = functions.assess_many(np.array([z]))
    assert screened.screened and screened.screen[STABILITY] > 0 and spy.calls == 0
    point = evaluate_point(str(problem.file), screen=True,
                           **{f"z{k}": v for k, v in enumerate(z)})
    assert point["screened"] == 1.0 and spy.calls == 0

    # the stable baseline passes the screen and is simulated once
    passed = assess(functions, np.array(problem.unit(base)))
    assert not passed.screened and spy.calls == 1
    assert passed.objective == pytest.approx(passed.terms["peak_contact_load.shock.DE"] / 100.0)
