"""Concurrency of the compiled-model cache (codegen/cache.py, codegen/compile.py).

- Three processes started at the same moment (a barrier) build, compile, load and run the
  same model with an empty cache: all succeed, the results are bit-identical, the cache
  holds one entry and no build leftovers. (Two processes and the rename race made
  deterministic: tests/test_compile.py; Dask workers compiling at once:
  tests/test_reliability_reproducible.py::test_local_processes_and_dask_sweeps_are_bit_identical.)
- A damaged entry (manifest garbage, manifest missing, library emptied, library replaced by
  other bytes of the same size) is detected by its checksum and rebuilt, and the rebuilt
  library gives the same numbers. (Truncated library: tests/test_compile.py.)
"""

from __future__ import annotations

import json
import multiprocessing
import os
import sys
from pathlib import Path

import pytest

from onboard.codegen import cache

# processes started at once and cache damage: the long run (pyproject markers)
pytestmark = pytest.mark.long

sys.path.insert(0, str(Path(__file__).parent))
from fuzz.sim_point import simulate_point  # noqa: E402


def _child(cache_dir, work_dir, barrier, queue):
    try:
        barrier.wait(timeout=120)
        result = simulate_point(3000.0, 2.0, cache_dir, work_dir)
        queue.put(("ok", result["digest"], result["final_state"].tobytes()))
    except Exception as error:  # pragma: no cover - reported to the parent
        queue.put(("error", repr(error), b""))


def test_three_processes_compile_and_run_the_same_model_at_once(tmp_path):
    cache_dir, work_dir = tmp_path / "cache", tmp_path / "work"
    context = multiprocessing.get_context("spawn")
    barrier, queue = context.Barrier(3), context.Queue()
    children = [context.Process(target=_child, args=(str(cache_dir), str(work_dir), barrier, queue))
                for _ in range(3)]
    for child in children:
        child.start()
    results = [queue.get(timeout=240) for _ in children]
    for child in children:
        child.join(timeout=60)
    assert all(r[0] == "ok" for r in results), results
    assert len({r[1] for r in results}) == 1 and len({r[2] for r in results}) == 1
    entries = [p for p in os.listdir(cache_dir) if not p.startswith(".")]
    assert len(entries) == 1, entries
    assert not [p for p in os.listdir(cache_dir) if p.startswith((".build", ".trash"))]


def _damage_manifest_garbage(entry):
    (entry / cache.MANIFEST_NAME).write_text("{not json")


def _damage_manifest_missing(entry):
    (entry / cache.MANIFEST_NAME).unlink()


def _damage_library_empty(entry):
    (entry / cache.LIBRARY_NAME).write_bytes(b"")


def _damage_library_same_size(entry):
    library = entry / cache.LIBRARY_NAME
    data = bytearray(library.read_bytes())
    data[len(data) // 2] ^= 0xFF                       # one flipped byte, size unchanged
    library.write_bytes(bytes(data))


DAMAGES = [_damage_manifest_garbage, _damage_manifest_missing, _damage_library_empty,
           _damage_library_same_size]


def test_damaged_cache_entries_are_detected_and_rebuilt(tmp_path):
    """One pristine entry is built in a child process; each damage is applied to a copy of
    it in a cache of its own, so that this process never maps a file that gets damaged
    (rewriting a mapped library is a SIGBUS for whoever has it loaded)."""
    import shutil

    pristine, work_dir = tmp_path / "pristine", tmp_path / "work"
    context = multiprocessing.get_context("spawn")
    barrier, queue = context.Barrier(1), context.Queue()
    child = context.Process(target=_child, args=(str(pristine), str(work_dir), barrier, queue))
    child.start()
    status, digest, final = queue.get(timeout=240)
    child.join(timeout=60)
    assert status == "ok", digest
    (key,) = [p for p in os.listdir(pristine) if not p.startswith(".")]
    for damage in DAMAGES:
        cache_dir = tmp_path / damage.__name__
        shutil.copytree(pristine, cache_dir)
        entry = cache_dir / key
        damage(entry)
        assert cache.read_valid_manifest(entry) is None, damage.__name__
        again = simulate_point(3000.0, 2.0, cache_dir, work_dir)
        assert again["digest"] == digest and again["final_state"].tobytes() == final, damage.__name__
        assert cache.read_valid_manifest(entry) is not None, damage.__name__
        assert json.loads((entry / cache.MANIFEST_NAME).read_text())["key"] == key
        assert not [p for p in os.listdir(cache_dir) if p.startswith((".build", ".trash"))]
