"""simulate.interrupt: SIGINT/SIGTERM recorded as a stop request, honoured at safe points.

Oracle: the signal's effect is observable (flag, handler identity, partial run); every
signal is sent to this process with os.kill, which delivers it before os.kill returns to
the interpreter loop (POSIX: a signal sent to the calling process is delivered before
kill() returns when it is not blocked)."""

import dataclasses
import os
import signal
from pathlib import Path

import numpy as np
import pytest

from onboard.codegen.model import load_model
from onboard.codegen.rhs import build_system
from onboard.simulate import interrupt

MODELS = Path(__file__).resolve().parents[1] / "examples" / "models"


def test_signal_is_recorded_not_raised_and_handlers_are_restored():
    before = {n: signal.getsignal(n) for n in (signal.SIGINT, signal.SIGTERM)}
    with interrupt.stop_requests():
        assert not interrupt.requested()
        os.kill(os.getpid(), signal.SIGTERM)        # no exception here: only recorded
        assert interrupt.requested()
        assert interrupt.requested_signal() == signal.SIGTERM
        with interrupt.stop_requests():             # nested: shares the pending request
            assert interrupt.requested()
    assert {n: signal.getsignal(n) for n in before} == before
    with interrupt.stop_requests():                 # a new outermost block starts clean
        assert not interrupt.requested()


def test_second_ctrl_c_raises_at_once():
    with interrupt.stop_requests():
        os.kill(os.getpid(), signal.SIGINT)
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)


def test_request_pending_before_a_run_stops_it_after_its_first_chunk():
    """A stop request that arrived before run_system (e.g. during the equilibrium solve,
    where CasADi's argument conversion may swallow a KeyboardInterrupt) ends the run as
    partial after one chunk, with the computed samples kept."""
    from onboard.simulate.run import run_system

    model = dataclasses.replace(load_model(MODELS / "jeffcott_rotor.toml"), gravity=False)
    system = build_system(model, n_modes=4)
    t_out = np.linspace(0.0, 1.0, 10001)
    with interrupt.stop_requests():
        os.kill(os.getpid(), signal.SIGTERM)
        result = run_system(system, t_out, first_chunk_duration=0.01)
    assert result.status == "partial"
    samples = result.dataset.sizes["time"]
    assert 0 < samples < t_out.size
    complete = run_system(system, t_out[:samples])   # same samples as an uninterrupted run
    assert complete.status == "completed"
    np.testing.assert_array_equal(complete.dataset["time"].values,
                                  result.dataset["time"].values)
