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
zone A) are smooth surrogates from the linear analysis, differentiated by forward finite
differences of that cheap analysis (CasADi ``enable_fd`` on a Callback).

Derivative safety. The TDB resistance torque of :mod:`codegen.tdb.spin_up` is written as
z F^(1 + y) d_m / C_s^y (F = max(f_n, 0)), whose AD derivative out of contact is 0, not the
NaN (inf * 0) of the printed z (F/C_s)^y F d_m; no swap is needed when building.
"""

from __future__ import annotations

import time

import casadi
import numpy as np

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


class _LinearConstraints(casadi.Callback):
    """Smooth linear constraints g(z) (damping soft-min, zone-A LSE), derivatives by
    forward finite differences of the linear analysis (CasADi enable_fd)."""

    def __init__(self, evaluator, names, sharpness):
        casadi.Callback.__init__(self)
        self.evaluator, self.names, self.sharpness = evaluator, names, sharpness
        self.n = len(evaluator.problem.variables)
        self.construct("linear_constraints", {"enable_fd": True, "fd_method": "forward"})

    def get_n_in(self):
        return 1

    def get_n_out(self):
        return 1

    def get_sparsity_in(self, i):
        return casadi.Sparsity.dense(self.n, 1)

    def get_sparsity_out(self, i):
        return casadi.Sparsity.dense(len(self.names), 1)

    def eval(self, arg):
        values = self.evaluator.problem.physical(np.clip(np.asarray(arg[0]).ravel(), 0, 1))
        g, _ = self.evaluator.linear_constraints(values, smooth=self.sharpness)
        return [casadi.DM([min(g.get(n, 0.0), 1e3) for n in self.names])]


def gradient_solve(evaluator, start_values: dict, log=None, *, iterations: int | None = None,
                   progress=None, iteration_callback=None) -> dict:
    """IPOPT from ``start_values`` (physical); returns the design IPOPT ends on, evaluated in
    full by the compiled simulation (true peaks), plus IPOPT's statistics. Each IPOPT
    objective evaluation is logged as a "gradient" row with the surrogate objective.
    ``iteration_callback``: CasADi's nlpsol option (a Function returning non-zero stops
    IPOPT), e.g. design.optimise.tune.StopWhenRequested."""
    problem = evaluator.problem
    iterations = problem.gradient.iterations if iterations is None else iterations
    start = time.perf_counter()
    objective = TransientObjective(evaluator)
    build_time = time.perf_counter() - start
    states = objective.start_states(start_values)
    z0 = np.clip(problem.unit(start_values), 0.0, 1.0)
    lin_names = [n for n, on in (("min_damping_ratio", problem.constraints.min_damping_ratio is not None),
                                 ("sensitivity_peak", problem.constraints.max_sensitivity is not None)) if on]
    callback = _LinearConstraints(evaluator, lin_names, 50.0) if lin_names else None
    z = objective.z
    # the NLP differentiates these value-only Functions itself (reverse AD for f)
    f = objective.value_function(z, *[casadi.DM(s) for s in states])
    g_parts = []
    if objective.g_names:
        g_parts.append(objective.g_function(z, *[casadi.DM(s) for s in states]))
    if callback is not None:
        g_parts.append(callback(z))
    g = casadi.vertcat(*g_parts) if g_parts else casadi.MX(0, 1)
    names = objective.g_names + lin_names
    options = {"ipopt.max_iter": max(iterations, 1), "ipopt.hessian_approximation": "limited-memory",
               "ipopt.print_level": 0, "print_time": False, "ipopt.tol": 1e-6,
               "ipopt.acceptable_tol": 1e-4, "ipopt.mu_strategy": "adaptive"}
    if iteration_callback is not None:
        options["iteration_callback"] = iteration_callback
    solver = casadi.nlpsol("tune", "ipopt", {"x": z, "f": f, "g": g}, options)
    solve_start = time.perf_counter()
    solution = solver(x0=z0, lbx=0.0, ubx=1.0, lbg=-casadi.inf, ubg=0.0)
    solve_time = time.perf_counter() - solve_start
    stats = solver.stats()
    z_opt = np.clip(np.asarray(solution["x"]).ravel(), 0.0, 1.0)
    values = problem.physical(z_opt)
    result = evaluator.evaluate(values)
    if log is not None:
        from .evaluate import penalised
        from .global_search import feasible
        log.add("gradient", int(stats.get("iter_count", 0)), values, result,
                penalised(result, problem.global_search.penalty, problem.constraints.enforced),
                feasible(result, problem.constraints.enforced))
    if progress:
        progress(f"gradient: {stats.get('return_status')} after {stats.get('iter_count')} "
                 f"iterations, surrogate {float(solution['f']):.4g}")
    return {"values": values, "unit": list(z_opt), "result": result,
            "surrogate": float(solution["f"]), "constraint_names": names,
            "status": stats.get("return_status"), "iterations": int(stats.get("iter_count", 0)),
            "build_time": build_time, "solve_time": solve_time,
            "steps_per_window": {n: tr.n_steps for n, tr in objective.cases.items()}}
