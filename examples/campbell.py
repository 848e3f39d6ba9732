"""Campbell diagram of an AMB rotor: copy this script and change MODEL and the speeds.

    python examples/campbell.py [MODEL] [--out campbell.png]

It builds the engine from the model file, linearises the closed loop (rotor, controllers,
amplifiers, AMB forces) about the levitated equilibrium at every speed, tracks the modes,
and prints the critical speeds (1X crossings), the least damped mode and any unstable speed.
The same is available as ``onboard campbell MODEL --speeds 0:12600:100 --plot FILE``.
"""

import argparse
import json
from pathlib import Path

import numpy as np

from onboard.design import campbell as cb
from onboard.design import study

HERE = Path(__file__).resolve().parent
MODEL = HERE / "models" / "benchmark_amb_rotor.toml"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("model", nargs="?", default=str(MODEL))
    parser.add_argument("--out", default="campbell.png")
    parser.add_argument("--json", default=None, help="also write the per-speed JSON here")
    args = parser.parse_args()

    speeds_rpm = np.linspace(0.0, 12600.0, 64)          # the rig's maximum speed
    data = study.campbell(args.model, speeds_rpm, harmonics=(1, 2), max_frequency=1500.0)
    cb.plot(data, args.out, title=f"Campbell diagram: {Path(args.model).name}")
    print(f"wrote {args.out}: {data.sizes['mode']} modes, {len(speeds_rpm)} speeds")

    for k in range(data.sizes["critical"]):
        print(f"critical speed {float(data.critical_speed_rpm[k]):8.0f} rpm  "
              f"mode {int(data.critical_mode[k])} ({str(data.critical_whirl.values[k])}) "
              f"x{float(data.critical_harmonic[k]):g}")
    zeta = data["damping_ratio"].values
    i, m = np.unravel_index(np.nanargmin(zeta), zeta.shape)
    print(f"least damped: mode {m} ({data.mode_whirl.values[m]}) zeta = {zeta[i, m]:.4f} at "
          f"{float(data.speed_rpm[i]):.0f} rpm, {float(data.frequency[i, m]):.1f} Hz")
    unstable = data["speed_rpm"].values[data["unstable"].values.any(axis=1)]
    print("unstable from %.0f rpm" % unstable[0] if unstable.size else "stable over the range")
    if args.json:
        Path(args.json).write_text(json.dumps(cb.to_json(data), indent=1))
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
