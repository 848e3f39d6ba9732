"""Multi-objective answers (design/optimise/pareto.py, clearance_tradeoff.py, issue 11 item 7).

Oracles:
- non-dominated filtering against a brute-force O(n^2) dominance check on random points
  (with ties and duplicates) and against a hand-made set whose front is known;
- NSGA-II (pymoo, ask/tell as pareto.nsga2 drives it) against the closed-form front of a
  constrained ZDT1 problem: f1 = x0, f2 = g (1 - sqrt(f1 / g)), g = 1 + 9 x1, front
  f2 = 1 - sqrt(f1) at x1 = 0, with the constraint x0 >= 0.2;
- the sensitivity peak recovered from an evaluation log against
  constraints.sensitivity_constraint (S = S_max (1 + g));
- on the rig: a design with a far too small proportional gain is rejected by the linear
  screen before any transient; the clearance trade-off's loads at ratio r equal
  Evaluator.evaluate with tdb.NAME.clearance = r g0 given directly (g0 read from the model
  file here), and the drop load grows with the clearance (free fall through c: impact
  energy m g c).
"""

import csv
import math

import numpy as np
import pytest

from onboard.design.optimise import constraints as cons
from onboard.design.optimise import pareto
from onboard.design.optimise.problem import load_problem
from tune_problems import RIG_MODEL, objective, rig_problem, shock_case, variable

RIG_DROP = RIG_MODEL.parent / "scenarios/drop_at_rest.toml"


def brute_force_front(points):
    """Row i is on the front iff no row j dominates it (<= everywhere, < somewhere);
    rows with a non-finite entry are off the front and dominate nothing."""
    p = np.asarray(points, dtype=float)
    finite = np.all(np.isfinite(p), axis=1)
    mask = np.zeros(len(p), dtype=bool)
    for i in range(len(p)):
        if not finite[i]:
            continue
        mask[i] = not any(finite[j] and np.all(p[j] <= p[i]) and np.any(p[j] < p[i])
                          for j in range(len(p)) if j != i)
    return mask


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("objectives", [2, 3])
def test_nondominated_equals_brute_force(seed, objectives):
    rng = np.random.default_rng(seed)
    points = rng.random((120, objectives))
    if seed % 2:                                  # ties and exact duplicates
        points = np.round(points * 6) / 6
        points[:10] = points[10:20]
    if seed == 4:
        points[5, 0] = np.nan
        points[7, 1] = np.inf
    assert np.array_equal(pareto.nondominated(points), brute_force_front(points))


def test_nondominated_hand_made_set():
    points = [[1, 5], [2, 3], [3, 3], [4, 1], [2, 4], [5, 5], [4, 1], [0.5, 6], [6, 0.5]]
    # [3, 3] is dominated by [2, 3], [2, 4] by [2, 3], [5, 5] by all; the two [4, 1] are
    # equal (both kept)
    expected = [True, True, False, True, False, False, True, True, True]
    assert pareto.nondominated(points).tolist() == expected
    assert pareto.nondominated(np.zeros((0, 2))).tolist() == []


def test_nsga2_finds_the_constrained_zdt1_front():
    def evaluate(X):
        f1 = X[:, 0]
        g = 1.0 + 9.0 * X[:, 1]
        f2 = g * (1.0 - np.sqrt(f1 / g))
        return np.column_stack([f1, f2]), (0.2 - X[:, 0])[:, None]

    X, F, G, generation = pareto.nsga2(evaluate, 2, 1, population=30, generations=40, seed=3)
    assert len(X) == 30 * 40 and generation.max() == 39
    feasible = G[:, 0] <= 0
    front = pareto.nondominated(np.where(feasible[:, None], F, np.nan))
    f1, f2 = F[front, 0], F[front, 1]
    assert np.all(f1 >= 0.2 - 1e-12)
    # distance to the closed-form front f2 = 1 - sqrt(f1): x1 -> 0 is reached to a few 1e-3
    # by 40 generations (SBX / polynomial mutation are continuous); 0.02 is a loose bound
    assert np.max(np.abs(f2 - (1.0 - np.sqrt(f1)))) < 0.02
    # spread over the feasible range f1 in [0.2, 1]
    assert f1.min() < 0.22 and f1.max() > 0.95 and front.sum() >= 15


def test_log_rows_recover_sensitivity_and_feasibility():
    problem = load_problem(RIG_MODEL.parents[1] / "optimisation" / "pid_feedforward_section.toml")
    s_max = problem.constraints.max_sensitivity
    labels = pareto.load_labels(problem, "shock")
    assert labels == ["peak_contact_load.shock.DE", "peak_contact_load.shock.NDE"]

    def row(s, damping_g, saturation_g, de=100.0, nde=120.0):
        return {"solver": "global", "x.a": "1.0", "objective.peak_contact_load.shock.DE": repr(de),
                "objective.peak_contact_load.shock.NDE": repr(nde),
                "g.sensitivity_peak": repr(cons.sensitivity_constraint([s], s_max)),
                "g.min_damping_ratio": repr(damping_g),
                "g.current_saturation.shock": repr(saturation_g)}

    rows = [row(2.5, -1e-4, 0.3),     # shock saturation is reported, not enforced: feasible
            row(3.5, -1e-4, -0.1),    # above the problem's 2.9 but below the cap 4: feasible
            row(2.7, 1e-4, -0.1),     # damping violated
            row(4.2, -1e-4, -0.1),    # above the cap
            {"solver": "global", "x.a": "1.0"}]          # no sensitivity column: left out
    table = pareto.log_table(rows, problem, labels, cap=4.0)
    assert len(table) == 4
    assert [t["sensitivity_peak"] for t in table] == pytest.approx([2.5, 3.5, 2.7, 4.2], rel=1e-12)
    assert [t["violation"] == 0.0 for t in table] == [True, True, False, False]
    assert table[0]["load"] == 120.0
    assert table[3]["violation"] == pytest.approx(4.2 / 4.0 - 1.0)


def _rig_problem_file(tmp_path):
    text = rig_problem(
        variable("controllers.augmented_pid.proportional_gain", "1350 A/m", "2700 A/m", "log"),
        variable("controllers.augmented_pid.derivative_gain", "1.05 A s/m", "2.63 A s/m", "log"),
        variable("tdb_clearance_ratio.DE", 0.2, 0.5),
        shock_case(),
        f'[[load_cases]]\nname = "drop"\nscenario = "{RIG_DROP}"\nend = "1.05 s"\n'
        'window = ["0.99 s", "1.05 s"]\n',
        objective("peak_contact_load", "100 N", tdb="DE"),
        objective("peak_contact_load", "100 N", tdb="NDE"),
        '[constraints]\nspeeds = ["9500 rpm", "9500 rpm"]\nspeed_points = 1\n'
        'max_sensitivity = 2.9\ncurrent_saturation = "report"\n')
    path = tmp_path / "problem.toml"
    path.write_text(text)
    return load_problem(path)


def test_front_on_the_rig_screens_and_writes(tmp_path):
    import xarray as xr
    from onboard.design.optimise.evaluate import Evaluator

    problem = pareto.load_problem_for(_rig_problem_file(tmp_path), ["shock"])
    evaluator = Evaluator(problem)
    pareto.register(evaluator)
    labels = pareto.load_labels(problem)
    names = sorted(evaluator.evaluate(pareto.committed_values(evaluator))["constraints"])
    # the committed design: the model file's parameters and the DE TDB's own ratio (as the
    # Evaluator computes it from the model file)
    committed = pareto.committed_values(evaluator)
    assert committed["tdb_clearance_ratio.DE"] == pytest.approx(evaluator.clearance_ratios()["DE"], rel=1e-12)
    assert committed["controllers.augmented_pid.proportional_gain"] == 1950.0
    weak = dict(committed)
    weak["controllers.augmented_pid.proportional_gain"] = 50.0   # below the negative stiffness
    row = pareto.evaluate_design(problem, labels, names, 4.0, **weak)
    assert row["transient"] == 0.0 and row["violation"] > 0 and math.isnan(row["load"])

    chosen = dict(pareto.committed_values(evaluator))
    chosen["controllers.augmented_pid.derivative_gain"] = 1.8
    out = pareto.pareto_front(evaluator, population=4, generations=2, seed=2, chosen=chosen,
                              scheduler="serial", out_dir=tmp_path / "front")
    assert out["chosen"]["source"] == "chosen"
    assert out["chosen"]["x.controllers.augmented_pid.derivative_gain"] == 1.8
    assert out["evaluations"] == 1 + 4 * 2
    front = out["front"]
    assert front and all(r["feasible"] for r in front)
    assert np.all(np.diff([r["sensitivity_peak"] for r in front]) >= 0)
    assert np.all(np.diff([r["load"] for r in front]) <= 0)   # a front: less |S|, more load
    with out["paths"]["csv"].open() as handle:
        written = list(csv.DictReader(handle))
    assert written[0]["source"] == "committed" and written[-1]["source"] == "chosen"
    data = xr.open_dataset(out["paths"]["netcdf"])
    assert data["load"].attrs["units"] == "N"
    assert data["x.controllers.augmented_pid.proportional_gain"].attrs["units"] == "A/m"
    assert int(data["on_front"].sum()) == len(front)
    data.close()
    assert out["paths"]["figure"].stat().st_size > 10_000
    again = pareto.read_front(out["paths"]["csv"])        # the written front read back
    assert [r["load"] for r in again["front"]] == [r["load"] for r in front]
    assert again["chosen"]["source"] == "chosen" and len(written) == len(out["rows"]) + 1


def test_clearance_tradeoff_equals_direct_clearances(tmp_path):
    from onboard.codegen.model.load import load_model
    from onboard.design.optimise.clearance_tradeoff import clearance_tradeoff
    from onboard.design.optimise.evaluate import Evaluator

    problem = _rig_problem_file(tmp_path)
    gain = "controllers.augmented_pid.proportional_gain"
    designs = {"committed": {gain: 1950.0}, "stiffer": {gain: 2500.0}}
    out = clearance_tradeoff(problem, designs, [0.15, 0.5], scheduler="serial",
                             out_dir=tmp_path / "trade")
    data = out["dataset"]
    drop = data["drop_peak_load"]
    assert drop.attrs["units"] == "N" and drop.dims == ("design", "clearance_ratio", "tdb")
    # the impact energy m g c grows with the clearance: the drop at rest is harder at 0.5
    assert float(drop.sel(design="committed", clearance_ratio=0.5, tdb="DE")) > \
        float(drop.sel(design="committed", clearance_ratio=0.15, tdb="DE"))
    # independent path: the clearances as p entries, r g0 with g0 from the model file
    model = load_model(RIG_MODEL)
    air_gap = {a.name: a.electromagnet.air_gap for a in model.ambs}
    assert set(air_gap.values()) == {air_gap[model.ambs[0].name]}   # one gap on the rig
    g0 = air_gap[model.ambs[0].name]
    direct = Evaluator(pareto.load_problem_for(problem, ["shock", "drop"]), linear=False)
    values = {gain: 2500.0, "tdb.DE.clearance": 0.5 * g0, "tdb.NDE.clearance": 0.5 * g0}
    result = direct.evaluate(values)["objectives"]
    for case in ("drop", "shock"):
        for tdb in ("DE", "NDE"):
            assert float(data[f"{case}_peak_load"].sel(design="stiffer", clearance_ratio=0.5, tdb=tdb)) \
                == pytest.approx(result[f"peak_contact_load.{case}.{tdb}"], rel=1e-9, abs=1e-9)
    # as committed: the model file's clearances
    result = direct.evaluate({gain: 1950.0})["objectives"]
    assert float(data["committed_drop_peak_load"].sel(design="committed", tdb="DE")) == \
        pytest.approx(result["peak_contact_load.drop.DE"], rel=1e-9, abs=1e-9)
    assert out["paths"]["figure"].stat().st_size > 10_000
    assert out["paths"]["csv"].read_text().count("\n") == 2 * 3 + 1
