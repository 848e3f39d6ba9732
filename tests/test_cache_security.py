"""codegen.cache trusts only libraries this user's onboard built.

- A library planted in an entry with a manifest whose size and SHA-256 match it (but no
  HMAC of this user's key) is never loaded: its constructor, which writes a marker file,
  does not run; the entry is rebuilt with one warning line.
- Under umask 000 the key, the cache root and its entries are still 0700/0600.
- A truncated library with a matching size/SHA-256 manifest is one warning line and a
  rebuild, never a crash (the load runs in a child process so that a SIGBUS fails the test).
- A root of mode 1777 (with an entry planted by uid 65534), or owned by uid 65534, is not
  used: the library is built in the private directory the warning names.
- An entry owned by another user is rebuilt; a key file readable by others is refused.

The victim compiles a one-line Function (about 0.3 s); loads that must not be able to
crash or to reuse a library already mapped by pytest run in a fresh interpreter.
"""

from __future__ import annotations

import hashlib
import json
import os
import stat
import subprocess
import sys
import warnings

import casadi
import pytest

from onboard.codegen import cache, compile as cg
from onboard.errors import InputError

pytestmark = pytest.mark.skipif(cg.find_compiler() is None, reason="needs a C compiler")

NOBODY = 65534

VICTIM = r"""
import json, sys, warnings
import casadi
from onboard.codegen import compile as cg
x = casadi.SX.sym("x")
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    library = cg.compile_functions({"f": casadi.Function("f", [x], [2 * casadi.sin(x)])}, "sec")
    value = float(library.functions["f"](0.5))
print(json.dumps({"library": str(library.library), "hit": library.cache_hit, "value": value,
                  "warnings": [str(w.message) for w in caught
                               if w.category.__name__ == "CacheWarning"]}))
"""

PLANTED_C = r"""
#include <stdio.h>
#include <stdlib.h>
__attribute__((constructor)) static void planted(void) {
    const char *path = getenv("ONBOARD_TEST_MARKER");
    FILE *file = path ? fopen(path, "w") : NULL;
    if (file) { fputs("constructor ran\n", file); fclose(file); }
}
"""


@pytest.fixture
def env(tmp_path, monkeypatch):
    """A private cache root and key file; the marker the planted constructor would write."""
    monkeypatch.setenv("ONBOARD_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setenv("ONBOARD_CACHE_KEY_FILE", str(tmp_path / "config" / "cache_key"))
    monkeypatch.setenv("ONBOARD_TEST_MARKER", str(tmp_path / "marker"))
    monkeypatch.delenv("ONBOARD_NO_COMPILER", raising=False)
    return tmp_path


def run_victim(umask=None):
    """Compile and evaluate the tiny Function in a fresh interpreter; returns its report."""
    code = VICTIM if umask is None else f"import os; os.umask({umask})\n" + VICTIM
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 0, (result.returncode, result.stderr[-2000:])
    return json.loads(result.stdout.splitlines()[-1])


def plant(entry, library_bytes):
    """Replace the entry's library by ``library_bytes`` and make the size and SHA-256 of
    the manifest match it, as an attacker without the user key can."""
    manifest = json.loads((entry / cache.MANIFEST_NAME).read_text())
    manifest["library_size"] = len(library_bytes)
    manifest["library_sha256"] = hashlib.sha256(library_bytes).hexdigest()
    tmp = entry / "planted.tmp"
    tmp.write_bytes(library_bytes)
    os.replace(tmp, entry / cache.LIBRARY_NAME)
    (entry / cache.MANIFEST_NAME).write_text(json.dumps(manifest))


def planted_library(tmp_path):
    source = tmp_path / "planted.c"
    source.write_text(PLANTED_C)
    output = tmp_path / "planted.so"
    subprocess.run([cg.find_compiler(), "-shared", "-fPIC", "-o", str(output), str(source)],
                   check=True, capture_output=True)
    return output.read_bytes()


def one_refusal(report, *words):
    assert len(report["warnings"]) == 1, report["warnings"]
    (message,) = report["warnings"]
    assert "\n" not in message and all(word in message for word in words), message
    return message


def test_planted_library_with_matching_checksum_is_not_loaded(env):
    first = run_victim()
    entry = cache.Path(first["library"]).parent
    plant(entry, planted_library(env))
    again = run_victim()
    assert not (env / "marker").exists(), "the planted library's constructor ran"
    one_refusal(again, str(entry), "not signed", "rebuilding")
    assert not again["hit"] and again["library"] == first["library"]
    assert again["value"] == first["value"]
    assert cache.read_valid_manifest(entry) is not None
    assert run_victim()["hit"]


def test_umask_000_still_gives_private_modes(env, monkeypatch):
    monkeypatch.setenv("ONBOARD_CACHE_DIR", str(env / "deep" / "er" / "cache"))
    report = run_victim(umask=0)
    entry = cache.Path(report["library"]).parent
    mode = lambda path: stat.S_IMODE(os.stat(path).st_mode)  # noqa: E731
    for directory in (env / "deep", env / "deep" / "er", entry.parent, entry, env / "config"):
        assert mode(directory) == 0o700, directory
    assert mode(env / "config" / "cache_key") == 0o600
    assert mode(entry / cache.LIBRARY_NAME) == 0o700
    files = [p for p in entry.iterdir() if p.name != cache.LIBRARY_NAME]
    assert files and all(mode(p) == 0o600 for p in files), [(p.name, oct(mode(p))) for p in files]


def test_truncated_library_with_matching_manifest_is_one_line_and_a_rebuild(env):
    first = run_victim()
    library = cache.Path(first["library"])
    data = library.read_bytes()
    plant(library.parent, data[: len(data) // 3])
    again = run_victim()
    one_refusal(again, str(library.parent), "rebuilding")
    assert not again["hit"] and again["value"] == first["value"]
    assert library.read_bytes() == data


def test_world_writable_root_with_a_planted_entry_is_not_used(env):
    """The probe of the issue: root mode 1777, an entry of uid 65534 with a planted library
    and a manifest that matches it."""
    first = run_victim()
    root = env / "cache"
    entry = cache.Path(first["library"]).parent
    plant(entry, planted_library(env))
    for path in (root, entry, *entry.iterdir()):
        os.chown(path, NOBODY, NOBODY)
    os.chmod(root, 0o1777)
    again = run_victim()
    assert not (env / "marker").exists(), "the planted library's constructor ran"
    message = one_refusal(again, str(root), "mode 1777", "not used")
    fallback = cache.Path(again["library"]).parents[1]
    assert root not in cache.Path(again["library"]).parents
    assert f"building in {fallback} instead" in message
    assert again["value"] == first["value"]


def test_root_owned_by_another_user_is_not_used(env):
    root = env / "cache"
    root.mkdir(mode=0o700)
    os.chown(root, NOBODY, NOBODY)
    x = casadi.SX.sym("x")
    with pytest.warns(cache.CacheWarning, match=f"owned by uid {NOBODY}.*not used"):
        library = cg.compile_functions({"g": casadi.Function("g", [x], [x + 1])}, "owner")
    assert root not in library.library.parents
    assert not os.listdir(root)
    assert float(library.functions["g"](1.0)) == 2.0


def test_entry_of_another_user_is_rebuilt(env):
    x = casadi.SX.sym("x")
    functions = {"h": casadi.Function("h", [x], [3 * x])}
    entry = cg.compile_functions(functions, "entry").library.parent
    os.chown(entry, NOBODY, NOBODY)
    with pytest.warns(cache.CacheWarning, match=f"entry directory is owned by uid {NOBODY}"):
        again = cg.compile_functions(functions, "entry")
    assert not again.cache_hit and os.stat(entry).st_uid == os.geteuid()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert cg.compile_functions(functions, "entry").cache_hit


def test_key_file_readable_by_others_is_refused(env):
    x = casadi.SX.sym("x")
    functions = {"k": casadi.Function("k", [x], [x])}
    cg.compile_functions(functions, "key")
    os.chmod(env / "config" / "cache_key", 0o644)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError, match="cache_key: mode = 644") as error:
            cg.compile_functions(functions, "key")
    assert "\n" not in str(error.value)
