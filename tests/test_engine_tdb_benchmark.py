"""The shock benchmark with TDB contact (issue 3 speed case + issue 4 item 8), accuracy part:
the benchmark's solver setting (dopri5, rtol 1e-3, per-state atol from
simulate.run.state_tolerances) reproduces the peak AMB force and the peak TDB normal force
of a fixed-step RK4 reference at 1 us within the issue's 1 % (AMB) while contact happens,
and the peak contact force within 2 %.

Oracle: the same compiled model integrated by the classical RK4 at h = 1 us (bench/RESULTS.md:
RK4 at 1 us and 0.5 us agree to 6e-4 % on the peak AMB force, 2e-3 % on the contact force),
so the reference error is far below the tolerances. The timing is not tested (shared
machine); bench/bench_tdb.py measures it.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from onboard.codegen.base_motion import BaseMotion, ShockTrain
from onboard.codegen.model import load_model
from onboard.codegen.rhs import build_system
from onboard.simulate.integrate import SolverSettings
from onboard.codegen.compile import compile_system
from onboard.simulate.run import run_system, state_tolerances

MODEL = Path(__file__).resolve().parents[1] / "examples" / "models" / "benchmark_amb_rotor_tdb.toml"
G = 9.80665


@pytest.fixture(scope="module")
def shock_system():
    model = load_model(MODEL)
    motion = BaseMotion((ShockTrain("shock", "z0", "half_sine", 3 * G, 0.02, count=1,
                                    period=0.2, start_time=0.2),))
    system = build_system(model, base_motion=motion)
    return system, compile_system(system.rhs, system.outputs, system.structure_key)


def test_benchmark_setting_meets_the_peak_force_criterion_with_contact(shock_system):
    system, compiled = shock_system
    t = np.arange(0.0, 0.3 + 0.5e-4, 1e-4)
    parameters = {"speed": 9500 * 2 * math.pi / 60}
    reference = run_system(system, t, parameters=parameters, compiled=compiled,
                           settings=SolverSettings(method="rk4", step=1e-6),
                           include_states=False).dataset
    fast = run_system(system, t, parameters=parameters, compiled=compiled,
                      settings=SolverSettings(rtol=1e-3, atol=state_tolerances(system, 1e-8)),
                      include_states=False)
    assert fast.status == "completed"
    window = reference.time >= 0.2
    ref_contact = reference.contact_force_normal.where(window, drop=True)
    # contact happens at both TDBs (the shock throws the rotor through its clearance)
    assert float(ref_contact.max("time").min()) > 50.0
    ds = fast.dataset

    def peak_amb(d):
        return float(abs(d.amb_force.where(d.time >= 0.2, drop=True)).max())

    def peak_contact(d):
        return float(d.contact_force_normal.where(d.time >= 0.2, drop=True).max())

    amb_error = abs(peak_amb(ds) / peak_amb(reference) - 1)
    contact_error = abs(peak_contact(ds) / peak_contact(reference) - 1)
    print(f"peak AMB force {peak_amb(ds):.4f} N (reference {peak_amb(reference):.4f} N, "
          f"{100 * amb_error:.3g} %), peak contact {peak_contact(ds):.3f} N (reference "
          f"{peak_contact(reference):.3f} N, {100 * contact_error:.3g} %), "
          f"{fast.n_steps} steps, {fast.n_rejected} rejected")
    assert amb_error < 0.01          # the criterion (measured 0.54 %)
    # the contact peak is sharper (a 0.1 um entry smoothing, 20 us impacts): at rtol 1e-3 it
    # was measured 0.06 % here and up to 1.14 % for other shock start times (bench/RESULTS.md),
    # so the bound is 2 %; rtol 1e-4 brings it below 0.05 %
    assert contact_error < 0.02
    assert float(ds.contact_force_normal.min()) >= 0.0  # no traction
