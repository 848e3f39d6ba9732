"""Gradient-based design through the transient simulation: CasADi AD through a fixed-step
RK4 map of the compiled model's right-hand side, smooth peak surrogates, IPOPT (nlpsol).

Differentiable simulation. For each load case, the window ``gradient_window`` (default: the
objective window) is integrated by classical RK4 with the fixed step ``gradient.step``
(5 us, the seed's own step): one SX step Function

    step(x, t, p) -> (x + h/6 (k1 + 2 k2 + 2 k3 + k4), y(t, x, p))

repeated with ``Function.mapaccum`` over the window's N steps; y are the outputs the
objectives and constraints read. The design vector z (unit cube, log or linear per
variable, :class:`design.optimise.problem.Variable`) enters p through CasADi operations, so
d J / d z is exact reverse-mode AD (adjoint) through the N steps. The state at the window
start is taken from the compiled adaptive simulation (dopri5) of the current design and held
fixed while IPOPT iterates (its dependence on z before the window is neglected; it is the
settled unbalance response, small beside the shock response); each gradient run refreshes it.

Objective: sum over objectives of weight * smooth_max(samples) / reference, with the
problem's surrogate (log-sum-exp or p-norm, :mod:`design.optimise.objectives`) over the RK4
samples. Transient constraints (enforced ones: current headroom, AMB and TDB capacity) are
smooth maxima of the same trajectory (AD). Linear constraints (damping over the speed grid,
zone A) are the smooth surrogates of :mod:`design.optimise.linear_gradient` with exact
derivatives (eigenvalue sensitivities, the modal adjoint of S_j).

The solver. :class:`EvaluatorFunctions` is the :class:`design.optimise.refine.RefineFunctions`
of an Evaluator (surrogates with their derivatives, and the Evaluator's full evaluation as
the true values); :func:`gradient_solve` (the call of ``onboard tune``) runs
:func:`design.optimise.refine.refine` (IPOPT with the constraints as g <= 0) on it, logs
every iterate with its full evaluation, and returns the endpoint if it is feasible, else the
best feasible iterate, with the verdict.

Derivative safety. The TDB resistance torque of :mod:`codegen.tdb.spin_up` is written as
z F^(1 + y) d_m / C_s^y (F = max(f_n, 0)), whose AD derivative out of contact is 0, not the
NaN (inf * 0) of the printed z (F/C_s)^y F d_m; no swap is needed when building.
"""

from __future__ import annotations

import math
import time

import casadi
import numpy as np

from onboard.errors import InputError

from . import constraints as cons
from .objectives import radial, smooth_max
from .problem import CLEARANCE_RATIO, SECTION_PREFIX


def rk4_step_function(system, step: float, output_names) -> casadi.Function:
    """step(x, t, p) -> (x_next, y) with y the named outputs stacked (at t, x)."""
    x = casadi.SX.sym("x", system.nx)
    t = casadi.SX.sym("t")
    p = casadi.SX.sym("p", system.np)
    u = casadi.SX(system.nu, 1)
    h = step

    def f(tt, xx):
        return system.rhs(tt, xx, u, p)

    k1 = f(t, x)
    k2 = f(t + h / 2, x + h / 2 * k1)
    k3 = f(t + h / 2, x + h / 2 * k2)
    k4 = f(t + h, x + h * k3)
    x_next = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    outputs = system.outputs(t, x, u, p)
    layout = system.output_slices()
    y = casadi.vertcat(*[casadi.vec(outputs[layout[name]]) for name in output_names])
    return casadi.Function("rk4_step", [x, t, p], [x_next, y])


class CaseTrajectory:
    """The differentiable RK4 simulation of one load-case window (module docstring)."""

    def __init__(self, evaluator, case, step: float):
        self.evaluator, self.case, self.step = evaluator, case, step
        self.system = system = evaluator.cases[case.name].system
        self.window = case.gradient_window or case.window
        self.n_steps = int(round((self.window[1] - self.window[0]) / step))
        names = [s.name for s in system.output_layout]
        self.output_names = [n for n in ("displacement", "contact_force_normal",
                                         "control_current", "amb_force") if n in names]
        self.sizes = {}
        outputs = system.outputs.sx_out()
        layout = system.output_slices()
        for n in self.output_names:
            self.sizes[n] = outputs[layout[n]].numel()
        self.shapes = {spec.name: [len(spec.coords[d]) for d in spec.dims]
                       for spec in system.output_layout}
        self.coords = {spec.name: spec.coords for spec in system.output_layout}
        step_function = rk4_step_function(system, step, self.output_names)
        self.map = step_function.mapaccum("rk4_window", self.n_steps, [0], [0])
        self.times = self.window[0] + step * np.arange(self.n_steps)

    def parameter_expression(self, values: dict, base: dict):
        """p (MX) with the design's entries as expressions of the design values (MX)."""
        system = self.system
        p0 = system.parameter_vector(base)
        entries = [casadi.MX(float(v)) for v in p0]
        for name, value in self.evaluator.section_parameters(values).items():
            entries[system.parameter_names.index(name)] = value
        for name, value in values.items():
            if name.startswith(SECTION_PREFIX):
                continue
            if name == CLEARANCE_RATIO:
                for t in self.evaluator.tdbs:
                    key = f"tdb.{t.name}.clearance"
                    if key in system.parameter_names:
                        entries[system.parameter_names.index(key)] = value * self.evaluator.air_gap[t.name]
            elif name in system.parameter_names:
                entries[system.parameter_names.index(name)] = value
        return casadi.vertcat(*entries)

    def series(self, y):
        """Stacked outputs (ny x N) -> {name: (N, ...) expression columns} (lists of rows)."""
        out, row = {}, 0
        for n in self.output_names:
            out[n] = (row, self.sizes[n])
            row += self.sizes[n]
        return out

    def start_state(self, values: dict):
        """State at the window start from the compiled dopri5 run of the design."""
        info = self.evaluator.cases[self.case.name]
        params = self.evaluator.case_parameters(self.case.name, values)
        result = info.simulation.run(params, x0=info.system.state_initial.copy(),
                                     t=np.array([0.0, self.window[0]]), progress=False,
                                     include_states=True)
        return np.asarray(result.x[-1], dtype=float)


class TransientObjective:
    """J(z) and dJ/dz by AD through the RK4 windows of the problem's load cases."""

    def __init__(self, evaluator, step: float | None = None):
        problem = evaluator.problem
        self.evaluator, self.problem = evaluator, problem
        self.step = step or problem.gradient.step
        self.cases = {}
        for case in problem.load_cases:
            if any(o.load_case == case.name for o in problem.objectives):
                self.cases[case.name] = CaseTrajectory(evaluator, case, self.step)
        n = len(problem.variables)
        self.z = casadi.MX.sym("z", n)
        self.x0 = {name: casadi.MX.sym(f"x0_{name}", tr.system.nx) for name, tr in self.cases.items()}
        values = {v.name: v.from_unit(self.z[k]) for k, v in enumerate(problem.variables)}
        surrogate, sharpness = problem.gradient.surrogate, problem.gradient.sharpness
        total = 0
        self.terms = {}
        g_terms = {}
        for name, tr in self.cases.items():
            base = evaluator.cases[name].simulation.parameters
            p = tr.parameter_expression(values, base)
            _, y = tr.map(self.x0[name], casadi.DM(tr.times).T, p)
            rows = tr.series(None)
            case = problem.load_case(name)
            for obj in problem.objectives:
                if obj.load_case != name:
                    continue
                samples = self._samples(obj.kind, obj.target, tr, y, rows)
                if obj.kind == "control_effort":
                    value = casadi.sqrt(casadi.sum1(casadi.sum2(samples ** 2)) / samples.numel())
                else:
                    value = smooth_max(casadi.vec(samples), surrogate, sharpness, obj.reference)
                self.terms[obj.label] = value
                total = total + case.weight * obj.weight * value / obj.reference
            g_terms.update(self._transient_constraints(name, tr, y, rows, values))
        self.objective_expression = total
        inputs = [self.z] + [self.x0[n] for n in self.cases]
        self.function = casadi.Function("J", inputs, [total, casadi.gradient(total, self.z)])
        self.value_function = casadi.Function("J_value", inputs, [total])
        self.terms_function = casadi.Function("terms", inputs, list(self.terms.values()))
        self.g_names = list(g_terms)
        g = casadi.vertcat(*g_terms.values()) if g_terms else casadi.MX(0, 1)
        self.g_function = casadi.Function("g_transient", inputs, [g])
        self.g_expression = g

    def _samples(self, kind, target, tr, y, rows):
        start, size = rows[{"peak_contact_load": "contact_force_normal",
                            "peak_displacement": "displacement",
                            "control_effort": "control_current"}[kind]]
        if kind == "peak_contact_load":
            j = list(tr.coords["contact_force_normal"]["tdb"]).index(target)
            return y[start + j, :].T
        if kind == "peak_displacement":
            stations = list(tr.coords["displacement"]["station"])
            k = stations.index(target)
            # row-major (station, axis) flattened by casadi.vec of a (stations x 2) matrix:
            # column-major, so x of station k is row k, z is row n_stations + k
            n = len(stations)
            return radial(y[start + k, :], y[start + n + k, :], 1e-9).T
        return y[start:start + size, :].T

    def _transient_constraints(self, name, tr, y, rows, values):
        problem, ev = self.problem, self.evaluator
        c = problem.constraints
        out = {}
        sharp = problem.gradient.sharpness

        def limit(amb, field):
            # a current limit that is a design variable is the variable (symbolic in z), as
            # in Evaluator.transient (Evaluator._limit); else the model's value
            return values.get(f"ambs.{amb.name}.{field}", getattr(amb, field))

        if c.current_saturation and c.enforced(f"current_saturation.{name}") and "control_current" in rows:
            start, size = rows["control_current"]
            worst = []
            for j, (amb, line) in enumerate(ev.lines[:size]):
                bias, low, high = (limit(amb, f) for f in ("bias_current", "current_min", "current_max"))
                headroom = cons.current_headroom(bias, low, high)
                worst.append(smooth_max(casadi.vec(casadi.fabs(y[start + j, :])), "log_sum_exp",
                                        sharp, headroom) / headroom - 1.0)
            out[f"current_saturation.{name}"] = smooth_max(casadi.vertcat(*worst), "log_sum_exp", sharp, 1.0)
        if c.amb_load_capacity and c.enforced(f"amb_load_capacity.{name}") and "amb_force" in rows:
            start, size = rows["amb_force"]
            worst = []
            for j, (amb, line) in enumerate(ev.lines[:size]):
                cap = cons.amb_capacity(amb.electromagnet, limit(amb, "current_min"),
                                        limit(amb, "current_max"))
                worst.append(smooth_max(casadi.vec(casadi.fabs(y[start + j, :])), "log_sum_exp",
                                        sharp, cap) / cap - 1.0)
            out[f"amb_load_capacity.{name}"] = smooth_max(casadi.vertcat(*worst), "log_sum_exp", sharp, 1.0)
        if c.tdb_static_capacity and c.enforced(f"tdb_static_capacity.{name}") and "contact_force_normal" in rows:
            start, size = rows["contact_force_normal"]
            worst = []
            for j, tdb in enumerate(tr.coords["contact_force_normal"]["tdb"]):
                key = f"tdb.{tdb}.static_capacity"
                cap = values.get(key, ev.cases[name].simulation.parameters.get(       # as Evaluator.transient
                    key, float(tr.system.parameter_defaults[tr.system.parameter_names.index(key)])))
                worst.append(smooth_max(casadi.vec(y[start + j, :]), "log_sum_exp", sharp, cap) / cap - 1.0)
            out[f"tdb_static_capacity.{name}"] = smooth_max(casadi.vertcat(*worst), "log_sum_exp", sharp, 1.0)
        return out

    def start_states(self, values: dict) -> list:
        return [tr.start_state(values) for tr in self.cases.values()]

    def __call__(self, unit, start_states):
        j, grad = self.function(np.asarray(unit, float), *start_states)
        return float(j), np.asarray(grad, float).ravel()


class EvaluatorFunctions:
    """The :class:`design.optimise.refine.RefineFunctions` of an Evaluator's problem:

    * ``objective``: the transient surrogate J(z) and its adjoint gradient
      (:class:`TransientObjective`, start states of the windows fixed at ``start_values``);
    * ``constraints``: the enforced transient smooth maxima of the RK4 windows (AD
      Jacobian) and the linear constraints of
      :class:`design.optimise.linear_gradient.LinearGradient` (exact derivatives), under the
      Evaluator's names; a design without a levitated equilibrium gives NaN (IPOPT cuts
      its step back);
    * ``true_values``: the Evaluator's full evaluation (compiled dopri5 load cases over
      their windows, hard peaks, the linear analysis with refined peaks), its enforced
      constraints; the full results are kept in ``results`` for the iteration log."""

    def __init__(self, evaluator, start_values: dict, *, linear_options: dict | None = None):
        from .linear_gradient import LinearGradient
        problem = evaluator.problem
        self.evaluator, self.problem = evaluator, problem
        self.variable_names = [v.name for v in problem.variables]
        self.transient = TransientObjective(evaluator)
        self.states = [casadi.DM(x) for x in self.transient.start_states(start_values)]
        c = problem.constraints
        self.linear = None
        if evaluator.linear is not None and (c.min_damping_ratio is not None or c.max_sensitivity is not None):
            self.linear = LinearGradient(evaluator, **(linear_options or {}))
        tr = self.transient
        inputs = [tr.z] + [tr.x0[n] for n in tr.cases]
        g = tr.g_expression
        self._derivatives = casadi.Function(
            "J_g", inputs, [tr.objective_expression, casadi.gradient(tr.objective_expression, tr.z),
                            g, casadi.jacobian(g, tr.z)])
        self._values = casadi.Function("J_g_values", inputs, [tr.objective_expression, g])
        self._last = self._linear_last = (None, None)
        self.results: dict = {}

    def _transient(self, z):
        key = np.asarray(z, float).tobytes()
        if self._last[0] != key:
            out = self._derivatives(np.asarray(z, float), *self.states)
            self._last = (key, [np.asarray(o, float) for o in out])
        return self._last[1]

    def objective(self, z):
        j, grad, _, _ = self._transient(z)
        return float(j.item()), grad.ravel()

    def constraints(self, z):
        _, _, g, jac = self._transient(z)
        values = {name: float(g[k, 0]) for k, name in enumerate(self.transient.g_names)}
        gradients = {name: jac[k] for k, name in enumerate(self.transient.g_names)}
        linear_values, linear_gradients = self._linear(z)
        values.update(linear_values)
        gradients.update(linear_gradients)
        return values, gradients

    def _linear(self, z):
        """({name: g}, {name: dg/dz}) of the enforced linear constraints."""
        key = np.asarray(z, float).tobytes()
        if self._linear_last[0] == key:
            return self._linear_last[1]
        values, gradients = {}, {}
        if self.linear is not None:
            c = self.problem.constraints
            names = [n for n, on in (("min_damping_ratio", c.min_damping_ratio is not None),
                                     ("sensitivity_peak", c.max_sensitivity is not None))
                     if on and c.enforced(n)]
            try:
                linear = self.linear(np.clip(np.asarray(z, float), 0.0, 1.0))
                values.update({n: linear["g"][n] for n in names})
                gradients.update({n: linear["dg"][n] for n in names})
            except InputError:           # no levitated equilibrium: as bad as unstable
                values.update({n: math.nan for n in names})
                gradients.update({n: np.full(len(self.variable_names), math.nan) for n in names})
        self._linear_last = (key, (values, gradients))
        return values, gradients

    def values(self, z):
        """(J, {name: g}) without the transient derivatives (line-search trial points)."""
        j, g = self._values(np.asarray(z, float), *self.states)
        g = np.asarray(g, float).ravel()
        out = {name: float(g[k]) for k, name in enumerate(self.transient.g_names)}
        out.update(self._linear(z)[0])
        return float(j), out

    def true_values(self, z):
        values = self.problem.physical(np.clip(np.asarray(z, float), 0.0, 1.0))
        result = self.evaluator.evaluate(values)
        self.results[np.asarray(z, float).tobytes()] = result
        enforced = self.problem.constraints.enforced
        return float(result["objective"]), {k: float(v) for k, v in result["constraints"].items()
                                            if enforced(k)}

    def result(self, z):
        """The Evaluator's full result at z (computed by ``true_values``, or now)."""
        key = np.asarray(z, float).tobytes()
        if key not in self.results:
            self.true_values(z)
        return self.results[key]


def _verdict(refined) -> str:
    """One line: IPOPT status, termination, the endpoint's verdict, which design is returned."""
    if refined.feasible:
        endpoint = "endpoint feasible"
    else:
        endpoint = "endpoint INFEASIBLE (" + ", ".join(
            f"{k} g = {v:+.4g}" for k, v in refined.violated.items()) + ")"
    return f"{refined.status} ({refined.termination}); {endpoint}; result: {refined.returned}"


def gradient_solve(evaluator, start_values: dict, log=None, *, iterations: int | None = None,
                   progress=None, iteration_callback=None) -> dict:
    """Feasible refinement (:func:`design.optimise.refine.refine`) from ``start_values``
    (physical) on :class:`EvaluatorFunctions`: every iterate is evaluated in full (true
    objective and constraints by the compiled simulation) and logged as a "gradient" row;
    the returned design is the endpoint if feasible, else the best feasible iterate; the
    verdict (IPOPT status, termination, violated constraints) is in ``status`` and
    ``verdict``. ``iteration_callback``: a CasADi Function of nlpsol's outputs returning
    non-zero to stop (design.optimise.tune.StopWhenRequested)."""
    from .evaluate import penalised
    from .global_search import feasible
    from .refine import refine
    problem = evaluator.problem
    iterations = problem.gradient.iterations if iterations is None else iterations
    start = time.perf_counter()
    functions = EvaluatorFunctions(evaluator, start_values)
    build_time = time.perf_counter() - start
    enforced = problem.constraints.enforced

    def log_row(row):
        values = problem.physical(row["z"])
        result = functions.result(row["z"])
        if log is not None:
            log.add("gradient", row["iteration"], values, result,
                    penalised(result, problem.global_search.penalty, enforced),
                    feasible(result, enforced))
        if progress:
            progress(f"gradient iteration {row['iteration']}: objective {row['objective']:.4g} "
                     f"(surrogate {row['objective_surrogate']:.4g}), step {row['step_norm']:.3g}, "
                     + ("feasible" if row["feasible"] else "infeasible: " + ", ".join(row["violated"])))

    solve_start = time.perf_counter()
    z0 = np.clip(problem.unit(start_values), 0.0, 1.0)
    refined = refine(functions, z0, iterations=max(iterations, 1), log_row=log_row,
                     iteration_callback=iteration_callback)
    solve_time = time.perf_counter() - solve_start
    values = problem.physical(refined.z)
    result = functions.result(refined.z)
    if refined.endpoint is not None and not any(r is refined.endpoint for r in refined.iterates):
        log_row(refined.endpoint)              # the endpoint outside the iterates (a stop)
    verdict = _verdict(refined)
    if progress:
        progress(f"gradient: {verdict}")
    return {"values": values, "unit": list(map(float, refined.z)), "result": result,
            "surrogate": float(refined.endpoint["objective_surrogate"]),
            "constraint_names": list(refined.multipliers), "status": verdict,
            "ipopt_status": refined.status, "termination": refined.termination,
            "feasible": refined.feasible, "violated": refined.violated,
            "returned": refined.returned, "multipliers": refined.multipliers,
            "iterations": refined.iterations,
            "iterates": [_json_row(r) for r in refined.iterates],
            "build_time": build_time, "solve_time": solve_time,
            "steps_per_window": {n: tr.n_steps for n, tr in functions.transient.cases.items()}}


def _json_row(row) -> dict:
    return {k: (list(map(float, v)) if isinstance(v, np.ndarray) else v) for k, v in row.items()}
