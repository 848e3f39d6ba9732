"""A slow sweep run as a subprocess by tests/test_reliability_interrupt.py.

``python3 slow_sweep.py OUT.nc CALLS.log SCHEDULER``: f(x, y) = x^2 + 10 y on an 8 x 5 grid,
each point sleeping ``delay`` s and appending "x y" to the log, checkpointing at every
chunk. Exit 130 when interrupted (SIGINT or SIGTERM), after design.sweep wrote the partial file.
"""

from __future__ import annotations

import sys
import time

import numpy as np


def slow_point(x, y, log, delay=0.05):
    time.sleep(delay)
    with open(log, "a") as handle:
        handle.write(f"{x!r} {y!r}\n")
    return x * x + 10.0 * y


def main(argv):
    from onboard.design import sweep

    out, log, scheduler = argv
    try:
        sweep.run_sweep(slow_point, grid={"x": np.arange(8.0), "y": np.arange(5.0)},
                        fixed={"log": log}, scheduler=scheduler, workers=2, chunk_size=1,
                        output=out, checkpoint_seconds=0.0, progress=False)
    except KeyboardInterrupt:
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
