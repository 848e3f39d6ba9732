"""Speed benchmark of issue 4 (item 8): the shock benchmark of issue 3 with both TDBs active
and contact happening, and the rotor drop at rest; wall time per simulated second, one core.

Cases (``examples/models/benchmark_amb_rotor_tdb.toml``: the issue-3 benchmark rotor, 40
elements, 10 modes, nonlinear AMBs, augmented PIDs, plus two TDBs with the seed's contact
law, Stribeck friction and spin-up):

``shock``  9500 rpm, gravity, unbalance, 3 G vertical half-sine shocks of 20 ms every 0.2 s
           from 0.3 s (as bench/bench_shock.py), AMBs on: each shock throws the rotor onto
           the TDBs (the clearance is 108 / 98 um);
``drop``   rotor at rest, AMBs cut at 0.2 s, the rotor falls onto the TDBs and settles.

Both start from the levitated static equilibrium. For each case: a fixed-step RK4 reference at 1 us (checked against 0.5 us), then each
candidate setting with the wall and CPU time per simulated second (best of ``--repeat``), the
numbers of steps and rejected steps, the error of the peak AMB force and of the peak TDB
normal force against the reference. Target (issue 3/4): <= 0.05 s per simulated second with
the peak AMB force within 1 % of the reference. No assertion: figures go to bench/RESULTS.md.

    python3 bench/bench_tdb.py [--duration 1.0] [--repeat 3] [--quick]
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "examples" / "models" / "benchmark_amb_rotor_tdb.toml"
G = 9.80665


def build(case: str, duration: float):
    from onboard.codegen.base_motion import BaseMotion, ShockTrain
    from onboard.codegen.model import load_model
    from onboard.codegen.rhs import build_system

    model = load_model(MODEL)
    if case == "shock":
        n_pulses = max(1, int((duration - 0.3) / 0.2) + 1)
        motion = BaseMotion((ShockTrain("shock", "z0", "half_sine", 3 * G, 0.02,
                                        count=n_pulses, period=0.2, start_time=0.3),))
    else:
        motion = BaseMotion(())
    start = time.perf_counter()
    system = build_system(model, base_motion=motion)
    return model, system, time.perf_counter() - start


def state_scaled_atol(system, displacement: float) -> np.ndarray:
    """Per-state absolute tolerance (:func:`simulate.run.state_tolerances`)."""
    from onboard.simulate.run import state_tolerances
    return state_tolerances(system, displacement)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=1.0, help="simulated time (s)")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="fewer candidate settings")
    parser.add_argument("--case", choices=("shock", "drop", "both"), default="both")
    args = parser.parse_args(argv)

    os.environ.setdefault("OMP_NUM_THREADS", "1")
    os.environ["ONBOARD_CACHE_DIR"] = tempfile.mkdtemp(prefix="onboard-bench-cache-")
    from onboard.codegen.compile import compile_system, cpu_identity, default_flags
    from onboard.simulate.integrate import SolverSettings, integrate

    print(f"machine: {cpu_identity()}, {os.cpu_count()} cpus, load {os.getloadavg()[0]:.2f}, "
          f"python {platform.python_version()}, one process, one thread")
    cases = ("shock", "drop") if args.case == "both" else (args.case,)
    for case in cases:
        model, system, build_time = build(case, args.duration)
        print(f"\n== case {case}: {MODEL.name}, {system.n_modes} modes, nx = {system.nx}, "
              f"np = {system.np}, rhs {system.rhs.n_instructions()} SX instructions; "
              f"build {build_time:.2f} s")
        start = time.perf_counter()
        functions, library = compile_system(system.rhs, system.outputs, system.structure_key)
        print(f"compile (cold cache, flags {' '.join(default_flags())}): "
              f"{time.perf_counter() - start:.2f} s")
        overrides = {"speed": 9500 * 2 * math.pi / 60} if case == "shock" else \
            {"ambs.DE.shutdown_time": 0.2, "ambs.NDE.shutdown_time": 0.2}
        p = system.parameter_vector(overrides)
        # levitated static equilibrium, as the TDB scenarios (simulate.run.levitated_state):
        # from the undeflected state the AMBs' catch transient would touch the NDE TDB
        from onboard.simulate.prepared import levitated_state
        x0 = levitated_state(system, p)
        output_step = 1e-4 if case == "shock" else 5e-5
        t_out = np.arange(0.0, args.duration + 0.5 * output_step, output_step)
        names = [spec.name for spec in system.output_layout]
        sizes = [spec.size for spec in system.output_layout]

        def block(y, name):
            offset = int(np.sum(sizes[:names.index(name)]))
            return y[:, offset:offset + sizes[names.index(name)]]

        t_from = 0.3 if case == "shock" else 0.2

        def peaks(sol):
            window = t_out >= t_from
            return (float(np.max(np.abs(block(sol.y, "amb_force")[window]))),
                    float(np.max(block(sol.y, "contact_force_normal")[window])))

        def run(settings, repeat):
            best, best_cpu, sol = math.inf, math.inf, None
            for _ in range(repeat):
                start, start_cpu = time.perf_counter(), time.process_time()
                sol = integrate(functions, library, t_out, x0, p, settings, chunk_outputs=1000)
                best = min(best, time.perf_counter() - start)
                best_cpu = min(best_cpu, time.process_time() - start_cpu)
            return best, best_cpu, sol

        wall, _, reference = run(SolverSettings(method="rk4", step=1e-6), 1)
        ref_amb, ref_contact = peaks(reference)
        _, _, finer = run(SolverSettings(method="rk4", step=5e-7), 1)
        fine_amb, fine_contact = peaks(finer)
        contact = block(reference.y, "contact_force_normal")
        print(f"reference rk4 h = 1 us: {reference.status}, {reference.n_steps} steps, "
              f"{wall:.2f} s; peak |amb_force| {ref_amb:.4f} N, peak contact force "
              f"{ref_contact:.3f} N (in contact {100 * np.mean(contact > 0):.1f} % of the "
              f"samples); rk4 0.5 us differs by {abs(fine_amb / ref_amb - 1) * 100:.1e} % "
              f"(AMB) and {abs(fine_contact / ref_contact - 1) * 100:.1e} % (contact)")

        scaled = state_scaled_atol(system, 1e-9)
        candidates = [("dopri5", dict(rtol=1e-3, atol=1e-7)),
                      ("dopri5", dict(rtol=1e-4, atol=1e-8)),
                      ("dopri5", dict(rtol=1e-5, atol=1e-9)),
                      ("dopri5", dict(rtol=1e-6, atol=1e-9)),
                      ("dopri5", dict(rtol=1e-4, atol="per-state 1e-8")),
                      ("dopri5", dict(rtol=1e-3, atol="per-state 1e-8")),
                      ("dopri5", dict(rtol=1e-5, atol="per-state 1e-9")),
                      ("rk4", dict(step=5e-6)), ("rk4", dict(step=2e-5))]
        if args.quick:
            candidates = candidates[:2] + candidates[4:6]
        print(f"{'method':8s} {'settings':30s} {'steps':>8s} {'rejected':>8s} {'wall s/s':>9s} "
              f"{'cpu s/s':>9s} {'AMB peak err %':>14s} {'contact peak err %':>18s}")
        for method, options in candidates:
            settings_options = dict(options)
            atol = settings_options.get("atol")
            if isinstance(atol, str):
                settings_options["atol"] = state_scaled_atol(system, float(atol.split()[-1]))
            settings = SolverSettings(method=method, **settings_options)
            wall, cpu, sol = run(settings, args.repeat)
            if sol.status != "completed":
                print(f"{method:8s} {str(options):30s} {sol.status}: {sol.message}")
                continue
            amb_peak, contact_peak = peaks(sol)
            text = ", ".join(f"{k}={v:g}" if not isinstance(v, str) else f"{k}={v}"
                             for k, v in options.items())
            print(f"{method:8s} {text:30s} {sol.n_steps:8d} {sol.n_rejected:8d} "
                  f"{wall / args.duration:9.4f} {cpu / args.duration:9.4f} "
                  f"{abs(amb_peak / ref_amb - 1) * 100:14.1e} "
                  f"{abs(contact_peak / ref_contact - 1) * 100:18.1e}")
        del scaled
    return 0


if __name__ == "__main__":
    sys.exit(main())
