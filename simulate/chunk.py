"""What an integration driver returns for one chunk of output times, and the divergence
check the Python drivers share with the C driver (``codegen/c_templates/driver.c``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from onboard.codegen.driver import Status


@dataclass
class Chunk:
    """One call of a driver: the outputs it reached and why it stopped.

    t : output times reached (s); x : states there (len(t) x nx); y : stacked outputs;
    status : :class:`codegen.driver.Status`; bad_component, t_bad : the state index and the
    time (s) of a stop (-1 and NaN when none); wall_time : wall time of the call (s).
    """

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    status: Status
    n_steps: int
    n_rejected: int
    n_rhs: int
    bad_component: int
    t_bad: float
    wall_time: float


def per_state(value, nx: int) -> np.ndarray:
    """A scalar or one value per state as a contiguous float vector of nx values."""
    return np.ascontiguousarray(np.broadcast_to(np.asarray(value, dtype=float), (nx,)).copy())


def first_bad(x: np.ndarray, limit: np.ndarray | None) -> tuple[int, Status]:
    """(index, status) of the first component that is non-finite or (with ``limit``)
    beyond ``|x_i| > limit_i``; (-1, Status.OK) when there is none."""
    x = np.asarray(x, dtype=float)
    bad = ~np.isfinite(x)
    if limit is not None:
        bad |= np.abs(x) > limit
    if not bad.any():
        return -1, Status.OK
    i = int(np.argmax(bad))
    return i, Status.NONFINITE if not np.isfinite(x[i]) else Status.LIMIT


def output_buffers(n: int, nx: int, ny: int, buffers=None):
    """(x_out, y_out): C-contiguous float arrays of n x nx and n x max(ny, 1) for a driver
    to write the outputs of n output times into: ``buffers`` (a caller's (x, y) of at least
    n rows, e.g. views into the whole run's arrays) or new zero arrays."""
    if buffers is None:
        return np.zeros((n, nx)), np.zeros((n, max(ny, 1)))
    x_out, y_out = buffers[0][:n], buffers[1][:n]
    if not (x_out.flags.c_contiguous and y_out.flags.c_contiguous
            and x_out.shape == (n, nx) and y_out.shape == (n, max(ny, 1))):
        raise ValueError("output buffers must be C-contiguous n x nx and n x max(ny, 1)")
    return x_out, y_out
