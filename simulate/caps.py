"""Checks of a scenario before its system is built or run (issue 17 items 6 and 7): the
output size against the ``output_bytes`` cap (:mod:`codegen.limits`) and a rotor that
nothing holds.

Memory of a run (:func:`memory_estimate`, bytes). The integrator keeps per output sample
the time, the state (nx) and the outputs (ny), as float64 chunks which are concatenated at
the end (simulate/integrate.py ``Parts.solution``: both copies live at once), and the
Dataset copies the outputs (and the states with ``--states``)::

    bytes = samples x 8 x (2 (1 + nx + ny) + ny [+ nx])

with samples = round(duration / output_step) + 1 (simulate/scenario.py
``Scenario.output_times``). Before the build nx and ny are unknown; :func:`check_samples`
then refuses what even one output column could not hold (samples x 8 x 5 bytes, the
formula with nx = 0 and ny = 1), so ``duration = "1e6 s"`` with ``output_step = "1 ns"``
(1e15 samples) is one line before anything is built. No time estimate is given: the step
count of an adaptive run follows the contacts and the stiffness met on the way and is not
known before the run; the fixed-step methods take duration / step steps, which ``--check``
prints (:func:`fixed_steps`).
"""

from __future__ import annotations

from onboard.codegen.limits import check_count
from onboard.errors import InputError

BYTES_PER_VALUE = 8


def output_samples(scenario) -> int:
    """Output samples of a scenario: round(duration / output_step) + 1."""
    return int(round(scenario.duration / scenario.output_step)) + 1


def memory_estimate(samples: int, nx: int, ny: int, include_states: bool = False) -> float:
    """Bytes a run holds at its end (module docstring)."""
    per_sample = 2 * (1 + nx + ny) + ny + (nx if include_states else 0)
    return float(samples) * BYTES_PER_VALUE * per_sample


def output_width(system) -> int:
    """Output values per sample (ny) of a built system (0 without outputs)."""
    outputs = system.outputs
    if outputs is None:
        return 0
    return sum(int(outputs.numel_out(i)) for i in range(outputs.n_out()))


def check_samples(scenario) -> None:
    """Before the build: the samples with a single output column within the cap."""
    samples = output_samples(scenario)
    check_count("output_bytes", memory_estimate(samples, 0, 1), file=scenario.file,
                field="output_step",
                shown=f"{scenario.output_step:g} s over {scenario.duration:g} s "
                      f"({samples:.4g} samples, at least {memory_estimate(samples, 0, 1):.4g} bytes)")


def check_memory(scenario, system, include_states: bool = False) -> float:
    """After the build: the estimate with the system's nx and ny within the cap; returns it."""
    samples = output_samples(scenario)
    ny = output_width(system)
    estimate = memory_estimate(samples, system.nx, ny, include_states)
    check_count("output_bytes", estimate, file=scenario.file, field="output_step",
                shown=f"{scenario.output_step:g} s over {scenario.duration:g} s "
                      f"({samples} samples x {system.nx} states, {ny} outputs: "
                      f"{estimate / 1e6:.4g} MB)")
    return estimate


def fixed_steps(scenario) -> int | None:
    """Steps of a fixed-step run (duration / step), None for the adaptive methods."""
    step = getattr(scenario.solver, "step", None)
    if not step or scenario.solver.method not in ("rk4", "rk5"):
        return None
    return int(round(scenario.duration / step))


def check_rotor_held(scenario) -> None:
    """Refuse a run in which nothing holds the rotor against gravity: no AMB, no linear
    bearing, no TDB in the scenario's selection and no element of a registered table,
    with gravity on. The rotor would fall without end (the issue's probe: 2 s of free fall,
    exit 0). A drop onto TDBs (AMBs shut down, TDBs present) is held by the TDBs and runs;
    a model with ``gravity = false`` is a free rotor (e.g. a free-free modal test) and runs."""
    model = scenario.model
    if not model.gravity:
        return
    tdbs = list(model.tdb_tables) if scenario.tdbs is None else list(scenario.tdbs)
    if model.ambs or model.linear_bearings or tdbs or any(model.element_tables.values()):
        return
    raise InputError(model.file, "ambs", "<none>",
                     "an AMB, a linear bearing or a TDB to hold the rotor (with gravity = true "
                     "and nothing to hold it the rotor falls without end), or gravity = false "
                     "for a free rotor")
