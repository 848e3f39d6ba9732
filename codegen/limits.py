"""Resource caps: inputs that are valid but would exhaust the machine are refused before the
work starts, with one line (``InputError``, exit 2) that names the cap and how to lift it.

Why (issue 17 item 6, measured on main before the caps): an accelerogram ``file =
"/dev/zero"`` grew the process to 9.7 GB in 2.4 min; ``duration = "1e6 s"`` with
``output_step = "1 ns"`` passed ``--check`` and then failed on a 7.11 PiB allocation; 10 000
shaft elements failed with MemoryError after 32 s; 100 000 shocks passed ``--check`` after
550 s. The caps (:data:`CAPS`) sit far above every example and test of the repository (the
largest: 40 elements, 12 000 samples of a record of 0.3 MB, ten shocks) and below what the
two-core, few-GB machines the toolkit runs on can hold:

- ``record_file_bytes``: an accelerogram file larger than 200 MB (one hour at 1 kHz with
  time and three channels of 12 characters each is 3.6e6 x 4 x 13 bytes = 187 MB), or not a
  regular file (``/dev/zero``, a FIFO: no size to check), is refused after ``os.stat`` and
  before a byte is read, and read with a bounded reader (:func:`read_bounded`);
- ``output_bytes``: the results held in memory, samples x (1 time + outputs + states) x 8
  bytes, above 2 GB (:func:`check_output_memory`);
- ``shaft_elements``: more than 5 000 finite elements (the assembly and the modal
  reduction are dense: 500 took 333 s for ``--check``);
- ``events``: more than 10 000 shocks in one shock train (each pulse is a branch of the
  generated expression).

``onboard simulate --no-caps`` (or ``ONBOARD_NO_CAPS=1``, or :func:`disabled` in Python)
lifts every cap; the cap values can also be set one by one in the environment
(``ONBOARD_CAP_<NAME>``, e.g. ``ONBOARD_CAP_SHAFT_ELEMENTS=20000``).
"""

from __future__ import annotations

import contextlib
import os
import stat
from pathlib import Path

from onboard.errors import InputError

#: cap name -> (default value, unit in words)
CAPS = {
    "record_file_bytes": (200e6, "bytes"),
    "output_bytes": (2e9, "bytes"),
    "shaft_elements": (5000, "elements"),
    "events": (10000, "shocks"),
}
LIFT = "(onboard simulate --no-caps, or ONBOARD_NO_CAPS=1, lifts the caps)"

_disabled = [False]


def enabled() -> bool:
    """Whether the caps apply (not lifted by :func:`disabled`, :func:`set_enabled` or
    ``ONBOARD_NO_CAPS=1``)."""
    if _disabled[0]:
        return False
    return os.environ.get("ONBOARD_NO_CAPS", "").strip() in ("", "0")


def set_enabled(value: bool) -> None:
    """Lift (False) or restore (True) the caps for this process (``--no-caps``)."""
    _disabled[0] = not value


@contextlib.contextmanager
def disabled():
    """The caps lifted inside the ``with`` block."""
    previous = _disabled[0]
    _disabled[0] = True
    try:
        yield
    finally:
        _disabled[0] = previous


def cap(name: str) -> float:
    """The value of a cap: ``ONBOARD_CAP_<NAME>`` if set (a number), else :data:`CAPS`."""
    default, _ = CAPS[name]
    text = os.environ.get(f"ONBOARD_CAP_{name.upper()}", "").strip()
    if not text:
        return default
    try:
        value = float(text)
    except ValueError:
        raise InputError(None, f"ONBOARD_CAP_{name.upper()}", text, "a number") from None
    if not value > 0:
        raise InputError(None, f"ONBOARD_CAP_{name.upper()}", text, "a positive number")
    return value


def _words(value: float, unit: str) -> str:
    if unit == "bytes":
        return f"{value / 1e6:.4g} MB" if value < 1e9 else f"{value / 1e9:.4g} GB"
    return f"{value:.6g} {unit}"


def check_count(name: str, value: float, *, file=None, field: str, shown=None) -> None:
    """Refuse ``value`` above the cap ``name`` (one line naming the field and the cap)."""
    if not enabled():
        return
    limit = cap(name)
    if value > limit:
        _, unit = CAPS[name]
        raise InputError(file, field, _words(value, unit) if shown is None else shown,
                         f"at most {_words(limit, unit)} (the {name} cap) {LIFT}")


def check_record_file(path: Path, *, file=None, field: str) -> None:
    """A record file (accelerogram CSV) before it is read: it exists, is a regular file (a
    device such as /dev/zero or a FIFO has no size and no end) and is not larger than the
    ``record_file_bytes`` cap. ``file``/``field``: the scenario file and the field naming
    the record."""
    try:
        info = os.stat(path)
    except OSError as exc:
        raise InputError(file, field, str(path),
                         f"an existing, readable CSV file ({exc.strerror})") from None
    if not stat.S_ISREG(info.st_mode):
        raise InputError(file, field, str(path), "a regular CSV file (not a directory, "
                         "a device or a FIFO)")
    check_count("record_file_bytes", info.st_size, file=file, field=field,
                shown=f"{path} ({_words(info.st_size, 'bytes')})")


def read_bounded(path: Path, limit: float | None = None) -> bytes:
    """The bytes of ``path``, at most ``limit`` (default the ``record_file_bytes`` cap when
    the caps apply): a file that grew past it after :func:`check_record_file` is refused
    rather than read to its end."""
    if limit is None:
        limit = cap("record_file_bytes") if enabled() else None
    with open(path, "rb") as stream:
        if limit is None:
            return stream.read()
        data = stream.read(int(limit) + 1)
    if len(data) > limit:
        raise InputError(str(path), "<file>", f"more than {_words(limit, 'bytes')}",
                         f"at most {_words(limit, 'bytes')} (the record_file_bytes cap) {LIFT}")
    return data
