"""On-disk cache of compiled libraries, safe for several processes at once.

Layout: ``<root>/<key>/`` holds the shared library ``lib.so``, its generated C sources and a
``manifest.json`` with the SHA-256 checksum of the library and what it was built from. The
root is ``$ONBOARD_CACHE_DIR`` if set, else ``~/.cache/onboard``.

Publication is atomic: an entry is built in a private temporary directory under the root
and renamed into place with one ``os.rename`` (atomic on POSIX within one file system). When
two processes build the same entry at once, the first rename wins and the second process
finds a valid entry and discards its own build; both succeed. An entry whose library does
not match its checksum (truncated, corrupted, half-deleted) is moved aside and rebuilt.
"""

from __future__ import annotations

import errno
import hashlib
import json
import os
import shutil
import time
import uuid
from pathlib import Path

LIBRARY_NAME = "lib.so"
MANIFEST_NAME = "manifest.json"


def cache_root() -> Path:
    """The cache root directory (created if missing)."""
    root = os.environ.get("ONBOARD_CACHE_DIR")
    path = Path(root).expanduser() if root else Path.home() / ".cache" / "onboard"
    path.mkdir(parents=True, exist_ok=True)
    return path


def make_key(parts: dict) -> str:
    """A stable hexadecimal key from a JSON-serialisable mapping of everything that matters."""
    text = json.dumps(parts, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:40]


def file_sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def entry_dir(key: str, root: Path | None = None) -> Path:
    return (root or cache_root()) / key


def read_valid_manifest(directory: Path) -> dict | None:
    """The manifest of a complete entry, or None if the entry is missing or corrupted."""
    manifest_path = directory / MANIFEST_NAME
    library = directory / LIBRARY_NAME
    try:
        manifest = json.loads(manifest_path.read_text())
        if not library.is_file() or library.stat().st_size != manifest["library_size"]:
            return None
        if file_sha256(library) != manifest["library_sha256"]:
            return None
        return manifest
    except (OSError, ValueError, KeyError, TypeError):
        return None


def sweep_stale(root: Path, age: float = 3600.0) -> None:
    """Remove build/trash directories left by killed processes (older than ``age`` s)."""
    now = time.time()
    for entry in root.glob(".build-*"):
        try:
            if now - entry.stat().st_mtime > age:
                shutil.rmtree(entry, ignore_errors=True)
        except OSError:
            pass
    for entry in root.glob(".trash-*"):
        shutil.rmtree(entry, ignore_errors=True)


def new_build_dir(key: str, root: Path | None = None) -> Path:
    """A private directory to build an entry in (same file system as the cache)."""
    sweep_stale(root or cache_root())
    path = (root or cache_root()) / f".build-{key}-{os.getpid()}-{uuid.uuid4().hex[:8]}"
    path.mkdir(parents=True)
    return path


def write_manifest(build_dir: Path, manifest: dict) -> dict:
    """Add the library checksum to ``manifest`` and write it into ``build_dir``."""
    library = build_dir / LIBRARY_NAME
    manifest = dict(manifest)
    manifest["library_sha256"] = file_sha256(library)
    manifest["library_size"] = library.stat().st_size
    tmp = build_dir / (MANIFEST_NAME + ".tmp")
    tmp.write_text(json.dumps(manifest, indent=1, sort_keys=True, default=str))
    os.replace(tmp, build_dir / MANIFEST_NAME)
    return manifest


def publish(build_dir: Path, key: str, root: Path | None = None) -> tuple[Path, dict]:
    """Move a finished build into place; returns the entry directory and its manifest.

    If another process published a valid entry first, ours is discarded and theirs used.
    A corrupted entry in the way is moved aside (and deleted) first.
    """
    root = root or cache_root()
    final = entry_dir(key, root)
    for _ in range(10):
        try:
            os.rename(build_dir, final)
            manifest = read_valid_manifest(final)
            if manifest is None:
                raise RuntimeError(f"cache entry {final} is invalid right after its build")
            return final, manifest
        except OSError as error:
            if error.errno not in (errno.EEXIST, errno.ENOTEMPTY, errno.EISDIR):
                raise
        manifest = read_valid_manifest(final)
        if manifest is not None:
            shutil.rmtree(build_dir, ignore_errors=True)
            return final, manifest
        # corrupted entry in the way: move it aside, then retry the rename
        trash = root / f".trash-{key}-{uuid.uuid4().hex[:8]}"
        try:
            os.rename(final, trash)
        except FileNotFoundError:
            pass
        shutil.rmtree(trash, ignore_errors=True)
    raise RuntimeError(f"could not publish cache entry {final}")
