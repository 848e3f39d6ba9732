"""Progress bar over simulated time (tqdm), shown on a terminal or when asked for."""

from __future__ import annotations

import sys


class Progress:
    """``with Progress(duration, enabled) as bar: bar.update_to(t)``; silent when disabled.

    ``enabled``: True (always), False (never) or None (only when stderr is a terminal).
    """

    def __init__(self, duration: float, enabled: bool | None = None, description: str = "simulate"):
        if enabled is None:
            enabled = bool(getattr(sys.stderr, "isatty", lambda: False)())
        self.enabled = enabled
        self.duration = float(duration)
        self.bar = None
        self.description = description
        self._last = 0.0

    def __enter__(self):
        if self.enabled:
            from tqdm import tqdm
            self.bar = tqdm(total=self.duration, desc=self.description, unit="s(sim)",
                            unit_scale=False, dynamic_ncols=True, file=sys.stderr,
                            bar_format="{l_bar}{bar}| {n:.4f}/{total:.4f} s [{elapsed}<{remaining}]")
        return self

    def update_to(self, simulated_time: float, **postfix):
        if self.bar is None:
            return
        step = max(0.0, min(simulated_time, self.duration) - self._last)
        self._last += step
        if postfix:
            self.bar.set_postfix(postfix, refresh=False)
        self.bar.update(step)

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.close()
        return False
