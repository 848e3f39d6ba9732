"""Progress of long runs: a tqdm bar on a terminal, plain lines otherwise.

Every long ``onboard`` command takes ``--progress/--no-progress`` (:func:`mode` turns the
flag into a mode): ``--progress`` draws a tqdm bar on stderr, ``--no-progress`` is silent,
and by default the bar is drawn on a terminal and one plain line per phase or finished
run goes to stderr otherwise (:func:`line`), so that redirected output stays readable.
"""

from __future__ import annotations

import sys
import time

#: the plain-lines mode (no bar: one line on stderr per phase or finished run)
LINES = "lines"


def on_terminal() -> bool:
    """Whether stderr is a terminal."""
    return bool(getattr(sys.stderr, "isatty", lambda: False)())


def mode(flag: bool | None) -> bool | str:
    """The progress mode of a ``--progress/--no-progress`` flag: True (bar), False (silent);
    None (neither given): the bar on a terminal, else :data:`LINES`."""
    if flag is None:
        return True if on_terminal() else LINES
    return bool(flag)


def line(command: str, text: str) -> None:
    """One plain progress line ``onboard COMMAND: TEXT`` on stderr, flushed at once."""
    print(f"onboard {command}: {text}", file=sys.stderr, flush=True)


class Progress:
    """``with Progress(duration, enabled) as bar: bar.update_to(t)`` over simulated time (s).

    ``enabled``: True (a tqdm bar), False (silent), None (the bar only when stderr is a
    terminal, else silent) or :data:`LINES` (one line when the integration starts and one
    when it ends, with its wall time).
    """

    def __init__(self, duration: float, enabled: bool | str | None = None,
                 description: str = "simulate"):
        if enabled is None:
            enabled = on_terminal()
        self.lines = enabled == LINES
        self.enabled = enabled is True
        self.duration = float(duration)
        self.bar = None
        self.description = description
        self._last = 0.0
        self._start = 0.0

    def __enter__(self):
        if self.enabled:
            from tqdm import tqdm
            self.bar = tqdm(total=self.duration, desc=self.description, unit="s(sim)",
                            unit_scale=False, dynamic_ncols=True, file=sys.stderr,
                            bar_format="{l_bar}{bar}| {n:.4f}/{total:.4f} s [{elapsed}<{remaining}]")
        elif self.lines:
            line(self.description, f"integrating {self.duration:.6g} s (simulated)")
        self._start = time.perf_counter()
        return self

    def update_to(self, simulated_time: float, **postfix):
        step = max(0.0, min(simulated_time, self.duration) - self._last)
        self._last += step
        if self.bar is None:
            return
        if postfix:
            self.bar.set_postfix(postfix, refresh=False)
        self.bar.update(step)

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.close()
        elif self.lines:
            line(self.description, f"integrated {self._last:.6g} s (simulated) in "
                 f"{time.perf_counter() - self._start:.3g} s")
        return False
