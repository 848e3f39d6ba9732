"""``onboard derive``: regenerate the derived element code (derivation/generated).

* ``onboard derive`` re-derives every element from the energies (SymPy) and rewrites the
  files in derivation/generated that changed;
* ``onboard derive --check`` derives and compares only: exit code 1 and the names of the
  files that differ when the checked-in code does not match a fresh derivation;
* ``onboard derive --latex FILE`` also writes a Markdown/LaTeX listing of every derived
  matrix and vector (docs/derivation.md is that listing).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

NAME = "derive"
HELP = "regenerate (or --check) the SymPy-derived element matrices in derivation/generated"


def add_arguments(parser):
    parser.add_argument("--check", action="store_true",
                        help="do not write; exit 1 and list the generated files that differ")
    parser.add_argument("--latex", metavar="FILE", type=Path,
                        help="also write a Markdown/LaTeX listing of every derived matrix")
    parser.add_argument("--directory", type=Path, default=None,
                        help="generated-code directory (default: derivation/generated)")


def run(args) -> int:
    from onboard.derivation import generate

    directory = args.directory or generate.GENERATED_DIR
    start = time.perf_counter()
    if args.check:
        differ = generate.check(directory)
        elapsed = time.perf_counter() - start
        if differ:
            for path in differ:
                print(f"onboard derive --check: differs from a fresh derivation: {path}",
                      file=sys.stderr)
            print("onboard derive --check: run `onboard derive` to regenerate", file=sys.stderr)
            return 1
        print(f"onboard derive --check: {directory} is up to date ({elapsed:.1f} s)")
    else:
        written = generate.write(directory)
        elapsed = time.perf_counter() - start
        for path in written:
            print(f"wrote {path}")
        print(f"onboard derive: {len(written)} file(s) changed ({elapsed:.1f} s)")
    if args.latex:
        args.latex.parent.mkdir(parents=True, exist_ok=True)
        args.latex.write_text(generate.listing())
        print(f"wrote {args.latex}")
    return 0
