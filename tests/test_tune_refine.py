"""The feasible refinement (design.optimise.refine) on analytic problems with known
constrained optima: Rosenbrock's function in the disk x^2 + y^2 <= 1.5 (optimum on the
circle, from a one-dimensional minimisation along it solved independently, and its KKT
multiplier), the per-iterate log, the endpoint verdict and the best-feasible fallback."""

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from onboard.design.optimise.refine import RefineFunctions, judge, refine

LOW, HIGH = -1.5, 1.5          # x, y = LOW + (HIGH - LOW) z
RADIUS2 = 1.5


class Rosenbrock:
    """min (1 - x)^2 + 100 (y - x^2)^2 s.t. x^2 + y^2 <= 1.5, in the unit cube of (x, y)."""

    variable_names = ("x", "y")

    def __init__(self):
        self.calls = 0

    @staticmethod
    def point(z):
        return LOW + (HIGH - LOW) * np.asarray(z, float)

    def objective(self, z):
        self.calls += 1
        x, y = self.point(z)
        f = (1 - x) ** 2 + 100 * (y - x * x) ** 2
        grad = np.array([-2 * (1 - x) - 400 * x * (y - x * x), 200 * (y - x * x)])
        return f, grad * (HIGH - LOW)

    def constraints(self, z):
        x, y = self.point(z)
        return {"disk": x * x + y * y - RADIUS2}, {"disk": np.array([2 * x, 2 * y]) * (HIGH - LOW)}


def circle_optimum():
    """Independent solution: on the active circle x = r cos t, y = r sin t minimise f(t)
    (a bracket from a 3600-point scan, then Brent to 1e-12); the unconstrained minimum
    (1, 1) lies outside (x^2 + y^2 = 2 > 1.5), so the constraint is active. The multiplier
    from grad f + lambda grad g = 0: lambda = -(grad f . grad g) / |grad g|^2."""
    r = math.sqrt(RADIUS2)

    def f(t):
        x, y = r * math.cos(t), r * math.sin(t)
        return (1 - x) ** 2 + 100 * (y - x * x) ** 2

    grid = np.linspace(0, 2 * math.pi, 3600, endpoint=False)
    t0 = grid[int(np.argmin([f(t) for t in grid]))]
    t = minimize_scalar(f, bracket=(t0 - 0.01, t0, t0 + 0.01), tol=1e-12).x
    x, y = r * math.cos(t), r * math.sin(t)
    grad_f = np.array([-2 * (1 - x) - 400 * x * (y - x * x), 200 * (y - x * x)])
    grad_g = np.array([2 * x, 2 * y])
    return np.array([x, y]), float(-(grad_f @ grad_g) / (grad_g @ grad_g))


def test_rosenbrock_in_a_disk_is_found_with_the_constraint_active():
    """From the feasible start (0, 0): the optimum within 1e-6 in (x, y) (IPOPT tol 1e-8;
    the KKT point is regular, so the error in x is of the order of the optimality error),
    the constraint active (-1e-6 margin of the NLP: -1.1e-6 < g <= 0), its multiplier positive and equal to the KKT one
    within 1e-5 relative; the endpoint feasible up to IPOPT's constraint tolerance."""
    problem = Rosenbrock()
    assert isinstance(problem, RefineFunctions)
    optimum, multiplier = circle_optimum()
    rows = []
    result = refine(problem, [0.5, 0.5], iterations=200, tol=1e-10, log_row=rows.append)
    assert result.status == "Solve_Succeeded" and result.termination.startswith("converged")
    x = problem.point(result.endpoint["z"])
    assert x == pytest.approx(optimum, abs=2e-6)   # the 1e-6 margin moves it by ~4e-7
    assert -1.1e-6 < result.endpoint["constraints"]["disk"] <= 0 and result.feasible
    assert result.multipliers["disk"] > 0
    assert result.multipliers["disk"] == pytest.approx(multiplier, rel=1e-5)
    # every iterate logged, as it came, with the fields of the record
    assert rows == result.iterates and len(rows) == result.iterations + 1
    assert rows[0]["z"] == pytest.approx([0.5, 0.5], abs=1e-6) and rows[0]["feasible"]
    for row in rows:
        for key in ("iteration", "variables", "objective", "objective_surrogate", "constraints",
                    "step_norm", "primal_infeasibility", "dual_infeasibility", "ipopt_inf_pr",
                    "ipopt_inf_du", "feasible", "violated"):
            assert key in row
    assert rows[-1]["dual_infeasibility"] < 1e-6
    # the step norms are the distances between logged iterates
    assert rows[3]["step_norm"] == pytest.approx(np.linalg.norm(rows[3]["z"] - rows[2]["z"]))


def test_an_infeasible_endpoint_is_reported_and_the_best_feasible_iterate_returned():
    """With IPOPT's own filter bound (max_violation None: theta_max_fact 1e4) the iterates
    leave the disk on the way (an infeasible-path method): for each
    iteration limit 1 ... 16 the endpoint is judged on g, the violated constraint is named
    with its value, the termination says the limit was reached, and the result is the best
    feasible iterate (lowest objective among the feasible ones) whenever the endpoint is
    infeasible. At least one limit ends infeasible (measured: 13, with g = 0.103)."""
    infeasible_ends = 0
    for limit in range(1, 17):
        result = refine(Rosenbrock(), [0.5, 0.5], iterations=limit, max_violation=None)
        end = result.endpoint
        assert result.feasible == (end["constraints"]["disk"] <= 0)
        if result.status == "Maximum_Iterations_Exceeded":
            assert "iteration limit" in result.termination
        if not result.feasible:
            infeasible_ends += 1
            assert result.violated == {"disk": end["constraints"]["disk"]} and end["constraints"]["disk"] > 0
            feasible = [r for r in result.iterates if r["feasible"]]
            best = min(feasible, key=lambda r: r["objective"])
            assert result.best_feasible is best
            assert np.array_equal(result.z, best["z"]) and result.returned.startswith("best feasible")
            assert result.values["constraints"]["disk"] <= 0
    assert infeasible_ends >= 1


@pytest.mark.parametrize("start", [(0.5, 0.5), (0.8, 0.5), (0.5, 0.8), (0.7, 0.7)])
def test_the_filter_bound_keeps_the_iterates_feasible(start):
    """With the default max_violation = 1e-4 no trial point violating g by more than 1e-4
    is accepted (IPOPT's filter, theta <= theta_max), so every iterate has g <= 1e-4;
    measured on these four starts over the whole run (tol 1e-10): one iterate of 38 - 80
    outside the disk, at g = 1.2e-5 (start (0.5, 0.8)), all others strictly inside (with
    IPOPT's default bound the first 16 iterates reached g = 0.103, 0.26, 0.052, 0.019); the
    endpoint is the optimum of the first test, feasible."""
    problem = Rosenbrock()
    result = refine(problem, list(start), iterations=300, tol=1e-10)
    assert all(row["constraints"]["disk"] <= 1e-4 for row in result.iterates)
    assert sum(not row["feasible"] for row in result.iterates) <= 1
    assert result.feasible and result.returned == "endpoint"
    assert problem.point(result.z) == pytest.approx(circle_optimum()[0], abs=2e-6)


def test_true_values_decide_feasibility_and_a_stop_request_ends_the_run():
    """With ``true_values`` (here a constraint 1e-3 stricter than the surrogate one) the
    verdict uses the true g; a callback returning True at its third call (iteration 2)
    stops IPOPT there (User_Requested_Stop, stated in the termination) before that iterate
    is evaluated: two iterates logged, the third point is the endpoint."""

    class Stricter(Rosenbrock):
        def true_values(self, z):
            x, y = self.point(z)
            f, _ = self.objective(z)
            return f, {"disk": x * x + y * y - RADIUS2 + 1e-3}

    result = refine(Stricter(), [0.5, 0.5], iterations=200, tol=1e-10)
    assert result.endpoint["constraints"]["disk"] == pytest.approx(1e-3 - 1e-6, abs=1e-7)   # margin
    assert not result.feasible and result.violated["disk"] > 0
    seen = []

    def stop_at_the_third(current):
        seen.append(current["x"].copy())
        return len(seen) >= 3

    stopped = refine(Rosenbrock(), [0.5, 0.5], iterations=200, iteration_callback=stop_at_the_third)
    assert stopped.status == "User_Requested_Stop" and "stop requested" in stopped.termination
    assert len(stopped.iterates) == 2
    assert np.array_equal(stopped.endpoint["z"], seen[2]) and stopped.endpoint["iteration"] == 2


def test_value_only_trial_points_give_the_same_run():
    """A problem with ``values`` (no derivatives) serves IPOPT's line-search trial points:
    the run is the same as without it (same iterates to rounding), and the value-only
    method is used (the line search's trial points that are not accepted iterates)."""

    class WithValues(Rosenbrock):
        def __init__(self):
            super().__init__()
            self.value_calls = 0

        def values(self, z):
            self.value_calls += 1
            f, _ = Rosenbrock.objective(self, z)
            return f, self.constraints(z)[0]

    plain, fast = Rosenbrock(), WithValues()
    a = refine(plain, [0.5, 0.5], iterations=300, tol=1e-10)
    b = refine(fast, [0.5, 0.5], iterations=300, tol=1e-10)
    assert len(a.iterates) == len(b.iterates)
    assert np.allclose([r["z"] for r in a.iterates], [r["z"] for r in b.iterates], atol=1e-12)
    assert fast.value_calls > 0


def test_a_nan_region_makes_ipopt_cut_its_step_back():
    """An objective that is NaN beyond x = 0.9 (as a design without equilibrium): IPOPT
    backtracks (CasADi warns), no iterate lies in the NaN region, the run ends normally."""

    class Holed(Rosenbrock):
        def objective(self, z):
            f, g = super().objective(z)
            return (math.nan, g * math.nan) if self.point(z)[0] > 0.9 else (f, g)

    result = refine(Holed(), [0.5, 0.5], iterations=60)
    assert all(Holed.point(row["z"])[0] <= 0.9 for row in result.iterates)
    assert all(math.isfinite(row["objective"]) for row in result.iterates)
    assert result.feasible and result.status != "Invalid_Number_Detected"


def test_judge():
    assert judge({"a": -1.0, "b": 0.0}) == (True, {})
    assert judge({"a": 0.5, "b": math.nan}) == (False, {"a": 0.5, "b": pytest.approx(math.nan, nan_ok=True)})


# ---------------------------------------------------------------- the Evaluator-backed path
@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    """K_P and K_D of the academic rig against the peak DE load of a 20 ms window of the
    3.1 G shock (4000 RK4 steps), with damping and zone A at 9500 rpm."""
    from tune_problems import objective, rig_problem, shock_case, variable

    from onboard.design.optimise.evaluate import Evaluator
    from onboard.design.optimise.global_search import baseline_values
    from onboard.design.optimise.problem import load_problem
    from onboard.design.optimise.transient_gradient import EvaluatorFunctions
    text = rig_problem(
        variable("controllers.augmented_pid.proportional_gain", "1350 A/m", "2700 A/m", "log"),
        variable("controllers.augmented_pid.derivative_gain", "1.05 A s/m", "2.63 A s/m", "log"),
        shock_case(end="1.015 s", window=("0.995 s", "1.015 s")),
        objective("peak_contact_load", "100 N", tdb="DE"),
        """[constraints]
speeds = ["9500 rpm", "9500 rpm"]
speed_points = 1
min_damping_ratio = 0.001
max_sensitivity = 2.9
current_saturation = "report"
[gradient]
sharpness = 200.0
iterations = 2
""")
    path = tmp_path_factory.mktemp("refine_rig") / "problem.toml"
    path.write_text(text)
    problem = load_problem(path)
    evaluator = Evaluator(problem)
    values = baseline_values(problem)
    return problem, evaluator, values, EvaluatorFunctions(evaluator, values)


def test_evaluator_functions_transient_constraint_jacobian(rig):
    """The enforced transient constraints' AD Jacobian (through the RK4 window) against
    central differences of the value-only Function (h = 1e-6 in the unit cube; the same
    accuracy argument and measured agreement as tests/test_tune_gradient.py: 1e-4 relative
    to the largest component), and the linear ones named as the Evaluator names them."""
    problem, _, values, functions = rig
    z = np.array(problem.unit(values))
    g, dg = functions.constraints(z)
    assert {"min_damping_ratio", "sensitivity_peak"} <= set(g)
    transient = functions.transient
    assert transient.g_names and set(transient.g_names) <= set(g)
    h = 1e-6
    value = lambda point: np.asarray(transient.g_function(point, *functions.states), float).ravel()
    fd = np.array([(value(z + h * e) - value(z - h * e)) / (2 * h) for e in np.eye(z.size)]).T
    for k, name in enumerate(transient.g_names):
        assert np.max(np.abs(fd[k] - dg[name])) < 1e-4 * np.max(np.abs(fd[k])), name


@pytest.mark.slow   # 19 - 23 s on the shared 2-core machine
def test_gradient_solve_logs_every_iterate_with_its_full_evaluation(rig):
    """Two IPOPT iterations from the rig's (feasible) baseline: every iterate is a
    "gradient" row of the iteration log with the Evaluator's true values, the verdict is
    stated, and the design returned is feasible by the Evaluator's constraints."""
    from onboard.design.optimise.global_search import feasible
    from onboard.design.optimise.log import IterationLog
    from onboard.design.optimise.transient_gradient import gradient_solve
    problem, evaluator, values, _ = rig
    log = IterationLog(problem)
    messages = []
    out = gradient_solve(evaluator, values, log, progress=messages.append)
    rows = [r for r in log.rows if r["solver"] == "gradient"]
    assert len(rows) == len(out["iterates"]) >= 2
    for row, iterate in zip(rows, out["iterates"]):
        assert row["objective"] == pytest.approx(iterate["objective"], rel=1e-12)
        assert bool(row["feasible"]) == iterate["feasible"]
    assert out["iterates"][0]["feasible"]             # the baseline is feasible
    assert out["ipopt_status"] in out["status"] and ("feasible" in out["status"])
    assert feasible(out["result"], problem.constraints.enforced)
    assert any(m.startswith("gradient: ") for m in messages)
