"""Options shared by the commands that run a sweep on the sweep executor
(``onboard qualify``, ``onboard stability-map``): where it runs, resuming, progress.
Not a command (no ``NAME``)."""

from __future__ import annotations

import argparse


def add_sweep_arguments(parser, *, items: str, resume_help: str, progress_tail: str = "") -> None:
    """``--scheduler``, ``--workers``, ``--resume`` and ``--progress`` for a sweep over
    ``items`` (e.g. "runs", "points")."""
    parser.add_argument("--scheduler", default=None,
                        help="'serial', or a Dask scheduler address tcp://host:port "
                             "(default: local processes)")
    parser.add_argument("--workers", type=int, default=None, help="local processes")
    parser.add_argument("--resume", action="store_true", help=resume_help)
    parser.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                        help=f"tqdm bar over the {items} (--no-progress: silent; default: the "
                             f"bar on a terminal, else plain lines on stderr{progress_tail})")
