"""``onboard import-ross ROTOR.toml [-o MODEL.toml]``: a rotor saved by ROSS -> a model file.

Reads a rotor written by ROSS's ``Rotor.save`` (ROSS 2.x or 3.x, TOML or JSON) and writes
the onboard model file (codegen.model.ross_import: shaft sections, materials, discs and
linear bearings, with comments saying which ROSS element each came from); without ``-o``
the model file goes to standard output. What onboard cannot represent (speed-dependent or
cross-coupled bearing coefficients, support point masses, ...) is refused in one line.
"""

from __future__ import annotations

import sys

NAME = "import-ross"
HELP = "convert a rotor saved by ROSS (Rotor.save, 2.x or 3.x) into an onboard model file"


def add_arguments(parser):
    from onboard.codegen.model.ross_import import TAPER_PIECES

    parser.add_argument("rotor", help="ROSS rotor file (.toml or .json, from Rotor.save)")
    parser.add_argument("-o", "--output", metavar="MODEL.toml", default=None,
                        help="model file to write (default: standard output)")
    parser.add_argument("--name", default=None,
                        help="model name (default: the rotor file's stem)")
    parser.add_argument("--taper-pieces", type=int, default=TAPER_PIECES, metavar="N",
                        help="cylindrical sections per tapered ROSS shaft element "
                             f"(default {TAPER_PIECES})")


def run(args) -> int:
    from onboard.codegen.model.ross_import import import_ross

    text = import_ross(args.rotor, args.output, name=args.name, taper_pieces=args.taper_pieces)
    if args.output is None:
        sys.stdout.write(text)
    else:
        print(f"wrote {args.output}", file=sys.stderr)
    return 0
