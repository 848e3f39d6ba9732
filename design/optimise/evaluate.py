"""Evaluation of a design point: the compiled transient load cases and the linear analysis.

:class:`Evaluator` builds, once per problem (per process), for each load case the scenario's
system and compiled library (one build serves every design: the decision variables are
entries of p) and, for the linear constraints, the model's system without TDBs with its
:class:`simulate.linearise.Linearizer`. ``evaluate(values, perturbation=None)`` with values {variable: physical
value} returns every objective term, the weighted total and every constraint g (<= 0);
``perturbation`` {p name: SI value} is applied after the design's own overrides (also
``tdb_clearance_tolerance`` / ``tdb_clearance_tolerance.NAME``: relative change of the
design's TDB clearance). With a ``[robust]`` table and no perturbation it evaluates the
nominal design and the robust set (:mod:`design.optimise.robust`) and returns the robust
statistic at the top level, the nominal under ``"nominal"``.

Every load case starts at its start time (0, or ``settle`` before its first window) from the
levitated equilibrium of the design (:meth:`simulate.prepared.Simulation.equilibrium`:
controller integrators and amplifier currents at their steady state, contact states at rest),
not from the undeflected rotor; objectives are taken over the case's windows only.

The TDB clearance ratio r (TDB radial clearance / AMB nominal air gap g0) sets
``tdb.NAME.clearance = r g0`` with g0 of the AMB nearest to the TDB, on every TDB
(``tdb_clearance_ratio``) or one (``tdb_clearance_ratio.NAME``); the misalignments of the
model file are kept. A ``[split_controllers]`` table gives each listed AMB its own copy of a
shared controller (:mod:`design.optimise.split`) before anything is built.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from onboard.errors import InputError

from . import constraints as cons
from .objectives import missing_target, true_value, window_samples
from .problem import TDB_OBJECTIVES, CLEARANCE_RATIO, SECTION_PREFIX, Problem, is_clearance_ratio

#: perturbation key: relative change of every TDB clearance (".NAME": of one TDB)
CLEARANCE_TOLERANCE = "tdb_clearance_tolerance"

#: objective name -> output names needed
_NEEDED = ("displacement", "contact_force_normal", "control_current", "amb_force")


def spin_angle(parameters: dict, t: float) -> float:
    """Spin angle (rad) at time t of the engine's speed profile (codegen.rhs.speed_profile):
    the integral from 0 to t of Omega = clip(W0 + a max(t - ts, 0)) between W0 and W1, i.e.
    W0 t + a (t1 - ts)^2 / 2 + (W1 - W0) (t - te), t1 = min(t, te), te = ts + (W1 - W0) / a
    (the last term only after te); W0 t for a constant speed."""
    w0 = parameters.get("speed", 0.0)
    w1 = parameters.get("speed_final", w0)
    rate = parameters.get("speed_ramp_rate", 0.0)
    ts = parameters.get("speed_ramp_start", 0.0)
    if rate == 0.0 or t <= ts:
        return w0 * t
    te = ts + (w1 - w0) / rate
    t1 = min(t, te)
    return w0 * t + rate * (t1 - ts) ** 2 / 2 + ((w1 - w0) * (t - te) if t > te else 0.0)


class CaseRun:
    """A load case prepared once: its :class:`simulate.prepared.Simulation`, output times
    (s) and the output coordinates; ``read``: the p names its system reads."""

    def __init__(self, simulation, times):
        self.simulation = simulation
        self.system = simulation.system
        self.times = times
        self.coords = {spec.name: spec.coords for spec in self.system.output_layout}
        self._read = None

    @property
    def scenario(self):
        return self.simulation.scenario

    @property
    def read(self) -> frozenset:
        if self._read is None:
            self._read = self.system.parameters_read()
        return self._read


class Evaluator:
    def __init__(self, problem: Problem, *, linear: bool = True):
        from onboard.codegen.model.load import load_model
        from onboard.codegen.rhs import build_system
        from onboard.codegen.tdb.config import parse_tdbs
        from onboard.simulate.linearise import Linearizer
        from onboard.simulate.prepared import prepare
        from onboard.simulate.scenario import load_scenario

        from .split import split_model

        self.problem = problem
        original_model = load_model(problem.model)
        self.model = split_model(original_model, problem.split_controllers, problem.file)
        from .sensors import with_accelerometers
        self.model = with_accelerometers(self.model, problem.accelerometers,
                                         problem.split_controllers, problem.file)
        self.section = None
        self._switch_on_feedforward()
        if problem.tdb_mode_damping is not None:
            self._add_section(problem.tdb_mode_damping)
        self.cases = {}
        for case in problem.load_cases:
            scenario = load_scenario(case.scenario)
            if scenario.model_file and str(scenario.model_file) != str(problem.model):
                from pathlib import Path
                if Path(scenario.model_file).resolve() != Path(problem.model).resolve():
                    raise InputError(problem.file, f"load_cases.{case.name}.scenario",
                                     str(case.scenario), f"a scenario of the problem's model {problem.model}")
            if self.model is not original_model:
                scenario = dataclasses.replace(scenario, model=self.model)
            if case.windows_from == "settled_state":
                from .restart import check_restartable
                check_restartable(problem, case, scenario)
            simulation = prepare(scenario)
            simulation.settings = dataclasses.replace(simulation.settings, state_limit=1e6)
            dt = float(np.median(np.diff(scenario.output_times)))
            times = case.start + dt * np.arange(int(math.floor((case.end - case.start) / dt
                                                               + 0.5)) + 1)
            self.cases[case.name] = CaseRun(simulation, times)
        for k, obj in enumerate(problem.objectives):
            why = missing_target(obj, self.cases[obj.load_case].coords)
            if why:
                raise InputError(problem.file, f"objectives.{k}.{'tdb' if obj.kind in TDB_OBJECTIVES else 'station'}",
                                 obj.target, why)
        self.tdbs = parse_tdbs(self.model.tdb_tables, self.model.file) if self.model.tdb_tables else []
        self.air_gap = {}
        for t in self.tdbs:
            if not self.model.ambs:
                break
            nearest = min(self.model.ambs, key=lambda a: abs(a.position - t.position))
            self.air_gap[t.name] = nearest.electromagnet.air_gap
        self.known = set().union(*[set(c.system.parameter_names) for c in self.cases.values()])
        self._check_variables()
        self.linear = None
        if linear:
            system = build_system(self.model, tdbs=())   # the levitated rotor: no contact
            self.linear = dict(system=system, linearizer=Linearizer(system))
        self.baseline = self._baseline()
        if problem.robust is not None:
            from .robust import check_perturbations
            check_perturbations(self, problem.robust)
        # AMB limits per action line (for saturation / capacity)
        self.lines = []
        for a in self.model.ambs:
            for line in a.action_lines:
                self.lines.append((a, line))

    def _check_variables(self):
        """Every variable names a p entry of a load case, a TDB clearance ratio of a model
        with TDBs and AMBs (``.NAME``: one of its TDBs) or a section field."""
        problem, tdb_names = self.problem, [t.name for t in self.tdbs]
        for k, v in enumerate(problem.variables):
            if v.name.startswith(SECTION_PREFIX):
                continue  # checked by load_problem; mapped on the section's coefficients
            if is_clearance_ratio(v.name):
                if not self.tdbs or not self.model.ambs:
                    raise InputError(problem.file, f"variables.{k}.name", v.name,
                                     "a model with TDBs and AMBs (clearance ratio)")
                tdb = v.name.removeprefix(CLEARANCE_RATIO).removeprefix(".")
                if tdb and tdb not in tdb_names:
                    raise InputError(problem.file, f"variables.{k}.name", v.name,
                                     f"{CLEARANCE_RATIO}.NAME with NAME a TDB ({', '.join(tdb_names)})")
            elif v.name not in self.known:
                raise InputError(problem.file, f"variables.{k}.name", v.name,
                                 "a parameter of the built system (System.parameter_names)")

    def clearance_ratios(self) -> dict:
        """{TDB name: clearance / nominal air gap of the nearest AMB} of the model file."""
        return {t.name: t.values["clearance"] / self.air_gap[t.name] for t in self.tdbs}

    def _baseline(self) -> dict:
        """{variable: value} of the model file's design (the per-TDB clearance ratio, the
        mean over the TDBs for ``tdb_clearance_ratio``, the section's neutral values), or the
        problem's [initial] value; InputError (one line) when a variable's bounds do not
        contain its start."""
        problem, ratios = self.problem, self.clearance_ratios() if self.air_gap else {}
        parameters = self.model.parameters()
        system = next(iter(self.cases.values())).system
        values = {}
        for k, v in enumerate(problem.variables):
            if v.name in problem.initial:
                values[v.name] = problem.initial[v.name]
                continue
            if v.name == CLEARANCE_RATIO:
                value = float(np.mean(list(ratios.values())))
            elif is_clearance_ratio(v.name):
                value = float(ratios[v.name.removeprefix(CLEARANCE_RATIO + ".")])
            elif v.name.startswith(SECTION_PREFIX):
                field_name = v.name.removeprefix(SECTION_PREFIX)
                value = {"gain": 1.0, "phase": 0.0}.get(field_name)
                if value is None:
                    value = float(self.section["fixed"][field_name])
            elif v.name in parameters:
                value = float(parameters[v.name])
            else:
                value = float(system.parameter_defaults[system.parameter_names.index(v.name)])
            if not v.lower <= value <= v.upper:
                raise InputError(problem.file, f"variables.{k}.lower", v.name,
                                 f"bounds [{v.lower:.6g}, {v.upper:.6g}] that contain the "
                                 f"baseline {value:.6g} (or an [initial] value inside them)")
            values[v.name] = value
        return values

    def _switch_on_feedforward(self):
        """A variable controllers.C.base_acceleration_gain puts the feedforward of
        controller C in the built systems (structure ``base_acceleration_feedforward``; a
        model file without the field has no such p entry)."""
        from types import MappingProxyType
        controllers = dict(self.model.controllers)
        changed = False
        for v in self.problem.variables:
            parts = v.name.split(".")
            if len(parts) == 3 and parts[0] == "controllers" and parts[2] == "base_acceleration_gain" \
                    and parts[1] in controllers and not controllers[parts[1]].base_acceleration_feedforward:
                controllers[parts[1]] = dataclasses.replace(controllers[parts[1]],
                                                            base_acceleration_feedforward=True)
                changed = True
        if changed:
            self.model = dataclasses.replace(self.model, controllers=MappingProxyType(controllers))

    def _add_section(self, switch):
        """Append the neutral coupled-mode section to the controller (tdb_mode); its centre
        defaults to the first coupled rotor-TDB mode of the baseline at the highest speed."""
        from onboard.codegen.rhs import build_system
        from onboard.codegen.stations import Station
        from onboard.codegen.tdb.config import parse_tdbs
        from onboard.simulate.linearise import Linearizer
        from . import tdb_mode
        frequency = switch.frequency
        mode = None
        if frequency is None:
            tdbs = parse_tdbs(self.model.tdb_tables, self.model.file) if self.model.tdb_tables else []
            if not tdbs:
                raise InputError(self.problem.file, "tdb_mode_damping", switch.controller,
                                 "a model with TDBs (or a fixed tdb_mode_damping.frequency)")
            stations = [Station(f"tdb.{t.name}", t.position) for t in tdbs]
            linearizer = Linearizer(build_system(self.model, extra_stations=stations, tdbs=()))
            mode = tdb_mode.coupled_mode(linearizer, tdb_mode.contact_stiffness(tdbs),
                                         speed=max(self.problem.constraints.speeds))
            frequency = mode.frequency
        if switch.controller not in self.model.controllers:
            raise InputError(self.problem.file, "tdb_mode_damping.controller", switch.controller,
                             f"one of the controllers {sorted(self.model.controllers)}")
        self.model, index = tdb_mode.with_section(self.model, switch.controller, frequency)
        self.section = dict(controller=switch.controller, index=index,
                            fixed=switch.fixed(frequency), baseline_mode=mode)

    def section_values(self, values: dict) -> dict | None:
        """{field: value} of the section for a design (fixed values for non-variables)."""
        if self.section is None:
            return None
        out = dict(self.section["fixed"])
        for name, value in values.items():
            if name.startswith(SECTION_PREFIX):
                out[name.removeprefix(SECTION_PREFIX)] = value
        return out

    def section_parameters(self, values: dict) -> dict:
        """{p name: coefficient} of the section (floats or CasADi expressions)."""
        from . import tdb_mode
        if self.section is None:
            return {}
        return tdb_mode.section_overrides(self.section["controller"], self.section["index"],
                                          self.section_values(values))

    # ------------------------------------------------------------------ design -> p
    def overrides(self, values: dict, perturbation: dict | None = None) -> dict:
        """{parameter name: SI value} of a design (clearance ratios and section expanded),
        then the ``perturbation`` {p name: SI value} on top; ``tdb_clearance_tolerance``
        (``.NAME``) multiplies the design's clearance of every (that) TDB by 1 + value."""
        out = {k: float(v) for k, v in self.section_parameters(values).items()}
        for name, value in values.items():
            if name.startswith(SECTION_PREFIX):
                continue
            if is_clearance_ratio(name):
                tdb = name.removeprefix(CLEARANCE_RATIO).removeprefix(".")
                for t in self.tdbs:
                    if not tdb or t.name == tdb:
                        out[f"tdb.{t.name}.clearance"] = float(value) * self.air_gap[t.name]
            else:
                out[name] = float(value)
        for name, value in (perturbation or {}).items():
            if name == CLEARANCE_TOLERANCE or name.startswith(CLEARANCE_TOLERANCE + "."):
                tdb = name.removeprefix(CLEARANCE_TOLERANCE).removeprefix(".")
                for t in self.tdbs:
                    if not tdb or t.name == tdb:
                        key = f"tdb.{t.name}.clearance"
                        out[key] = out.get(key, t.values["clearance"]) * (1.0 + float(value))
            else:
                out[name] = float(value)
        return out

    def case_parameters(self, case_name: str, values: dict, perturbation: dict | None = None) -> dict:
        """p values {name: SI} of a design in one load case: the scenario's, with the
        design's (and the perturbation's) entries that this case's system reads (e.g. the
        base-acceleration feedforward is left out of a case without base motion, where it
        multiplies 0)."""
        c = self.cases[case_name]
        names = c.read
        return c.simulation.parameter_values(
            {k: v for k, v in self.overrides(values, perturbation).items() if k in names})

    def _limit(self, amb, name, overrides):
        return overrides.get(f"ambs.{amb.name}.{name}", getattr(amb, name))

    # ------------------------------------------------------------------ transient
    def start_state(self, case_name: str, values: dict, perturbation: dict | None = None,
                    parameters: dict | None = None, at: float | None = None) -> np.ndarray:
        """x at the case's start time: the levitated static equilibrium of the design
        (controller and amplifier states at their steady state; :func:`simulate.prepared.
        levitated_state` at the start time's base motion), or the scenario's declared
        initial states when it does not start levitated (AMBs off at t = 0); the spin angle
        is the scenario's at that time (:func:`spin_angle`), so a case started ``settle``
        before its first window meets each shock at the unbalance phase of the full run.
        ``at`` (s): another start time than the case's."""
        c = self.cases[case_name]
        params = parameters if parameters is not None else \
            self.case_parameters(case_name, values, perturbation)
        start = float(c.times[0] if at is None else at)
        if not c.simulation.starts_levitated:
            x = c.system.state_initial.copy()
        else:
            from onboard.simulate.prepared import levitated_state
            x = levitated_state(c.system, c.system.parameter_vector(params), t=start)
        x[c.system.nx - 1] = spin_angle(params, start)   # the unbalance phase of the full run
        return x

    def simulate(self, case_name: str, values: dict, *, times=None, perturbation=None):
        """The compiled run of a load case from its settled start (:meth:`start_state`)
        through ``times`` (default: the case's, from its start time to its end)."""
        c = self.cases[case_name]
        params = self.case_parameters(case_name, values, perturbation)
        times = c.times if times is None else np.asarray(times, dtype=float)
        x0 = self.start_state(case_name, values, parameters=params, at=float(times[0]))
        return c.simulation.run(params, x0=x0, t=times, progress=False)

    def window_series(self, case, result) -> dict:
        """The outputs over the case's windows (samples of every window, in order) and
        ``segments``: the (first, last + 1) sample indices of each window in them.
        ``result``: one run through every window, or a list of runs (one per window, in
        order: design.optimise.restart; a single-element list is one run)."""
        results = list(result) if isinstance(result, (list, tuple)) else [result]
        if len(results) == 1:
            pairs = [(results[0], case.windows)]
        else:
            pairs = [(r, [w]) for r, w in zip(results, case.windows)]
        times, parts, segments, count = [], {name: [] for name in _NEEDED}, [], 0
        for run, windows in pairs:
            keep, segs = window_samples(run.t, windows)
            times.append(run.t[keep])
            segments += [(a + count, b + count) for a, b in segs]
            count += len(keep)
            for name in _NEEDED:
                if name in run.dataset:
                    parts[name].append(np.asarray(run.dataset[name].values)[keep])
        series = {"coords": self.cases[case.name].coords, "time": np.concatenate(times),
                  "segments": segments}
        for name, arrays in parts.items():
            if arrays:
                series[name] = np.concatenate(arrays)
        return series

    def transient(self, values: dict, perturbation: dict | None = None) -> tuple[dict, dict, dict]:
        """(objective values, transient constraints, series per load case)."""
        problem = self.problem
        overrides = self.overrides(values, perturbation)
        series, status = {}, {}
        for case in problem.load_cases:
            if case.windows_from == "settled_state":
                from .restart import run_windows
                runs = [r for _, r in run_windows(self, case, values, perturbation)]
            else:
                runs = [self.simulate(case.name, values, perturbation=perturbation)]
            for result in runs:
                if result.status == "partial":
                    # simulate.integrate turns Ctrl-C/SIGTERM into a partial solution; here
                    # it must stop the tuning run, not be scored as a failed (infeasible) design
                    raise KeyboardInterrupt(f"load case {case.name}: {result.message}")
            failed = [r.status for r in runs if r.status != "completed"]
            status[case.name] = failed[0] if failed else "completed"
            if failed:
                series[case.name] = None
                continue
            series[case.name] = self.window_series(case, runs)
        objectives, g = {}, {}
        for obj in problem.objectives:
            s = series[obj.load_case]
            objectives[obj.label] = math.inf if s is None else true_value(obj, s)
        for case in problem.load_cases:
            s = series[case.name]
            c = problem.constraints
            if c.current_saturation:
                values_g = []
                for j, (amb, line) in enumerate(self.lines):
                    headroom = cons.current_headroom(self._limit(amb, "bias_current", overrides),
                                                     self._limit(amb, "current_min", overrides),
                                                     self._limit(amb, "current_max", overrides),
                                                     c.current_range)
                    values_g.append(math.inf if s is None else
                                    cons.saturation_constraint(s["control_current"][:, j], headroom))
                g[f"current_saturation.{case.name}"] = max(values_g) if values_g else -1.0
            if c.amb_load_capacity:
                values_g = []
                for j, (amb, line) in enumerate(self.lines):
                    cap = cons.amb_capacity(amb.electromagnet, self._limit(amb, "current_min", overrides),
                                            self._limit(amb, "current_max", overrides))
                    values_g.append(math.inf if s is None else
                                    cons.amb_capacity_constraint(s["amb_force"][:, j], cap))
                g[f"amb_load_capacity.{case.name}"] = max(values_g) if values_g else -1.0
            if c.tdb_static_capacity and s is not None and "contact_force_normal" in s:
                tdbs = list(s["coords"]["contact_force_normal"]["tdb"])
                system = self.cases[case.name].system
                params = self.case_parameters(case.name, values, perturbation)
                worst = -1.0
                for j, name in enumerate(tdbs):
                    key = f"tdb.{name}.static_capacity"
                    cap = params.get(key, system.parameter_defaults[system.parameter_names.index(key)])
                    worst = max(worst, cons.tdb_capacity_constraint(s["contact_force_normal"][:, j], cap))
                g[f"tdb_static_capacity.{case.name}"] = worst
            elif c.tdb_static_capacity and s is None:
                g[f"tdb_static_capacity.{case.name}"] = math.inf
        return objectives, g, {"series": series, "status": status}

    # ------------------------------------------------------------------ linear
    def linearisations(self, values: dict, perturbation: dict | None = None):
        lin = self.linear["linearizer"]
        names = set(self.linear["system"].parameter_names)
        overrides = {k: v for k, v in self.overrides(values, perturbation).items() if k in names}
        out = []
        x0 = None
        for speed in self.problem.constraints.speeds:
            l = lin.linearise(overrides, speed=speed, x0=x0)
            x0 = l.equilibrium
            out.append(l)
        return out

    def linear_constraints(self, values: dict, smooth: float | None = None,
                           perturbation: dict | None = None) -> tuple[dict, dict]:
        """(constraints g, details) of stability/damping and zone A over the speed grid."""
        c = self.problem.constraints
        f0, f1, n = c.sensitivity_frequencies
        frequencies = np.geomspace(f0, f1, n)
        g, details = {}, {"speeds_rpm": [s * 60 / (2 * math.pi) for s in c.speeds]}
        try:
            lins = self.linearisations(values, perturbation)
        except Exception as error:  # no equilibrium: as bad as unstable
            details["error"] = " ".join(str(error).split())
            if c.min_damping_ratio is not None:
                g["min_damping_ratio"] = math.inf
            if c.max_sensitivity is not None:
                g["sensitivity_peak"] = math.inf
            return g, details
        summaries = [cons.spectral_summary(l.state_matrix) for l in lins]
        details["spectral_abscissa"] = max(s["spectral_abscissa"] for s in summaries)
        details["min_damping_ratio"] = min(s["min_damping_ratio"] for s in summaries)
        if c.min_damping_ratio is not None:
            g["min_damping_ratio"] = cons.damping_constraint(summaries, c.min_damping_ratio, smooth)
        if c.max_sensitivity is not None:
            peaks, where = [], []
            for speed, l in zip(c.speeds, lins):
                modal = cons.ModalSensitivity(l.state_matrix, l.disturbance_inputs, l.measured_rows)
                if smooth is None:
                    line_peaks = modal.peaks(frequencies)
                    j = int(np.argmax([p for p, _ in line_peaks]))
                    peaks.append(line_peaks[j][0])
                    where.append((line_peaks[j][0], line_peaks[j][1], l.lines[j],
                                  speed * 60 / (2 * math.pi)))
                else:
                    from .objectives import log_sum_exp
                    mag = modal(frequencies)
                    peaks.append(log_sum_exp(mag.ravel(), smooth, 1.0))
                    k, j = np.unravel_index(int(np.argmax(mag)), mag.shape)
                    where.append((float(np.max(mag)), float(frequencies[k]), l.lines[j],
                                  speed * 60 / (2 * math.pi)))
            g["sensitivity_peak"] = cons.sensitivity_constraint(peaks, c.max_sensitivity)
            worst = max(where)
            details.update(sensitivity_peak=worst[0], sensitivity_frequency_hz=worst[1],
                           sensitivity_line=worst[2], sensitivity_speed_rpm=worst[3])
        return g, details

    # ------------------------------------------------------------------ all
    def total(self, objectives: dict) -> float:
        total = 0.0
        for obj in self.problem.objectives:
            case = self.problem.load_case(obj.load_case)
            total += case.weight * obj.weight * objectives[obj.label] / obj.reference
        return total

    def evaluate(self, values: dict, perturbation: dict | None = None, *,
                 robust: bool | None = None) -> dict:
        """Objectives, total and constraints of a design (module docstring). ``perturbation``
        {p name: SI value} is applied after the design's overrides (the contract with the
        robust set, the accelerometer and the report). ``robust`` (default: the problem has
        a [robust] table and no perturbation is given) adds the robust set: the top-level
        objective, objectives and constraints are then the robust statistic, ``"nominal"``
        and ``"robust"`` hold both side by side (:func:`design.optimise.robust.evaluate_robust`)."""
        if robust is None:
            robust = self.problem.robust is not None and perturbation is None
        if robust:
            from .robust import evaluate_robust
            return evaluate_robust(self, values)
        start = time.perf_counter()
        if perturbation:
            from .robust import check_perturbation
            check_perturbation(self, perturbation)
        objectives, g, extra = self.transient(values, perturbation)
        g_lin, details = self.linear_constraints(values, perturbation=perturbation) \
            if self.linear else ({}, {})
        g.update(g_lin)
        result = {"objective": self.total(objectives), "objectives": objectives,
                  "constraints": g, "details": details, "status": extra["status"],
                  "wall_time": time.perf_counter() - start}
        return result


def penalised(result: dict, penalty: float, enforced=None) -> float:
    """Objective + penalty * sum (e + e^2), e = max(0, g) (the global search's merit
    function: the linear term makes a small violation, e.g. |S| = 3.2 against 3, cost
    penalty * 0.07 rather than the negligible penalty * 0.004 of a pure quadratic); a
    non-finite value (diverged load case) gives 1e12. ``enforced(name) -> bool`` selects the
    constraints that count (default: all)."""
    value = result["objective"]
    excess = [max(0.0, g) for name, g in result["constraints"].items()
              if enforced is None or enforced(name)]
    if not math.isfinite(value) or not all(math.isfinite(e) for e in excess):
        return 1e12
    return float(value + penalty * sum(e + e * e for e in excess))
