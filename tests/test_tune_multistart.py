"""Feasible-first multi-start search on analytic problems (design.optimise.feasible_search,
multistart, convergence), and the multi-start ``onboard tune`` end to end.

Oracle: min f = (x - 0.8)^2 + (y - 0.7)^2 subject to g = x + y - 1 <= 0 on [0, 1]^2. The
unconstrained minimum (0.8, 0.7) violates g, so g is active; KKT: 2 (x - 0.8) = 2 (y - 0.7)
= -mu, x + y = 1 -> (x, y) = (0.55, 0.45), mu = 0.5 > 0, f* = 2 * 0.25^2 = 0.125.
Tolerance 2e-3 on z and 1e-3 on f (0.8 %): differential evolution with the stall criterion
below ends within 2e-6 of z* here (measured, seeds 1-3); the unconstrained minimum (f = 0)
or a penalty-shifted one would miss by far more.
"""

from __future__ import annotations

import csv
import json
import math
from types import SimpleNamespace

import numpy as np
import pytest

from onboard.design.optimise import convergence
from onboard.design.optimise.feasible_search import search
from onboard.design.optimise.multistart import run_starts

Z_STAR = np.array([0.55, 0.45])
F_STAR = 0.125
SETTINGS = SimpleNamespace(population=15, generations=200, tolerance=0.0,
                           stall_generations=20, stall_tolerance=1e-9, agreement=0.01,
                           active_tolerance=1e-3)


class Quadratic:
    """The oracle problem; the constraint is the cheap screen (``expensive=False``) or known
    only after evaluate (``expensive=True``). Every evaluate call is recorded."""

    dimension = 2

    def __init__(self, expensive: bool = False):
        self.expensive = expensive
        self.screen_names = () if expensive else ("sum",)
        self.expensive_names = ("sum",) if expensive else ()
        self.evaluated = []

    @staticmethod
    def g(z):
        return float(z[0] + z[1] - 1.0)

    def screen(self, z):
        return {} if self.expensive else {"sum": self.g(z)}

    def evaluate(self, z):
        self.evaluated.append(np.array(z))
        f = float((z[0] - 0.8) ** 2 + (z[1] - 0.7) ** 2)
        return (f, {"sum": self.g(z)}) if self.expensive else (f, {})


@pytest.mark.parametrize("expensive, initial_screen", [(False, 0), (True, 0), (False, 5)])
def test_three_seeds_find_the_kkt_optimum_and_agree(expensive, initial_screen):
    """The constraint as the screen or known only after evaluate; initial population from
    scipy's Latin hypercube or from 5 x members screened candidates."""
    functions = Quadratic(expensive)
    settings = SimpleNamespace(**{**SETTINGS.__dict__, "initial_screen": initial_screen})
    outcomes, summary, best = run_starts(functions, [1, 2, 3], settings)
    for outcome in outcomes:
        assert outcome.feasible
        assert np.max(np.abs(outcome.best.z - Z_STAR)) < 2e-3
        assert abs(outcome.best.objective - F_STAR) < 1e-3
        assert outcome.stop == "stall" and outcome.generations < SETTINGS.generations
    assert summary["verdict"] == convergence.ESTABLISHED and summary["missing"] == []
    assert summary["spread"] <= SETTINGS.agreement
    assert all(s["active"] == ["sum"] for s in summary["starts"])      # g active at z*
    assert np.max(np.abs(best.z - Z_STAR)) < 2e-3


def test_screened_points_are_never_evaluated():
    """A spy on evaluate: it is called only on points that pass the screen, once per
    computed evaluation, and the search screened a substantial number out."""
    functions = Quadratic()
    outcome = search(functions, seed=4, settings=SETTINGS)
    assert outcome.screened > 100
    assert all(Quadratic.g(z) <= 0 for z in functions.evaluated)
    assert len(functions.evaluated) == outcome.computed
    assert outcome.evaluated + outcome.screened == outcome.trials
    assert outcome.evaluated_feasible == outcome.evaluated      # only the screen constrains


def test_screened_initial_population_is_feasible():
    """initial_screen = 5: 5 x 30 candidates screened, the 30 members all satisfy
    x + y <= 1 (half the square is feasible, so 75 of 150 candidates are, on average),
    so every evaluation of the initial population is of a feasible design."""
    functions = Quadratic()
    settings = SimpleNamespace(**{**SETTINGS.__dict__, "initial_screen": 5, "generations": 0})
    outcome = search(functions, seed=5, settings=settings)
    assert outcome.initial_screened == 150
    assert outcome.trials == 30 and outcome.screened == 0 and outcome.evaluated_feasible == 30


def test_same_seed_same_search():
    first = search(Quadratic(), seed=9, settings=SETTINGS)
    second = search(Quadratic(), seed=9, settings=SETTINGS)
    assert first.history == second.history and list(first.best.z) == list(second.best.z)


def test_stall_rule_by_hand():
    inf = math.inf
    assert not convergence.stalled([inf, inf, inf, inf], 2, 1e-3)      # nothing feasible
    assert not convergence.stalled([2.0, 1.0], 2, 1e-3)                 # too few generations
    assert convergence.stalled([2.0, 1.0, 1.0, 1.0], 2, 1e-3)           # no gain in 2
    assert not convergence.stalled([2.0, 1.0, 1.0, 0.99], 2, 1e-3)      # 1 % gain
    assert convergence.stalled([2.0, 1.0, 1.0, 0.9995], 2, 1e-3)        # 0.05 % < 0.1 %
    assert not convergence.stalled([2.0, 1.0, 1.0, 1.0], 0, 1e-3)       # switched off


def _start(seed, objective, feasible=True, stop="stall"):
    return {"seed": seed, "objective": objective, "feasible": feasible, "stop": stop,
            "constraints": {"a": -0.5, "b": 0.004, "c": -0.02}, "generations": 5,
            "trials": 10, "screened": 4, "evaluated": 6, "evaluated_feasible": 5}


def test_verdict_by_hand():
    agree = convergence.summarise([_start(1, 1.0), _start(2, 1.05)], 0.1, 0.01)
    assert agree["verdict"] == convergence.ESTABLISHED
    assert agree["spread"] == pytest.approx(0.05)
    assert agree["starts"][0]["active"] == ["b"]
    assert agree["feasible_share"] == pytest.approx(10 / 12)
    apart = convergence.summarise([_start(1, 1.0), _start(2, 1.2)], 0.1, 0.01)
    assert apart["verdict"] == convergence.BEST_FOUND and "spread" in apart["missing"][0]
    infeasible = convergence.summarise([_start(1, 1.0), _start(2, 1.0, feasible=False)],
                                       0.1, 0.01)
    assert infeasible["verdict"] == convergence.BEST_FOUND
    assert "seed 2" in infeasible["missing"][0]
    single = convergence.summarise([_start(1, 1.0)], 0.1, 0.01)
    assert single["verdict"] == convergence.BEST_FOUND
    limited = convergence.summarise([_start(1, 1.0), _start(2, 1.0, stop="generations")],
                                    0.1, 0.01)
    assert limited["verdict"] == convergence.ESTABLISHED and "seed 2" in limited["notes"][0]
    # the damping constraint zeta_min - zeta = 0.004 with zeta_min 1e-3 is 4 zeta_min away
    assert convergence.active_constraints({"b": 0.004}, 0.01, {"b": 1e-3}) == []


def test_multi_start_tune_end_to_end(tmp_path):
    """``onboard tune --seeds 7,8`` on the two-variable rig problem (serial, one generation):
    one search per seed in the log, the convergence section in the report, the evidence in
    summary.json; designs that violate a linear constraint are logged screened, without a
    transient."""
    from onboard.cli import main
    from tune_problems import two_variable_shock_problem

    problem = tmp_path / "problem.toml"
    problem.write_text(two_variable_shock_problem(generations=1))
    out = tmp_path / "out"
    code = main(["tune", str(problem), "--out", str(out), "--scheduler", "serial",
                 "--seeds", "7,8", "--no-gradient", "--no-figures", "--no-progress"])
    assert code == 0
    with (out / "iterations.csv").open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    global_rows = [r for r in rows if r["solver"] == "global"]
    assert {(r["start"], r["seed"]) for r in global_rows} == {("1", "7"), ("2", "8")}
    assert len(global_rows) == 2 * 2 * 3 * 2           # starts x generations x popsize x n
    linear = ("g.stability", "g.min_damping_ratio", "g.sensitivity_peak")
    for r in global_rows:
        violated = any(float(r[k]) > 0 for k in linear)
        assert r["screened"] == str(int(violated))
        if violated:
            assert r["objective"] == "nan" and r["g.amb_load_capacity.shock"] == ""
    summary = json.loads((out / "summary.json").read_text())
    search_summary = summary["global_search"]
    assert search_summary["seeds"] == [7, 8]
    assert search_summary["screened"] == sum(r["screened"] == "1" for r in global_rows)
    assert search_summary["transient_evaluations"] == sum(r["screened"] == "0"
                                                          for r in global_rows)
    assert search_summary["verdict"] in (convergence.ESTABLISHED, convergence.BEST_FOUND)
    report = (out / "report.md").read_text()
    assert "## Global search: convergence" in report
    assert f"**{search_summary['verdict']}**" in report


class NarrowDisc(Quadratic):
    """A feasible region of radius 0.05 around (0.3, 0.6) (0.8 % of the square), the
    objective's minimum on its rim towards (0.8, 0.7): with a plain Latin-hypercube start
    only a member or two is feasible, as on the rig (docs/optimisation.md)."""

    @staticmethod
    def g(z):
        return float((z[0] - 0.3) ** 2 + (z[1] - 0.6) ** 2 - 0.05 ** 2)


def test_stall_clock_waits_for_a_mostly_feasible_population():
    """While fewer than half of the members are feasible, an unchanged best feasible
    objective is not a stall: the search goes on moving the population into the narrow
    region. Oracle: the KKT point on the rim, z* = c + r (d / |d|), d = (0.5, 0.1)."""
    settings = SimpleNamespace(**{**SETTINGS.__dict__, "stall_generations": 3,
                                  "stall_tolerance": 1e-3, "population": 10})
    d = np.array([0.5, 0.1])
    z_star = np.array([0.3, 0.6]) + 0.05 * d / np.linalg.norm(d)
    outcome = search(NarrowDisc(), seed=4, settings=settings)
    assert outcome.feasible
    assert np.linalg.norm(np.asarray(outcome.best.z) - z_star) < 0.02


def test_stall_clock_starts_at_a_half_feasible_population():
    flat = [1.0] * 6
    assert convergence.stalled(flat, 3, 1e-3)          # the plain criterion would stop here
    assert not convergence.stalled_when_feasible(flat, [0.1] * 6, 3, 1e-3)
    assert not convergence.stalled_when_feasible(flat, [0.1, 0.1, 0.1, 0.6, 0.6, 0.6], 3, 1e-3)
    assert convergence.stalled_when_feasible(flat, [0.1, 0.1, 0.6, 0.6, 0.6, 0.6], 3, 1e-3)


def test_polish_reaches_the_kkt_point_from_a_stopped_search():
    """Differential evolution stopped early (2 generations) leaves the quadratic's best away
    from z* = (0.55, 0.45); the Nelder-Mead polish (extreme barrier on g <= 0) ends on the
    active constraint within 5e-3 of z* and never returns an infeasible design."""
    from onboard.design.optimise.polish import polish
    from onboard.design.optimise.feasible_search import assess
    functions = Quadratic()
    start = assess(functions, np.array([0.3, 0.3]))
    best, count = polish(functions, start, evaluations=300, step=0.1)
    assert 0 < count <= 300
    assert functions.g(best.z) <= 0
    assert np.linalg.norm(np.asarray(best.z) - Z_STAR) < 5e-3
    assert best.objective == pytest.approx(F_STAR, abs=2e-3)
    settings = SimpleNamespace(**{**SETTINGS.__dict__, "generations": 2, "polish_evaluations": 200})
    outcome = search(Quadratic(), seed=1, settings=settings)
    assert outcome.polished > 0 and outcome.feasible
    assert np.linalg.norm(np.asarray(outcome.best.z) - Z_STAR) < 5e-3
