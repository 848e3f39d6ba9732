"""Signed on-disk memo of quantity texts converted to SI (for :mod:`codegen.units`).

A cached ``onboard simulate`` converts the same few hundred quantity texts ("8.7 mm",
"3000 rpm", ...) at every start; pint, which converts them, costs about 0.3 s to import
(docs/reliability.md section 6). The memo keeps {(kind, text): SI float} of every text
that converted to a finite number, so that a run whose texts are all in it never imports
pint. The value is exactly the float pint gave (JSON keeps a float's repr, which reads back
to the same float), so results are bit-identical with and without the memo.

File: ``<cache root>/.units/<key>.json`` (:func:`codegen.cache.private_subdir`: only in a
root private to this user, else no memo), ``<key>`` a hash of the pint version, the onboard
version and the source bytes of the converting code (a change of either starts a new memo).
It is signed like a compiled library (:func:`codegen.cache.write_signed_json`: HMAC with
the user key); a file that fails the check (edited, truncated, not this user's alone,
signed for another key) is refused with one :class:`codegen.cache.CacheWarning` line and
rebuilt from pint, never trusted. Written atomically at process exit when a text was added
(merged with what another process wrote meanwhile); beyond :data:`MAX_ENTRIES` only the
texts of this process are kept (a fuzz run must not make every start read a huge file;
measured: 278 texts of the academic rig and the benchmark rotor take 10.3 kB, 37 bytes a
text, so a full memo is about 0.19 MB).
"""

from __future__ import annotations

import atexit
import hashlib
from pathlib import Path

#: HMAC context of the memo files
CONTEXT = "quantity-memo-v1"
#: entries beyond which a save keeps only the texts this process used
MAX_ENTRIES = 5000


def _pint_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("pint")
    except PackageNotFoundError:       # pragma: no cover - pint is a dependency
        return "unknown"


class QuantityMemo:
    """{(kind, text): SI float}, read from and saved to the signed memo file (module
    docstring). ``code`` are the files whose source makes the conversion (their bytes key
    the file). ``get`` -> float or None; ``put`` a new finite conversion."""

    def __init__(self, code: list[Path]):
        self._code = [Path(path) for path in code]
        self._entries: dict | None = None
        self._used: dict = {}
        self._dirty = False
        self._path: Path | None = None
        self._secret: bytes | None = None     # the user key when the memo was read

    @staticmethod
    def _name(kind: str, text: str) -> str:
        return f"{kind}\0{text}"

    def file(self) -> Path | None:
        """The memo file of this pint and this code, or None without a private root."""
        from onboard import __version__
        from onboard.codegen.cache import make_key, private_subdir

        folder = private_subdir(".units")
        if folder is None:
            return None
        parts = {"pint": _pint_version(), "onboard": __version__,
                 "code": [hashlib.sha256(p.read_bytes()).hexdigest() for p in self._code]}
        return folder / f"{make_key(parts)}.json"

    def _load(self) -> dict:
        """The entries, read on first use from the memo file of the cache root and user key
        of that moment (both kept for the save at exit); no memo file when there is no
        private root or no usable user key (the conversions are then pint's, as before)."""
        from onboard.codegen.cache import user_key
        from onboard.errors import InputError

        if self._entries is None:
            self._entries = {}
            try:
                self._path = self.file()
                self._secret = user_key() if self._path is not None else None
            except (OSError, InputError):
                self._path = self._secret = None
            if self._path is not None:
                self._entries = self._read(self._path, self._secret)
        return self._entries

    @staticmethod
    def _read(path: Path, secret: bytes) -> dict:
        """The verified entries of ``path`` ({} when missing; one warning when refused)."""
        from onboard.codegen.cache import _warn, read_signed_json

        payload, problem = read_signed_json(path, CONTEXT, secret)
        if problem is None and payload is not None and not (
                isinstance(payload, dict)
                and all(isinstance(v, float) for v in payload.values())):
            problem = "its entries are not all floats"
        if problem is not None:
            _warn(f"onboard: quantity memo {path} refused ({problem}); rebuilding it")
            return {}
        return payload or {}

    def get(self, kind: str, text: str) -> float | None:
        name = self._name(kind, text)
        number = self._load().get(name)
        if number is not None:
            self._used[name] = number
        return number

    def put(self, kind: str, text: str, number: float) -> None:
        name = self._name(kind, text)
        self._load()[name] = self._used[name] = float(number)
        if not self._dirty and self._path is not None:
            self._dirty = True
            atexit.register(self.save)

    def save(self) -> None:
        """Merge the new entries into the memo file (atomic replace); errors are ignored:
        the memo is only a cache."""
        from onboard.codegen.cache import read_signed_json, write_signed_json

        if not self._dirty or self._path is None:
            return
        try:
            on_disk, problem = read_signed_json(self._path, CONTEXT, self._secret)
            merged = dict(on_disk) if problem is None and isinstance(on_disk, dict) else {}
            merged = {k: v for k, v in merged.items() if isinstance(v, float)}
            merged.update(self._entries or {})
            if len(merged) > MAX_ENTRIES:
                merged = dict(list(self._used.items())[-MAX_ENTRIES:])
            write_signed_json(self._path, merged, CONTEXT, self._secret)
            self._dirty = False
        except OSError:
            pass
