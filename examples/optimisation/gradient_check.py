"""Measurements behind docs/optimisation.md "Measured": the transient objective's AD gradient
against central differences, the RK4 + log-sum-exp surrogate against the compiled dopri5 peak,
and the cost of the differentiable window, on the problem of tests/test_tune_gradient.py (the
academic rig's 3.1 G shock at 9500 rpm, window 0.995 - 1.03 s with DE contact; variables K_P,
K_D, clearance ratio at 0.3; peak DE load and control effort; sharpness 200).

    python3 examples/optimisation/gradient_check.py

Prints the figures (no file written).
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))


def main() -> int:
    from test_tune_gradient import PROBLEM
    from onboard.design.optimise.evaluate import Evaluator
    from onboard.design.optimise.global_search import baseline_values
    from onboard.design.optimise.problem import load_problem
    from onboard.design.optimise.transient_gradient import TransientObjective

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "problem.toml"
        path.write_text(PROBLEM)
        problem = load_problem(path)
    evaluator = Evaluator(problem, linear=False)
    objective = TransientObjective(evaluator)
    values = baseline_values(problem)
    values["tdb_clearance_ratio"] = 0.3
    states = objective.start_states(values)
    z = np.array(problem.unit(values))
    steps = {n: tr.n_steps for n, tr in objective.cases.items()}

    value = lambda point: float(objective.value_function(point, *states))
    value(z)                                 # first calls: set-up, not timed
    j, grad = objective(z, states)
    t0 = time.perf_counter()
    value(z)
    forward_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    j, grad = objective(z, states)
    gradient_s = time.perf_counter() - t0
    print(f"RK4 steps {steps}; forward window {forward_s:.2f} s, value + adjoint gradient "
          f"{gradient_s:.2f} s (CasADi VM)")
    names = [v.name.rsplit(".", 1)[-1] for v in problem.variables]
    for h in (1e-5, 1e-6):
        errors = []
        for k in range(z.size):
            e = np.zeros_like(z)
            e[k] = h
            fd = (value(z + e) - value(z - e)) / (2 * h)
            errors.append(abs(fd - grad[k]) / abs(grad[k]))
        print(f"h = {h:g}: AD vs central differences, relative error "
              + ", ".join(f"{n} {err:.1e}" for n, err in zip(names, errors)))
    surrogate = float(objective.terms_function(z, *states)[0])
    exact = evaluator.transient(values)[0]["peak_contact_load.shock.DE"]
    print(f"peak DE load, clearance ratio 0.3: RK4 + LSE(200) surrogate {surrogate:.1f} N, "
          f"compiled dopri5 {exact:.1f} N")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
