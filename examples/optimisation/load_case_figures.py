"""Figures of docs/optimisation_cases.md: the academic rig's 3.1 G shock case at 9500 rpm
(shocks 1 - 3, the baseline controller of the model file, the file's own TDB clearances).

- contact in the first 50 ms from the undeflected rotor (the former load-case start) and
  from the settled start (levitated equilibrium);
- one evaluation's wall time of the shock case (transient only, compiled library loaded,
  median of three): the former start (undeflected, 0 - 3.1 s), the settled start from 0, and
  the settled start 0.3 s before shock 1 (``settle = "0.3 s"``, 0.7 - 3.1 s);
- peak DE / NDE loads over the 80 ms windows of shocks 1 - 3 (``shock_windows = "80 ms"``),
  and the contact impulse and RMS load there;
- a robust set (DE friction_dry 0.2 / 0.3, clearance tolerance -10 / +10 %: grid of 4,
  worst with the nominal) for the wall time of a robust evaluation.

Run: python3 examples/optimisation/load_case_figures.py
"""

import os
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from onboard.design.optimise.evaluate import Evaluator
from onboard.design.optimise.problem import load_problem

ROOT = Path(__file__).resolve().parents[2]
MODEL = ROOT / "examples/academic_rig/model.toml"
SHOCK = ROOT / "examples/academic_rig/scenarios/shock_9500rpm.toml"


def problem(folder: Path, case: str, robust: str = "") -> Path:
    text = f'''model = "{MODEL}"
[[variables]]
name = "controllers.augmented_pid.proportional_gain"
lower = "1500 A/m"
upper = "2700 A/m"
scale = "log"
[[load_cases]]
name = "shock"
scenario = "{SHOCK}"
end = "3.1 s"
{case}
'''
    for kind in ("peak_contact_load", "contact_impulse", "rms_contact_load"):
        for tdb in ("DE", "NDE"):
            text += f'[[objectives]]\nkind = "{kind}"\nload_case = "shock"\ntdb = "{tdb}"\n'
    text += ('[constraints]\nspeeds = ["9500 rpm", "9500 rpm"]\nspeed_points = 1\n'
             'current_saturation = "report"\n' + robust)
    path = folder / f"problem_{abs(hash(case + robust))}.toml"
    path.write_text(text)
    return path


def wall(function, repeat=3) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main():
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    folder = Path(tempfile.mkdtemp())
    ev0 = Evaluator(load_problem(problem(folder, 'shock_windows = "80 ms"')), linear=False)
    ev3 = Evaluator(load_problem(problem(folder, 'shock_windows = "80 ms"\nsettle = "0.3 s"')),
                    linear=False)
    values = ev0.baseline
    case = ev0.cases["shock"]
    params = ev0.case_parameters("shock", values)

    def former():
        return case.simulation.run(params, x0=case.system.state_initial.copy(), t=case.times,
                                   progress=False)

    runs = {"undeflected": former(), "settled": ev0.simulate("shock", values)}
    for label, run in runs.items():
        t = run.t
        f = run.dataset["contact_force_normal"]
        early = t <= 0.05
        print(f"{label} start, max contact in 0 - 50 ms: "
              + ", ".join(f"{n} {float(f.sel(tdb=n).values[early].max()):.2f} N" for n in ("DE", "NDE")))
    ev0.simulate("shock", values)
    ev3.simulate("shock", values)
    print(f"wall, former start (undeflected, 0 - 3.1 s): {wall(former):.2f} s")
    print(f"wall, settled start from 0 (0 - 3.1 s): {wall(lambda: ev0.transient(values)):.2f} s")
    print(f"wall, settled start, settle 0.3 s (0.7 - 3.1 s): {wall(lambda: ev3.transient(values)):.2f} s")
    for label, ev in (("start 0", ev0), ("settle 0.3 s", ev3)):
        objectives = ev.transient(values)[0]
        print(f"baseline, shocks 1 - 3 windows of 80 ms ({label}): "
              + ", ".join(f"{k} {v:.4g}" for k, v in objectives.items()))
    run = runs["settled"]
    for n in ("DE", "NDE"):
        f = run.dataset["contact_force_normal"].sel(tdb=n).values
        peaks = [float(f[(run.t >= a - 1e-12) & (run.t <= b + 1e-12)].max())
                 for a, b in ev0.problem.load_cases[0].windows]
        print(f"settled start from 0, {n} peak per shock window: "
              + " / ".join(f"{x:.2f}" for x in peaks) + " N")
    former_run = runs["undeflected"]
    f = former_run.dataset["contact_force_normal"]
    window = (former_run.t >= 0.99) & (former_run.t <= 3.1)
    print("former start, window 0.99 - 3.1 s: " + ", ".join(
        f"{n} {float(f.sel(tdb=n).values[window].max()):.4g} N" for n in ("DE", "NDE")))
    robust = '''[robust]
[[robust.perturbations]]
name = "tdb.DE.friction_dry"
values = [0.2, 0.3]
[[robust.perturbations]]
name = "tdb_clearance_tolerance"
values = [-0.1, 0.1]
'''
    evr = Evaluator(load_problem(problem(folder, 'shock_windows = "80 ms"\nsettle = "0.3 s"',
                                         robust)), linear=False)
    evr.evaluate(values)
    start = time.perf_counter()
    result = evr.evaluate(values)
    print(f"robust evaluation (4 members + nominal, serial): {time.perf_counter() - start:.2f} s")
    for key in ("peak_contact_load.shock.DE", "peak_contact_load.shock.NDE"):
        print(f"  {key}: nominal {result['nominal']['objectives'][key]:.4g}, "
              f"worst {result['robust']['objectives'][key]:.4g}, members "
              + ", ".join(f"{m['objectives'][key]:.4g}" for m in result["robust"]["members"]))
    print("  members:", [m["perturbation"] for m in result["robust"]["members"]])


if __name__ == "__main__":
    np.set_printoptions(precision=4)
    main()
