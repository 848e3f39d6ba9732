"""The signed build cache of ``onboard simulate`` (simulate/build_cache.py).

Oracles: the system built from scratch (codegen.rhs.build_system) for the bit-for-bit
equality of the cached one (structure key, layouts, parameter defaults, modal basis, the
right-hand side and the outputs evaluated at a random state); the entry's own bytes for the
tampering cases (one byte changed, a file others may write, a payload signed with another
key), each refused with one CacheWarning line and rebuilt; the threadpoolctl contract
(limits apply to the BLAS libraries loaded when the block starts) for the import order of
the reduction.
"""

from __future__ import annotations

import os
import subprocess
import sys
import warnings

import numpy as np
import pytest

from onboard.codegen import cache
from onboard.simulate import build_cache
from onboard.simulate.prepared import build_scenario_system
from onboard.simulate.scenario import load_scenario

from test_startup import scenario_file


@pytest.fixture
def scenario(tmp_path, monkeypatch):
    monkeypatch.setenv("ONBOARD_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setenv("ONBOARD_CACHE_KEY_FILE", str(tmp_path / "config" / "cache_key"))
    return load_scenario(scenario_file(tmp_path))


def no_build(monkeypatch):
    """Make any build fail: the system must come from the cache."""
    import onboard.codegen.rhs as rhs

    def refused(*args, **kwargs):
        raise AssertionError("built although the entry was in the cache")
    monkeypatch.setattr(rhs, "build_system", refused)


def same_system(a, b) -> None:
    assert a.structure_key == b.structure_key
    assert a.state_names == b.state_names and a.parameter_names == b.parameter_names
    assert np.array_equal(a.parameter_defaults, b.parameter_defaults)
    assert np.array_equal(a.basis.modes, b.basis.modes)
    assert [o.name for o in a.output_layout] == [o.name for o in b.output_layout]
    x = a.state_initial + np.random.default_rng(3).standard_normal(a.nx) * 1e-6
    for f, g in ((a.rhs, b.rhs), (a.outputs, b.outputs)):
        for u, v in zip(f.call([0.01, x, np.zeros(a.nu), a.parameter_defaults]),
                        g.call([0.01, x, np.zeros(b.nu), b.parameter_defaults])):
            assert np.array_equal(np.array(u), np.array(v))
    assert a.parameters_read() == b.parameters_read()


def entry(tmp_path):
    (path,) = (tmp_path / "cache" / ".builds").glob("*.pickle")
    return path


def test_cached_system_is_the_built_one(scenario, tmp_path, monkeypatch):
    built = build_scenario_system(scenario)                         # no cache
    first = build_scenario_system(scenario, cache=True)             # built and stored
    assert os.stat(entry(tmp_path)).st_mode & 0o777 == 0o600
    no_build(monkeypatch)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        loaded = build_scenario_system(scenario, cache=True)
    same_system(loaded, built)
    same_system(first, built)


def flip_byte(path):
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0x01
    path.write_bytes(bytes(data))


def other_key(path):
    data = path.read_bytes().partition(b"\n")[2]
    cache.write_signed_bytes(path, data, build_cache.CONTEXT, secret=b"o" * 32)


@pytest.mark.parametrize("tamper", [flip_byte, lambda p: os.chmod(p, 0o666), other_key],
                         ids=["byte_changed", "writable_by_others", "other_key"])
def test_tampered_entry_is_refused_and_rebuilt(scenario, tmp_path, tamper):
    built = build_scenario_system(scenario, cache=True)
    path = entry(tmp_path)
    tamper(path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        again = build_scenario_system(scenario, cache=True)
    lines = [str(w.message) for w in caught if w.category is cache.CacheWarning]
    assert len(lines) == 1 and str(path) in lines[0] and "rebuilding" in lines[0], lines
    same_system(again, built)
    data, problem = cache.read_signed_bytes(path, build_cache.CONTEXT)
    assert problem is None and data is not None              # replaced by a valid entry
    assert os.stat(path).st_mode & 0o777 == 0o600


def test_key_follows_every_input_and_refuses_unknown_types(scenario):
    inputs = (scenario.model, scenario.base_motion, scenario.tdbs, False)
    key = build_cache.entry_key(inputs)
    assert build_cache.entry_key(inputs) == key
    assert build_cache.entry_key(inputs[:3] + (True,)) != key
    import dataclasses
    heavier = dataclasses.replace(scenario.model, gravity_acceleration=9.80665 * (1 + 1e-15))
    assert build_cache.entry_key((heavier,) + inputs[1:]) != key
    moved = (np.array([1.0, 2.0]), {"a": 1e-3})
    assert build_cache.entry_key(moved) != build_cache.entry_key((np.array([1.0, 2.0 + 1e-15]),
                                                                  {"a": 1e-3}))
    with pytest.raises(build_cache.Uncacheable):
        build_cache.entry_key((object(),))


THREADS = r"""
import sys
import threadpoolctl
seen = []
original = threadpoolctl.threadpool_limits
def recording(*args, **kwargs):
    seen.append("scipy.linalg" in sys.modules)
    return original(*args, **kwargs)
threadpoolctl.threadpool_limits = recording
import numpy as np
from onboard.codegen.reduction import modal_basis
assert "scipy.linalg" not in sys.modules
modal_basis(np.eye(4), np.diag([1.0, 2.0, 3.0, 4.0]), 2)
print(seen)
"""


def test_reduction_loads_lapack_before_limiting_its_threads():
    """threadpoolctl limits the BLAS libraries loaded when its block starts: scipy.linalg
    imported inside the block would run the reduction on every thread (another basis)."""
    result = subprocess.run([sys.executable, "-c", THREADS], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.split()[-1] == "[True]"
