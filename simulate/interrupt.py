"""Stop requests from SIGINT (Ctrl-C) and SIGTERM, shared by every long-running loop.

A signal handler that raises ``KeyboardInterrupt`` is not safe around CasADi: the exception
can surface inside SWIG's argument conversion of a ``casadi.Function`` call (a Python
callback run from C), where SWIG swallows it (the call goes on, the interrupt is lost) or
turns it into another exception (a run that was interrupted then looks like a bug: measured
with ``SIGALRM`` at random times during :func:`simulate.run.levitated_state`, 1 of 150
interruptions was swallowed). So the handler here only *records* the request; loops call
:func:`requested` at their safe points (after a chunk, between runs) and stop there. A second
Ctrl-C while a request is pending raises ``KeyboardInterrupt`` at once (the user insists).

``with stop_requests():`` nests: the outermost block installs the handlers and clears the
flag, inner blocks share it, the outermost exit restores the previous handlers. Outside the
main thread (Dask workers, threads) nothing is installed and :func:`requested` stays False.
"""

from __future__ import annotations

import contextlib
import signal
import threading

_state = {"depth": 0, "signal": None, "previous": {}}


def requested() -> bool:
    """True once SIGINT or SIGTERM arrived inside the outermost ``stop_requests`` block."""
    return _state["signal"] is not None


def requested_signal() -> int | None:
    """The number of the signal that asked to stop (None when none did)."""
    return _state["signal"]


def _handler(signum, frame):
    if _state["signal"] is not None and signum == signal.SIGINT:
        raise KeyboardInterrupt("second Ctrl-C")
    _state["signal"] = signum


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
