"""The fast paths of the compiled exponential integrator (codegen/c_templates/etd.c) and the
shared C header of the drivers (codegen/c_templates/onboard_eval.h).

Oracles: the general block-diagonal product of etd.c (any block order and size) against its
direct 1 x 1 / 2 x 2 product (blocks of consecutive states in order), on the same problem
(the same linear part with its blocks listed in reverse order takes the general path);
the phi-functions of a whole level computed in one batch against one step size at a time;
and the compile cache key against an edit of a header that a source includes.
"""

from __future__ import annotations

import casadi
import numpy as np
import pytest

from onboard.codegen import compile as codegen_compile
from onboard.simulate import exponential
from onboard.simulate.integrate import Integrator, SolverSettings

W1, W2, ZETA = 2e4, 60.0, 0.01


def _nonlinear_system():
    """Two coupled modes (a stiff one at 2e4 rad/s), a cubic spring and a harmonic force:
    eigenbasis of 2 x 2 rotation blocks, a nonlinear N."""
    t = casadi.SX.sym("t")
    x = casadi.SX.sym("x", 4)
    u = casadi.SX.sym("u", 0)
    p = casadi.SX.sym("p", 1)
    A = casadi.DM([[0, 0, 1, 0], [0, 0, 0, 1], [-W1 ** 2, 300.0, -2 * ZETA * W1, 0],
                   [300.0, -W2 ** 2, 0, -2 * ZETA * W2]])
    f = casadi.mtimes(A, x) + casadi.vertcat(0, 0, 0, p[0] * casadi.sin(40 * t)
                                             - 2e5 * x[1] ** 3)
    rhs = casadi.Function("rhs", [t, x, u, p], [f])
    out = casadi.Function("out", [t, x, u, p], [casadi.vertcat(x[0:2], x[1] ** 2)])
    return codegen_compile.compile_system(rhs, out, "test_etd_speed_paths")


def _run(functions, library, reverse_blocks: bool):
    settings = SolverSettings(method="etdrk4", rtol=1e-6, atol=1e-10)
    x0, p = np.array([1e-4, 1e-2, 0.0, 0.0]), np.array([2.0])
    integrator = Integrator(functions, library, settings, 0.0, x0, p)
    driver = integrator.driver
    assert driver.T is not None, "the eigenbasis path is what this test is about"
    if reverse_blocks:
        linear = driver.linear
        B = np.zeros((linear.nx, linear.nx))
        for size, members in linear.by_size.items():
            for stack_index, block_index in enumerate(members):
                b = linear.blocks[block_index]
                B[np.ix_(b, b)] = linear.stacks[size][stack_index]
        driver.set_linear(exponential.LinearPart(B, linear.blocks[::-1]))
        assert not np.array_equal(driver.linear.index, np.arange(linear.nx))
    return integrator.run(np.linspace(0.0, 0.2, 2001), chunk_outputs=300)


def test_direct_small_block_product_equals_the_general_one():
    """Same run, the blocks in order (direct 2 x 2 products) and reversed (the general
    indexed product): states and outputs agree to 1e-9 of their peaks (round-off of the
    sums, amplified by the step control at most over 0.2 s; a wrong index or a transposed
    block would be an O(1) difference)."""
    functions, library = _nonlinear_system()
    fast, general = _run(functions, library, False), _run(functions, library, True)
    assert fast.status == general.status == "completed"
    for a, b in ((fast.x, general.x), (fast.y, general.y)):
        scale = np.max(np.abs(b), axis=0)
        assert np.all(np.max(np.abs(a - b), axis=0) <= 1e-9 * scale)
    assert abs(fast.n_steps - general.n_steps) <= 2


@pytest.mark.parametrize("outputs_per_step", [1, 4, 16])
def test_level_batch_equals_one_step_size_at_a_time(outputs_per_step):
    """A level's phi-functions from one batched evaluation equal those computed for each
    step size alone (phi_scalar elementwise: to the last bit), for rotation blocks, a
    general 2 x 2 block and a 3 x 3 block (the matrix-exponential path)."""
    J = np.zeros((9, 9))
    J[0:2, 0:2] = [[-3, 400], [-400, -3]]
    J[2, 2] = -50
    J[3:5, 3:5] = [[-1, 40], [-30, -2]]
    J[5:8, 5:8] = [[-10, 4000, 3], [-4000, -10, 1], [0, 2, -7]]
    J[8, 8] = -1e4
    blocks = [np.array([0, 1]), np.array([2]), np.array([4, 3]), np.array([5, 7, 6]),
              np.array([8])]
    h = 1e-3
    batch = exponential.LinearPart(J, blocks)
    packed = batch.level(h, outputs_per_step)
    single = exponential.LinearPart(J, blocks)
    taus = [h * q / outputs_per_step for q in range(1, outputs_per_step)]
    for step in (h, 0.5 * h, *taus):
        single.functions(step)        # one step size per call
    for step in (h, 0.5 * h, *taus):
        for size, values in single.functions(step).items():
            for a, b in zip(values, batch.functions(step)[size]):
                np.testing.assert_array_equal(a, b)
    assert packed.size == batch.block_doubles * (6 + 4 * len(taus))
    # E of the level is e^{hA} block by block (against scipy, independently)
    import scipy.linalg
    E = packed[:batch.block_doubles]
    for b, start in zip(blocks, batch.matrix_start[:-1]):
        expected = scipy.linalg.expm(h * J[np.ix_(b, b)])
        np.testing.assert_allclose(E[start:start + len(b) ** 2].reshape(len(b), len(b)),
                                   expected, rtol=1e-12, atol=1e-15)


def test_the_drivers_share_one_header_and_the_key_follows_it(tmp_path):
    """driver.c and etd.c include onboard_eval.h; the compile cache key hashes every file a
    source includes with #include "...", so an edit of the header is a new library."""
    names = [p.name for p in codegen_compile.local_includes(
        [codegen_compile.DRIVER_SOURCE, codegen_compile.ETD_SOURCE])]
    assert names == ["onboard_eval.h"]
    source, header = tmp_path / "driver_copy.c", tmp_path / "shared.h"
    source.write_text('#include <math.h>\n#include "shared.h"\nint g(void) { return K; }\n')
    header.write_text("#define K 1\n")
    x = casadi.SX.sym("x")
    functions = {"f": casadi.Function("f", [x], [x + 1])}
    compiler = codegen_compile.find_compiler() or "cc"

    def key():
        return codegen_compile._Build(functions, "k", compiler, ("-O0",), {}, [source], []).key

    before = key()
    assert key() == before
    header.write_text("#define K 2\n")
    assert key() != before


@pytest.mark.parametrize("method", ["dopri5", "etdrk4", "rk4"])
def test_run_into_whole_run_buffers_equals_chunks_concatenated(method):
    """Integrator.run has the compiled drivers write every chunk straight into the run's
    arrays; the states and outputs equal, to the last bit, the chunks of Integrator.advance
    (each into its own new arrays, as before) concatenated, with the same chunk lengths."""
    functions, library = _nonlinear_system()
    settings = SolverSettings(method=method, rtol=1e-6, atol=1e-10, step=2e-5)
    x0, p = np.array([1e-4, 1e-2, 0.0, 0.0]), np.array([2.0])
    times = np.linspace(0.0, 0.05, 501)
    whole = Integrator(functions, library, settings, 0.0, x0, p).run(times, chunk_outputs=70)
    stepper = Integrator(functions, library, settings, 0.0, x0, p)
    chunks = [stepper.advance(times[i:i + 70]) for i in range(0, len(times), 70)]
    assert whole.status == "completed" and whole.stats["chunks"] == len(chunks)
    np.testing.assert_array_equal(whole.t, times)
    np.testing.assert_array_equal(whole.x, np.concatenate([c.x for c in chunks]))
    np.testing.assert_array_equal(whole.y, np.concatenate([c.y for c in chunks]))
    assert whole.y.shape == (len(times), 3)


def test_diverged_run_keeps_only_the_outputs_reached():
    """A run stopped by a state limit returns the outputs up to the stop, not the rest of
    the preallocated arrays: as many rows as times, equal to the free run's up to there."""
    functions, library = _nonlinear_system()
    x0, p, times = np.array([1e-4, 1e-2, 0, 0]), np.array([2.0]), np.linspace(0.0, 0.05, 501)
    free = Integrator(functions, library, SolverSettings(rtol=1e-6, atol=1e-10), 0.0, x0,
                      p).run(times, chunk_outputs=50)
    peak = np.max(np.abs(free.x[:, 3]))     # the slow mode's velocity, 0 at the start
    assert peak > 0
    limit = [1e9, 1e9, 1e9, 0.5 * peak]
    solution = Integrator(functions, library,
                          SolverSettings(rtol=1e-6, atol=1e-10, state_limit=limit), 0.0, x0,
                          p).run(times, chunk_outputs=50)
    assert solution.status == "diverged"
    n = len(solution.t)
    assert 0 < n < 501
    assert solution.x.shape == (n, 4) and solution.y.shape == (n, 3)
    assert np.all(np.abs(solution.x[:, 3]) <= 0.5 * peak)
    np.testing.assert_array_equal(solution.x, free.x[:n])
    np.testing.assert_array_equal(solution.y, free.y[:n])
