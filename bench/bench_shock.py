"""Speed benchmark of issue 3: wall time per simulated second, one core.

The 40-element rotor on two AMBs (nonlinear force eq. 2.17, augmented PIDs with a lead-lag
and a low-pass, amplifiers, saturation), reduced on 10 modes
(``examples/models/benchmark_amb_rotor.toml``), at 9500 rpm with its unbalance and gravity,
under a train of 3 G vertical half-sine shocks of 20 ms (seed 4.3.2 uses 20 ms shocks).

Printed: build time, cold compile time (fresh cache), then for each integration method the
wall time per simulated second (best of ``--repeat``) and the error of the peak AMB force
(over all four action lines, during the shocks) against a fixed-step RK4 reference at 1 us.
Targets (issue 3): <= 0.05 s per simulated second with the peak AMB force within 1 % of the
reference; compile < 30 s. No assertion: the figures go into bench/RESULTS.md.

    python3 bench/bench_shock.py [--duration 1.0] [--repeat 3] [--quick] [--methods dopri5,etdrk4]
"""

from __future__ import annotations

import argparse
import math
import os

# one thread for OpenMP / BLAS, set before numpy loads OpenBLAS (setting it later in main()
# is too late: OpenBLAS reads it when loaded)
for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "examples" / "models" / "benchmark_amb_rotor.toml"
G = 9.80665


def build(duration: float):
    from onboard.codegen.base_motion import BaseMotion, ShockTrain
    from onboard.codegen.model import load_model
    from onboard.codegen.rhs import build_system

    model = load_model(MODEL)
    n_pulses = max(1, int((duration - 0.3) / 0.2) + 1)
    shocks = ShockTrain("shock", "z0", "half_sine", 3 * G, 0.02, count=n_pulses, period=0.2,
                        start_time=0.3)
    start = time.perf_counter()
    system = build_system(model, base_motion=BaseMotion((shocks,)))
    return model, system, time.perf_counter() - start


def peak_force(t, force, t_from):
    window = t >= t_from
    return float(np.max(np.abs(force[window])))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=1.0, help="simulated time (s)")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="fewer candidate settings")
    parser.add_argument("--methods", default="",
                        help="only these methods, comma separated (e.g. dopri5,etdrk4)")
    args = parser.parse_args(argv)

    cache = tempfile.mkdtemp(prefix="onboard-bench-cache-")
    os.environ["ONBOARD_CACHE_DIR"] = cache
    from onboard.codegen.compile import compile_system, default_flags
    from onboard.simulate.integrate import SolverSettings, integrate

    model, system, build_time = build(args.duration)
    from onboard.codegen.compile import cpu_identity
    print(f"machine: {cpu_identity()}, {os.cpu_count()} cpus, load {os.getloadavg()[0]:.2f}, "
          f"python {platform.python_version()}, one process, one thread")
    print(f"model: {MODEL.name}: {system.n_modes} modes, nx = {system.nx}, np = {system.np}, "
          f"rhs {system.rhs.n_instructions()} SX instructions, outputs "
          f"{system.outputs.n_instructions()}")
    print(f"build (assembly, reduction, CasADi graph): {build_time:.2f} s")
    start = time.perf_counter()
    functions, library = compile_system(system.rhs, system.outputs, system.structure_key)
    total = time.perf_counter() - start
    print(f"compile (cold cache, flags {' '.join(default_flags())}): C generation "
          f"{library.codegen_time:.2f} s + compiler {library.compile_time:.2f} s "
          f"(total with loading {total:.2f} s)")
    start = time.perf_counter()
    compile_system(system.rhs, system.outputs, system.structure_key)
    print(f"compile (warm cache): {time.perf_counter() - start:.3f} s")

    p = system.parameter_vector({"speed": 9500 * 2 * math.pi / 60})
    x0 = system.state_initial
    output_step = 1e-4
    t_out = np.arange(0.0, args.duration + 0.5 * output_step, output_step)
    names = [spec.name for spec in system.output_layout]
    sizes = [spec.size for spec in system.output_layout]
    offset = int(np.sum(sizes[:names.index("amb_force")]))
    n_force = sizes[names.index("amb_force")]

    def run(settings):
        """Best wall time and best CPU time (process_time: immune to other processes on a
        shared machine) over the repeats."""
        best, best_cpu, sol = math.inf, math.inf, None
        for _ in range(args.repeat):
            start, start_cpu = time.perf_counter(), time.process_time()
            sol = integrate(functions, library, t_out, x0, p, settings, chunk_outputs=1000)
            best = min(best, time.perf_counter() - start)
            best_cpu = min(best_cpu, time.process_time() - start_cpu)
        return best, best_cpu, sol

    start = time.perf_counter()
    reference = integrate(functions, library, t_out, x0, p,
                          SolverSettings(method="rk4", step=1e-6), chunk_outputs=1000)
    ref_time = time.perf_counter() - start
    ref_force = reference.y[:, offset:offset + n_force]
    ref_peak = peak_force(t_out, ref_force, 0.3)
    ref_peak_all = peak_force(t_out, ref_force, 0.0)
    print(f"reference rk4 h = 1 us: {reference.status}, {reference.n_steps} steps, "
          f"{ref_time:.2f} s; peak |amb_force| during the shocks {ref_peak:.4f} N "
          f"(whole run {ref_peak_all:.4f} N)")

    candidates = [("dopri5", dict(rtol=1e-3, atol=1e-7)), ("dopri5", dict(rtol=1e-4, atol=1e-8)), ("dopri5", dict(rtol=1e-5, atol=1e-9)),
                  ("dopri5", dict(rtol=1e-6, atol=1e-10)), ("dopri5", dict(rtol=1e-8, atol=1e-12)),
                  ("rk4", dict(step=5e-6)), ("rk4", dict(step=2e-5)), ("rk5", dict(step=5e-6)),
                  ("rk5", dict(step=2e-5)), ("cvodes", dict(rtol=1e-6, atol=1e-10)),
                  ("etdrk4", dict(rtol=1e-3, atol=1e-7)), ("etdrk4", dict(rtol=1e-2, atol=1e-6)),
                  ("etdrk4", dict(rtol=1e-1, atol=1e-5))]
    if args.quick:
        candidates = candidates[:4] + [candidates[5]]
    if args.methods:
        candidates = [c for c in candidates if c[0] in args.methods.split(",")]
    print(f"{'method':8s} {'settings':28s} {'steps':>8s} {'rejected':>8s} {'wall s/s':>9s} "
          f"{'cpu s/s':>9s} "
          f"{'peak err %':>10s} {'max err/peak %':>14s}")
    for method, options in candidates:
        settings = SolverSettings(method=method, **options)
        if method == "cvodes":
            functions_cv, library_cv = compile_system(system.rhs, system.outputs,
                                                      system.structure_key, jacobian=True)
            start, start_cpu = time.perf_counter(), time.process_time()
            sol = integrate(functions_cv, library_cv, t_out, x0, p, settings, chunk_outputs=2000)
            wall, cpu = time.perf_counter() - start, time.process_time() - start_cpu
        else:
            wall, cpu, sol = run(settings)
        if sol.status != "completed":
            print(f"{method:8s} {str(options):28s} {sol.status}: {sol.message}")
            continue
        force = sol.y[:, offset:offset + n_force]
        peak_err = abs(peak_force(t_out, force, 0.3) - ref_peak) / ref_peak * 100
        max_err = float(np.max(np.abs(force - ref_force))) / ref_peak * 100
        text = ", ".join(f"{k}={v:g}" for k, v in options.items())
        print(f"{method:8s} {text:28s} {sol.n_steps:8d} {sol.n_rejected:8d} "
              f"{wall / args.duration:9.4f} {cpu / args.duration:9.4f} {peak_err:10.1e} "
              f"{max_err:14.1e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
