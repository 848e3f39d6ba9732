"""``onboard campbell MODEL --speeds START:STOP:N [--json] [--plot FILE]``.

Campbell diagram of the linearised closed loop: tracked modes (MAC + eigenvalue continuity),
whirl directions, 1X (and nX) lines, critical speeds, unstable modes marked. Speeds in rpm.
"""

from __future__ import annotations

import json

NAME = "campbell"
HELP = "Campbell diagram of the closed loop over a speed range (rpm)"


def add_arguments(parser):
    parser.add_argument("model", help="model TOML file")
    parser.add_argument("--speeds", required=True, metavar="START:STOP:N",
                        help="speeds in rpm, e.g. 0:12000:100")
    parser.add_argument("--json", action="store_true",
                        help="print per speed the frequencies (Hz), damping ratios, whirl")
    parser.add_argument("--plot", metavar="FILE", help="write the Campbell plot (PNG, PDF...)")
    parser.add_argument("--out", metavar="FILE.nc", help="write the Dataset to netCDF")
    parser.add_argument("--harmonics", default="1", metavar="N[,N...]",
                        help="excitation orders of the nX lines (default 1)")
    parser.add_argument("--max-frequency", type=float, default=None, metavar="HZ",
                        help="keep only modes whose lowest frequency is at most this "
                             "(default: all modes)")
    parser.add_argument("--min-frequency", type=float, default=1.0, metavar="HZ",
                        help="drop modes that stay below this frequency (default 1 Hz)")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="override a parameter (SI), e.g. "
                             "controllers.pid.derivative_gain=4; repeatable")
    parser.add_argument("--all-modes", action="store_true",
                        help="plot up to the highest mode instead of the band that holds "
                             "the critical speeds")


def run(args) -> int:
    from onboard.errors import InputError
    from onboard.design import campbell as cb
    from onboard.design import study

    speeds = study.parse_range(args.speeds, "--speeds")
    try:
        harmonics = [float(h) for h in str(args.harmonics).split(",")]
    except ValueError:
        raise InputError(None, "--harmonics", args.harmonics, "numbers like 1,2") from None
    data = study.campbell(args.model, speeds, study.parse_overrides(args.set),
                          harmonics=harmonics, max_frequency=args.max_frequency,
                          min_frequency=args.min_frequency)
    if args.plot:
        cb.plot(data, args.plot, title=f"Campbell diagram: {args.model}",
                all_modes=args.all_modes)
    if args.out:
        out = cb.describe(data.copy())
        out["unstable"] = out["unstable"].astype("int8")
        out.to_netcdf(args.out)
    doc = cb.to_json(data)
    if args.json:
        print(json.dumps(doc, indent=1))
        return 0
    print(f"{args.model}: {data.sizes['mode']} modes over {len(speeds)} speeds "
          f"({speeds[0]:g} to {speeds[-1]:g} rpm)")
    for c in doc["critical_speeds"]:
        print(f"critical speed {c['speed_rpm']:10.1f} rpm: mode {c['mode']} "
              f"{c['whirl']} x {c['harmonic']:g}")
    unstable = [s["speed_rpm"] for s in doc["speeds"] if any(s["unstable"])]
    print(f"unstable at {len(unstable)} speed(s)" + (f" from {unstable[0]:g} rpm" if unstable else ""))
    if args.plot:
        print(f"wrote {args.plot}")
    return 0
