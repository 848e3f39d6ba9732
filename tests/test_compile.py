"""codegen.compile / codegen.cache: compiled == uncompiled, cache safety, fallback."""

from __future__ import annotations

import multiprocessing
import os
import warnings

import casadi
import numpy as np
import pytest

from onboard.codegen import cache, compile as cg


@pytest.fixture(autouse=True)
def private_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("ONBOARD_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setenv("ONBOARD_CACHE_KEY_FILE", str(tmp_path / "config" / "cache_key"))
    monkeypatch.delenv("ONBOARD_NO_COMPILER", raising=False)
    yield


def nonlinear_system(n=6):
    """A nonlinear rhs with transcendental functions, conditionals and a sparse output."""
    t = casadi.SX.sym("t")
    x = casadi.SX.sym("x", n)
    u = casadi.SX.sym("u", 2)
    p = casadi.SX.sym("p", 3)
    xdot = casadi.vertcat(
        x[1], -p[0] * x[0] - p[1] * x[1] * casadi.sqrt(1 + x[0] ** 2) + u[0] * casadi.sin(3 * t),
        casadi.atan(x[3]) * casadi.cos(p[2] * t), casadi.if_else(x[2] > 0, x[2] ** 3, -x[4]),
        casadi.fmax(x[5], 0.1) * casadi.exp(-x[4] ** 2) + u[1], 0)  # structural zero last
    rhs = casadi.Function("rhs", [t, x, u, p], [xdot], ["t", "x", "u", "p"], ["xdot"])
    outputs = casadi.Function("outputs", [t, x, u, p],
                              [casadi.vertcat(x[0], x[2]), casadi.horzcat(x[1] * p[0], u[0])],
                              ["t", "x", "u", "p"], ["a", "b"])
    return rhs, outputs


def test_compiled_equals_uncompiled_random_inputs():
    """Same expression graph, C double arithmetic vs CasADi VM: 1e-12 relative (the tolerance
    asked for; both evaluate the same operations, differences are round-off only)."""
    rhs, outputs = nonlinear_system()
    system, library = cg.compile_system(rhs, outputs, "test-random", jacobian=True)
    assert library.compiled and library.compile_time > 0
    rng = np.random.default_rng(1)
    for _ in range(50):
        t = rng.uniform(0, 10)
        x = rng.normal(size=6)
        u = rng.normal(size=2)
        p = rng.uniform(0.1, 5, size=3)
        ref = np.asarray(rhs(t, x, u, p)).ravel()
        got = np.asarray(library.functions["onboard_rhs"](t, x, u, p)).ravel()
        np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-300)
        y_ref = np.concatenate([np.asarray(v).ravel(order="F") for v in outputs(t, x, u, p)])
        y_got = np.asarray(library.functions["onboard_out"](t, x, u, p)).ravel()
        np.testing.assert_allclose(y_got, y_ref, rtol=1e-12, atol=1e-300)
    assert system.output_layout == [("a", (2, 1)), ("b", (1, 2))]
    # the compiled Jacobian (used by CVODES) equals CasADi's symbolic Jacobian
    jac = library.functions["onboard_rhs"].jacobian()
    assert jac.class_name() == "External"
    x = rng.normal(size=6)
    ref = np.asarray(casadi.Function("j", rhs.sx_in(), [casadi.jacobian(rhs.call(rhs.sx_in())[0],
                                                                       rhs.sx_in()[1])])(
        0.3, x, [1, 2], [1, 2, 3]))
    got = np.asarray(jac(0.3, x, [1, 2], [1, 2, 3], np.zeros(6))[1])
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-300)


def test_cache_hit_and_key_depends_on_structure_and_flags():
    rhs, outputs = nonlinear_system()
    _, first = cg.compile_system(rhs, outputs, "k")
    _, second = cg.compile_system(rhs, outputs, "k")
    assert not first.cache_hit and second.cache_hit and second.compile_time == 0.0
    assert second.library == first.library
    _, other_flags = cg.compile_system(rhs, outputs, "k", flags=("-O1", "-fPIC", "-shared"))
    assert other_flags.key != first.key
    _, other_key = cg.compile_system(rhs, outputs, "k2")
    assert other_key.key != first.key
    manifest = second.manifest
    assert manifest["flags"] == list(cg.default_flags())
    assert manifest["casadi_version"] == casadi.__version__


def test_truncated_library_is_detected_and_rebuilt(tmp_path):
    """An entry truncated on disk (e.g. a build killed mid-copy, a full disk) fails its
    size check and is rebuilt with one warning line. The first build happens in another
    process so that this process never maps the file that gets truncated (truncating a
    mapped library in place is a SIGBUS for whoever has it loaded, not a cache question)."""
    cache_dir = os.environ["ONBOARD_CACHE_DIR"]
    context = multiprocessing.get_context("spawn")
    queue = context.Queue()
    child = context.Process(target=_build_in_child, args=(cache_dir, queue))
    child.start()
    status, path, value, _ = queue.get(timeout=120)
    child.join(timeout=60)
    assert status == "ok", path
    library = cache.Path(path)
    data = library.read_bytes()
    library.write_bytes(data[: len(data) // 3])
    assert cache.read_valid_manifest(library.parent) is None
    rhs, outputs = nonlinear_system()
    with pytest.warns(cache.CacheWarning, match="lib.so has .* bytes.*rebuilding"):
        _, again = cg.compile_system(rhs, outputs, "race")
    assert not again.cache_hit
    assert again.library == library
    assert cache.read_valid_manifest(library.parent) is not None
    rebuilt = np.asarray(again.functions["onboard_rhs"](0.5, np.ones(6), [1, 1], [1, 2, 3]))
    assert float(rebuilt.sum()) == value
    assert not [p for p in os.listdir(cache_dir) if p.startswith((".build", ".trash"))]


def _build_in_child(cache_dir, queue, barrier=None):
    os.environ["ONBOARD_CACHE_DIR"] = cache_dir
    try:
        rhs, outputs = nonlinear_system()
        if barrier is not None:
            barrier.wait(timeout=120)  # both processes start building at the same moment
        system, library = cg.compile_system(rhs, outputs, "race")
        value = np.asarray(library.functions["onboard_rhs"](0.5, np.ones(6), [1, 1], [1, 2, 3]))
        queue.put(("ok", str(library.library), float(value.sum()), library.cache_hit))
    except Exception as error:  # pragma: no cover - reported to the parent
        queue.put(("error", repr(error), 0.0, None))


@pytest.mark.long
def test_two_processes_build_the_same_function_at_once(tmp_path):
    cache_dir = str(tmp_path / "race-cache")
    context = multiprocessing.get_context("spawn")
    queue = context.Queue()
    barrier = context.Barrier(2)
    children = [context.Process(target=_build_in_child, args=(cache_dir, queue, barrier))
                for _ in range(2)]
    for child in children:
        child.start()
    results = [queue.get(timeout=120) for _ in children]
    for child in children:
        child.join(timeout=60)
    assert all(r[0] == "ok" for r in results), results
    assert results[0][1] == results[1][1]
    assert results[0][2] == results[1][2]
    entries = [p for p in os.listdir(cache_dir) if not p.startswith(".")]
    assert len(entries) == 1
    assert not [p for p in os.listdir(cache_dir) if p.startswith(".build")]


def test_losing_publisher_uses_the_winners_entry(tmp_path):
    """The rename race made deterministic: two finished builds of one key; the second
    publication finds a valid entry, discards its own build and returns the winner's."""
    root = tmp_path / "root"
    root.mkdir()
    builds = []
    for content in (b"first library", b"second library"):
        build = cache.new_build_dir("k" * 40, root)
        (build / cache.LIBRARY_NAME).write_bytes(content)
        cache.write_manifest(build, {"which": content.decode()}, "k" * 40)
        builds.append(build)
    final, manifest = cache.publish(builds[0], "k" * 40, root)
    assert manifest["which"] == "first library"
    final2, manifest2 = cache.publish(builds[1], "k" * 40, root)
    assert final2 == final and manifest2["which"] == "first library"
    assert not builds[1].exists()
    assert (final / cache.LIBRARY_NAME).read_bytes() == b"first library"


def test_fallback_without_compiler_warns_once(monkeypatch):
    monkeypatch.setenv("ONBOARD_NO_COMPILER", "1")
    monkeypatch.setattr(cg, "_warned_fallback", False)
    rhs, outputs = nonlinear_system()
    with pytest.warns(RuntimeWarning, match="falling back"):
        system, library = cg.compile_system(rhs, outputs, "fallback")
    assert not library.compiled and library.driver is None
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cg.compile_system(rhs, outputs, "fallback")  # no second warning
    value = np.asarray(library.functions["onboard_rhs"](0.0, np.ones(6), [0, 0], [1, 1, 1]))
    assert value.shape == (6, 1)


def test_compiled_equals_uncompiled_on_the_benchmark_rotor():
    """The 40-element AMB benchmark rotor (nonlinear AMB law, controllers, 10 modes): compiled
    rhs and outputs equal CasADi's evaluation to 1e-12 relative to each vector's largest
    entry (entries that cancel to ~0 carry the round-off of their larger terms)."""
    from pathlib import Path

    from onboard.codegen.model import load_model
    from onboard.codegen.rhs import build_system

    model = load_model(Path(__file__).resolve().parents[1] / "examples" / "models"
                       / "benchmark_amb_rotor.toml")
    system = build_system(model)
    functions, library = cg.compile_system(system.rhs, system.outputs, system.structure_key)
    assert library.compiled
    rng = np.random.default_rng(7)
    for _ in range(20):
        x = rng.normal(scale=1e-4, size=system.nx)
        x[-1] = rng.uniform(0, 100)  # spin angle
        p = system.parameter_vector({"speed": rng.uniform(0, 1000)})
        t = rng.uniform(0, 1)
        ref = np.asarray(system.rhs(t, x, [], p)).ravel()
        got = np.asarray(library.functions["onboard_rhs"](t, x, [], p)).ravel()
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12 * np.max(np.abs(ref)))
        y_ref = [np.asarray(v).ravel(order="F") for v in system.outputs(t, x, [], p)]
        y_got = np.asarray(library.functions["onboard_out"](t, x, [], p)).ravel()
        offset = 0
        for block in y_ref:
            part = y_got[offset:offset + block.size]
            offset += block.size
            np.testing.assert_allclose(part, block, rtol=0,
                                       atol=1e-12 * max(np.max(np.abs(block), initial=0), 1e-300))


def test_driver_reports_its_methods_and_state_layout(monkeypatch):
    """The Python side reads the method codes and the state buffer layout from the compiled
    driver (nothing repeated in Python), the status codes reach the compiler as macros, and a
    library whose onboard_call_t differs from codegen.driver.Call is refused."""
    import ctypes

    from onboard.codegen import driver

    rhs, outputs = nonlinear_system()
    _, library = cg.compile_system(rhs, outputs, "abi")
    assert library.driver.method_codes == {"dopri5": 0, "rk4": 1, "rk5": 2}
    assert library.manifest["defines"]["ONBOARD_ST_HMIN"] == int(driver.Status.HMIN)
    state = library.driver.new_state(0.25, np.arange(6.0))
    t, x = library.driver.read_state(state, 6)
    assert t == 0.25 and np.array_equal(x, np.arange(6.0))

    class Longer(ctypes.Structure):
        _fields_ = driver.Call._fields_ + [("extra", ctypes.c_double)]

    monkeypatch.setattr(driver, "Call", Longer)
    with pytest.raises(RuntimeError, match="onboard_call_t"):
        driver.Driver(library.driver.library)
