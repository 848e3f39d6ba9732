"""Design-layer benchmark (figures, not timed tests): run ``python bench/bench_design.py``.

1. Campbell diagram of 100 speeds of the 40-element benchmark AMB rotor (10 modes, four
   action lines, 48 closed-loop states): linearisation about the levitated equilibrium
   (Newton, warm-started) + modal analysis + tracking, build of the engine excluded.
2. A 50 x 50 Floquet map (harmonic omega_y base rotation, 20-300 Hz x 0-60 rad/s, 9500 rpm,
   Magnus-4 with 32 steps per period) on 2 local processes.
3. The sweep executor's speed-up: the same 1000 Floquet points serially and on 2 processes.

Targets of issue 6: Campbell < 2 s, Floquet map < 2 min on 2 cores, speed-up near 2.
The machine may be shared: CPU times are printed next to wall times.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "examples" / "models" / "benchmark_amb_rotor.toml"


def timed(function, *args, **kwargs):
    wall, cpu = time.perf_counter(), time.process_time()
    out = function(*args, **kwargs)
    return out, time.perf_counter() - wall, time.process_time() - cpu


def bench_campbell(n_speeds=100):
    from onboard.design import campbell as cb
    from onboard.design.study import load

    (model, system, linearizer), t_build, _ = timed(load, MODEL)
    speeds = np.linspace(0.0, 12600.0, n_speeds) * np.pi / 30
    first = linearizer.linearise({}, speed=0.0)
    data, wall, cpu = timed(cb.campbell, linearizer.state_matrix_of_speed({}), speeds,
                            first.x_rows, first.z_rows, max_frequency=1500.0)
    print(f"Campbell: {n_speeds} speeds, {first.n} states, {data.sizes['mode']} tracked modes: "
          f"{wall:.2f} s wall ({cpu:.2f} s CPU), engine build {t_build:.2f} s (excluded)")
    return wall


def floquet_setup(points_f, points_a):
    from onboard.design import stability_map as sm

    spec = sm.load_spec(ROOT / "examples" / "stability_map.toml")
    spec.frequencies = np.linspace(20.0, 300.0, points_f)
    spec.amplitudes = np.linspace(0.0, 60.0, points_a)
    return spec


def bench_floquet_map(n=50, workers=2):
    from onboard.design import stability_map as sm

    spec = floquet_setup(n, n)
    data, wall, cpu = timed(sm.run, spec, workers=workers, progress=False)
    mu = data["largest_multiplier"].values
    print(f"Floquet map {n}x{n} on {workers} processes: {wall:.1f} s wall "
          f"({wall / mu.size * 1e3:.1f} ms per point wall), max |mu| {np.nanmax(mu):.4f}, "
          f"{int(np.sum(mu > 1))} unstable, {data.attrs['failed_points']} failed")
    return wall


def bench_speedup(points=400):
    """Same Monodromy (engine built, linearised and sampled once), same grid: serial vs two
    local processes, so the ratio is the executor's, not the build's."""
    from onboard.design import floquet
    from onboard.design.base_rotation import HarmonicBaseRotation, QuadraticBaseRotation
    from onboard.design.study import load
    from threadpoolctl import threadpool_limits

    spec = floquet_setup(20, points // 20)
    _, system, linearizer = load(spec.model, base_motion=HarmonicBaseRotation(spec.axis))
    lin = linearizer.linearise(spec.overrides, speed=spec.speed)
    monodromy = floquet.Monodromy(QuadraticBaseRotation(system, linearizer, lin),
                                  steps=spec.steps, method="magnus4")
    # a fair serial baseline: one core (the workers use 1 thread each)
    threadpool_limits(limits=1, user_api="blas")
    args = (monodromy, spec.frequencies, spec.amplitudes, [0.0, 0.0], 0, 1)
    import resource

    serial_data, serial, serial_cpu = timed(floquet.base_rotation_map, *args,
                                            scheduler="serial", progress=False)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    parallel_data, parallel, _ = timed(floquet.base_rotation_map, *args, workers=2,
                                       progress=False)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    workers_cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    same = np.array_equal(serial_data["largest_multiplier"].values,
                          parallel_data["largest_multiplier"].values)
    print(f"sweep executor, {points} Floquet points: serial {serial:.2f} s, 2 processes "
          f"{parallel:.2f} s, speed-up {serial / parallel:.2f}; identical results: {same}; "
          f"CPU: serial {serial_cpu:.2f} s, workers {workers_cpu:.2f} s (the ideal speed-up "
          f"on two free cores is 2 x serial CPU / workers CPU = "
          f"{2 * serial_cpu / max(workers_cpu, 1e-9):.2f})")
    return serial / parallel


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="20x20 map, 100-point speed-up")
    args = parser.parse_args()
    print(f"cores: {os.cpu_count()}, load average {os.getloadavg()[0]:.2f}")
    bench_campbell()
    bench_floquet_map(20 if args.quick else 50)
    bench_speedup(200 if args.quick else 1000)
