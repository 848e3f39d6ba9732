"""One run of the study: its build, its integration and the figures of its Dataset.

One build and compilation per scenario file (:class:`_Builds`; the levels of a series are p
overrides); a run starts, like ``onboard simulate``, from the levitated static equilibrium
(an AMBs-off ensemble member displaced from it by :func:`perturbed_state`).

Figures computed from the results (:func:`run_metrics`): the maximal vertical displacement is
max |z| at the sensor planes (the seed's measured quantity) from the start of the base motion
on; loads are the TDB normal forces (output ``contact_force_normal``) sampled on the output
grid, which is fine enough (drop 0.01 ms) that a peak between samples is underestimated by at
most 1 % (measured on the drop: 196.2 N at 0.05 ms, 198.5 N at 0.01 ms, same at 0.005 ms).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from .plans import PERTURBATION_STATION, Run

#: a TDB is "in contact" when its normal load exceeds this (N): the smoothed contact law is
#: exactly 0 out of contact, 0.1 N is 0.3 % of the resting load
CONTACT_THRESHOLD = 0.1


class _Builds:
    """One build + compilation per scenario file (levels are p overrides)."""

    def __init__(self):
        self._cache = {}

    def get(self, path: Path, modes: int | None = None, tdb_options: dict | None = None):
        """The :class:`simulate.prepared.Simulation` of a scenario file; ``modes`` replaces
        the model's number of modes, ``tdb_options`` sets raw fields in every ``[tdb.*]``
        table (validated by codegen.tdb.config like the file's own): in memory only."""
        import dataclasses
        from types import MappingProxyType

        from onboard.simulate.prepared import prepare
        from onboard.simulate.scenario import load_scenario

        options = tuple(sorted((tdb_options or {}).items()))
        key = (str(path), modes) + ((options,) if options else ())
        if key not in self._cache:
            scenario = load_scenario(path)
            model = scenario.model
            if modes is not None:
                model = dataclasses.replace(
                    model, reduction=dataclasses.replace(model.reduction, modes=int(modes)))
            if options:
                model = dataclasses.replace(model, tdb_tables={
                    name: MappingProxyType(dict(table, **dict(options)))
                    for name, table in model.tdb_tables.items()})
            self._cache[key] = prepare(dataclasses.replace(scenario, model=model))
        return self._cache[key]


def simulate_run(run: Run, rig_dir, builds: _Builds | None = None):
    """Integrate one run; returns (Dataset, wall time s, status)."""
    builds = builds or _Builds()
    simulation = builds.get(Path(rig_dir) / "scenarios" / run.scenario, run.modes,
                            run.tdb_options)
    scenario = simulation.scenario
    duration = scenario.duration if run.duration is None else run.duration
    step = scenario.output_step if run.output_step is None else run.output_step
    count = int(round(duration / step))
    t_out = np.linspace(0.0, count * step, count + 1)
    start = time.perf_counter()
    # like onboard simulate: TDB scenarios start from the levitated static equilibrium
    x0 = simulation.initial_state(run.overrides)
    if run.perturbation:
        x0 = perturbed_state(simulation.system, x0, run.perturbation)
    result = simulation.run(run.overrides, x0=x0, t=t_out,
                            attributes={"scenario_name": run.name})
    return result.dataset, time.perf_counter() - start, result.status


def perturbed_state(system, x0, displacement: float, station: str = PERTURBATION_STATION):
    """``x0`` with the modal coordinates changed by the minimum-norm combination that moves
    ``station`` by ``displacement`` (m) along x: dq = r (dx / r.r), r the station's x row of
    the modes kept (velocities and element states unchanged; on the rig, 1 nm at the DE TDB
    moves the DE sensor 0.44 nm along x and no station along z beyond 1e-22 m)."""
    row = np.asarray(system.station_rows[station][0], dtype=float)
    x = np.array(x0, dtype=float)
    x[:system.n_modes] += row * (float(displacement) / float(row @ row))
    return x


def run_metrics(ds, start_time: float = 0.0) -> dict:
    """Figures of one run, computed from its Dataset (SI units, loads in N, speeds in rpm).

    max_z_<plane>: max |z| (m) at sensor.DE / sensor.NDE / tdb.* from ``start_time`` on;
    peak_load_<tdb>: max normal load (N) from ``start_time`` on and its time (runs start from
    the levitated equilibrium, :func:`simulate.run.levitated_state`; counting from the test's
    start also keeps any settling out); resting_load_<tdb>: mean normal load
    over the last 0.1 s; coil_current_min/max (A) from ``start_time`` on; tdb_speed_max (rpm);
    contact_fraction_<tdb>: share of the samples after ``start_time`` in contact;
    late_contact_<tdb>: share in contact over the last 10 % of the run.
    """
    t = ds["time"].values
    after = t >= start_time
    z = ds["displacement"].sel(axis="z")
    out = {"duration": float(t[-1]), "samples": int(t.size)}
    for station in ds["station"].values:
        out[f"max_z_{station}"] = float(np.max(np.abs(z.sel(station=station).values[after])))
    loads = ds["contact_force_normal"]
    tail = t >= t[-1] - 0.1
    late = t >= t[-1] - 0.1 * (t[-1] - t[0])
    for tdb in ds["tdb"].values:
        f = loads.sel(tdb=tdb).values
        k = int(np.argmax(np.where(after, f, -np.inf)))
        out[f"peak_load_{tdb}"] = float(f[k])
        out[f"peak_time_{tdb}"] = float(t[k])
        out[f"resting_load_{tdb}"] = float(np.mean(f[tail]))
        out[f"contact_fraction_{tdb}"] = float(np.mean(f[after] > CONTACT_THRESHOLD))
        out[f"late_contact_{tdb}"] = float(np.mean(f[late] > CONTACT_THRESHOLD))
        out[f"tdb_speed_max_{tdb}"] = float(np.max(np.abs(ds["tdb_speed"].sel(tdb=tdb).values)))
    currents = ds["coil_current"].values[after]
    out["coil_current_min"] = float(np.min(currents))
    out["coil_current_max"] = float(np.max(currents))
    return out
