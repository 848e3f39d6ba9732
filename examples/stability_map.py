"""Stability maps of an AMB rotor: copy this script and change the specification.

    python examples/stability_map.py [SPEC.toml] [--scheduler tcp://host:8786]

1. the Floquet map of examples/stability_map.toml: the largest Floquet multiplier of the
   linearised closed loop under a harmonic base rotation omega(t) = a cos(2 pi f t), over a
   grid of base frequency f and amplitude a (|mu| > 1: parametric instability);
2. a map of the closed-loop spectral abscissa over the proportional and derivative gains of
   the controller at the same speed (< 0: asymptotically stable).
Both run on the sweep executor (local processes, or Dask with --scheduler) and are written to
netCDF and PNG. The CLI equivalent: ``onboard stability-map SPEC.toml --plot F --out F.nc``.
"""

import argparse
from pathlib import Path

import numpy as np

from onboard.design import stability_map as sm

HERE = Path(__file__).resolve().parent


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("spec", nargs="?", default=str(HERE / "stability_map.toml"))
    parser.add_argument("--scheduler", default=None)
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args()

    spec = sm.load_spec(args.spec)
    floquet_map = sm.run(spec, scheduler=args.scheduler, workers=args.workers,
                         output="floquet_map.nc")
    sm.plot(floquet_map, "floquet_map.png")
    mu = floquet_map["largest_multiplier"]
    worst = mu.where(mu == mu.max(), drop=True)
    print(f"Floquet map: {mu.size} points, largest |mu| = {float(mu.max()):.4f} at "
          f"f = {float(worst.frequency[0]):.1f} Hz, a = {float(worst.amplitude[0]):.1f} rad/s; "
          f"{int((mu > 1).sum())} unstable points -> floquet_map.png, floquet_map.nc")

    gains = sm.MapSpec(file=spec.file, model=spec.model, kind="controller", speed=spec.speed,
                       overrides=spec.overrides,
                       x=sm.Axis("controllers.augmented_pid.proportional_gain",
                                 np.linspace(3000.0, 12000.0, 12)),
                       y=sm.Axis("controllers.augmented_pid.derivative_gain",
                                 np.linspace(0.5, 10.0, 12)))
    abscissa = sm.run(gains, scheduler=args.scheduler, workers=args.workers,
                      output="gain_map.nc")
    sm.plot(abscissa, "gain_map.png")
    a = abscissa["spectral_abscissa"]
    print(f"gain map: {a.size} points, {int((a < 0).sum())} stable; most stable "
          f"{float(a.min()):.2f} 1/s -> gain_map.png, gain_map.nc")


if __name__ == "__main__":
    main()
