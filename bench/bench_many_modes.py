"""Many-mode benchmark of issue 12 item 3: CPU time per simulated second against kept modes.

The benchmark rotor with its AMBs replaced by linear bearings of their equivalent stiffness
and damping, with its two TDBs (``bench/benchmark_rotor_linear_bearings_tdb.toml``: every
mode stays stable, unlike the AMB closed loop above 12 modes), at 9500 rpm with its unbalance
and gravity, from the static equilibrium on the bearings, under the 3 G vertical half-sine
shocks of 20 ms of bench/bench_shock.py (every 0.2 s from t = 0.3 s), outputs every 0.1 ms.
The shocks push the journals into their TDBs (contact, friction, race spin-up).

For 10, 20 and 40 kept modes: a fine fixed-step RK4 reference (``--reference-step``), then
dopri5 (the explicit default) at the given tolerances and etdrk4 (simulate/exponential.py)
at them and at 10x, 100x and 1000x looser ones (equal accuracy: the peak errors decide);
printed: steps, rejected, CPU s per simulated second (process_time, best of ``--repeat``:
the machine is shared), the set-up time of etdrk4 (Jacobian, blocks, phi matrices), and the
errors of the peak bearing force and of the peak TDB contact force against the reference.
No assertion: the figures go into bench/RESULTS.md ("Many modes").

    python3 bench/bench_many_modes.py [--duration 1.0] [--modes 10,20,40] [--repeat 2]
"""

from __future__ import annotations

import argparse
import math
import os

# one thread for OpenMP / BLAS, set before numpy loads OpenBLAS (setting it later in main()
# is too late: OpenBLAS reads it when loaded)
for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "bench" / "benchmark_rotor_linear_bearings_tdb.toml"
G = 9.80665


def build(n_modes: int, duration: float):
    from onboard.codegen.base_motion import BaseMotion, ShockTrain
    from onboard.codegen.model import load_model
    from onboard.codegen.rhs import build_system

    count = max(1, int((duration - 0.3) / 0.2) + 1)
    shocks = ShockTrain("shock", "z0", "half_sine", 3 * G, 0.02, count=count, period=0.2,
                        start_time=0.3)
    return build_system(load_model(MODEL), n_modes=n_modes, base_motion=BaseMotion((shocks,)))


def peaks(system, y):
    """(peak |bearing force| over both bearings and axes, peak contact force) in N."""
    out, offset = {}, 0
    for spec in system.output_layout:
        out[spec.name] = y[:, offset:offset + spec.size]
        offset += spec.size
    contact = out.get("contact_force_normal", np.zeros((len(y), 1)))
    return float(np.max(np.abs(out["bearing_force"]))), float(np.max(np.abs(contact)))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=1.0)
    parser.add_argument("--modes", default="10,20,40")
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--rtol", type=float, default=1e-4)
    parser.add_argument("--atol", type=float, default=1e-8)
    parser.add_argument("--reference-step", type=float, default=2e-6)
    args = parser.parse_args(argv)
    os.environ.setdefault("ONBOARD_CACHE_DIR", tempfile.mkdtemp(prefix="onboard-bench-"))
    from onboard.codegen.compile import compile_system, cpu_identity
    from onboard.simulate.integrate import Integrator, SolverSettings, integrate
    from onboard.simulate.prepared import levitated_state

    print(f"machine: {cpu_identity()}, load {os.getloadavg()[0]:.2f} (shared)")
    t_out = np.arange(0.0, args.duration + 0.5e-4, 1e-4)
    for n in [int(v) for v in args.modes.split(",")]:
        system = build(n, args.duration)
        functions, library = compile_system(system.rhs, system.outputs, system.structure_key)
        p = system.parameter_vector({"speed": 9500 * 2 * math.pi / 60})
        x0 = levitated_state(system, p)
        start = time.process_time()
        ref = integrate(functions, library, t_out, x0, p,
                        SolverSettings(method="rk4", step=args.reference_step), chunk_outputs=1000)
        ref_cpu = time.process_time() - start
        ref_bearing, ref_contact = peaks(system, ref.y)
        print(f"{n} modes, nx = {system.nx}, rhs {system.rhs.n_instructions()} instructions; "
              f"reference rk4 h = {args.reference_step:g} s: {ref.status}, {ref_cpu:.1f} s CPU, "
              f"peak bearing force {ref_bearing:.3f} N, peak contact force {ref_contact:.3f} N")
        runs = [("dopri5", args.rtol, args.atol)] + [("etdrk4", args.rtol * f, args.atol * f)
                                                      for f in (1, 10, 100, 1000)]
        for method, rtol, atol in runs:
            settings = SolverSettings(method=method, rtol=rtol, atol=atol)
            best, sol, setup = math.inf, None, 0.0
            for _ in range(args.repeat):
                start = time.process_time()
                integrator = Integrator(functions, library, settings, t_out[0], x0, p)
                sol = integrator.run(t_out, chunk_outputs=1000)
                best = min(best, time.process_time() - start)
                setup = getattr(integrator.driver, "setup_time", 0.0)
            if sol.status != "completed":
                print(f"  {method}: {sol.status}: {sol.message}")
                continue
            bearing, contact = peaks(system, sol.y)
            print(f"  {method:7s} rtol {rtol:g} atol {atol:g}: {sol.n_steps} steps, "
                  f"{sol.n_rejected} rejected, {best / args.duration:.4f} s CPU per simulated s "
                  f"(set-up {setup:.2f} s); "
                  f"peak bearing force error {abs(bearing - ref_bearing) / ref_bearing * 100:.3f} %, "
                  f"peak contact force error "
                  f"{abs(contact - ref_contact) / max(ref_contact, 1e-30) * 100:.3f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
