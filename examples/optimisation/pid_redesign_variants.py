"""Variants of the academic-rig PID redesign (issue 7) that separate what lowers the peak DE
load: the ten 3.1 G shocks (0 - 11 s) at the model file's own TDB clearances (108 / 98 um,
not the mean clearance ratio of examples/pid_redesign.py's "model clearances" row) for the
baseline, the tuned controller, the baseline with only the tuned feedforward gain, the tuned
controller without feedforward and the baseline with the rigid-rotor cancelling gain
-(m / 2) / |k_i|; the coupled rotor-TDB modes with contact at the DE TDB only; the wall time
of one evaluation of the problem (three load cases + linear constraints).

    python3 examples/optimisation/pid_redesign_variants.py [--out DIR]

Reads DIR/summary.json (default examples/optimisation/pid_redesign, written by
examples/pid_redesign.py) and writes DIR/variants.md and DIR/variants.json.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
EXAMPLES = HERE.parent
sys.path.insert(0, str(EXAMPLES.parent))
sys.path.insert(0, str(EXAMPLES))

RPM = 2 * math.pi / 60
FEEDFORWARD = "controllers.augmented_pid.base_acceleration_gain"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(HERE / "pid_redesign"))
    args = parser.parse_args(argv)
    out = Path(args.out)
    start = time.perf_counter()
    from onboard.codegen import amb
    from onboard.codegen.assembly import assemble_model
    from onboard.codegen.model.load import load_model
    from onboard.codegen.rhs import build_system
    from onboard.codegen.stations import Station
    from onboard.codegen.tdb.config import parse_tdbs
    from onboard.simulate.linearise import Linearizer
    from onboard.design.optimise import tdb_mode
    from onboard.design.optimise.global_search import baseline_values, evaluator_for
    from onboard.design.optimise.problem import CLEARANCE_RATIO
    from pid_redesign import full_shock_peaks

    problem_file = str((EXAMPLES / "pid_redesign.toml").resolve())
    evaluator = evaluator_for(problem_file)
    model = evaluator.model
    baseline = baseline_values(evaluator.problem)
    tuned = json.loads((out / "summary.json").read_text())["tuned"]["values"]

    mass = assemble_model(model).total_mass
    electromagnet = model.ambs[0].electromagnet
    k_i = float(amb.current_stiffness(electromagnet, model.ambs[0].bias_current))
    rigid = 0.5 * mass / k_i

    def at_file_clearances(values, **changes):
        v = {k: x for k, x in values.items() if k != CLEARANCE_RATIO}
        v.update(changes)
        return v

    designs = {
        "baseline": at_file_clearances(baseline),
        "tuned controller": at_file_clearances(tuned),
        f"baseline + tuned K_ff ({tuned[FEEDFORWARD]:.4f})":
            at_file_clearances(baseline, **{FEEDFORWARD: tuned[FEEDFORWARD]}),
        "tuned controller without K_ff": at_file_clearances(tuned, **{FEEDFORWARD: 0.0}),
        f"baseline + rigid-rotor K_ff ({rigid:.4f})":
            at_file_clearances(baseline, **{FEEDFORWARD: rigid}),
    }
    shocks = {label: full_shock_peaks(evaluator, v) for label, v in designs.items()}

    t0 = time.perf_counter()
    evaluator.evaluate(baseline)
    evaluation_s = time.perf_counter() - t0

    tdbs = parse_tdbs(model.tdb_tables, model.file)
    stations = [Station(f"tdb.{t.name}", t.position) for t in tdbs]
    contact = tdb_mode.contact_stiffness(tdbs)
    plain = load_model(evaluator.problem.model)     # the model file's controller, no section
    linearizer = Linearizer(build_system(plain, extra_stations=stations, tdbs=()))
    speed = max(evaluator.problem.constraints.speeds)
    modes = {}
    for label, k in (("both", contact), ("DE only", {"tdb.DE": contact["tdb.DE"]})):
        modes[label] = [dict(frequency=m.frequency, damping_ratio=m.damping_ratio,
                             contact_share=m.contact_share)
                        for m in tdb_mode.contact_modes(linearizer, k, speed=speed,
                                                        max_frequency=400.0)]
    total = time.perf_counter() - start

    clearances = ", ".join(f"{t.name} {1e6 * t['clearance']:.0f} um" for t in tdbs)
    lines = ["# Academic-rig PID redesign: variants", "",
             "Ten 3.1 G shocks (9500 rpm, 0 - 11 s) at the model file's TDB clearances "
             f"({clearances}); "
             f"rigid-rotor K_ff = (m / 2) / k_i, m = {mass:.3f} kg, k_i = {k_i:.2f} N/A:", "",
             "| design | peak DE load (N) | peak NDE load (N) | max abs i_c (A) |", "|---|---|---|---|"]
    for label, c in shocks.items():
        lines.append(f"| {label} | {c['DE']:.1f} | {c['NDE']:.1f} | {c['max_control_current']:.2f} |")
    lines += ["", f"Closed-loop modes below 400 Hz with contact stiffness k_eq = "
                  f"{contact['tdb.DE']:.3g} N/m, baseline controller, {speed / RPM:.0f} rpm "
                  "(contact share 2 d ln f / d ln k):", "",
              "| contact at | frequency (Hz) | damping ratio | contact share |", "|---|---|---|---|"]
    for label, rows in modes.items():
        for m in rows:
            lines.append(f"| {label} | {m['frequency']:.1f} | {m['damping_ratio']:.4f} | "
                         f"{m['contact_share']:.3f} |")
    lines += ["", f"One evaluation of the problem (baseline, three load cases + linear constraints, "
                  f"one process): {evaluation_s:.2f} s. Run time {total:.0f} s "
                  f"(OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', 'unset')})."]
    (out / "variants.md").write_text("\n".join(lines) + "\n")
    (out / "variants.json").write_text(json.dumps(
        {"shocks": shocks, "rigid_feedforward_gain": rigid, "mass_kg": mass, "k_i": k_i,
         "contact_modes": modes, "evaluation_s": evaluation_s, "total_s": total}, indent=1))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
