"""The whole tuning run behind ``onboard tune``: baseline, global search, gradient solver,
tuned model file, report. Ctrl-C or SIGTERM during a solver keeps the log and writes the best
design so far (model file and report, marked partial); the command exits 130. The signals are
recorded as a stop request (:mod:`simulate.interrupt`) and honoured at the solvers' safe
points, so that none is lost inside a CasADi call."""

from __future__ import annotations

import json
import time
from pathlib import Path

from onboard.simulate import interrupt

from .evaluate import penalised
from .refine import IterationCallback
from .global_search import baseline_values, evaluator_for, feasible, global_search
from .log import IterationLog, read_memo
from .model_writer import write_tuned_model
from .problem import load_problem
from .report import write_report
from .screen import with_stability


class StopWhenRequested(IterationCallback):
    """IPOPT ``iteration_callback``: returns 1 (IPOPT ends with User_Requested_Stop) once a
    stop request is pending (:mod:`simulate.interrupt`), 0 otherwise. Its inputs are the
    NLP solver's outputs (x of ``n`` variables, f, ...); only the flag is read."""

    def __init__(self, n: int):
        super().__init__(n, 0, lambda named: interrupt.requested(), name="stop_when_requested")


def model_overrides(evaluator, values: dict) -> tuple[dict, dict]:
    """({dotted model-file name: SI value}, {name: unit}) of a design."""
    system = next(iter(evaluator.cases.values())).system
    units = dict(zip(system.parameter_names, system.parameter_units))
    overrides = evaluator.overrides(values)
    return overrides, {k: units.get(k, "1") for k in overrides}


def tune(problem_path, out_dir, *, scheduler=None, workers=None, global_search_on=True,
         gradient_on=True, figures=True, progress=print, resume=None, seeds=None) -> dict:
    """``resume``: an iteration log of an earlier (interrupted) run of the same problem; its
    global-search evaluations are reused, not recomputed (memoised on the exact decision
    vector; the search has fixed seeds, so the same points recur). ``seeds``: one global
    search start per seed (default: the problem's ``seed`` and ``starts``). SIGINT and
    SIGTERM stop the run, keep the log, write the best design so far and mark
    summary/report partial."""
    start = time.perf_counter()
    problem = load_problem(problem_path)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    evaluator = evaluator_for(str(problem.file))
    memo = read_memo(resume) if resume else {}
    log = IterationLog(problem, out / "iterations.csv")
    baseline, base_result = _baseline(problem, evaluator, log, progress)
    timings, solver_info, interrupted = _solve(
        problem, evaluator, log, baseline, memo, progress, scheduler=scheduler,
        workers=workers, global_search_on=global_search_on, gradient_on=gradient_on,
        seeds=seeds)
    if interrupted:
        progress("interrupted: writing the best design so far")
    best = log.best
    tuned_values = best["values"]
    # the global search logs flat rows; evaluate the best design in full (details included)
    tuned_result = with_stability(best["result"] if "details" in best["result"]
                                  else evaluator.evaluate(tuned_values))
    note = (f"best of {len(log.rows)} evaluations ({best['solver']}), merit {best['merit']:.6g}"
            + (" - PARTIAL: run interrupted" if interrupted else ""))
    tuned_model, note = _write_tuned_model(problem, evaluator, tuned_values, out, note)
    log.close()
    timings["total_s"] = time.perf_counter() - start
    notes = [note, "timings: " + ", ".join(f"{k} {v:.1f}" for k, v in timings.items())]
    if "gradient" in solver_info:
        g = solver_info["gradient"]
        notes.append(f"gradient solver (IPOPT, AD through {g['steps_per_window']} RK4 steps): "
                     f"{g['status']}, {g['iterations']} iterations, surrogate {g['surrogate']:.4g}, "
                     f"{g['solve_time']:.1f} s")
    convergence = solver_info.get("global", {}).get("convergence")
    report = write_report(out, problem, evaluator, {"baseline": base_result, "tuned": tuned_result},
                          {"baseline": baseline, "tuned": tuned_values},
                          {"baseline": problem.model, "tuned": tuned_model}, log=log,
                          notes=notes, figures=figures, partial=interrupted,
                          convergence=convergence)
    summary = _summary(problem, log, baseline, base_result, tuned_values, tuned_result,
                       resume=resume, interrupted=interrupted, timings=timings,
                       solver_info=solver_info, tuned_model=tuned_model, report=report, out=out)
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=_json_default))
    progress(f"tuned ({best['solver']}): objective {tuned_result['objective']:.4g}; wrote {tuned_model}, {report}")
    return summary


def _baseline(problem, evaluator, log, progress) -> tuple[dict, dict]:
    """(values, result) of the model file's design, logged as the run's first row."""
    enforced = problem.constraints.enforced
    baseline = baseline_values(problem)
    base_result = with_stability(evaluator.evaluate(baseline))
    log.add("baseline", 0, baseline, base_result,
            penalised(base_result, problem.global_search.penalty, enforced),
            feasible(base_result, enforced))
    progress(f"baseline: objective {base_result['objective']:.4g}, "
             + ", ".join(f"{k} {v:.4g}" for k, v in base_result["objectives"].items()))
    return baseline, base_result


def _solve(problem, evaluator, log, baseline, memo, progress, *, scheduler, workers,
           global_search_on, gradient_on, seeds=None) -> tuple[dict, dict, bool]:
    """The global search then the gradient solver, each when enabled; returns (timings s,
    solver information, interrupted).

    SIGINT/SIGTERM are recorded (simulate.interrupt), not raised where CasADi may swallow
    them: the global search stops at its next point or wait (design.sweep), IPOPT at its
    next iteration (StopWhenRequested), a compiled transient after its chunk (partial run,
    which Evaluator.transient turns into KeyboardInterrupt)."""
    timings, interrupted, solver_info = {}, False, {}
    with interrupt.stop_requests():
        try:
            if global_search_on and problem.global_search.generations >= 0:
                t0 = time.perf_counter()
                solver_info["global"] = global_search(problem, log, scheduler=scheduler,
                                                      workers=workers, progress=progress,
                                                      memo=memo, seeds=seeds)
                timings["global_search_s"] = time.perf_counter() - t0
            if gradient_on and problem.gradient.iterations > 0 and not interrupt.requested():
                from .transient_gradient import gradient_solve
                t0 = time.perf_counter()
                start_values = log.best["values"] if log.best and log.best["solver"] != "baseline" else {
                    v.name: min(max(baseline[v.name], v.lower), v.upper) for v in problem.variables}
                # held here: nlpsol keeps no Python reference to the callback object
                stop = StopWhenRequested(len(problem.variables))
                gradient = gradient_solve(evaluator, start_values, log, progress=progress,
                                          iteration_callback=stop)
                solver_info["gradient"] = {k: v for k, v in gradient.items() if k != "result"}
                timings["gradient_s"] = time.perf_counter() - t0
        except KeyboardInterrupt:
            interrupted = True
        interrupted = interrupted or interrupt.requested()
    return timings, solver_info, interrupted


def _write_tuned_model(problem, evaluator, values, out, note) -> tuple[Path, str]:
    """Write ``<model stem>_tuned.toml`` of the design ``values`` (a coupled-mode section
    design as an appended filter); returns (its path, the note with the section's values)."""
    overrides, units = model_overrides(evaluator, values)
    append = None
    if evaluator.section is not None:
        from .tdb_mode import section_table
        section = evaluator.section_values(values)
        coefficients = set(evaluator.section_parameters(values))
        overrides = {k: v for k, v in overrides.items() if k not in coefficients}
        append = {evaluator.section["controller"]: [section_table(
            {k: float(v) for k, v in section.items()})]}
        note += ("\ncoupled rotor-TDB mode section (design.optimise.tdb_mode): "
                 + ", ".join(f"{k} {float(v):.6g}" for k, v in section.items()))
    tuned_model = write_tuned_model(problem.model, overrides, units,
                                    out / f"{Path(problem.model).stem}_tuned.toml", note,
                                    append_filters=append)
    return tuned_model, note


def _summary(problem, log, baseline, base_result, tuned_values, tuned_result, *, resume,
             interrupted, timings, solver_info, tuned_model, report, out) -> dict:
    """The content of ``summary.json``: both designs, the evaluation counts, the files."""
    best = log.best
    return {"baseline": {"values": baseline, "objectives": base_result["objectives"],
                         "constraints": base_result["constraints"],
                         "details": base_result["details"]},
            "tuned": {"values": tuned_values, "objectives": tuned_result["objectives"],
                      "constraints": tuned_result["constraints"],
                      "details": tuned_result["details"],
                      "solver": best["solver"], "merit": best["merit"],
                      "feasible": feasible(tuned_result, problem.constraints.enforced)},
            "evaluations": len(log.rows), "computed_evaluations": len(log.rows) - log.reused,
            "reused_evaluations": log.reused, "resumed_from": str(resume) if resume else None,
            "global_search": _search_summary(solver_info.get("global")),
            "interrupted": interrupted, "partial": interrupted, "timings": timings,
            "solvers": {name: {k: v for k, v in info.items() if k not in ("starts", "convergence")}
                        for name, info in solver_info.items()},
            "model": str(tuned_model), "report": str(report),
            "log": str(out / "iterations.csv")}


def _search_summary(info) -> dict | None:
    """The global search's convergence evidence for summary.json: verdict, what is missing,
    spread, per start (seed, best objective, feasible, active constraints, generations,
    stop reason, designs, screened, transient evaluations, share feasible, seconds per
    evaluation) and the share of the transient evaluations that were of feasible designs."""
    if not info:
        return None
    c = info["convergence"]
    keys = ("seed", "objective", "feasible", "active", "at_bounds", "generations", "stop",
            "trials", "initial_screened", "screened", "evaluated", "evaluated_feasible", "computed", "wall_time_s",
            "seconds_per_evaluation", "history")
    return {"verdict": c["verdict"], "missing": c["missing"], "notes": c["notes"],
            "spread": c["spread"], "agreement": c["agreement"],
            "active_tolerance": c["active_tolerance"], "seeds": info["seeds"],
            "designs": c["trials"], "screened": c["screened"],
            "initial_screened": c["initial_screened"],
            "transient_evaluations": c["evaluated"],
            "feasible_transient_evaluations": c["evaluated_feasible"],
            "feasible_share": c["feasible_share"],
            "starts": [{k: s[k] for k in keys} for s in c["starts"]]}


def _json_default(value):
    try:
        return float(value)
    except (TypeError, ValueError):
        return str(value)
