"""Stop requests from SIGINT (Ctrl-C) and SIGTERM, shared by every long-running loop.

A signal handler that raises ``KeyboardInterrupt`` is not safe around CasADi: the exception
can surface inside SWIG's argument conversion of a ``casadi.Function`` call (a Python
callback run from C), where SWIG swallows it (the call goes on, the interrupt is lost) or
turns it into another exception (a run that was interrupted then looks like a bug: measured
with ``SIGALRM`` at random times during :func:`simulate.prepared.levitated_state`, 1 of 150
interruptions was swallowed). So the handler here only *records* the request; loops call
:func:`requested` at their safe points (after a chunk, between runs) and stop there. A second
Ctrl-C while a request is pending raises ``KeyboardInterrupt`` at once (the user insists).

``with stop_requests():`` nests: the outermost block installs the handlers and clears the
flag, inner blocks share it, the outermost exit restores the previous handlers. Outside the
main thread (Dask workers, threads) nothing is installed and :func:`requested` stays False.

Two kinds of region refine this inside a ``stop_requests`` block:

- ``with raising():`` a blocking wait that runs no CasADi in this process (waiting for the
  futures of a process pool or a Dask cluster): there the handler records the request *and*
  raises ``KeyboardInterrupt``, so that the wait is broken off; entering the region with a
  request already pending raises at once. Outside such a region nothing is raised.
- ``with shielded():`` a write that must not be interrupted (an exception inside the
  netCDF/HDF5 writer leaves xarray's HDF5 lock held and the next write waits forever): the
  handler only records, even a second Ctrl-C.

Both only act in the main thread (where Python runs signal handlers); in other threads they
do nothing.

:func:`check` is the safe point of a loop that stops by exception: it raises
``KeyboardInterrupt`` when a request is pending.
"""

from __future__ import annotations

import contextlib
import signal
import threading

_state = {"depth": 0, "signal": None, "previous": {}, "raising": 0, "shielded": 0}


def requested() -> bool:
    """True once SIGINT or SIGTERM arrived inside the outermost ``stop_requests`` block."""
    return _state["signal"] is not None


def requested_signal() -> int | None:
    """The number of the signal that asked to stop (None when none did)."""
    return _state["signal"]


def check() -> None:
    """Raise ``KeyboardInterrupt`` when a stop request is pending (a loop's safe point)."""
    if _state["signal"] is not None:
        raise KeyboardInterrupt(f"signal {_state['signal']}")


def _handler(signum, frame):
    second = _state["signal"] is not None and signum == signal.SIGINT
    if _state["signal"] is None:
        _state["signal"] = signum
    if _state["shielded"]:
        return
    if second:
        raise KeyboardInterrupt("second Ctrl-C")
    if _state["raising"]:
        raise KeyboardInterrupt(f"signal {signum}")


@contextlib.contextmanager
def raising():
    """A blocking wait without CasADi calls in this process: a signal raises
    ``KeyboardInterrupt`` here (and is recorded); a pending request raises on entry."""
    check()
    if threading.current_thread() is not threading.main_thread():
        yield                    # handlers run in the main thread: nothing to break off here
        return
    _state["raising"] += 1
    try:
        yield
    finally:
        _state["raising"] -= 1


@contextlib.contextmanager
def shielded():
    """A write that must finish: signals are only recorded, even a second Ctrl-C."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _state["shielded"] += 1
    try:
        yield
    finally:
        _state["shielded"] -= 1


@contextlib.contextmanager
def stop_requests():
    """Record SIGINT/SIGTERM as a stop request for the duration of the block (see module)."""
    outermost = _state["depth"] == 0
    installed = outermost and threading.current_thread() is threading.main_thread()
    if outermost:
        _state["signal"] = None
    if installed:
        _state["previous"] = {number: signal.signal(number, _handler)
                              for number in (signal.SIGINT, signal.SIGTERM)}
    _state["depth"] += 1
    try:
        yield
    finally:
        _state["depth"] -= 1
        if installed:
            for number, previous in _state["previous"].items():
                signal.signal(number, previous)
            _state["previous"] = {}
