"""``onboard modal MODEL --speed RPM [--json]``: modes of the linearised closed loop.

The closed loop (rotor, controllers, amplifiers, linearised AMB forces) is linearised about
the levitated equilibrium under gravity at the given spin speed (simulate.linearise); the
modes are listed with frequency (Hz), damping ratio, log decrement, decay rate -Re(lambda)
(1/s) and whirl direction. A pair with damping ratio >= 0.999 (design.modal.OVERDAMPED_DAMPING,
in practice two real poles split by the gyroscopic coupling) is marked "overdamped": it
decays before completing a cycle of its (slow) whirl.
"""

from __future__ import annotations

import json

NAME = "modal"
HELP = "closed-loop modes (frequency, damping, whirl) of a model at one spin speed"


def add_arguments(parser):
    parser.add_argument("model", help="model TOML file")
    parser.add_argument("--speed", type=float, required=True, metavar="RPM",
                        help="spin speed in rpm")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="override a parameter (SI), e.g. controllers.pid.derivative_gain=4")
    parser.add_argument("--contact", action="append", default=[], metavar="STATION=N/m",
                        help="linear contact stiffness at a station (rotor resting on a TDB, "
                             "seed 4.4.2), e.g. amb.DE=2e6")
    parser.add_argument("--min-frequency", type=float, default=1.0, metavar="HZ",
                        help="hide modes below this damped frequency (default 1 Hz)")
    parser.add_argument("--max-frequency", type=float, default=None, metavar="HZ",
                        help="hide modes above this damped frequency (default: none hidden)")


def run(args) -> int:
    from onboard.design import study
    from onboard.design.modal import OVERDAMPED_DAMPING

    result = study.modal(args.model, args.speed, study.parse_overrides(args.set),
                         min_frequency=args.min_frequency, max_frequency=args.max_frequency,
                         contact_stiffness=study.parse_contacts(args.contact))
    if args.json:
        print(json.dumps(result, indent=1))
        return 0
    print(f"{result['model']} at {result['speed_rpm']:g} rpm "
          f"(spectral abscissa {result['spectral_abscissa']:.4g} 1/s)")
    print(f"{'mode':>4} {'freq (Hz)':>11} {'damping':>9} {'log dec':>9} {'decay (1/s)':>12}  whirl")
    for k, (f, z, d, w, u) in enumerate(zip(result["frequencies_hz"], result["damping_ratios"],
                                            result["log_decrements"], result["whirl"],
                                            result["unstable"])):
        decay = d * f   # -Re(lambda) = delta Im(lambda) / (2 pi)
        note = ", overdamped" if z >= OVERDAMPED_DAMPING else ""
        print(f"{k:>4} {f:11.3f} {z:9.4f} {d:9.4f} {decay:12.4g}  {w}{note}"
              f"{'  UNSTABLE' if u else ''}")
    if result["static_currents_A"]:
        print("static control currents (A): " + ", ".join(
            f"{k} {v:.4f}" for k, v in result["static_currents_A"].items()))
    return 0
