"""Current limits that are design variables enter the differentiable path's constraints
(design.optimise.transient_gradient) as they enter the true constraints
(design.optimise.evaluate): the headroom min(I0 - i_min, i_max - I0) of the design's bias
current, not the model's."""

import casadi
import numpy as np
import pytest
from tune_problems import objective, rig_problem, shock_case, variable

from onboard.design.optimise import constraints as cons
from onboard.design.optimise.evaluate import Evaluator
from onboard.design.optimise.global_search import baseline_values
from onboard.design.optimise.problem import load_problem
from onboard.design.optimise.transient_gradient import TransientObjective

PROBLEM = rig_problem(
    variable("ambs.DE.bias_current", "0.5 A", "1.5 A"),
    variable("ambs.NDE.bias_current", "0.5 A", "1.5 A"),
    shock_case(),
    objective("control_effort", "1 A"),
    """[constraints]
speeds = ["0 rpm", "0 rpm"]
speed_points = 1
current_saturation = true
amb_load_capacity = false
tdb_static_capacity = false
[gradient]
sharpness = 200.0
""")


def test_symbolic_limits_give_the_numeric_headroom_and_capacity():
    # the same function on CasADi symbols and on numbers (closed form: min(1.4, 1.6) = 1.4 A)
    bias, low, high = casadi.MX.sym("bias"), casadi.MX.sym("low"), casadi.MX.sym("high")
    headroom = casadi.Function("h", [bias, low, high], [cons.current_headroom(bias, low, high)])
    assert float(headroom(1.4, 0.0, 3.0)) == cons.current_headroom(1.4, 0.0, 3.0) == 1.4
    assert cons.current_headroom(2.5, 0.0, 3.0) == 0.5


def test_design_bias_current_sets_the_gradient_paths_saturation_headroom(tmp_path):
    """At I0 = 1.4 A (model: 1.0 A) the headroom is 1.4 A, not 1.0 A: the smooth constraint
    max|i_c| / headroom - 1 of the RK4 path agrees with the true one of the dopri5 run within
    10 % in (g + 1) (LSE overshoot ln(7000)/200 = 4.4 % of the peak, plus RK4 against
    dopri5, ~1 %); with the model's headroom (g + 1) would be 1.4 times larger."""
    path = tmp_path / "problem.toml"
    path.write_text(PROBLEM)
    problem = load_problem(path)
    evaluator = Evaluator(problem, linear=False)
    objective = TransientObjective(evaluator)
    values = baseline_values(problem)
    values["ambs.DE.bias_current"] = values["ambs.NDE.bias_current"] = 1.4
    states = objective.start_states(values)
    z = np.array(problem.unit(values))
    smooth = dict(zip(objective.g_names,
                      np.asarray(objective.g_function(z, *states), float).ravel()))
    true = evaluator.transient(values)[1]["current_saturation.shock"]
    assert true > -0.99                                 # the shock loads the coils
    assert smooth["current_saturation.shock"] + 1.0 == pytest.approx(true + 1.0, rel=0.10)
