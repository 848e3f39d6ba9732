"""Gradient refinement from a feasible design, with the constraints as real inequality
constraints (issue 11, item 3): IPOPT through ``casadi.nlpsol``, every iterate logged, the
endpoint reported feasible or not.

The protocol (:class:`RefineFunctions`). A problem is anything with

* ``variable_names``: the names of the n variables, each in the unit cube [0, 1];
* ``objective(z) -> (f, df/dz)``: a float and an array of n;
* ``constraints(z) -> ({name: g}, {name: dg/dz})``: every g <= 0 when feasible, the same
  names at every z;
* optionally ``true_values(z) -> (f, {name: g})``: the exact objective and constraints where
  ``objective``/``constraints`` are smooth surrogates (e.g. a log-sum-exp of a peak). When
  given, feasibility and the best iterate are judged on them;
* optionally ``values(z) -> (f, {name: g})``: the surrogates without derivatives, for the
  line search's trial points (a forward RK4 window instead of forward plus adjoint).

Nothing else: the global search (another module) can feed the same kind of object. The
unit cube is the box of the NLP (IPOPT's bounds 0 <= z <= 1).

The NLP. min f(z) s.t. g(z) <= 0, 0 <= z <= 1, one CasADi Callback giving (f, g) with a
Jacobian Callback giving (df/dz, dg/dz) from the same evaluation (cached on z: IPOPT asks for
values and derivatives at the same point separately), limited-memory (L-BFGS) Hessian,
``tol`` / ``acceptable_tol`` and ``max_iter`` as given. IPOPT's iterates need not be
feasible (its slacks keep g <= 0 only at convergence); its filter's upper bound on the
violation (``theta_max_fact``, here ``max_violation`` = 1e-4 instead of IPOPT's 1e4)
rejects trial points that violate the constraints by more than that, so the line search
backtracks towards the feasible set instead of accepting a large objective decrease at any
violation (Rosenbrock starts of tests/test_tune_refine.py: one iterate of 38 - 80 at
g = 1.2e-5, against g up to 0.26 with the default). It is not a guarantee: with the
adaptive barrier update IPOPT's free mode accepted a rig step to g = +0.27
(docs/optimisation_gradient.md), and the monotone mode's restoration phase ignores it too
(measured on Rosenbrock: g up to 2.8). Every iterate is logged
(iteration, z, surrogate f and g, the true ones when the problem gives them, the step norm
|z_k - z_(k-1)|, IPOPT's inf_pr / inf_du), the endpoint is judged and, if it is infeasible,
the best feasible iterate is the result; the violated constraints are named with their g.
Why IPOPT and not scipy's SLSQP: both are infeasible-path methods; IPOPT takes the bounds as
an interior-point barrier (the unit cube is never left, which the linearisation of a PID
outside its bounds would not survive), reports a termination status that distinguishes
tol, acceptable_tol and the iteration limit, gives the multipliers, and is the solver the
rest of the optimisation layer already uses (transient_gradient).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Protocol, Sequence, runtime_checkable

import casadi
import numpy as np

#: IPOPT return status -> termination in words
TERMINATION = {
    "Solve_Succeeded": "converged: optimality error below tol",
    "Solved_To_Acceptable_Level": "converged to acceptable_tol (acceptable_iter iterations below it)",
    "Maximum_Iterations_Exceeded": "stopped: iteration limit reached",
    "User_Requested_Stop": "stopped: stop requested (iteration callback)",
    "Infeasible_Problem_Detected": "stopped: IPOPT found the constraints locally infeasible",
    "Search_Direction_Becomes_Too_Small": "stalled: search direction too small",
    "Restoration_Failed": "stalled: feasibility restoration failed",
    "Error_In_Step_Computation": "stalled: error in the step computation",
    "Invalid_Number_Detected": "stopped: non-finite function value",
    "Maximum_CpuTime_Exceeded": "stopped: time limit reached",
}


@runtime_checkable
class RefineFunctions(Protocol):
    """The problem protocol of :func:`refine` (module docstring)."""

    variable_names: Sequence[str]

    def objective(self, z) -> tuple[float, np.ndarray]: ...

    def constraints(self, z) -> tuple[dict, dict]: ...


@dataclass
class RefineResult:
    """``z``: the design returned (unit cube): the endpoint if it is feasible and the best
    feasible design seen (within 1e-9 relative in the objective: the last iterates of a
    converged run differ by rounding), else the best feasible iterate, else the
    (infeasible) endpoint;
    ``values``: {"objective", "constraints"} at ``z`` (true when the problem gives them);
    ``status``: IPOPT's return status, ``termination`` in words; ``feasible`` and
    ``violated`` {name: g > 0}: of the **endpoint**; ``returned``: which design ``z`` is;
    ``iterates``: one dict per iteration; ``best_feasible``: the best feasible iterate
    (or None); ``endpoint``: IPOPT's last point (a record like the iterates),
    ``multipliers``: {name: lambda >= 0} of the constraints at the endpoint."""

    z: np.ndarray
    values: dict
    status: str
    termination: str
    feasible: bool
    violated: dict
    returned: str
    iterates: list = field(default_factory=list)
    best_feasible: dict | None = None
    endpoint: dict | None = None
    multipliers: dict = field(default_factory=dict)
    iterations: int = 0


class _Oracle:
    """Evaluations of a :class:`RefineFunctions` cached on z (the last few points)."""

    def __init__(self, functions, n: int):
        self.functions, self.n = functions, n
        self.names: list | None = None
        self.cache: dict = {}
        self.value_cache: dict = {}
        self.error: BaseException | None = None

    def __call__(self, z):
        z = np.asarray(z, dtype=float).ravel()
        key = z.tobytes()
        if key not in self.cache:
            f, df = self.functions.objective(z)
            g, dg = self.functions.constraints(z)
            if self.names is None:
                self.names = list(g)
            if set(g) != set(self.names):
                raise ValueError(f"constraint names changed: {sorted(g)} != {sorted(self.names)}")
            jac = np.array([np.asarray(dg[k], float).ravel() for k in self.names]).reshape(-1, self.n)
            self.cache[key] = (float(f), np.asarray(df, float).ravel(),
                               np.array([float(g[k]) for k in self.names]), jac)
            if len(self.cache) > 64:
                self.cache.pop(next(iter(self.cache)))
        return self.cache[key]

    def values(self, z):
        """(f, g) only: the problem's ``values`` when it has one (cached apart), else the
        full evaluation."""
        z = np.asarray(z, dtype=float).ravel()
        key = z.tobytes()
        if key in self.cache or not hasattr(self.functions, "values"):
            f, _, g, _ = self(z)
            return f, g
        if key not in self.value_cache:
            f, g = self.functions.values(z)
            self.value_cache[key] = (float(f), np.array([float(g[k]) for k in self.names]))
            if len(self.value_cache) > 64:
                self.value_cache.pop(next(iter(self.value_cache)))
        return self.value_cache[key]

    def safe_values(self, z):
        try:
            return self.values(z)
        except BaseException as error:          # noqa: BLE001 - re-raised by refine()
            if self.error is None:
                self.error = error
            return math.nan, np.full(len(self.names or []), math.nan)

    def safe(self, z):
        """As __call__, but an exception is kept (re-raised after the solve) and NaNs
        returned, so that IPOPT cuts its step back instead of CasADi swallowing the error."""
        try:
            return self(z)
        except BaseException as error:          # noqa: BLE001 - re-raised by refine()
            if self.error is None and not isinstance(error, ValueError):
                self.error = error
            nan = math.nan
            return nan, np.full(self.n, nan), np.full(len(self.names or []), nan), \
                np.full((len(self.names or []), self.n), nan)


class _Values(casadi.Callback):
    """(f, g) of the problem; its Jacobian callback gives (df/dz, dg/dz)."""

    def __init__(self, oracle, ng):
        casadi.Callback.__init__(self)
        self.oracle, self.ng = oracle, ng
        self.construct("refine_values", {})

    def get_n_in(self):
        return 1

    def get_n_out(self):
        return 2

    def get_sparsity_in(self, i):
        return casadi.Sparsity.dense(self.oracle.n, 1)

    def get_sparsity_out(self, i):
        return casadi.Sparsity.dense(1, 1) if i == 0 else casadi.Sparsity.dense(self.ng, 1)

    def eval(self, arg):
        f, g = self.oracle.safe_values(np.asarray(arg[0]))
        return [f, g]

    def has_jacobian(self, *args):
        return True

    def get_jacobian(self, name, inames, onames, opts):
        self._jacobian = _Jacobian(self.oracle, self.ng, name, opts)
        return self._jacobian


class _Jacobian(casadi.Callback):
    def __init__(self, oracle, ng, name, opts):
        casadi.Callback.__init__(self)
        self.oracle, self.ng = oracle, ng
        self.construct(name, opts)

    def get_n_in(self):
        return 3                                # z, nominal f, nominal g

    def get_n_out(self):
        return 2                                # df/dz (1 x n), dg/dz (ng x n)

    def get_sparsity_in(self, i):
        return [casadi.Sparsity.dense(self.oracle.n, 1), casadi.Sparsity.dense(1, 1),
                casadi.Sparsity.dense(self.ng, 1)][i]

    def get_sparsity_out(self, i):
        n = self.oracle.n
        return casadi.Sparsity.dense(1, n) if i == 0 else casadi.Sparsity.dense(self.ng, n)

    def eval(self, arg):
        _, df, _, jac = self.oracle.safe(np.asarray(arg[0]))
        return [casadi.DM(df).T, casadi.DM(jac)]


class IterationCallback(casadi.Callback):
    """IPOPT's ``iteration_callback`` as a CasADi Callback: ``on_iterate({x, f, g, lam_x,
    lam_g})`` sees each iterate (numpy vectors of ``n`` variables and ``ng`` constraints) and
    returns True to stop (IPOPT ends with User_Requested_Stop)."""

    def __init__(self, n, ng, on_iterate, name: str = "refine_iterations"):
        casadi.Callback.__init__(self)
        self.n, self.ng, self.on_iterate = n, ng, on_iterate
        self.construct(name, {})

    def get_n_in(self):
        return casadi.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return casadi.nlpsol_out(i)

    def get_name_out(self, i):
        return "stop"

    def get_sparsity_in(self, i):
        size = {"x": self.n, "f": 1, "g": self.ng, "lam_x": self.n, "lam_g": self.ng}
        return casadi.Sparsity.dense(size.get(casadi.nlpsol_out(i), 0), 1)

    def eval(self, arg):
        named = {casadi.nlpsol_out(i): np.asarray(a, float).ravel() for i, a in enumerate(arg)}
        return [1 if self.on_iterate(named) else 0]


def _stop_flag(callback, named) -> bool:
    """A user iteration callback: a Python callable({x, f, g, lam_x, lam_g}) -> bool (IPOPT's
    current iterate), or a CasADi Function with nlpsol's outputs as inputs (e.g.
    design.optimise.tune.StopWhenRequested)."""
    if callback is None:
        return False
    if isinstance(callback, casadi.Function):
        args = []
        for i in range(callback.n_in()):
            sp = callback.sparsity_in(i)
            value = named.get(callback.name_in(i))
            args.append(casadi.DM(value) if value is not None and value.size == sp.numel()
                        else casadi.DM(sp))
        return bool(float(callback.call(args)[0]))
    return bool(callback(named))


def judge(g: dict) -> tuple[bool, dict]:
    """(feasible, {violated name: g}) of a constraint dict (g <= 0 feasible; NaN violates)."""
    violated = {k: float(v) for k, v in g.items() if not (v <= 0.0)}
    return not violated, violated


def refine(functions, z_start, *, iterations: int = 10, log_row: Callable | None = None,
           iteration_callback=None, tol: float = 1e-6, acceptable_tol: float = 1e-4,
           acceptable_iter: int = 5, check: bool = True,
           max_violation: float | None = 1e-4, margin: float = 1e-6) -> RefineResult:
    """IPOPT from ``z_start`` (unit cube) on a :class:`RefineFunctions` problem (module
    docstring). ``log_row(record)`` is called with each iterate's record as it comes;
    ``iteration_callback`` (callable({x, f, g, lam_x, lam_g}) -> bool or a CasADi Function of
    nlpsol's outputs) stops IPOPT when it returns true, before that iterate is evaluated; ``check``: evaluate ``true_values`` at each
    iterate when the problem has it; ``max_violation``: IPOPT's ``theta_max_fact``, the
    filter's upper bound on the constraint violation of a trial point (theta_max =
    max_violation max(1, theta(z_start)); IPOPT's default 1e4 lets the first steps leave the
    feasible set far behind, None restores it); ``margin``: the NLP asks g <= -margin so that
    a converged active constraint ends strictly feasible (the verdict is on g <= 0)."""
    z0 = np.clip(np.asarray(z_start, dtype=float).ravel(), 0.0, 1.0)
    n = z0.size
    oracle = _Oracle(functions, n)
    oracle(z0)                                  # fixes the constraint names
    names = oracle.names
    exact = getattr(functions, "true_values", None) if check else None
    iterates: list[dict] = []

    def record(named):
        z = named["x"]
        f, df, g, jac = oracle.safe(z)
        lam_g, lam_x = named.get("lam_g", np.zeros(len(names))), named.get("lam_x", np.zeros(n))
        row = {"iteration": len(iterates), "z": z.copy(),
               "variables": dict(zip(functions.variable_names, z.tolist())),
               "objective_surrogate": f, "constraints_surrogate": dict(zip(names, g.tolist())),
               "step_norm": float(np.linalg.norm(z - iterates[-1]["z"])) if iterates else 0.0,
               "primal_infeasibility": float(max(0.0, np.max(g))) if g.size else 0.0,
               "dual_infeasibility": float(np.max(np.abs(df + jac.T @ lam_g + lam_x))),
               "multipliers": dict(zip(names, lam_g.tolist()))}
        if exact is not None:
            row["objective"], row["constraints"] = exact(z)
        else:
            row["objective"], row["constraints"] = f, row["constraints_surrogate"]
        row["feasible"], row["violated"] = judge(row["constraints"])
        return row

    def on_iterate(named):
        # the stop request first: an iterate at which a stop is requested is not evaluated
        # (the endpoint record below is, unless the problem's evaluation refuses)
        if oracle.error is not None or _stop_flag(iteration_callback, named):
            return True
        try:
            row = record(named)
        except BaseException as error:          # noqa: BLE001 - re-raised below
            oracle.error = error
            return True
        iterates.append(row)
        if log_row is not None:
            log_row(row)
        return False

    values = _Values(oracle, len(names))
    monitor = IterationCallback(n, len(names), on_iterate)
    z = casadi.MX.sym("z", n)
    f, g = values(z)
    options = {"ipopt.max_iter": max(int(iterations), 0), "ipopt.tol": tol,
               "ipopt.acceptable_tol": acceptable_tol, "ipopt.acceptable_iter": acceptable_iter,
               "ipopt.hessian_approximation": "limited-memory", "ipopt.print_level": 0,
               "print_time": False, "ipopt.mu_strategy": "adaptive",
               "iteration_callback": monitor, "error_on_fail": False}
    if max_violation is not None:           # the filter's upper bound on the violation
        options["ipopt.theta_max_fact"] = float(max_violation)
        options["ipopt.theta_min_fact"] = min(1e-4, 0.1 * float(max_violation))
    solver = casadi.nlpsol("refine", "ipopt", {"x": z, "f": f, "g": g}, options)
    solution = solver(x0=z0, lbx=0.0, ubx=1.0, lbg=-casadi.inf, ubg=-float(margin))
    if oracle.error is not None:
        raise oracle.error
    stats = solver.stats()
    if stats.get("return_status") in ("Invalid_Option", "Invalid_Problem_Definition"):
        raise ValueError(f"IPOPT refused the problem: {stats.get('return_status')}")
    _attach_ipopt_columns(iterates, stats)
    return _result(functions, oracle, solution, stats, iterates, record)


def _attach_ipopt_columns(iterates, stats):
    """IPOPT's own inf_pr / inf_du / mu per iteration (of its slack reformulation)."""
    table = stats.get("iterations") or {}
    for key in ("inf_pr", "inf_du", "mu", "alpha_pr"):
        column = table.get(key) or []
        for row, value in zip(iterates, column):
            row[f"ipopt_{key}"] = float(value)


def _result(functions, oracle, solution, stats, iterates, record) -> RefineResult:
    status = str(stats.get("return_status"))
    z_end = np.clip(np.asarray(solution["x"], float).ravel(), 0.0, 1.0)
    lam = np.asarray(solution["lam_g"], float).ravel()
    endpoint = next((r for r in reversed(iterates) if np.array_equal(r["z"], z_end)), None)
    if endpoint is None:
        endpoint = record({"x": z_end, "lam_g": lam, "lam_x": np.asarray(solution["lam_x"], float).ravel()})
        endpoint["iteration"] = len(iterates)
    feasible_rows = [r for r in iterates + [endpoint] if r["feasible"] and math.isfinite(r["objective"])]
    best = min(feasible_rows, key=lambda r: r["objective"]) if feasible_rows else None
    if best is None:
        chosen, returned = endpoint, "endpoint (no feasible iterate)"
    elif best is endpoint or (endpoint["feasible"] and endpoint["objective"]
                              <= best["objective"] + 1e-9 * abs(best["objective"])):
        chosen, returned = endpoint, "endpoint"
    else:
        chosen = best
        returned = (f"best feasible iterate {best['iteration']} "
                    + ("(endpoint infeasible)" if not endpoint["feasible"] else "(lower objective than the endpoint)"))
    return RefineResult(
        z=chosen["z"].copy(), values={"objective": chosen["objective"], "constraints": chosen["constraints"]},
        status=status, termination=TERMINATION.get(status, f"IPOPT status {status}"),
        feasible=endpoint["feasible"], violated=endpoint["violated"], returned=returned,
        iterates=iterates, best_feasible=best, endpoint=endpoint,
        multipliers=dict(zip(oracle.names, lam.tolist())), iterations=int(stats.get("iter_count", 0)))
