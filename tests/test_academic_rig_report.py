"""The validation report machinery (validation/, onboard report) on a tiny subset.

Oracles: a hand-built Dataset with known maxima for the figures of a run; issue 5's
tolerances for the PASS/MISS verdicts (values placed either side of each bound); the engine's
own output for the one short simulated run (the report's numbers must be the maxima of the
run's normal loads, recomputed here from the Dataset, not values copied from anywhere).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from onboard.codegen.model import load_model
from onboard import validation as report

ROOT = Path(__file__).resolve().parents[1]
RIG = ROOT / "examples" / "academic_rig"


def _dataset(t, z_de, z_nde, f_de, f_nde, currents=(0.5, 1.5), speed=(0.0, 0.0)):
    n = t.size
    z = np.zeros((n, 2, 2))
    z[:, 0, 1], z[:, 1, 1] = z_de, z_nde
    coil = np.empty((n, 1, 2))
    coil[:, 0, 0], coil[:, 0, 1] = currents
    return xr.Dataset(
        {"displacement": (("time", "station", "axis"), z),
         "contact_force_normal": (("time", "tdb"), np.stack([f_de, f_nde], axis=1)),
         "tdb_speed": (("time", "tdb"), np.tile(speed, (n, 1))),
         "coil_current": (("time", "action_line", "coil"), coil)},
        coords={"time": t, "station": ["sensor.DE", "sensor.NDE"], "axis": ["x", "z"],
                "tdb": ["DE", "NDE"], "action_line": ["DE_45"], "coil": ["upper", "lower"]})


def test_run_metrics_of_a_known_dataset():
    # 0 - 2 s at 1 ms: a sine of 50 um at DE and 80 um at NDE from 1 s on, a spike of 30 um
    # and 40 N before the start (must not count), a 25 N load at NDE over the last 0.5 s.
    t = np.round(np.arange(0, 2.0 + 1e-9, 1e-3), 9)
    on = t >= 1.0
    z_de = np.where(on, 50e-6 * np.sin(2 * np.pi * 20 * t), 0.0)
    z_nde = np.where(on, -80e-6 * np.cos(2 * np.pi * 20 * t), 0.0)
    z_de[100] = 300e-6
    f_de = np.zeros_like(t)
    f_de[100] = 40.0
    f_de[1500] = 12.0
    f_nde = np.where(t >= 1.5, 25.0, 0.0)
    m = report.run_metrics(_dataset(t, z_de, z_nde, f_de, f_nde), start_time=1.0)
    # the 20 Hz sine sampled at 1 ms: its largest samples lie pi/50 from the crest
    assert m["max_z_sensor.DE"] == pytest.approx(50e-6 * math.cos(math.pi / 50), rel=1e-9)
    assert m["max_z_sensor.NDE"] == pytest.approx(80e-6, rel=1e-12)
    assert m["peak_load_DE"] == 12.0 and m["peak_time_DE"] == pytest.approx(1.5)
    assert m["resting_load_NDE"] == 25.0 and m["resting_load_DE"] == 0.0
    # NDE in contact on [1.5, 2] of [1, 2]: 501 of 1001 samples
    assert m["contact_fraction_NDE"] == pytest.approx(501 / 1001)
    assert m["late_contact_NDE"] == 1.0
    assert (m["coil_current_min"], m["coil_current_max"]) == (0.5, 1.5)


def _results(drop_peak=None, resting=(30.0, 30.0), amb_off=None, static=None):
    metrics, runs = {}, []
    if drop_peak is not None:
        runs.append(report.Run("drop_at_rest", "drop", "drop_at_rest.toml"))
        metrics["drop_at_rest"] = {"peak_load_DE": drop_peak, "peak_time_DE": 1.0,
                                   "resting_load_DE": resting[0], "resting_load_NDE": resting[1]}
    if amb_off is not None:
        runs.append(report.Run("amb_off_1.1G", "amb_off", "amb_off_harmonic.toml"))
        metrics["amb_off_1.1G"] = {"peak_load_DE": amb_off, "peak_load_NDE": 0.5 * amb_off}
    return report.StudyResults(RIG, False, metrics, runs, {}, {}, {}, static or {})


@pytest.mark.parametrize("factor, verdict", [(1.29, "PASS"), (1.31, "MISS"), (0.71, "PASS"),
                                             (0.69, "MISS")])
def test_drop_and_amb_off_verdicts_follow_issue_5_tolerances(factor, verdict):
    # 30 % on the drop peak (370 N); 40 % on the AMBs-off peak (1 500 N) with the same
    # factor mapped to the 40 % band; 10 % on the resting loads (30 N).
    rows = report.acceptance(_results(drop_peak=370.0 * factor, resting=(32.9, 33.1),
                                      amb_off=1500.0 * (1 + (factor - 1) * 4 / 3)))
    by = {(r["key"], r["criterion"]): r["verdict"] for r in rows}
    assert by[("drop_peak", "drop at rest: peak DE load within 30 % of 370 N")] == verdict
    resting = [r["verdict"] for r in rows if r["key"] == "resting"]
    assert resting == ["PASS", "MISS"]            # 32.9 N: +9.7 %, 33.1 N: +10.3 %
    amb = [r for r in rows if r["key"] == "amb_off"][0]
    assert amb["verdict"] == verdict
    # every miss carries a reason
    assert all(r["reason"] for r in rows if r["verdict"] == "MISS")


def test_report_of_one_short_run_is_computed_from_its_results(tmp_path):
    # The drop at rest cut at 1.06 s (the first contacts, AMBs off at 1 s), 0.02 ms output.
    run = report.Run("drop_at_rest", "drop", "drop_at_rest.toml", duration=1.06,
                     output_step=2e-5, start_time=0.9, keep=True)
    results = report.run_study(RIG, runs=[run], progress=False, static=False)
    path = report.write_report(results, tmp_path)
    text = path.read_text()
    ds = results.datasets["drop_at_rest"]
    t = ds["time"].values
    loads = ds["contact_force_normal"].sel(tdb="DE").values[t >= 0.9]
    peak = float(loads.max())
    assert peak > 50.0                      # the rotor did land (k_eq delta_rd = 57 N order)
    assert results.metrics["drop_at_rest"]["peak_load_DE"] == peak
    assert f"{peak:.1f} N" in text          # the acceptance line shows the run's own peak
    row = [r for r in report.acceptance(results) if r["key"] == "drop_peak"][0]
    assert row["verdict"] == ("PASS" if abs(peak / 370.0 - 1) <= 0.30 else "MISS")
    assert f"**{row['verdict']}**" in text
    figure = tmp_path / "academic_rig_figures" / "drop_at_rest.png"
    assert figure.is_file() and figure.stat().st_size < 200_000   # small PNG


def test_static_figures_match_the_seed_tables():
    # Table 4.1 within 3 % and Table 4.3 within 0.5 % (issue 5), and the lever rule: the two
    # static TDB loads add up to the weight of the FE rotor (m g, 1e-12) and balance its
    # moment about the DE TDB (the centre of mass from the FE first moment).
    s = report.static_figures(RIG / "model.toml")
    for mode, seeds in report.SEED["table_4_1"].items():
        for got, seed in zip(s["table_4_1"][mode], seeds):
            assert abs(got / seed - 1) < 0.03, (mode, got, seed)
    assert abs(s["current_stiffness"] / -104.8 - 1) < 5e-3
    assert abs(s["negative_stiffness"] / 2.18e5 - 1) < 5e-3
    lever = s["lever_rule"]
    model = load_model(RIG / "model.toml")
    g = model.gravity_acceleration
    assert lever["DE"] + lever["NDE"] == pytest.approx(lever["mass"] * g, rel=1e-12)
    from onboard.codegen.units import to_si
    y_de, y_nde = (to_si(model.tdb_tables[n]["position"], "length") for n in ("DE", "NDE"))
    assert lever["NDE"] * (y_nde - y_de) == pytest.approx(
        lever["mass"] * g * (lever["centre_of_mass"] - y_de), rel=1e-12)
    assert lever["mass"] == pytest.approx(s["rotor_mass"], rel=1e-9)


def test_cli_rejects_a_directory_without_a_model(tmp_path, capsys):
    from onboard.cli import main

    assert main(["report", str(tmp_path), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "model.toml" in err


def test_rigid_diagnosis_runs_change_only_the_modes_kept():
    # The diagnosis runs keep 4 modes instead of the file's 16: 2 x 12 fewer modal states
    # (displacement and velocity per mode), every parameter the same.
    builds = report._Builds()
    path = RIG / "scenarios" / "drop_at_rest.toml"
    flexible, p_flexible = builds.get(path).system, builds.get(path).parameters
    rigid, p_rigid = builds.get(path, modes=4).system, builds.get(path, modes=4).parameters
    assert flexible.nx - rigid.nx == 2 * (16 - 4)
    assert p_flexible == p_rigid
    assert list(flexible.parameter_names) == list(rigid.parameter_names)


def test_amb_off_ensemble_in_the_plan_after_the_first_runs():
    # the fast and full plans: the first runs keep their order (the signalled-report test
    # stops after two), the AMBs-off test is AMB_OFF_MEMBERS runs of one scenario with
    # initial offsets k x 1 nm (k = 0 the unperturbed run), and one dashpot-reading drop
    for full in (False, True):
        runs = report.plan(full)
        assert [r.name for r in runs[:2]] == ["drop_at_rest", "harmonic_0rpm_0.1G"]
        members = [r for r in runs if r.group == "amb_off"]
        assert len(members) == report.AMB_OFF_MEMBERS == 5
        assert [r.perturbation for r in members] == pytest.approx([k * 1e-9 for k in range(5)])
        assert len({(r.scenario, r.duration, r.output_step, r.start_time) for r in members}) == 1
        variant = [r for r in runs if r.group == "series_dashpots"]
        assert [(r.scenario, r.tdb_options) for r in variant] == \
            [("drop_at_rest.toml", {"series_damping": "dashpots"})]


def _ensemble(peaks):
    runs = [report.Run("amb_off_1.1G" if k == 0 else f"amb_off_1.1G_dx{k}nm", "amb_off",
                       "amb_off_harmonic.toml", perturbation=k * 1e-9) for k in range(len(peaks))]
    metrics = {r.name: {"peak_load_DE": p, "peak_load_NDE": 0.1 * p} for r, p in zip(runs, peaks)}
    return report.StudyResults(RIG, False, metrics, runs, {}, {}, {}, {})


@pytest.mark.parametrize("peaks, verdict", [
    ([700.0, 950.0, 1000.0, 2200.0, 800.0], "PASS"),   # median 950 N: inside 900 - 2 100 N
    ([700.0, 850.0, 1000.0, 2000.0, 880.0], "MISS"),   # median 880 N, although 2 runs inside
])
def test_amb_off_verdict_is_on_the_median_of_the_ensemble(peaks, verdict):
    # the median (numpy, independent of the report's text) decides; min / max are shown
    row = [r for r in report.acceptance(_ensemble(peaks)) if r["key"] == "amb_off"][0]
    assert row["verdict"] == verdict
    median = float(np.median(peaks))
    assert f"median {median:.0f} N of 5 runs (min {min(peaks):.0f}, max {max(peaks):.0f} N)" \
        in row["onboard"]


def test_perturbed_state_moves_the_station_by_the_offset():
    # oracle: the station's x row of the modes applied to the change gives the offset
    # (1e-12 relative), the change is parallel to that row (minimum norm: rank 1), z there is
    # unchanged, velocities untouched
    builds = report._Builds()
    system = builds.get(RIG / "scenarios" / "amb_off_harmonic.toml").system
    x0 = np.zeros(system.nx)
    x = report.perturbed_state(system, x0, 3e-9)
    n = system.n_modes
    row_x, row_z = system.station_rows[report.PERTURBATION_STATION][:2]
    assert row_x @ x[:n] == pytest.approx(3e-9, rel=1e-12)
    assert abs(row_z @ x[:n]) < 1e-12 * 3e-9
    assert np.linalg.matrix_rank(np.vstack([x[:n], row_x]), tol=1e-12 * np.linalg.norm(x)) == 1
    assert np.all(x[n:] == 0.0)


def test_dashpot_variant_changes_only_the_series_damping():
    # the in-memory variant: another structure (the c_eq formula), the same p; the drop
    # reason quotes c_eq of both readings, checked against the closed forms on the file's
    # values (codegen.tdb.config), and the variant's own peak
    from onboard.codegen.tdb.config import parse_tdb

    builds = report._Builds()
    path = RIG / "scenarios" / "drop_at_rest.toml"
    base, p_base = builds.get(path).system, builds.get(path).parameters
    dashpots = builds.get(path, tdb_options={"series_damping": "dashpots"})
    variant, p_variant = dashpots.system, dashpots.parameters
    assert base.structure_key != variant.structure_key
    assert p_base == p_variant and base.nx == variant.nx
    assert [e.config.series_damping for e in variant.elements if hasattr(e, "config")] == \
        ["dashpots", "dashpots"]
    model = load_model(RIG / "model.toml")
    c = parse_tdb("DE", model.tdb_tables["DE"])
    k_rd, c_rd, k_brg, c_brg = (c[k] for k in ("ribbon_stiffness", "ribbon_damping",
                                              "bearing_stiffness", "bearing_damping"))
    c_eq = report.equivalent_dampings(RIG / "model.toml")
    assert c_eq["impedance"]["DE"] == pytest.approx(
        (c_rd * k_brg**2 + c_brg * k_rd**2) / (k_rd + k_brg) ** 2, rel=1e-12)
    assert c_eq["dashpots"]["DE"] == pytest.approx(c_rd * c_brg / (c_rd + c_brg), rel=1e-12)
    results = _results(drop_peak=244.0)
    results.runs.append(report.Run("dashpots_drop_at_rest", "series_dashpots",
                                   "drop_at_rest.toml", tdb_options={"series_damping": "dashpots"}))
    results.metrics["dashpots_drop_at_rest"] = {"peak_load_DE": 371.5, "peak_load_NDE": 290.0}
    row = [r for r in report.acceptance(results) if r["key"] == "drop_peak"][0]
    assert row["verdict"] == "MISS"
    assert f"({c_eq['dashpots']['DE']:.0f} instead of {c_eq['impedance']['DE']:.0f} N s/m" \
        in row["reason"] and "371.5 N (+0 %" in row["reason"]


def test_dashpot_diagnosis_row_is_computed_from_its_run(tmp_path):
    # two short drops (cut at 1.06 s, 0.02 ms output): the file and the dashpot variant; the
    # diagnosis table shows each run's own maximum, recomputed here from its Dataset
    runs = [report.Run("drop_at_rest", "drop", "drop_at_rest.toml", duration=1.06,
                       output_step=2e-5, start_time=0.9, keep=True),
            report.Run("dashpots_drop_at_rest", "series_dashpots", "drop_at_rest.toml",
                       duration=1.06, output_step=2e-5, start_time=0.9, keep=True,
                       tdb_options={"series_damping": "dashpots"})]
    results = report.run_study(RIG, runs=runs, progress=False, static=False)
    text = report.write_report(results, tmp_path).read_text()
    peaks = {}
    for name in ("drop_at_rest", "dashpots_drop_at_rest"):
        ds = results.datasets[name]
        after = ds["time"].values >= 0.9
        peaks[name] = [float(ds["contact_force_normal"].sel(tdb=t).values[after].max())
                       for t in ("DE", "NDE")]
    row = [line for line in text.splitlines() if line.startswith("| series dashpots")][0]
    assert f"| {peaks['dashpots_drop_at_rest'][0]:.1f} / {peaks['dashpots_drop_at_rest'][1]:.1f} |" in row
    assert peaks["dashpots_drop_at_rest"] != peaks["drop_at_rest"]
    assert "tdb.*.series_damping = dashpots" in text          # the runs table names the variant
