"""``onboard sensitivity MODEL --speed RPM [--json] [--plot FILE]``: AMB robustness.

Per action line: the bearing's equivalent stiffness and damping against frequency (seed
Figure 2.13) and the sensitivity function of the closed loop broken at the line's controller
input (the other lines closed) with its peak and ISO 14839-3 zone (A < 3 = 9.5 dB, B < 4,
C < 5, D above); also the MIMO largest singular value over all lines, printed without a zone:
ISO 14839-3 rates the loop of each axis; the MIMO peak (every direction of all lines at once,
coupled through the rotor) is a stricter robustness figure, not a zone of the standard.
"""

from __future__ import annotations

import json

NAME = "sensitivity"
HELP = "ISO 14839-3 sensitivity peaks and zones, equivalent stiffness/damping per action line"


def add_arguments(parser):
    parser.add_argument("model", help="model TOML file")
    parser.add_argument("--speed", type=float, required=True, metavar="RPM",
                        help="spin speed in rpm at which the loop is linearised")
    parser.add_argument("--json", action="store_true",
                        help="print the peaks (linear, dB), their frequencies (Hz) and zones "
                             "per action line and the MIMO peak as JSON")
    parser.add_argument("--plot", metavar="FILE", help="write |S| and Figure 2.13 curves")
    parser.add_argument("--frequencies", default="1:5000:600", metavar="FMIN:FMAX:N",
                        help="log-spaced frequency grid in Hz (default 1:5000:600)")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="override a parameter (SI), e.g. "
                             "controllers.pid.derivative_gain=4; repeatable")


def run(args) -> int:
    import numpy as np

    from onboard.errors import InputError
    from onboard.design import sensitivity as sn
    from onboard.design import study

    parts = str(args.frequencies).split(":")
    try:
        f_min, f_max, n = float(parts[0]), float(parts[1]), int(parts[2])
        if len(parts) != 3 or not (0 < f_min < f_max) or n < 10:
            raise ValueError
    except (ValueError, IndexError):
        raise InputError(None, "--frequencies", args.frequencies,
                         "FMIN:FMAX:N with 0 < FMIN < FMAX and N >= 10") from None
    stiffness, report, summary = study.sensitivity(
        args.model, args.speed, study.parse_overrides(args.set),
        frequencies=np.geomspace(f_min, f_max, n))
    if args.plot:
        sn.plot(stiffness.isel(line=0), report, args.plot,
                title=f"AMB robustness: {args.model} at {args.speed:g} rpm")
    if args.json:
        print(json.dumps(summary, indent=1))
        return 0
    print(f"{args.model} at {args.speed:g} rpm")
    for line, s in summary["lines"].items():
        print(f"{line:>16}: peak |S| {s['peak']:.3f} ({s['peak_db']:.1f} dB) at "
              f"{s['peak_frequency_hz']:.1f} Hz, zone {s['zone']}")
    print(f"{'MIMO':>16}: max singular value {summary['mimo_peak']:.3f} "
          "(all lines at once; ISO 14839-3 zones rate each axis, not this)")
    if args.plot:
        print(f"wrote {args.plot}")
    return 0
