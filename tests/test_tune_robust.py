"""Robust objectives: perturbations with a known effect on the academic rig (a zero clearance
tolerance is the nominal run exactly, a one-value friction set is that value's run), the
statistic by hand, the perturbation sets, and bad input."""

import math

import numpy as np
import pytest
from tune_problems import RIG_SHOCK, objective, rig_problem, variable

from onboard.errors import InputError
from onboard.design.optimise.evaluate import Evaluator
from onboard.design.optimise.problem import load_problem
from onboard.design.optimise.robust import Perturbation, Robust, members, statistic

#: the first 3.1 G shock at 9500 rpm, DE contact inside the window; started 0.2 s before it
CASE = (f'[[load_cases]]\nname = "shock"\nscenario = "{RIG_SHOCK}"\nend = "1.03 s"\n'
        'window = ["0.995 s", "1.03 s"]\nsettle = "0.2 s"\n')
BASE = rig_problem(
    variable("controllers.augmented_pid.proportional_gain", "1500 A/m", "2700 A/m", "log"),
    CASE, objective("peak_contact_load", "100 N", tdb="DE"),
    objective("contact_impulse", "1 N s", tdb="DE"),
    '[constraints]\nspeeds = ["9500 rpm", "9500 rpm"]\nspeed_points = 1\n'
    'current_saturation = "report"\n')


def _evaluator(tmp_path, robust: str = "", linear: bool = False) -> Evaluator:
    path = tmp_path / "problem.toml"
    path.write_text(BASE + robust)
    return Evaluator(load_problem(path), linear=linear)


def test_zero_clearance_tolerance_is_the_nominal_run(tmp_path):
    """tdb_clearance_tolerance = 0 leaves every p value as it is: the same run, the same
    numbers exactly; +10 % multiplies the design's clearance of every TDB by 1.1 (108 and
    98 um of the file -> 118.8 and 107.8 um), .DE that TDB only."""
    ev = _evaluator(tmp_path, linear=True)
    values = ev.baseline
    nominal = ev.evaluate(values)
    perturbed = ev.evaluate(values, perturbation={"tdb_clearance_tolerance": 0.0})
    assert nominal["objectives"]["peak_contact_load.shock.DE"] > 10.0
    assert perturbed["objectives"] == nominal["objectives"]
    assert perturbed["constraints"] == nominal["constraints"]
    over = ev.overrides(values, {"tdb_clearance_tolerance": 0.1})
    assert over["tdb.DE.clearance"] == pytest.approx(118.8e-6, rel=1e-12)
    assert over["tdb.NDE.clearance"] == pytest.approx(107.8e-6, rel=1e-12)
    over = ev.overrides({"tdb_clearance_ratio.DE": 0.3}, {"tdb_clearance_tolerance.DE": -0.1})
    assert over == pytest.approx({"tdb.DE.clearance": 0.9 * 0.3 * 0.432e-3}, rel=1e-12)


ONE_FRICTION = '''
[robust]
include_nominal = false
[[robust.perturbations]]
name = "tdb.DE.friction_dry"
values = [0.25]
'''


def test_one_value_friction_set_is_that_values_run(tmp_path):
    """A set of one member {friction_dry 0.25}, nominal excluded: the robust objective is
    the peak of a direct run of the prepared simulation with that friction, from the same
    settled start, taken here by hand over the window; the nominal (0.3) is beside it."""
    ev = _evaluator(tmp_path, ONE_FRICTION)
    values = ev.baseline
    result = ev.evaluate(values)
    case = ev.cases["shock"]
    params = dict(ev.case_parameters("shock", values), **{"tdb.DE.friction_dry": 0.25})
    run = case.simulation.run(params, x0=ev.start_state("shock", values, parameters=params),
                              t=case.times, progress=False)
    t = run.t
    inside = (t >= 0.995 - 1e-12) & (t <= 1.03 + 1e-12)
    de = run.dataset["contact_force_normal"].sel(tdb="DE").values[inside]
    assert result["objectives"]["peak_contact_load.shock.DE"] == pytest.approx(float(de.max()), rel=1e-12)
    assert result["robust"]["members"][0]["perturbation"] == {"tdb.DE.friction_dry": 0.25}
    nominal = ev.evaluate(values, robust=False)
    assert result["nominal"]["objectives"] == nominal["objectives"]
    assert result["robust"]["statistic"] == "worst"


WORST = '''
[robust]
statistic = "worst"
[[robust.perturbations]]
name = "tdb_clearance_tolerance"
values = [-0.2, 0.2]
'''


def test_worst_case_is_the_largest_member(tmp_path):
    """Worst over {nominal, clearance -20 %, +20 %}: each objective term and each
    constraint is the maximum of the three evaluations (computed here one by one)."""
    ev = _evaluator(tmp_path, WORST)
    values = ev.baseline
    result = ev.evaluate(values)
    runs = [ev.evaluate(values, robust=False)] + [
        ev.evaluate(values, perturbation={"tdb_clearance_tolerance": x}) for x in (-0.2, 0.2)]
    for key in runs[0]["objectives"]:
        assert result["objectives"][key] == max(r["objectives"][key] for r in runs)
    for key in runs[0]["constraints"]:
        assert result["constraints"][key] == max(r["constraints"][key] for r in runs)
    assert result["objective"] == max(r["objective"] for r in runs)
    loads = [r["objectives"]["peak_contact_load.shock.DE"] for r in runs]
    assert len(set(loads)) == 3       # the tolerance changes the contact


def test_statistic_and_sets_by_hand():
    """worst = max; quantile (method "higher") = the smallest member value with at least
    a fraction q of the members at or below it; a diverged member (inf) stays inf."""
    worst = Robust((), statistic="worst")
    q = Robust((), statistic="quantile", quantile=0.5)
    assert statistic([1.0, 5.0, 3.0], worst) == 5.0
    assert statistic([1.0, 5.0, 3.0, 2.0], q) == 3.0
    assert statistic([1.0, math.inf, 3.0], Robust((), statistic="quantile", quantile=0.9)) == math.inf
    a = Perturbation("a", (0.0, 1.0), 0.0, 1.0)
    b = Perturbation("b", (0.2, 0.25, 0.3))
    grid = members(Robust((a, b)))
    assert len(grid) == 6 and grid[0] == {"a": 0.0, "b": 0.2} and grid[-1] == {"a": 1.0, "b": 0.3}
    sample = members(Robust((a, b), sampling="sample", samples=50, seed=3))
    assert sample == members(Robust((a, b), sampling="sample", samples=50, seed=3))
    assert all(0.0 <= m["a"] <= 1.0 and m["b"] in (0.2, 0.25, 0.3) for m in sample)
    assert len({m["a"] for m in sample}) == 50


def test_grid_from_bounds_and_points(tmp_path):
    """lower / upper / points: equally spaced values (0, 1, 2 ms)."""
    path = tmp_path / "problem.toml"
    path.write_text(BASE + '[robust]\n[[robust.perturbations]]\nname = "ambs.DE.bias_current"\n'
                    'lower = "0.9 A"\nupper = "1.1 A"\npoints = 3\n')
    robust = load_problem(path).robust
    assert robust.perturbations[0].values == pytest.approx((0.9, 1.0, 1.1))


@pytest.mark.parametrize("table,field", [
    ('[robust]\n[[robust.perturbations]]\nname = "tdb.MID.friction_dry"\nvalues = [0.2]\n',
     "robust.perturbations.0.name"),
    ('[robust]\n[[robust.perturbations]]\nname = "tdb_clearance_tolerance.MID"\nvalues = [0.1]\n',
     "robust.perturbations.0.name"),
])
def test_unknown_perturbation_is_one_line(tmp_path, table, field):
    with pytest.raises(InputError) as info:
        _evaluator(tmp_path, table)
    assert info.value.field == field and "\n" not in str(info.value)


@pytest.mark.parametrize("table,field", [
    ('[robust]\nstatistic = "median"\n[[robust.perturbations]]\nname = "x"\nvalues = [1]\n',
     "robust.statistic"),
    ('[robust]\n[[robust.perturbations]]\nname = "x"\n', "robust.perturbations.0.values"),
    ('[robust]\nstatistic = "worst"\n', "robust.perturbations"),
    ('[robust]\nquantile = 1.5\n[[robust.perturbations]]\nname = "x"\nvalues = [1]\n',
     "robust.quantile"),
    ('[robust]\n[[robust.perturbations]]\nname = "x"\nlower = 2\nupper = 1\n',
     "robust.perturbations.0.upper"),
])
def test_bad_robust_table_is_one_line(tmp_path, table, field):
    path = tmp_path / "problem.toml"
    path.write_text(BASE + table)
    with pytest.raises(InputError) as info:
        load_problem(path)
    assert info.value.field == field and "\n" not in str(info.value)


def test_python_perturbation_is_checked(tmp_path):
    ev = _evaluator(tmp_path)
    with pytest.raises(InputError) as info:
        ev.evaluate(ev.baseline, perturbation={"tdb.DE.friction": 0.2})
    assert info.value.field == "perturbation.tdb.DE.friction"
    assert np.isfinite(ev.evaluate(ev.baseline, perturbation={"unbalances.disc.phase": 1.0})["objective"])


def test_processes_executor_gives_the_serial_numbers(tmp_path):
    """The robust set on two forked worker processes (design.sweep.run_sweep) gives the
    serial evaluation's numbers exactly (same library, same p values, same start)."""
    table = WORST.replace('statistic = "worst"', 'statistic = "worst"\nexecutor = "processes"')
    serial = _evaluator(tmp_path, WORST)
    values = serial.baseline
    expected = serial.evaluate(values)
    path = tmp_path / "forked.toml"
    path.write_text(BASE + table)
    forked = Evaluator(load_problem(path), linear=False)
    result = forked.evaluate(values)
    assert result["objectives"] == expected["objectives"]
    assert [m["objectives"] for m in result["robust"]["members"]] == \
        [m["objectives"] for m in expected["robust"]["members"]]


def test_two_problems_of_one_file_run_their_own_members_on_processes(tmp_path):
    """Two evaluators of one problem file (the second's robust set changed with
    dataclasses.replace, as examples/pid_redesign.py removes the sensor): on forked workers
    each evaluates its own members, the numbers of its serial evaluation exactly (the
    workers inherit the evaluator being evaluated, not the first one of that file)."""
    import dataclasses

    path = tmp_path / "problem.toml"
    path.write_text(BASE + WORST.replace('statistic = "worst"',
                                         'statistic = "worst"\nexecutor = "processes"'))
    first = Evaluator(load_problem(path), linear=False)
    robust = first.problem.robust
    narrow = dataclasses.replace(robust.perturbations[0], values=(-0.05, 0.05))
    second_problem = dataclasses.replace(first.problem, robust=dataclasses.replace(
        robust, perturbations=(narrow,)))
    second = Evaluator(second_problem, linear=False)
    serial = Evaluator(dataclasses.replace(second_problem, robust=dataclasses.replace(
        second_problem.robust, executor="serial")), linear=False)
    values = first.baseline
    wide = first.evaluate(values)
    got, expected = second.evaluate(values), serial.evaluate(values)
    assert [m["objectives"] for m in got["robust"]["members"]] == \
        [m["objectives"] for m in expected["robust"]["members"]]
    assert [m["objectives"] for m in got["robust"]["members"]] != \
        [m["objectives"] for m in wide["robust"]["members"]]
