"""The academic rig validation study (issue 5): run the seed's scenarios, compare with the seed.

``onboard report examples/academic_rig`` (``onboard/commands/report.py``) calls
:func:`run_study` then :func:`write_report`. The study is one model file and one controller for
every scenario (``examples/academic_rig/model.toml`` and ``scenarios/*.toml``); nothing is tuned
per scenario. Levels of a test series are parameter overrides of one compiled build
(``harmonic.amplitude``, ``shocks.peak`` in m/s^2), so the series costs one compilation.

Two plans (:func:`plan`):

- fast (default; measured 22 s with the compiled libraries cached, 28 s from an empty
  cache, 23 runs, of which the AMBs-off ensemble's 4 extra runs take 4.3 s and the dashpot
  drop 0.4 s plus one build; 17 s before those 5 runs): the drop at rest; the harmonic 20 Hz standstill
  series at the seed's six levels with the seed's 5 s per level; the shock series at 9 500
  rpm with the first three of the ten shocks per level; AMBs off under 1.1 G for 1 s after
  the 0.5 s ramp, as an ensemble of :data:`AMB_OFF_MEMBERS` runs (below); and a diagnosis of
  the contact loads: the drop, the 3.1 G shocks and the AMBs-off test again with the rotor
  kept rigid (4 modes, one more build), and the drop with the seed's series-dashpot reading
  of eq. 3.5's c_eq (``series_damping = "dashpots"`` applied to the model in memory, one more
  build; the acceptance stays on the model file);
- full (``--full``): the seed's durations (ten shocks, AMBs off 3 s under 1.1 G) plus the
  harmonic 1.1 G runs at 3 000, 6 000 and 9 500 rpm of the scenario files.

The AMBs-off test is chaotic (seed 4.6.1): its single peak load changes with rounding (the
same commit gave 707 N with one Python and 680 N with another). It runs as an ensemble:
member k (k = 0 .. :data:`AMB_OFF_MEMBERS` - 1) starts from the levitated equilibrium
displaced by k x :data:`AMB_OFF_PERTURBATION` (1 nm) along x at the DE TDB (the minimum-norm
combination of the modes kept; member 0 is the unperturbed run), and the acceptance judges
the **median** of the members' peak loads (min and max reported): it is the typical run,
the counterpart of the seed's single simulation, and does not follow one member's excursion.
Measured on the fast study's 2.5 s, 30 runs: members k = 0 .. 19, and k = 0 .. 4 again with
every offset shifted by 1e-13 m and by 1e-16 m (rounding-sized): single peaks 680 - 880 N
(29 % spread; 17 of the 30 are 679.9 N); medians of six 5-run ensembles (k = 0-4, 5-9,
10-14, 15-19 and the two shifted ones) 726.1, 679.9, 683.1, 679.9, 679.9, 679.9 N (7 %
spread). The minimum was 679.9 N in all six (the most reproducible figure, but a lower bound
of the runs, not a typical one). Every one of the 30 peaks misses the 900 - 2 100 N band.

Figures computed from the results (:func:`run_metrics`): the maximal vertical displacement is
max |z| at the sensor planes (the seed's measured quantity) from the start of the base motion
on; loads are the TDB normal forces (output ``contact_force_normal``) sampled on the output
grid, which is fine enough (drop 0.01 ms) that a peak between samples is underestimated by at
most 1 % (measured on the drop: 196.2 N at 0.05 ms, 198.5 N at 0.01 ms, same at 0.005 ms).

Seed figures (:data:`SEED`) are copied from the seed's tables (Tables 4.1, 4.3, 4.8, 4.10 and
4.2.2 / 4.6.1 text; /work/shared/reference/academic_rig.md): they are the reference, never
the engine's results.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

G = 9.80665  # m/s^2, the unit "G" of the seed's levels
RPM = 2.0 * math.pi / 60.0

#: seed figures (units in the key or the comment); sources in the comments
SEED = {
    # Table 4.1, Hz: mode -> (0 rpm, 15 000 rpm backward, 15 000 rpm forward)
    "table_4_1": {"rigid 1": (75, 75, 75), "rigid 2": (92, 89, 94),
                  "bending 1": (203, 194, 213), "bending 2": (581, 563, 598),
                  "bending 3": (1142, 1036, 1260), "bending 4": (2103, 2088, 2119)},
    # Table 4.3: current stiffness N/A, negative stiffness N/m
    "current_stiffness": -104.8, "negative_stiffness": 2.18e5,
    # 4.2.2: drop at rest, peak DE normal load (N), resting load per TDB (N)
    "drop_peak_DE": 370.0, "resting_load": 30.0,
    # Table 4.8, numerical rows: harmonic 20 Hz standstill
    "harmonic_levels": (0.1, 0.3, 0.5, 0.7, 0.9, 1.1),
    "harmonic_displacement_DE": (18, 51, 85, 113, 130, 140),    # um
    "harmonic_displacement_NDE": (10, 28, 47, 70, 90, 108),     # um
    "harmonic_load_DE": (0, 0, 0, 31, 47, 50),                  # N
    "harmonic_load_NDE": (0, 0, 0, 0, 7, 35),                   # N
    # Table 4.10, numerical rows: shocks at 9 500 rpm
    "shock_levels": (0.5, 1.0, 1.4, 1.9, 2.3, 2.8, 3.1),
    "shock_displacement_DE": (54, 102, 110, 114, 140, 147, 150),
    "shock_displacement_NDE": (50, 86, 100, 104, 112, 126, 131),
    "shock_load_DE": (0, 45, 71, 230, 365, 490, 582),
    "shock_load_NDE": (0, 1, 71, 120, 163, 277, 312),
    # 4.6.1: AMBs off, 1.1 G 20 Hz: maximal normal load "almost 1 500 N"
    "amb_off_peak": 1500.0,
}

#: issue 5 acceptance tolerances (relative)
TOLERANCE = {"table_4_1": 0.03, "table_4_3": 0.005, "drop_peak": 0.30, "resting": 0.10,
             "harmonic_displacement": 0.20, "shock_displacement": 0.20, "shock_load": 0.30,
             "amb_off": 0.40}

#: a TDB is "in contact" when its normal load exceeds this (N): the smoothed contact law is
#: exactly 0 out of contact, 0.1 N is 0.3 % of the resting load
CONTACT_THRESHOLD = 0.1

#: AMBs-off ensemble (module docstring): members, initial x displacement step (m) and where
AMB_OFF_MEMBERS = 5
AMB_OFF_PERTURBATION = 1e-9
PERTURBATION_STATION = "tdb.DE"

#: the seed's other reading of eq. 3.5's c_eq, applied to every TDB table in memory (diagnosis)
SERIES_DASHPOTS = {"series_damping": "dashpots"}


@dataclass
class Run:
    """One simulation of the study: a scenario file, overrides of p (SI), a duration."""

    name: str
    group: str
    scenario: str                      # file name in <rig>/scenarios
    overrides: dict = field(default_factory=dict)
    duration: float | None = None      # s; None: the scenario's
    output_step: float | None = None   # s; None: the scenario's
    level: float | None = None         # G
    start_time: float = 0.0            # s, from which displacement maxima count
    keep: bool = False                 # keep the Dataset (figures)
    modes: int | None = None           # modes kept (None: the model file's); a diagnosis
    tdb_options: dict = field(default_factory=dict)  # raw fields set in every [tdb.*] table
    perturbation: float = 0.0          # m: initial x displacement added at PERTURBATION_STATION


def plan(full: bool = False, harmonic_levels=None, shock_levels=None) -> list[Run]:
    """The runs of the fast (default) or full study (module docstring)."""
    harmonic_levels = SEED["harmonic_levels"] if harmonic_levels is None else harmonic_levels
    shock_levels = SEED["shock_levels"] if shock_levels is None else shock_levels
    runs = [Run("drop_at_rest", "drop", "drop_at_rest.toml", output_step=1e-5, start_time=0.9,
                keep=True)]
    for level in harmonic_levels:
        runs.append(Run(f"harmonic_0rpm_{level:g}G", "harmonic_0rpm", "harmonic_standstill.toml",
                        {"harmonic.amplitude": level * G}, level=level, start_time=0.5,
                        output_step=5e-5, keep=level == max(harmonic_levels)))
    shocks = 10 if full else 3
    for level in shock_levels:
        runs.append(Run(f"shock_9500rpm_{level:g}G", "shock_9500rpm", "shock_9500rpm.toml",
                        {"shocks.peak": level * G}, duration=1.0 + shocks - 0.1 if not full else None,
                        level=level, start_time=1.0, output_step=5e-5,
                        keep=level == max(shock_levels)))
    runs.append(Run("amb_off_1.1G", "amb_off", "amb_off_harmonic.toml",
                    duration=None if full else 2.5, output_step=2e-5, start_time=1.0, keep=True))
    for k in range(1, AMB_OFF_MEMBERS):     # the ensemble (module docstring)
        runs.append(Run(f"amb_off_1.1G_dx{k}nm", "amb_off", "amb_off_harmonic.toml",
                        duration=None if full else 2.5, output_step=2e-5, start_time=1.0,
                        perturbation=k * AMB_OFF_PERTURBATION))
    # diagnosis of the contact loads (docs/validation/drop_investigation.md): the same file
    # with the rotor kept rigid (4 modes: rigid-body translations and tilts)
    runs += [Run("rigid_drop_at_rest", "rigid", "drop_at_rest.toml", output_step=1e-5,
                 start_time=0.9, modes=4),
             Run("rigid_shock_9500rpm_3.1G", "rigid", "shock_9500rpm.toml",
                 {"shocks.peak": 3.1 * G}, duration=1.0 + shocks - 0.1 if not full else None,
                 level=3.1, start_time=1.0, output_step=5e-5, modes=4),
             Run("rigid_amb_off_1.1G", "rigid", "amb_off_harmonic.toml",
                 duration=None if full else 2.5, output_step=2e-5, start_time=1.0, modes=4)]
    # the drop with the seed's series-dashpot reading of c_eq (drop_investigation.md, 6)
    runs.append(Run("dashpots_drop_at_rest", "series_dashpots", "drop_at_rest.toml",
                    output_step=1e-5, start_time=0.9, tdb_options=dict(SERIES_DASHPOTS)))
    if full:
        for rpm in (3000, 6000, 9500):
            # 71 - 100 s simulated: a 0.5 ms output grid keeps the results near 100 MB (the
            # loads of these runs are then sampled coarsely; they are not in the acceptance)
            runs.append(Run(f"harmonic_{rpm}rpm_1.1G", "harmonic_speed", f"harmonic_{rpm}rpm.toml",
                            level=1.1, start_time=1.0, output_step=5e-4, keep=rpm == 9500))
    return runs


# ---------------------------------------------------------------------------- simulation
class _Builds:
    """One build + compilation per scenario file (levels are p overrides)."""

    def __init__(self):
        self._cache = {}

    def get(self, path: Path, modes: int | None = None, tdb_options: dict | None = None):
        """(scenario, system, p, settings, compiled) of a scenario file; ``modes`` replaces
        the model's number of modes, ``tdb_options`` sets raw fields in every ``[tdb.*]``
        table (validated by codegen.tdb.config like the file's own): in memory only."""
        import dataclasses
        from types import MappingProxyType

        from codegen.compile import compile_system
        from simulate.run import build_scenario_system, scenario_parameters
        from simulate.scenario import load_scenario

        options = tuple(sorted((tdb_options or {}).items()))
        key = (str(path), modes) + ((options,) if options else ())
        if key not in self._cache:
            scenario = load_scenario(path)
            if modes is not None:
                model = scenario.model
                reduction = dataclasses.replace(model.reduction, modes=int(modes))
                scenario = dataclasses.replace(
                    scenario, model=dataclasses.replace(model, reduction=reduction))
            if options:
                model = scenario.model
                tables = {name: MappingProxyType(dict(table, **dict(options)))
                          for name, table in model.tdb_tables.items()}
                scenario = dataclasses.replace(
                    scenario, model=dataclasses.replace(model, tdb_tables=tables))
            system = build_scenario_system(scenario)
            settings = scenario.solver.settings()
            compiled = compile_system(system.rhs, system.outputs, system.structure_key,
                                      jacobian=settings.method == "cvodes")
            self._cache[key] = (scenario, system, scenario_parameters(scenario, system),
                                settings, compiled)
        return self._cache[key]


def simulate_run(run: Run, rig_dir, builds: _Builds | None = None):
    """Integrate one run; returns (Dataset, wall time s, status)."""
    import dataclasses

    from simulate.run import DEFAULT_STATE_LIMIT, _starts_levitated, levitated_state, run_system

    builds = builds or _Builds()
    scenario, system, parameters, settings, compiled = builds.get(
        Path(rig_dir) / "scenarios" / run.scenario, run.modes, run.tdb_options)
    if np.all(np.asarray(settings.state_limit) == math.inf):
        settings = dataclasses.replace(settings, state_limit=DEFAULT_STATE_LIMIT)
    duration = scenario.duration if run.duration is None else run.duration
    step = scenario.output_step if run.output_step is None else run.output_step
    count = int(round(duration / step))
    t_out = np.linspace(0.0, count * step, count + 1)
    p = dict(parameters)
    p.update(run.overrides)
    start = time.perf_counter()
    # like onboard simulate: TDB scenarios start from the levitated static equilibrium
    x0 = levitated_state(system, system.parameter_vector(p)) if _starts_levitated(scenario) \
        else None
    if run.perturbation:
        x0 = perturbed_state(system, system.state_initial if x0 is None else x0,
                             run.perturbation)
    result = run_system(system, t_out, parameters=p, x0=x0, settings=settings,
                        compiled=compiled, include_states=False,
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


@dataclass
class StudyResults:
    rig_dir: Path
    full: bool
    metrics: dict                     # run name -> run_metrics
    runs: list                        # the Run objects
    datasets: dict                    # run name -> Dataset (runs with keep=True)
    wall_times: dict                  # run name -> s
    statuses: dict                    # run name -> status
    static: dict                      # Table 4.1 / 4.3 / lever rule, :func:`static_figures`
    total_wall_time: float = 0.0
    partial: bool = False             # interrupted (SIGINT/SIGTERM): only finished runs kept


def run_study(rig_dir, *, full: bool = False, runs: list[Run] | None = None,
              progress: bool | None = None, static: bool = True) -> StudyResults:
    """Run the plan (or ``runs``) with a progress bar over the runs; returns the figures."""
    import sys

    from tqdm import tqdm

    rig_dir = Path(rig_dir)
    runs = plan(full) if runs is None else runs
    builds = _Builds()
    metrics, datasets, walls, statuses = {}, {}, {}, {}
    start = time.perf_counter()
    enabled = bool(getattr(sys.stderr, "isatty", lambda: False)()) if progress is None else progress
    bar = tqdm(runs, desc="onboard report", unit="run", disable=not enabled, file=sys.stderr,
               dynamic_ncols=True)
    from simulate import interrupt

    # SIGINT/SIGTERM are recorded (simulate.interrupt) and honoured between runs; a run in
    # flight stops after its chunk and comes back "partial": the finished runs are reported
    finished, partial = [], False
    with interrupt.stop_requests():
        try:
            for run in bar:
                bar.set_postfix_str(run.name)
                if interrupt.requested():
                    partial = True
                    break
                ds, wall, status = simulate_run(run, rig_dir, builds)
                if status == "partial" or interrupt.requested():
                    partial = True
                    break
                metrics[run.name] = run_metrics(ds, run.start_time)
                walls[run.name] = wall
                statuses[run.name] = status
                if run.keep:
                    datasets[run.name] = ds
                finished.append(run)
        except KeyboardInterrupt:     # a second Ctrl-C: stop at once, keep what finished
            partial = True
    bar.close()
    if partial:
        return StudyResults(rig_dir, full, metrics, finished, datasets, walls, statuses, {},
                            time.perf_counter() - start, partial=True)
    figures = static_figures(rig_dir / "model.toml") if static else {}
    return StudyResults(rig_dir, full, metrics, runs, datasets, walls, statuses, figures,
                        time.perf_counter() - start)


# ---------------------------------------------------------------------------- static figures
def table_4_1(model, stiffness: float = 8e5, speed_rpm: float = 15000.0):
    """Whirl frequencies (Hz) of the full FE rotor on ``stiffness`` (N/m, x and z) at the AMB
    planes, at 0 rpm and ``speed_rpm``: {mode: (f0, backward, forward)} in Table 4.1 order.
    Undamped, gyroscopic matrix times the spin speed (seed 4.1.1)."""
    from codegen.assembly import assemble_model
    from design.modal import modal_analysis

    stations = [s.position for s in model.sensors] + [a.position for a in model.ambs]
    rotor = assemble_model(model, extra_positions=stations)
    M, G_, K = rotor.matrices["M"], rotor.matrices["C_g"], rotor.matrices["K_e"].copy()
    for amb in model.ambs:
        T = rotor.interpolation(amb.position)
        K += stiffness * (np.outer(T[0], T[0]) + np.outer(T[1], T[1]))
    n = rotor.n_dof
    Minv = np.linalg.inv(M)
    rows = [rotor.interpolation(y) for y in rotor.node_positions]
    x_rows = np.hstack([np.array([r[0] for r in rows]), np.zeros((len(rows), n))])
    z_rows = np.hstack([np.array([r[1] for r in rows]), np.zeros((len(rows), n))])

    def frequencies(speed):
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ (speed * G_)]])
        modes = modal_analysis(A, x_rows, z_rows)
        keep = modes.frequencies > 1.0
        return modes.frequencies[keep][:12]

    f0, f1 = frequencies(0.0), frequencies(speed_rpm * RPM)
    names = list(SEED["table_4_1"])
    return {name: (float(f0[2 * k]), float(f1[2 * k]), float(f1[2 * k + 1]))
            for k, name in enumerate(names)}, rotor


def lever_rule_loads(model, rotor) -> dict:
    """Static TDB loads (N) of the rigid rotor on its two TDBs: the weight m g shared by the
    lever rule about the centre of mass (first moment of the FE mass matrix)."""
    n = rotor.n_dof
    heave = np.zeros(n)
    pitch = np.zeros(n)
    for node, y in enumerate(rotor.node_positions):
        dofs = rotor.nodal_dofs(node)
        heave[dofs[1]] = 1.0
        pitch[dofs[1]] = y
        pitch[dofs[2]] = 1.0          # theta = dw/dy of w = y
    M = rotor.matrices["M"]
    mass = float(heave @ M @ heave)
    centre = float(heave @ M @ pitch) / mass
    tdbs = model.tdb_tables
    names = list(tdbs)
    from codegen.units import to_si
    y = {name: to_si(tdbs[name]["position"], "length") for name in names}
    a, b = names[0], names[1]
    span = y[b] - y[a]
    weight = mass * (model.gravity_acceleration if model.gravity else G)
    return {"mass": mass, "centre_of_mass": centre,
            a: weight * (y[b] - centre) / span, b: weight * (centre - y[a]) / span}


def drop_hand_calculation(model, rotor=None) -> dict:
    """Peak TDB load of the drop at rest by an energy balance (undamped, closed form,
    :func:`codegen.tdb.normal_laws.drop_peak_force`) for a rigid rotor whose weight each TDB
    carries by the lever rule, from the levitated centre (z = 0 at the TDB) to the bottom of
    the misaligned clearance (eq. 3.5 with the file's k_rd, k_brg, delta_rd)."""
    from codegen.tdb.config import parse_tdb
    from codegen.tdb.normal_laws import drop_peak_force

    if rotor is None:
        _, rotor = table_4_1(model)
    lever = lever_rule_loads(model, rotor)
    g = model.gravity_acceleration if model.gravity else G
    out = {}
    for name, table in model.tdb_tables.items():
        c = parse_tdb(name, table)
        mx, mz = c["misalignment_x"], c["misalignment_z"]
        # lowest point of the clearance circle reachable by a vertical fall from (0, 0)
        height = math.sqrt(max(c["clearance"] ** 2 - mx * mx, 0.0)) - mz
        mass = lever[name] / g
        out[name] = {"mass": mass, "drop_height": height,
                     "peak": drop_peak_force(mass, height, c["ribbon_stiffness"],
                                             c["bearing_stiffness"], c["ribbon_crushing"], g)}
    return out


def static_figures(model_file) -> dict:
    from codegen import amb as amb_laws
    from codegen.model import load_model

    model = load_model(model_file)
    table, rotor = table_4_1(model)
    ambs = model.ambs
    return {"table_4_1": table, "rotor_mass": float(rotor.total_mass),
            "current_stiffness": float(amb_laws.current_stiffness(ambs[0].electromagnet,
                                                                  ambs[0].bias_current)),
            "negative_stiffness": float(amb_laws.negative_stiffness(ambs[0].electromagnet,
                                                                    ambs[0].bias_current)),
            "lever_rule": lever_rule_loads(model, rotor),
            "drop_hand": drop_hand_calculation(model, rotor)}


# ---------------------------------------------------------------------------- acceptance
def _rel(value, reference):
    return value / reference - 1.0 if reference else float("nan")


def series(results: StudyResults, group: str, key: str, scale: float = 1.0):
    """(levels G, values) of a test series, in the plan's order."""
    runs = [r for r in results.runs if r.group == group]
    return (np.array([r.level for r in runs]),
            np.array([results.metrics[r.name][key] * scale for r in runs]))


#: why each criterion misses, from the investigation (docs/validation/drop_investigation.md)
REASONS = {
    "table_4_1": "geometry reconstruction (docs/academic_rig_reconstruction.md)",
    "table_4_3": "electromagnet data of Table 4.2",
    "drop_peak": ("rotor flexibility: the DE TDB (60 mm from the DE extremity, identified from "
                  "this test as far inboard as Table 4.1 within 3 % allows) is outboard of the "
                  "bending-1 node (149 mm); the same file kept rigid (4 modes) gives more than "
                  "the seed (diagnosis table below); further inboard TDBs gave 306 N (90 mm) and "
                  "315 - 375 N (journal inboard of the AMB) but 3.2 - 9.2 % on Table 4.1 "
                  "(docs/academic_rig_reconstruction.md, docs/validation/drop_investigation.md)"),
    "resting": ("geometry: the lever rule about the reconstructed centre of mass (the engine's "
                "resting loads equal it; the seed's '30 N each' is half the weight)"),
    "contact_start": "harmonic response at 20 Hz (controller's stiffness dip)",
    "harmonic_displacement": ("DE/NDE split of the response: with identical controllers the "
                              "reconstructed mass distribution puts more motion at the NDE, the "
                              "seed more at the DE (docs/academic_rig_reconstruction.md)"),
    "shock_displacement": ("DE/NDE split below contact: at the low levels the DE sensor moves "
                           "less than the NDE one (table below), in the seed more; above "
                           "contact the rebound height depends on the contact loads"),
    "shock_load": ("contact loads: rotor flexibility as for the drop (the same file kept "
                   "rigid: diagnosis table below; docs/validation/drop_investigation.md)"),
    "amb_off": ("contact loads: rotor flexibility as for the drop (the same file kept rigid: "
                "diagnosis table below; docs/validation/drop_investigation.md)"),
    "currents": "coil current limits reached",
    "dry_whip": "sustained contact at the end of a run at speed",
}


def acceptance(results: StudyResults) -> list[dict]:
    """Issue 5's acceptance, one dict per line: criterion, onboard, seed, verdict, reason."""
    m, s = results.metrics, results.static
    rows = []

    def add(key, criterion, onboard, seed, ok):
        rows.append({"key": key, "criterion": criterion, "onboard": onboard, "seed": seed,
                     "verdict": "PASS" if ok else "MISS",
                     "reason": "" if ok else REASONS.get(key, "")})

    def add_displacement(kind, group, title, table):
        """Max DE sensor displacement (um) of a level series against the seed's table."""
        levels, z = series(results, group, "max_z_sensor.DE", 1e6)
        ref = _seed_at(levels, SEED[f"{kind}_levels"], SEED[f"{kind}_displacement_DE"])
        err = z / ref - 1.0
        bad = [f"{lv:g} G {100 * e:+.0f} %" for lv, e in zip(levels, err)
               if abs(e) > TOLERANCE[f"{kind}_displacement"]]
        add(f"{kind}_displacement", f"{title}: max DE displacement within 20 % at every level",
            "worst " + f"{100 * np.max(np.abs(err)):.0f} %"
            + (f" ({', '.join(bad)})" if bad else ""), table, not bad)
        return levels

    if s:
        worst = max(abs(_rel(v, r)) for mode, seeds in SEED["table_4_1"].items()
                    for v, r in zip(s["table_4_1"][mode], seeds))
        add("table_4_1", "Table 4.1 within 3 %", f"worst {100 * worst:.2f} %", "Table 4.1",
            worst <= TOLERANCE["table_4_1"])
        ei = abs(_rel(s["current_stiffness"], SEED["current_stiffness"]))
        ex = abs(_rel(s["negative_stiffness"], SEED["negative_stiffness"]))
        add("table_4_3", "Table 4.3 within 0.5 %",
            f"k_i {s['current_stiffness']:.2f} N/A ({100 * ei:.2f} %), k_x "
            f"{s['negative_stiffness']:.4g} N/m ({100 * ex:.2f} %)", "-104.8 N/A, 2.18e5 N/m",
            max(ei, ex) <= TOLERANCE["table_4_3"])
    if "drop_at_rest" in m:
        d = m["drop_at_rest"]
        e = _rel(d["peak_load_DE"], SEED["drop_peak_DE"])
        add("drop_peak", "drop at rest: peak DE load within 30 % of 370 N",
            f"{d['peak_load_DE']:.1f} N ({100 * e:+.0f} %)", "370 N",
            abs(e) <= TOLERANCE["drop_peak"])
        if rows[-1]["verdict"] == "MISS" and "dashpots_drop_at_rest" in m:
            v = m["dashpots_drop_at_rest"]
            c = equivalent_dampings(results.rig_dir / "model.toml")
            rows[-1]["reason"] += (
                f"; with the seed's series-dashpot reading of c_eq ({c['dashpots']['DE']:.0f} "
                f"instead of {c['impedance']['DE']:.0f} N s/m at DE) the same file gives "
                f"{v['peak_load_DE']:.1f} N "
                f"({100 * _rel(v['peak_load_DE'], SEED['drop_peak_DE']):+.0f} %; diagnosis "
                "below); the acceptance is on the file's first-order impedance")
        for tdb in ("DE", "NDE"):
            e = _rel(d[f"resting_load_{tdb}"], SEED["resting_load"])
            add("resting", f"drop at rest: resting load {tdb} within 10 % of 30 N",
                f"{d[f'resting_load_{tdb}']:.1f} N ({100 * e:+.0f} %)", "30 N",
                abs(e) <= TOLERANCE["resting"])
    if any(r.group == "harmonic_0rpm" for r in results.runs):
        levels, de = series(results, "harmonic_0rpm", "peak_load_DE")
        _, nde = series(results, "harmonic_0rpm", "peak_load_NDE")
        touching = levels[(de > CONTACT_THRESHOLD) | (nde > CONTACT_THRESHOLD)]
        first = float(touching.min()) if touching.size else float("nan")
        add("contact_start", "harmonic standstill: contact starts between 0.5 and 0.7 G",
            f"{first:g} G" if touching.size else "no contact", "0.5 - 0.7 G",
            bool(touching.size) and 0.5 - 1e-9 <= first <= 0.7 + 1e-9)
        add_displacement("harmonic", "harmonic_0rpm", "harmonic standstill", "Table 4.8 Num")
    if any(r.group == "shock_9500rpm" for r in results.runs):
        levels = add_displacement("shock", "shock_9500rpm", "shock 9 500 rpm", "Table 4.10 Num")
        _, loads = series(results, "shock_9500rpm", "peak_load_DE")
        top = int(np.argmax(levels))
        e = _rel(loads[top], SEED["shock_load_DE"][-1]) if abs(levels[top] - 3.1) < 1e-9 else math.nan
        add("shock_load", "shock 9 500 rpm: max DE load at 3.1 G within 30 % of 582 N",
            f"{loads[top]:.1f} N at {levels[top]:g} G ({100 * e:+.0f} %)", "582 N",
            abs(e) <= TOLERANCE["shock_load"])
    peaks = amb_off_peaks(results)
    if peaks:
        median = float(np.median(peaks))
        e = _rel(median, SEED["amb_off_peak"])
        spread = (f" of {len(peaks)} runs (min {min(peaks):.0f}, max {max(peaks):.0f} N)"
                  if len(peaks) > 1 else "")
        add("amb_off", "AMBs off under 1.1 G: peak load within 40 % of 1 500 N (chaotic: "
            "median of the ensemble's peaks)",
            f"median {median:.0f} N{spread} ({100 * e:+.0f} %)", "about 1 500 N",
            abs(e) <= TOLERANCE["amb_off"])
        low, high = (SEED["amb_off_peak"] * (1 + f * TOLERANCE["amb_off"]) for f in (-1, 1))
        if rows[-1]["verdict"] == "MISS" and len(peaks) > 1 and \
                all(not low <= peak <= high for peak in peaks):
            rows[-1]["reason"] += (f"; every run of the ensemble misses too (peaks "
                                   f"{min(peaks):.0f} - {max(peaks):.0f} N, band "
                                   f"{low:.0f} - {high:.0f} N)")
    harmonic = [r.name for r in results.runs if r.group in ("harmonic_0rpm", "harmonic_speed")]
    if harmonic:
        lo = min(m[n]["coil_current_min"] for n in harmonic)
        hi = max(m[n]["coil_current_max"] for n in harmonic)
        add("currents", "currents inside [0, 3] A where the seed saw no saturation "
            "(harmonic tests)", f"{lo:.2f} - {hi:.2f} A", "no saturation", lo > 1e-3 and hi < 3 - 1e-3)
    spinning = [r.name for r in results.runs if r.group in ("shock_9500rpm", "harmonic_speed")]
    if spinning:
        worst = max(max(m[n]["late_contact_DE"], m[n]["late_contact_NDE"]) for n in spinning)
        add("dry_whip", "no established dry whip (runs at speed: contact over the last 10 % "
            "of the run below 95 % of the time)", f"largest late contact share {100 * worst:.0f} %",
            "no dry whip", worst < 0.95)
    return rows


def amb_off_peaks(results: StudyResults) -> list:
    """Peak load max(DE, NDE) (N) of each finished member of the AMBs-off ensemble (group
    ``amb_off``), in the plan's order."""
    m = results.metrics
    return [max(m[r.name]["peak_load_DE"], m[r.name]["peak_load_NDE"])
            for r in results.runs if r.group == "amb_off" and r.name in m]


def equivalent_dampings(model_file) -> dict:
    """c_eq (N s/m) of eq. 3.5 of each contact-law TDB of the file in both readings:
    {"impedance": {NAME: c}, "dashpots": {NAME: c}} (codegen.tdb.normal_laws)."""
    from codegen.model import load_model
    from codegen.tdb.config import parse_tdb
    from codegen.tdb.normal_laws import SERIES_DAMPING, equivalent_damping

    model = load_model(model_file)
    out = {reading: {} for reading in SERIES_DAMPING}
    for name, table in model.tdb_tables.items():
        c = parse_tdb(name, table, model.file)
        if c.law != "contact_law":
            continue
        for reading in SERIES_DAMPING:
            out[reading][name] = float(equivalent_damping(
                c["ribbon_stiffness"], c["ribbon_damping"], c["bearing_stiffness"],
                c["bearing_damping"], reading))
    return out


def _seed_at(levels, seed_levels, seed_values):
    table = dict(zip(seed_levels, seed_values))
    return np.array([float(table.get(round(float(lv), 6), math.nan)) for lv in levels])


# ---------------------------------------------------------------------------- report
def _fmt(value, digits=1):
    return "-" if value is None or (isinstance(value, float) and math.isnan(value)) \
        else f"{value:.{digits}f}"


def write_report(results: StudyResults, out_dir, *, dpi: int = 80) -> Path:
    """Write ``academic_rig.md`` (``academic_rig_full.md`` for the full study) and its PNG
    figures (``<stem>_figures/``) into ``out_dir``; returns the .md path. An interrupted
    study (``results.partial``) gives the metrics of the finished runs, marked partial at the
    top (the acceptance needs every run)."""
    out_dir = Path(out_dir)
    stem = "academic_rig_full" if results.full else "academic_rig"
    if results.partial:
        return _write_partial_report(results, out_dir / f"{stem}.md")
    fig_dir = out_dir / f"{stem}_figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    figures = make_figures(results, fig_dir, dpi=dpi)
    m, s = results.metrics, results.static
    lines = ["# The academic rig: onboard against the seed (chapter 4)", "",
             "Generated by `onboard report " + _rel_path(results.rig_dir)
             + (" --full" if results.full else "") + "`"
             + f" ({'full' if results.full else 'fast'} study, {len(results.runs)} runs, "
             f"{results.total_wall_time:.0f} s wall). One model file "
             f"(`{_rel_path(results.rig_dir / 'model.toml')}`), one controller, nothing tuned "
             "per scenario. Seed values from its Tables 4.1, 4.3, 4.8, 4.10 and sections "
             "4.2.2, 4.6.1. Every onboard value below is computed by this command from its "
             "own runs.", ""]
    rows = acceptance(results)
    lines += ["## Acceptance (issue 5)", "", "| criterion | onboard | seed | verdict | reason of a miss |",
              "|---|---|---|---|---|"]
    lines += [f"| {r['criterion']} | {r['onboard']} | {r['seed']} | **{r['verdict']}** | "
              f"{r['reason']} |" for r in rows]
    lines.append("")
    if s:
        lines += ["## Table 4.1: natural frequencies with 8e5 N/m at the AMBs (Hz)", "",
                  f"Full FE model of the file ({s['rotor_mass']:.3f} kg; seed 6.5 kg).", "",
                  "| mode | 0 rpm onboard / seed | 15 000 rpm backward | 15 000 rpm forward |",
                  "|---|---|---|---|"]
        for mode, seeds in SEED["table_4_1"].items():
            cells = [f"{v:.1f} / {r} ({100 * _rel(v, r):+.1f} %)"
                     for v, r in zip(s["table_4_1"][mode], seeds)]
            lines.append(f"| {mode} | " + " | ".join(cells) + " |")
        lines += ["", "## Table 4.3: linearised AMB (eq. 2.19, 2.20)", "",
                  "| | onboard | seed |", "|---|---|---|",
                  f"| current stiffness k_i (N/A) | {s['current_stiffness']:.2f} | -104.8 |",
                  f"| negative stiffness k_x (N/m) | {s['negative_stiffness']:.4g} | 2.18e5 |", ""]
    if "drop_at_rest" in m:
        d = m["drop_at_rest"]
        lines += ["## Drop at rest (AMBs off at 1 s, seed 4.2.2)", "",
                  "| | DE | NDE | seed |", "|---|---|---|---|",
                  f"| peak normal load (N) | {d['peak_load_DE']:.1f} (t = {d['peak_time_DE']:.4f} s) | "
                  f"{d['peak_load_NDE']:.1f} (t = {d['peak_time_NDE']:.4f} s) | about 370 at DE |",
                  f"| resting load, mean of the last 0.1 s (N) | {d['resting_load_DE']:.1f} | "
                  f"{d['resting_load_NDE']:.1f} | about 30 each |"]
        if s:
            lv = s["lever_rule"]
            lines.append(f"| lever rule, rigid rotor: m g shared about the centre of mass at "
                         f"{1e3 * lv['centre_of_mass']:.1f} mm (N) | {lv['DE']:.1f} | "
                         f"{lv['NDE']:.1f} | 31.9 each (half the weight) |")
            h = s["drop_hand"]
            lines.append("| hand calculation: undamped energy balance, lever-rule mass "
                         "falling from the levitated centre onto eq. 3.5 (N) | "
                         f"{h['DE']['peak']:.0f} ({h['DE']['mass']:.2f} kg, "
                         f"{1e6 * h['DE']['drop_height']:.1f} um) | {h['NDE']['peak']:.0f} "
                         f"({h['NDE']['mass']:.2f} kg, {1e6 * h['NDE']['drop_height']:.1f} um) | |")
        lines += ["", "The gap between the hand calculation and the engine is the rotor's "
                  "flexibility (see [drop_investigation.md](drop_investigation.md)).", ""]
    rigid = [r for r in results.runs if r.group == "rigid"]
    if rigid:
        pairs = {"rigid_drop_at_rest": ("drop_at_rest", "drop at rest", "about 370 at DE"),
                 "rigid_shock_9500rpm_3.1G": ("shock_9500rpm_3.1G", "shock 3.1 G, 9 500 rpm",
                                              "582 / 312"),
                 "rigid_amb_off_1.1G": ("amb_off_1.1G", "AMBs off, 1.1 G (unperturbed run)",
                                        "about 1 500")}
        lines += ["## Diagnosis: the same file with the rotor kept rigid (4 modes)", "",
                  "Peak TDB normal loads DE / NDE (N). The contact law is the file's; only the "
                  "number of modes kept changes (the file's reduction is converged: "
                  "[drop_investigation.md](drop_investigation.md)).", "",
                  "| test | flexible (model file) | rigid (4 modes) | seed |", "|---|---|---|---|"]
        for r in rigid:
            flexible, label, seed = pairs.get(r.name, (None, r.name, "-"))
            a = m.get(flexible)
            b = m[r.name]
            left = "-" if a is None else f"{a['peak_load_DE']:.1f} / {a['peak_load_NDE']:.1f}"
            lines.append(f"| {label} | {left} | {b['peak_load_DE']:.1f} / "
                         f"{b['peak_load_NDE']:.1f} | {seed} |")
        lines.append("")
    if "dashpots_drop_at_rest" in m:
        c = equivalent_dampings(results.rig_dir / "model.toml")
        v = m["dashpots_drop_at_rest"]
        a = m.get("drop_at_rest")

        def ceq(reading):
            return " / ".join(f"{value:.1f}" for value in c[reading].values())
        lines += ["## Diagnosis: drop at rest with the seed's series-dashpot reading of c_eq", "",
                  "Eq. 3.5 gives no formula for c_eq. The model file uses the first-order series "
                  "impedance (c_rd k_brg^2 + c_brg k_rd^2)/(k_rd + k_brg)^2 (`series_damping = "
                  "\"impedance\"`, the default, docs/tdb.md); this run sets `series_damping = "
                  "\"dashpots\"`, c_eq = c_rd c_brg/(c_rd + c_brg), in every TDB table in memory "
                  "(same file otherwise, one more build). The acceptance stays on the model file.",
                  "", "| drop at rest | c_eq DE / NDE (N s/m) | peak load DE / NDE (N) | seed |",
                  "|---|---|---|---|"]
        if a is not None:
            lines.append(f"| model file (first-order impedance) | {ceq('impedance')} | "
                         f"{a['peak_load_DE']:.1f} / {a['peak_load_NDE']:.1f} | about 370 at DE |")
        if "rigid_drop_at_rest" in m:
            b = m["rigid_drop_at_rest"]
            lines.append(f"| rotor kept rigid (4 modes), first-order impedance | "
                         f"{ceq('impedance')} | {b['peak_load_DE']:.1f} / "
                         f"{b['peak_load_NDE']:.1f} | about 370 at DE |")
        lines.append(f"| series dashpots (in memory) | {ceq('dashpots')} | "
                     f"{v['peak_load_DE']:.1f} / {v['peak_load_NDE']:.1f} | about 370 at DE |")
        lines.append("")
    for group, title, seed_keys in (
            ("harmonic_0rpm", "Harmonic 20 Hz, standstill (Table 4.8, numerical rows)",
             ("harmonic_levels", "harmonic_displacement_DE", "harmonic_displacement_NDE",
              "harmonic_load_DE", "harmonic_load_NDE")),
            ("shock_9500rpm", "Shocks of 20 ms at 9 500 rpm (Table 4.10, numerical rows)",
             ("shock_levels", "shock_displacement_DE", "shock_displacement_NDE",
              "shock_load_DE", "shock_load_NDE"))):
        runs = [r for r in results.runs if r.group == group]
        if not runs:
            continue
        seed = {k: dict(zip(SEED[seed_keys[0]], SEED[k])) for k in seed_keys[1:]}
        lines += [f"## {title}", "",
                  "max |z| at the sensor planes from the start of the base motion (um), max "
                  "TDB normal load (N), coil current range (A); seed in brackets.", "",
                  "| level | DE (um) | NDE (um) | DE load (N) | NDE load (N) | currents (A) | "
                  "TDB speeds (rpm) | simulated |", "|---|---|---|---|---|---|---|---|"]
        for r in runs:
            x = m[r.name]
            lv = round(r.level, 6)

            def sv(k):
                v = seed[k].get(lv)
                return "-" if v is None else f"{v:g}"
            lines.append(
                f"| {r.level:g} G | {1e6 * x['max_z_sensor.DE']:.1f} ({sv(seed_keys[1])}) | "
                f"{1e6 * x['max_z_sensor.NDE']:.1f} ({sv(seed_keys[2])}) | "
                f"{x['peak_load_DE']:.1f} ({sv(seed_keys[3])}) | "
                f"{x['peak_load_NDE']:.1f} ({sv(seed_keys[4])}) | "
                f"{x['coil_current_min']:.2f} - {x['coil_current_max']:.2f} | "
                f"{x['tdb_speed_max_DE']:.0f} / {x['tdb_speed_max_NDE']:.0f} | "
                f"{x['duration']:.1f} s |")
        lines.append("")
        saturated = [r.level for r in runs if m[r.name]["coil_current_min"] <= 1e-3
                     or m[r.name]["coil_current_max"] >= 3.0 - 1e-3]
        lines += [("A coil current reaches a limit (0 or 3 A) from " f"{min(saturated):g} G on."
                   if saturated else "No coil current reaches its limits (0, 3 A)."), ""]
    members = [r for r in results.runs if r.group == "amb_off" and r.name in m]
    if members:
        peaks = amb_off_peaks(results)
        wall = sum(results.wall_times.get(r.name, 0.0) for r in members)
        lines += ["## AMBs off, rotor on its TDBs, 1.1 G 20 Hz (seed 4.6.1)", "",
                  f"The response is chaotic (seed 4.6.1): a single peak changes with rounding. "
                  f"{len(members)} runs of {m[members[0].name]['duration']:.1f} s simulated; run "
                  f"k starts from the levitated equilibrium displaced by k x "
                  f"{1e9 * AMB_OFF_PERTURBATION:g} nm along x at the DE TDB ({wall:.1f} s wall "
                  "together). The acceptance judges the median of the peaks (seed: almost "
                  "1 500 N).", "",
                  "| run | initial x offset at the DE TDB (nm) | peak DE (N) | peak NDE (N) |",
                  "|---|---|---|---|"]
        for r in members:
            x = m[r.name]
            lines.append(f"| {r.name} | {1e9 * r.perturbation:g} | {x['peak_load_DE']:.1f} | "
                         f"{x['peak_load_NDE']:.1f} |")
        lines += ["", f"Peak load max(DE, NDE): min {min(peaks):.1f} N, median "
                  f"{float(np.median(peaks)):.1f} N, max {max(peaks):.1f} N.", ""]
    speed_runs = [r for r in results.runs if r.group == "harmonic_speed"]
    if speed_runs:
        lines += ["## Harmonic 1.1 G at speed (scenario files' ramp and hold)", "",
                  "| run | DE (um) | NDE (um) | DE load (N) | NDE load (N) | currents (A) | "
                  "TDB speeds (rpm) | late contact DE / NDE |", "|---|---|---|---|---|---|---|---|"]
        for r in speed_runs:
            x = m[r.name]
            lines.append(f"| {r.name} | {1e6 * x['max_z_sensor.DE']:.1f} | "
                         f"{1e6 * x['max_z_sensor.NDE']:.1f} | {x['peak_load_DE']:.1f} | "
                         f"{x['peak_load_NDE']:.1f} | {x['coil_current_min']:.2f} - "
                         f"{x['coil_current_max']:.2f} | {x['tdb_speed_max_DE']:.0f} / "
                         f"{x['tdb_speed_max_NDE']:.0f} | {100 * x['late_contact_DE']:.0f} % / "
                         f"{100 * x['late_contact_NDE']:.0f} % |")
        lines.append("")
    if figures:
        lines += ["## Figures", ""]
        lines += [f"![{title}]({fig_dir.name}/{path.name})" + "  \n" + f"*{title}*" + "\n"
                  for title, path in figures]
    lines += ["## Runs", "", "| run | scenario | overrides / variant | simulated (s) | wall (s) | status |",
              "|---|---|---|---|---|---|"]
    for r in results.runs:
        ov = [f"{k} = {v:.4g}" for k, v in r.overrides.items()]
        ov += [f"tdb.*.{k} = {v}" for k, v in r.tdb_options.items()]
        if r.modes is not None:
            ov.append(f"modes = {r.modes}")
        if r.perturbation:
            ov.append(f"x0 + {r.perturbation:g} m along x at {PERTURBATION_STATION}")
        ov = ", ".join(ov) or "-"
        lines.append(f"| {r.name} | scenarios/{r.scenario} | {ov} | "
                     f"{m[r.name]['duration']:.2f} | {results.wall_times[r.name]:.1f} | "
                     f"{results.statuses[r.name]} |")
    lines.append("")
    path = out_dir / f"{stem}.md"
    path.write_text("\n".join(lines))
    return path


def _write_partial_report(results: StudyResults, path: Path) -> Path:
    """The finished runs of an interrupted study: status, wall time and every metric (SI)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = ["# The academic rig: onboard against the seed (chapter 4)", "",
             f"**PARTIAL: the study was interrupted; {len(results.runs)} run(s) finished, "
             "the acceptance table needs them all. Rerun `onboard report "
             + _rel_path(results.rig_dir) + (" --full" if results.full else "") + "`.**", ""]
    for run in results.runs:
        lines += [f"## {run.name}", "",
                  f"status {results.statuses[run.name]}, wall time "
                  f"{results.wall_times[run.name]:.1f} s", "", "| metric | value |", "|---|---|"]
        lines += [f"| {k} | {v:.6g} |" if isinstance(v, (int, float)) else f"| {k} | {v} |"
                  for k, v in results.metrics[run.name].items()]
        lines.append("")
    path.write_text("\n".join(lines))
    return path


def _rel_path(path):
    try:
        return str(Path(path).resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def make_figures(results: StudyResults, fig_dir: Path, dpi: int = 80) -> list:
    """PNG figures (title, path): series against level, drop loads, TDB speeds, currents,
    orbits, the linearity map. Only what the runs provide is drawn."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = []

    def save(fig, name, title):
        path = fig_dir / name
        fig.tight_layout()
        fig.savefig(path, dpi=dpi)
        plt.close(fig)
        out.append((title, path))

    for group, prefix, title in (("harmonic_0rpm", "harmonic", "Harmonic 20 Hz, standstill"),
                                 ("shock_9500rpm", "shock", "Shocks at 9 500 rpm")):
        if not any(r.group == group for r in results.runs):
            continue
        levels_seed = SEED[f"{prefix}_levels"]
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.4))
        for tdb, colour in (("DE", "C0"), ("NDE", "C1")):
            lv, z = series(results, group, f"max_z_sensor.{tdb}", 1e6)
            _, f = series(results, group, f"peak_load_{tdb}")
            a1.plot(lv, z, "o-", color=colour, label=f"onboard {tdb}")
            a1.plot(levels_seed, SEED[f"{prefix}_displacement_{tdb}"], "s--", color=colour,
                    mfc="none", label=f"seed {tdb}")
            a2.plot(lv, f, "o-", color=colour, label=f"onboard {tdb}")
            a2.plot(levels_seed, SEED[f"{prefix}_load_{tdb}"], "s--", color=colour,
                    mfc="none", label=f"seed {tdb}")
        a1.set(xlabel="base acceleration (G)", ylabel="max vertical displacement (um)")
        a2.set(xlabel="base acceleration (G)", ylabel="max TDB normal load (N)")
        a1.legend(fontsize=7)
        a1.grid(alpha=0.3)
        a2.grid(alpha=0.3)
        fig.suptitle(title, fontsize=10)
        save(fig, f"{prefix}_series.png", f"{title}: maximal displacement and load against level")

    ds = results.datasets
    if "drop_at_rest" in ds:
        d = ds["drop_at_rest"]
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.2))
        t = d["time"].values
        w = (t > 0.99) & (t < 1.1)
        for tdb in d["tdb"].values:
            a1.plot(t[w], d["contact_force_normal"].sel(tdb=tdb).values[w], lw=0.7, label=tdb)
            a2.plot(t[w], 1e6 * d["displacement"].sel(station=f"tdb.{tdb}", axis="z").values[w],
                    lw=0.7, label=tdb)
        a1.axhline(SEED["drop_peak_DE"], color="k", ls="--", lw=0.8, label="seed peak DE")
        a1.set(xlabel="time (s)", ylabel="normal load (N)")
        a2.set(xlabel="time (s)", ylabel="z at the TDB (um)")
        a1.legend(fontsize=7)
        save(fig, "drop_at_rest.png", "Drop at rest: TDB normal loads and vertical displacement")
    fast_named = [n for n in ds if n.startswith("shock_9500rpm")] + \
        [n for n in ds if n.startswith("harmonic_9500rpm")]
    if fast_named:
        fig, ax = plt.subplots(figsize=(6, 3))
        for name in fast_named:
            d = ds[name]
            for tdb in d["tdb"].values:
                ax.plot(d["time"].values, d["tdb_speed"].sel(tdb=tdb).values, lw=0.8,
                        label=f"{name} {tdb}")
        ax.set(xlabel="time (s)", ylabel="TDB inner-race speed (rpm)")
        ax.legend(fontsize=7)
        save(fig, "tdb_speeds.png", "TDB speeds (spin-up by friction during contacts)")
    current_runs = [n for n in ds if n.startswith(("harmonic_0rpm", "shock_9500rpm"))]
    if current_runs:
        fig, axes = plt.subplots(1, len(current_runs), figsize=(4.5 * len(current_runs), 3),
                                 squeeze=False)
        for ax, name in zip(axes[0], current_runs):
            d = ds[name]
            t = d["time"].values
            if name.startswith("shock"):   # around the first shock
                start = next(r.start_time for r in results.runs if r.name == name)
                w = (t >= start - 0.02) & (t <= start + 0.3)
            else:
                w = t >= t[-1] - 0.5
            for line in d["action_line"].values[:2]:
                for coil in d["coil"].values:
                    ax.plot(t[w], d["coil_current"].sel(action_line=line, coil=coil).values[w],
                            lw=0.7, label=f"{line} {coil}")
            ax.axhline(0, color="k", lw=0.5)
            ax.axhline(3, color="k", lw=0.5)
            ax.set(xlabel="time (s)", ylabel="coil current (A)", title=name)
            ax.legend(fontsize=6)
        save(fig, "currents.png", "Coil currents of the DE lines: harmonic, last 0.5 s; shocks, "
             "the first shock (limits 0 and 3 A)")
    orbit_runs = [n for n in ds if n != "drop_at_rest"]
    if orbit_runs and results.static is not None:
        from codegen.model import load_model
        from codegen.tdb.config import parse_tdb
        model = load_model(results.rig_dir / "model.toml")
        tdbs = {n: parse_tdb(n, t) for n, t in model.tdb_tables.items()}
        fig, axes = plt.subplots(1, len(orbit_runs), figsize=(3.3 * len(orbit_runs), 3.3),
                                 squeeze=False)
        phi = np.linspace(0, 2 * np.pi, 200)
        for ax, name in zip(axes[0], orbit_runs):
            d = ds[name]
            for k, (tdb, c) in enumerate(tdbs.items()):
                x = 1e6 * d["displacement"].sel(station=f"tdb.{tdb}", axis="x").values
                z = 1e6 * d["displacement"].sel(station=f"tdb.{tdb}", axis="z").values
                ax.plot(x, z, lw=0.4, color=f"C{k}", label=tdb)
                r = 1e6 * c["clearance"]
                ax.plot(1e6 * c["misalignment_x"] + r * np.cos(phi),
                        1e6 * c["misalignment_z"] + r * np.sin(phi), "--", color=f"C{k}", lw=0.8)
            ax.set_aspect("equal")
            ax.set(xlabel="x (um)", ylabel="z (um)", title=name)
            ax.legend(fontsize=6)
        save(fig, "orbits.png", "Orbits at the TDB planes with the misaligned clearance circles")
    if results.static:
        from codegen.model import load_model
        from design import linearity
        model = load_model(results.rig_dir / "model.toml")
        amb = model.ambs[0]
        gap = amb.electromagnet.air_gap
        data = linearity.amb_linearity_map(amb.electromagnet, amb.bias_current,
                                           np.linspace(-0.9 * gap, 0.9 * gap, 61),
                                           np.linspace(-amb.bias_current, amb.bias_current, 41))
        fig = linearity.plot(data)
        fig.savefig(fig_dir / "linearity.png", dpi=dpi)
        plt.close(fig)
        out.append(("AMB linearity map (seed Figure 2.10): eq. 2.18 against eq. 2.17",
                    fig_dir / "linearity.png"))
    return out
