"""Signed on-disk cache of built systems, for a cached ``onboard simulate``.

Building a scenario's :class:`codegen.system.System` (FE assembly, modal reduction with
scipy.linalg, CasADi expressions of every force element) costs 0.2 - 0.25 s of CPU and
0.12 s of scipy.linalg imports at every start (docs/reliability.md section 6), for inputs
that did not change. The build is a pure function of the parsed model, the base motion, the
TDB selection, the gravity flag and the code, so the built System (CasADi Functions and
SX with ``casadi.global_pickle_context``, numpy arrays, layouts) is kept as a pickle under
``<cache root>/.builds/<key>.pickle``, ``<key>`` a SHA-256 of

- a canonical walk of those inputs (:func:`digest`: dataclasses field by field, mappings,
  sequences, numpy arrays by their bytes, floats by their repr); an input of any other type
  (no canonical form known) is not cached: the system is built as before;
- the code: the bytes of every ``.py`` file of the onboard packages, the element-table
  plugins registered (entry points, and the file of each plugin's module: a plugin whose
  other modules change without that file is not seen), the versions of Python, CasADi, numpy and scipy, the
  BLAS/OpenMP thread variables and the machine.

The same rules as for compiled libraries (codegen/cache.py): only in a cache root private to
this user (else no cache), the file 0600 behind an HMAC of the user key
(:func:`codegen.cache.write_signed_bytes`), checked before it is unpickled (a pickle runs
code, as a library does: only this user's onboard's own files are trusted); an entry that
fails the check (edited, truncated, not this user's alone, signed with another key) or does
not load is refused with one :class:`codegen.cache.CacheWarning` line and rebuilt. At most
:data:`MAX_ENTRIES` entries are kept (the oldest go). A loaded System is the one the build
gives: the same structure key, compiled library, parameters and results, bit for bit
(tests/test_build_cache.py).
"""

from __future__ import annotations

import dataclasses
import enum
import hashlib
import os
import pickle
import sys
from pathlib import Path

import numpy as np

#: HMAC context of the build entries
CONTEXT = "system-build-v1"
#: entries kept in ``<root>/.builds`` (the least recently written are removed)
MAX_ENTRIES = 16
#: the packages whose code builds a System (their .py files key the entries)
PACKAGES = ("onboard", "onboard.codegen", "onboard.derivation", "onboard.simulate")


class Uncacheable(Exception):
    """An input without a canonical form: the system is built, not cached."""


def digest(value, h) -> None:
    """Feed a canonical form of ``value`` into the hash ``h`` (module docstring)."""
    if value is None or isinstance(value, (bool, int, float, str, enum.Enum)):
        h.update(f"{type(value).__name__}:{value!r};".encode())
    elif isinstance(value, (bytes, Path)):
        h.update(f"{type(value).__name__}:{value!r};".encode())
    elif isinstance(value, np.ndarray):
        if value.dtype == object:
            raise Uncacheable("object array")
        h.update(f"ndarray:{value.dtype.str}:{value.shape}:".encode())
        h.update(np.ascontiguousarray(value).tobytes())
    elif isinstance(value, np.generic):
        h.update(f"{value.dtype.str}:{value.item()!r};".encode())
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        h.update(f"{type(value).__module__}.{type(value).__qualname__}(".encode())
        for item in dataclasses.fields(value):
            h.update(item.name.encode() + b"=")
            digest(getattr(value, item.name), h)
        h.update(b")")
    elif hasattr(value, "keys") and hasattr(value, "items"):          # dict, mappingproxy
        h.update(b"{")
        for key, item in value.items():
            digest(key, h)
            digest(item, h)
        h.update(b"}")
    elif isinstance(value, (list, tuple)):
        h.update(f"{type(value).__name__}[".encode())
        for item in value:
            digest(item, h)
        h.update(b"]")
    elif isinstance(value, (set, frozenset)):
        parts = []
        for item in value:
            part = hashlib.sha256()
            digest(item, part)
            parts.append(part.hexdigest())
        h.update(("set[" + ",".join(sorted(parts)) + "]").encode())
    else:
        raise Uncacheable(type(value).__qualname__)


def code_digest() -> str:
    """SHA-256 of the code that builds a System (module docstring)."""
    import importlib
    import importlib.util
    import platform
    from importlib.metadata import entry_points

    import casadi

    from .results import package_version

    h = hashlib.sha256()
    for name in PACKAGES:
        root = Path(importlib.import_module(name).__file__).parent
        for path in sorted(root.rglob("*.py")):
            h.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes())
    for point in sorted(entry_points(group="onboard.element_tables"), key=lambda e: e.name):
        h.update(f"{point.name}={point.value};".encode())
        spec = importlib.util.find_spec(point.value.split(":")[0])
        if spec is not None and spec.origin and Path(spec.origin).is_file():
            h.update(Path(spec.origin).read_bytes())      # a plugin outside onboard too
    from .run import THREAD_VARIABLES

    threads = {name: os.environ.get(name, "") for name in THREAD_VARIABLES}
    h.update(repr((sys.version, casadi.__version__, np.__version__, package_version("scipy"),
                   threads, platform.machine())).encode())
    return h.hexdigest()


def entry_key(inputs: tuple) -> str:
    """The entry name of a build from ``inputs`` (raises :class:`Uncacheable`)."""
    h = hashlib.sha256(code_digest().encode())
    digest(inputs, h)
    return h.hexdigest()[:40]


def cached_system(inputs: tuple, build):
    """The System ``build()`` gives for ``inputs`` (model, base motion, TDB selection,
    gravity flag), from the signed cache when an entry is there, else built and stored."""
    import casadi

    from onboard.codegen.cache import _warn, private_subdir, user_key
    from onboard.errors import InputError

    try:
        folder = private_subdir(".builds")
        path = folder / f"{entry_key(inputs)}.pickle" if folder is not None else None
        secret = user_key() if path is not None else None
    except (Uncacheable, OSError, InputError):
        path = None
    if path is None:
        return build()
    from onboard.codegen.cache import read_signed_bytes, write_signed_bytes

    data, problem = read_signed_bytes(path, CONTEXT, secret)
    if data is not None:
        try:
            with casadi.global_unpickle_context():
                return pickle.loads(data)
        except Exception as error:                      # noqa: BLE001 - rebuilt below
            problem = f"it does not load ({type(error).__name__})"
    if problem is not None:
        _warn(f"onboard: build cache entry {path} refused ({problem}); rebuilding it")
    system = build()
    try:
        with casadi.global_pickle_context():
            data = pickle.dumps(system, protocol=pickle.HIGHEST_PROTOCOL)
        write_signed_bytes(path, data, CONTEXT, secret)
        _prune(path.parent)
    except (pickle.PicklingError, TypeError, AttributeError, OSError, RuntimeError):
        pass                        # not picklable or not writable: built, not cached
    return system


def _prune(folder: Path) -> None:
    entries = sorted(folder.glob("*.pickle"), key=lambda p: p.stat().st_mtime)
    for old in entries[:-MAX_ENTRIES]:
        old.unlink(missing_ok=True)
