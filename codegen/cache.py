"""On-disk cache of compiled libraries: private to one user, safe for several processes.

Layout: ``<root>/<key>/`` holds the shared library ``lib.so``, its generated C sources and a
``manifest.json`` with what it was built from, the library's size and SHA-256, and
``library_hmac`` = HMAC-SHA256(user key, context + entry key + manifest + library bytes).
The root is ``$ONBOARD_CACHE_DIR`` if set, else ``~/.cache/onboard``.

Trust: only libraries this user's onboard built are loaded. The user key (32 random bytes)
lives outside the cache in ``$ONBOARD_CACHE_KEY_FILE``, else
``$XDG_CONFIG_HOME/onboard/cache_key``, else ``~/.config/onboard/cache_key``, created 0600
in a 0700 directory. :func:`verify_entry` reads the library bytes, checks size, SHA-256 and
HMAC before anyone loads it; a library planted with a matching checksum but without the key
fails the HMAC and is rebuilt (one :class:`CacheWarning` line), never loaded.

Permissions are umask-proof: directories are created 0700 and files set 0600 (``lib.so``
0700) with an explicit chmod. A root that is not a directory of this user, is writable by
group/others, or has an ancestor that another user (other than root) owns or that others
may write without the sticky bit, is refused with one warning line and the process builds
in a private ``tempfile.mkdtemp`` directory instead (removed at exit). An entry (or file in
it) owned by another user or writable by group/others is refused and rebuilt.

Publication is atomic: an entry is built in a private temporary directory under the root
and renamed into place with one ``os.rename`` (atomic on POSIX within one file system). When
two processes build the same entry at once, the first rename wins and the second process
finds a valid entry and discards its own build; both succeed. An entry that fails
verification (truncated, corrupted, half-deleted, unsigned) is moved aside and rebuilt.

Signed data files under the same rules (:func:`write_signed_json` / :func:`read_signed_json`,
:func:`write_signed_bytes` / :func:`read_signed_bytes`: 0600, HMAC of the user key, a
context and the file name, checked before use, written atomically): the memo of quantity
conversions (codegen/quantity_memo.py, ``<root>/.units``) and the built systems of
``onboard simulate`` (simulate/build_cache.py, ``<root>/.builds``).
"""

from __future__ import annotations

import atexit
import errno
import hashlib
import hmac
import json
import os
import secrets
import shutil
import stat
import tempfile
import time
import uuid
import warnings
from pathlib import Path

from onboard.errors import InputError

LIBRARY_NAME = "lib.so"
MANIFEST_NAME = "manifest.json"
KEY_FILE_ENV = "ONBOARD_CACHE_KEY_FILE"
HMAC_CONTEXT = b"onboard-cache-v1\0"
KEY_BYTES = 32

#: refused root (str) -> the private directory this process builds in instead
_fallback_roots: dict[str, Path] = {}


class CacheWarning(RuntimeWarning):
    """A cache root or entry was refused; the message (one line) says why and where instead."""


def _warn(message: str) -> None:
    warnings.warn(message, CacheWarning, stacklevel=3)


# --------------------------------------------------------------------------- permissions
def make_private_dirs(path: Path) -> Path:
    """Create ``path`` and its missing parents with mode 0700 whatever the umask."""
    missing = []
    current = Path(path)
    while not current.exists():
        missing.append(current)
        current = current.parent
    for directory in reversed(missing):
        try:
            os.mkdir(directory, 0o700)
        except FileExistsError:
            continue
        os.chmod(directory, 0o700)
    return Path(path)


def _mode_problem(info: os.stat_result, kind: str) -> str | None:
    """Why a file or directory with status ``info`` is not this user's alone, or None."""
    mode = stat.S_IMODE(info.st_mode)
    expected = stat.S_ISDIR if kind == "directory" else stat.S_ISREG
    if not expected(info.st_mode):
        return f"not a {kind}"
    if info.st_uid != os.geteuid():
        return f"owned by uid {info.st_uid} (mode {mode:o})"
    if mode & 0o022:
        return f"writable by group/others (mode {mode:o})"
    return None


def _ancestor_problem(path: Path) -> str | None:
    """Why an ancestor of ``path`` lets another user replace it, or None."""
    for parent in path.parents:
        info = os.stat(parent)
        mode = stat.S_IMODE(info.st_mode)
        if info.st_uid not in (os.geteuid(), 0):
            return f"inside {parent}, owned by uid {info.st_uid}"
        if mode & 0o022 and not mode & stat.S_ISVTX:
            return f"inside {parent}, writable by group/others (mode {mode:o})"
    return None


def private_dir_problem(path: Path) -> str | None:
    """Why the directory ``path`` (symlinks resolved) is not private to this user, or None."""
    try:
        info = os.lstat(path)
    except OSError as error:
        return f"unusable ({error.strerror})"
    return _mode_problem(info, "directory") or _ancestor_problem(path)


# --------------------------------------------------------------------------- roots
def cache_root() -> Path:
    """The cache root directory (created 0700 if missing), or this process's private
    fallback directory when the root is not private to this user (one warning line)."""
    requested = os.environ.get("ONBOARD_CACHE_DIR")
    path = Path(requested).expanduser() if requested else Path.home() / ".cache" / "onboard"
    path = Path(os.path.realpath(path))
    make_private_dirs(path)
    problem = private_dir_problem(path)
    return path if problem is None else _fallback_root(path, problem)


def private_subdir(name: str) -> Path | None:
    """``<root>/<name>`` created 0700 when the cache root is private to this user (as
    :func:`cache_root` checks), else None, silently: for caches of what onboard derives from
    installed packages (pint's parsed unit definitions, :mod:`codegen.units`) that are
    rebuilt without it, so a refused root is no reason for a warning or a temporary root."""
    requested = os.environ.get("ONBOARD_CACHE_DIR")
    root = Path(requested).expanduser() if requested else Path.home() / ".cache" / "onboard"
    try:
        root = Path(os.path.realpath(root))
        make_private_dirs(root)
        if private_dir_problem(root) is not None:
            return None
        path = make_private_dirs(root / name)
        return path if private_dir_problem(path) is None else None
    except OSError:
        return None


def _fallback_root(refused: Path, problem: str) -> Path:
    fallback = _fallback_roots.get(str(refused))
    if fallback is None:
        fallback = Path(tempfile.mkdtemp(prefix="onboard-cache-"))
        trouble = private_dir_problem(fallback)
        if trouble is not None:
            raise InputError(None, "TMPDIR", str(fallback.parent),
                             f"a directory other users cannot write ({trouble})")
        atexit.register(shutil.rmtree, fallback, True)
        _fallback_roots[str(refused)] = fallback
        _warn(f"onboard: cache root {refused} is {problem}; not used, building in "
              f"{fallback} instead")
    return fallback


# --------------------------------------------------------------------------- user key
def key_file() -> Path:
    """Where the user key lives: ``$ONBOARD_CACHE_KEY_FILE``, else the XDG config dir."""
    override = os.environ.get(KEY_FILE_ENV)
    if override:
        return Path(os.path.realpath(Path(override).expanduser()))
    config = os.environ.get("XDG_CONFIG_HOME", "")
    base = Path(config) if os.path.isabs(config) else Path.home() / ".config"
    return Path(os.path.realpath(base / "onboard" / "cache_key"))


def user_key() -> bytes:
    """The user's secret key (created on first use; refused unless 0600 and this user's)."""
    path = key_file()
    make_private_dirs(path.parent)
    problem = private_dir_problem(path.parent)
    if problem is not None:
        raise InputError(path.parent, "directory", problem,
                         "a directory of this user that others cannot write (mode 0700)")
    try:
        handle = os.open(path, os.O_RDONLY | os.O_NOFOLLOW)
    except FileNotFoundError:
        _create_key(path)
        handle = os.open(path, os.O_RDONLY | os.O_NOFOLLOW)
    with os.fdopen(handle, "rb") as stream:
        info = os.fstat(stream.fileno())
        if (not stat.S_ISREG(info.st_mode) or info.st_uid != os.geteuid()
                or stat.S_IMODE(info.st_mode) & 0o077):
            raise InputError(path, "mode", f"{stat.S_IMODE(info.st_mode):o} uid {info.st_uid}",
                             "a regular file of this user with mode 600")
        key = stream.read()
    if len(key) < KEY_BYTES:
        raise InputError(path, "length", len(key),
                         f"at least {KEY_BYTES} bytes (delete the file for a new key)")
    return key


def _create_key(path: Path) -> None:
    """Write a new random key next to ``path`` (0600) and link it into place, so that a
    concurrent creator's key is never overwritten and never read half-written."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}")
    handle = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o600)
    try:
        os.fchmod(handle, 0o600)
        os.write(handle, secrets.token_bytes(KEY_BYTES))
        os.fsync(handle)
        os.close(handle)
        try:
            os.link(tmp, path)
        except FileExistsError:
            pass
    finally:
        tmp.unlink(missing_ok=True)


# --------------------------------------------------------------------------- entries
def make_key(parts: dict) -> str:
    """A stable hexadecimal key from a JSON-serialisable mapping of everything that matters."""
    text = json.dumps(parts, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:40]


def entry_dir(key: str, root: Path | None = None) -> Path:
    return (root or cache_root()) / key


def library_hmac(secret: bytes, key: str, manifest: dict, library: bytes) -> str:
    """HMAC-SHA256 of the entry key, the manifest (without this field) and the library."""
    fields = {k: v for k, v in manifest.items() if k != "library_hmac"}
    mac = hmac.new(secret, HMAC_CONTEXT + key.encode() + b"\0", hashlib.sha256)
    mac.update(json.dumps(fields, sort_keys=True, default=str).encode() + b"\0")
    mac.update(library)
    return mac.hexdigest()


class _Refused(Exception):
    """A file of an entry that must not be trusted (the message says why)."""


def _read_private(path: Path) -> bytes:
    """The bytes of ``path`` if it is a regular file of this user that others cannot write."""
    try:
        handle = os.open(path, os.O_RDONLY | os.O_NOFOLLOW)
    except FileNotFoundError:
        raise _Refused(f"{path.name} is missing") from None
    except OSError as error:
        raise _Refused(f"{path.name} cannot be opened ({error.strerror})") from None
    with os.fdopen(handle, "rb") as stream:
        problem = _mode_problem(os.fstat(stream.fileno()), "regular file")
        if problem is not None:
            raise _Refused(f"{path.name} is {problem}")
        return stream.read()


def verify_entry(directory: Path) -> tuple[dict | None, str | None]:
    """``(manifest, None)`` for an entry this user built; ``(None, None)`` when there is no
    entry; ``(None, reason)`` for one that must not be loaded. The library's bytes are read
    here and checked (size, SHA-256, HMAC with the user key) before anything loads them."""
    try:
        info = os.lstat(directory)
    except FileNotFoundError:
        return None, None
    problem = _mode_problem(info, "directory")
    if problem is not None:
        return None, f"entry directory is {problem}"
    secret = user_key()
    try:
        manifest = json.loads(_read_private(directory / MANIFEST_NAME))
        library = _read_private(directory / LIBRARY_NAME)
        if len(library) != manifest["library_size"]:
            raise _Refused(f"{LIBRARY_NAME} has {len(library)} bytes, manifest says "
                           f"{manifest['library_size']}")
        if hashlib.sha256(library).hexdigest() != manifest["library_sha256"]:
            raise _Refused(f"{LIBRARY_NAME} does not match its SHA-256")
        expected = library_hmac(secret, directory.name, manifest, library)
        if not hmac.compare_digest(expected, str(manifest.get("library_hmac", ""))):
            raise _Refused("manifest is not signed with this user's key")
    except _Refused as refused:
        return None, str(refused)
    except (json.JSONDecodeError, UnicodeDecodeError, KeyError, TypeError, AttributeError):
        return None, f"{MANIFEST_NAME} is unreadable"
    return manifest, None


def read_valid_manifest(directory: Path) -> dict | None:
    """The manifest of a complete entry this user built, else None (see verify_entry)."""
    return verify_entry(directory)[0]


def warn_rebuild(directory: Path, reason: str) -> None:
    """The one line said when an existing entry is refused and rebuilt."""
    _warn(f"onboard: cache entry {directory} refused ({reason}); rebuilding it")


# --------------------------------------------------------------------------- building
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
    """A private (0700) directory to build an entry in (same file system as the cache)."""
    root = root or cache_root()
    sweep_stale(root)
    path = root / f".build-{key}-{os.getpid()}-{uuid.uuid4().hex[:8]}"
    os.mkdir(path, 0o700)
    os.chmod(path, 0o700)
    return path


def write_manifest(build_dir: Path, manifest: dict, key: str) -> dict:
    """Sign the library of ``build_dir`` for entry ``key``, write ``manifest`` (with size,
    SHA-256 and HMAC) and set every file to 0600, the library to 0700."""
    library = (build_dir / LIBRARY_NAME).read_bytes()
    manifest = json.loads(json.dumps(manifest, sort_keys=True, default=str))
    manifest["library_sha256"] = hashlib.sha256(library).hexdigest()
    manifest["library_size"] = len(library)
    manifest["library_hmac"] = library_hmac(user_key(), key, manifest, library)
    tmp = build_dir / (MANIFEST_NAME + ".tmp")
    handle = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o600)
    with os.fdopen(handle, "w") as stream:
        stream.write(json.dumps(manifest, indent=1, sort_keys=True))
    os.replace(tmp, build_dir / MANIFEST_NAME)
    for path in build_dir.iterdir():
        os.chmod(path, 0o700 if path.name == LIBRARY_NAME else 0o600)
    return manifest


def publish(build_dir: Path, key: str, root: Path | None = None) -> tuple[Path, dict]:
    """Move a finished build into place; returns the entry directory and its manifest.

    If another process published a valid entry first, ours is discarded and theirs used.
    An entry in the way that fails verification is moved aside (and deleted) first.
    """
    root = root or cache_root()
    final = entry_dir(key, root)
    for _ in range(10):
        try:
            os.rename(build_dir, final)
            manifest, problem = verify_entry(final)
            if manifest is None:
                raise RuntimeError(f"cache entry {final} is invalid right after its build: "
                                   f"{problem}")
            return final, manifest
        except OSError as error:
            if error.errno not in (errno.EEXIST, errno.ENOTEMPTY, errno.EISDIR):
                raise
        manifest = read_valid_manifest(final)
        if manifest is not None:
            shutil.rmtree(build_dir, ignore_errors=True)
            return final, manifest
        trash = root / f".trash-{key}-{uuid.uuid4().hex[:8]}"
        try:
            os.rename(final, trash)
        except FileNotFoundError:
            pass
        shutil.rmtree(trash, ignore_errors=True)
    raise RuntimeError(f"could not publish cache entry {final}")


# --------------------------------------------------------------------------- signed data
def _data_hmac(secret: bytes, context: str, name: str, payload: str) -> str:
    """HMAC-SHA256 (user key) of a data file's context, file name and payload text."""
    mac = hmac.new(secret, HMAC_CONTEXT + context.encode() + b"\0" + name.encode() + b"\0",
                   hashlib.sha256)
    mac.update(payload.encode())
    return mac.hexdigest()


def read_signed_json(path: Path, context: str,
                     secret: bytes | None = None) -> tuple[object | None, str | None]:
    """``(payload, None)`` of a data file :func:`write_signed_json` wrote with this user's key
    and ``context``; ``(None, None)`` when there is none; ``(None, reason)`` for one that must
    not be trusted (not this user's alone, unreadable, or its HMAC does not match: e.g.
    edited, truncated, or signed for another context or file name), as :func:`verify_entry`
    rules for libraries. ``secret``: the user key (default :func:`user_key`)."""
    path = Path(path)
    if not path.exists():
        return None, None
    try:
        record = json.loads(_read_private(path))
        payload = record["payload"]
        expected = _data_hmac(secret or user_key(), context, path.name, payload)
        if not hmac.compare_digest(expected, str(record.get("hmac", ""))):
            raise _Refused("it is not signed with this user's key")
        return json.loads(payload), None
    except _Refused as refused:
        return None, str(refused)
    except (json.JSONDecodeError, UnicodeDecodeError, KeyError, TypeError, AttributeError):
        return None, f"{path.name} is unreadable"


def write_signed_json(path: Path, payload, context: str, secret: bytes | None = None) -> None:
    """Write ``payload`` (JSON-serialisable) to ``path`` with its HMAC (user key, ``context``
    and the file name), 0600, atomically (a temporary file renamed into place: a concurrent
    reader sees the old file or the new one). ``secret``: the user key (default
    :func:`user_key`)."""
    path = Path(path)
    text = json.dumps(payload, sort_keys=True)
    record = {"hmac": _data_hmac(secret or user_key(), context, path.name, text),
              "payload": text}
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")
    handle = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o600)
    try:
        with os.fdopen(handle, "w") as stream:
            os.fchmod(stream.fileno(), 0o600)
            stream.write(json.dumps(record))
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def read_signed_bytes(path: Path, context: str,
                      secret: bytes | None = None) -> tuple[bytes | None, str | None]:
    """``(data, None)`` of a file :func:`write_signed_bytes` wrote with this user's key and
    ``context``; ``(None, None)`` when there is none; ``(None, reason)`` for one that must
    not be trusted (as :func:`read_signed_json`). The data are checked before anyone uses
    them: a pickle read here is as trusted as a library :func:`verify_entry` passed."""
    path = Path(path)
    if not path.exists():
        return None, None
    try:
        record = _read_private(path)
    except _Refused as refused:
        return None, str(refused)
    mac, _, data = record.partition(b"\n")
    expected = _data_hmac(secret or user_key(), context, path.name, "")
    expected = hmac.new(bytes.fromhex(expected), data, hashlib.sha256).hexdigest()
    if not hmac.compare_digest(expected.encode(), mac):
        return None, "it is not signed with this user's key"
    return data, None


def write_signed_bytes(path: Path, data: bytes, context: str,
                       secret: bytes | None = None) -> None:
    """Write ``data`` to ``path`` behind its HMAC (user key, ``context``, the file name),
    0600, atomically (:func:`write_signed_json`)."""
    path = Path(path)
    key = bytes.fromhex(_data_hmac(secret or user_key(), context, path.name, ""))
    mac = hmac.new(key, data, hashlib.sha256).hexdigest().encode()
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")
    handle = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o600)
    try:
        with os.fdopen(handle, "wb") as stream:
            os.fchmod(stream.fileno(), 0o600)
            stream.write(mac + b"\n" + data)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
