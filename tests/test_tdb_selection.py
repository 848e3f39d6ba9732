"""The TDB model-selection study of the industrial drop rig (validation/tdb_selection,
validation/registry.py, examples/industrial_rig/study.toml).

Oracles: a bouncing point mass written in closed form (rebound height e^2 h of a coefficient of
restitution e) for the rebound metric; a constant-torque spin-up (Omega = a t, eq. 2.69 with
Phi = 0) for the time to full speed; free fall, t = t_off + sqrt(2 c / g), for the first
contact of each TDB variant on the rig (short runs); the seed's Tables 3.3 - 3.5 as copied.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from onboard.errors import InputError
from onboard.validation.registry import study_of
from onboard.validation.tdb_selection import criteria, metrics, runs
from onboard.validation.tdb_selection.study_file import VARIANTS, read_study_file

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RIG = os.path.join(ROOT, "examples", "industrial_rig")
G = 9.80665


def _bounce(c=200e-6, e=0.7, depth=50e-6, rest=20e-6, dt=1e-6):
    """z(t), load(t) of a point mass dropped from 0 onto a spring at z = -c (load > 0 below),
    leaving it at e times the impact speed: free fall, a half-sine contact of the given depth,
    then a free flight (peak e^2 c above -c), then at rest on the spring, ``rest`` below -c.
    Returns t, z, load and the three heights / c of the first rebound: above the contact level
    (e^2), above the rest level ((e^2 c + rest) / c), from the impact's bottom
    ((e^2 c + depth) / c)."""
    v0 = math.sqrt(2 * G * c)
    t1 = v0 / G
    tc = 1e-3                                   # contact duration
    v1 = e * v0
    t2 = t1 + tc
    flight = 2 * v1 / G
    t = np.arange(0.0, t2 + flight + 2e-3, dt)
    z = np.where(t < t1, -G * t ** 2 / 2, 0.0)
    contact = (t >= t1) & (t < t2)
    z[contact] = -c - depth * np.sin(math.pi * (t[contact] - t1) / tc)
    fly = (t >= t2) & (t < t2 + flight)
    s = t[fly] - t2
    z[fly] = -c + v1 * s - G * s ** 2 / 2
    z[t >= t2 + flight] = -c - rest
    load = np.where(z < -c, 1e3 * (-c - z) / depth, 0.0)
    return t, z, load, (e ** 2, (e ** 2 * c + rest) / c, (e ** 2 * c + depth) / c)


def test_first_rebound_of_a_bouncing_mass():
    # Oracle: the free flight of a rebound at e v0 rises e^2 h above the contact (h = c, the
    # drop height); the rest and the impact's bottom lie `rest` and `depth` below the contact
    # level by construction. Tolerance 1e-3 (the 1 us sampling of the peak and of the contact
    # level).
    c, rest = 200e-6, 20e-6
    t, z, load, (height, above_rest, from_bottom) = _bounce(c=c, rest=rest)
    got = metrics.first_rebound(t, z, load, c, rest_level=-c - rest)
    assert got.above_contact == pytest.approx(height, abs=1e-3)
    assert got.above_rest == pytest.approx(above_rest, abs=1e-3)
    assert got.from_bottom == pytest.approx(from_bottom, abs=1e-3)
    # the peak of the flight at t2 + e v0 / g
    v0 = math.sqrt(2 * G * c)
    assert got.time == pytest.approx(v0 / G + 1e-3 + 0.7 * v0 / G, abs=2e-6)
    assert metrics.first_rebound(t, z, load, c).above_rest is None   # no rest level given
    # contact chatter shorter than FLIGHT_MIN is not a rebound: no free flight, 0
    never = metrics.first_rebound(t, np.minimum(z, -200e-6), np.where(t > 0.0065, 1.0, 0.0), 2e-4)
    assert never == (0.0, None, None, None)
    assert metrics.first_rebound(t, z, np.zeros_like(t), c) == (None,) * 4   # no contact


def test_rest_level_and_sensor_plane_of_drop_metrics():
    # drop_metrics takes the rest level as the mean z over the last 0.1 s: on the synthetic
    # bounce held at rest for 0.2 s, the reading above the rest is (e^2 c + rest) / c. A
    # sensor whose z is 0.9 times the TDB's (a rotor pivoting about a far point) reads
    # 0.9 e^2 above its own contact level, over the TDB's clearance.
    import xarray as xr

    c, rest = 200e-6, 20e-6
    t, z, load, (height, above_rest, _) = _bounce(c=c, rest=rest, dt=2e-5)
    t = np.concatenate([t, t[-1] + np.arange(1, 10001) * 2e-5])
    z = np.concatenate([z, np.full(10000, -c - rest)])
    load = np.concatenate([load, np.full(10000, 400.0)])
    zeros = np.zeros_like(t)
    ds = xr.Dataset({
        "displacement": (("time", "axis", "station"),
                         np.stack([np.stack([zeros, z], 1), np.stack([zeros, 0.9 * z], 1)], 2)),
        "contact_force_normal": (("time", "tdb"), load[:, None]),
        "tdb_speed": (("time", "tdb"), zeros[:, None]), "speed": ("time", zeros)},
        coords={"time": t, "axis": ["x", "z"], "station": ["tdb.DE", "sensor.DE"], "tdb": ["DE"]})
    cfg = {"clearance": c, "rotor_radius": 0.04, "inner_race_radius": 0.0403}
    m = metrics.drop_metrics(ds, {"DE": cfg}, 0.0)["DE"]
    # tolerance: the 20 us sampling of the contact level, the first contact sample at most
    # v dt below -c with the synthetic contact's entry speed v = pi depth / tc (0.157 m/s):
    # 3.1 um, 0.016 c; the peak's sampling error g dt^2 / 8 is negligible
    tol = math.pi * 50e-6 / 1e-3 * 2e-5 / c
    assert m["rebound_above_rest"] == pytest.approx(above_rest, abs=tol)
    assert m["rebound"] == pytest.approx(height, abs=tol)
    assert m["rebound_at_sensor"] == pytest.approx(0.9 * m["rebound"], rel=1e-9)
    assert m["resting_load"] == pytest.approx(400.0)


def test_sensitivity_runs_scale_the_files_values():
    # Oracle: the model file's own values (model.toml: c_rd 1.4e4 N s/m, crushing 100 um) and
    # the free decay of a damped oscillator, delta = 2 pi zeta / sqrt(1 - zeta^2): the log-
    # decrement reading's zeta gives back delta = 0.16. Tolerance 1e-9 relative (float).
    from onboard.validation.tdb_selection.runs import (LOG_DECREMENT_SHARE, SENSITIVITY,
                                                        VARIANT_DIAGNOSIS)

    zeta = 0.16 * LOG_DECREMENT_SHARE
    assert 2 * math.pi * zeta / math.sqrt(1 - zeta ** 2) == pytest.approx(0.16, rel=1e-9)
    study = read_study_file(os.path.join(RIG, "study.toml"))
    fields = {tag: f for tag, _, _, f in SENSITIVITY}
    for tag, key, file_value, factor in (("damping_loss_factor", "ribbon_damping", 1.4e4, 0.5),
                                         ("damping_log_decrement", "ribbon_damping", 1.4e4,
                                          LOG_DECREMENT_SHARE),
                                         ("crushing_double", "ribbon_crushing", 100e-6, 2.0)):
        run = runs.Run("drop_at_rest", "drop_at_rest.toml", "model_1", tag=tag,
                       tdb_fields=fields[tag])
        tdbs = runs.variant_tdbs(runs.prepare_run(run, RIG, study))
        for side in ("DE", "NDE"):
            assert tdbs[side][key] == pytest.approx(factor * file_value, rel=1e-9), (tag, side)
    plan = runs.plan(VARIANTS)
    names = {r.name for r in plan}
    assert {f"drop_at_rest_model_1_{tag}" for tag in fields} <= names
    assert {f"drop_at_rest_{v}_{tag}" for v, tag, _, _ in VARIANT_DIAGNOSIS} <= names
    assert len(names) == len(plan)


def test_spin_up_time_of_a_constant_torque():
    # Oracle: eq. 2.69 with Phi = 0 and a constant torque: Omega_tdb = a (t - t0); 99 % of the
    # rolling speed Omega R_r / R_ir is reached at t0 + 0.99 Omega R_r / (R_ir a). Tolerance
    # one sample (0.1 ms).
    t = np.arange(0.0, 0.5, 1e-4)
    omega, r, R, a = 680.7, 0.04, 0.0403, 5000.0
    rolling = omega * r / R
    race = np.clip(a * (t - 0.2), 0.0, rolling)
    got = metrics.spin_up_time(t, race, np.full_like(t, omega), r, R, 0.2)
    assert got == pytest.approx(0.99 * rolling / a, abs=1e-4)


def test_ordering_relations():
    assert criteria.relation(0.48, 0.49) == "~"           # 2 %: close
    assert criteria.relation(0.46, 0.49) == "<"           # 6 %
    seed = dict(zip(VARIANTS, (0.48, 0.48, 0.49, 0.60)))
    assert criteria.ordering_misses(seed, seed) == []
    swapped = dict(zip(VARIANTS, (0.48, 0.48, 0.60, 0.49)))
    assert len(criteria.ordering_misses(seed, swapped)) == 5   # every pair with model 3 or 3 mod


def test_study_file_and_registry(tmp_path):
    study = read_study_file(os.path.join(RIG, "study.toml"))
    assert tuple(study.variants) == VARIANTS
    assert study.normalising_load == pytest.approx(17.8e3)
    tables = {"DE": {"law": "contact_law", "clearance": "300 um"}, "NDE": {"law": "contact_law"}}
    modified = study.variants["model_3_modified"].tdb_tables(tables)
    assert modified["DE"]["law"] == "four_dof" and modified["DE"]["clearance"] == "300 um"
    assert modified["DE"]["dahl_slip_threshold"] == "50 N"     # 1 500 N / 30 (seed 3.3.2)
    assert modified["NDE"]["dahl_slip_threshold"] == "375 N"   # 1 500 N / 4
    assert study_of(RIG).name == "tdb_model_selection"
    assert study_of(os.path.join(ROOT, "examples", "academic_rig")).name == "academic_rig"
    (tmp_path / "study.toml").write_text('study = "nonsense"\n')
    with pytest.raises(InputError, match="study"):
        study_of(tmp_path)
    (tmp_path / "study.toml").write_text(
        'study = "tdb_model_selection"\nnormalising_load = "1 kN"\n[variants.model_1]\nlabel = "x"\n')
    with pytest.raises(InputError, match="variants"):
        read_study_file(tmp_path / "study.toml")


@pytest.mark.parametrize("variant", VARIANTS)
def test_each_variant_drops_onto_its_tdbs(variant):
    # Oracle: free fall. Levitated and centred until the AMB shut-down at 0.2 s, the rotor
    # translates freely (every support cut at once) and touches the NDE TDB (200 um, the
    # smaller clearance) first, at t = 0.2 + sqrt(2 c / g) = 0.2 + 6.39 ms. Tolerance 0.05 ms:
    # two 20 us output samples, plus the four-DOF races' 1 um sag under their weight (10 us).
    # The NDE impact then pitches the rotor, so the DE TDB (300 um) is touched after the NDE
    # and no later than its own free fall (7.82 ms).
    study = read_study_file(os.path.join(RIG, "study.toml"))
    run = runs.Run("drop_at_rest", "drop_at_rest.toml", variant, duration=0.215)
    simulation = runs.prepare_run(run, RIG, study)
    ds, _, status = runs.simulate_run(run, simulation)
    assert status == "completed"
    figures = metrics.drop_metrics(ds, runs.variant_tdbs(simulation), 0.2)
    fall = {side: 0.2 + math.sqrt(2 * c / G) for side, c in (("DE", 300e-6), ("NDE", 200e-6))}
    contact = {side: figures[side]["first_contact"] for side in fall}
    assert contact["NDE"] == pytest.approx(fall["NDE"], abs=5e-5)
    assert contact["NDE"] < contact["DE"] <= fall["DE"] + 5e-5
    for side in fall:
        assert figures[side]["peak_load"] > 1e3, side        # an impact, above the weight share


@pytest.mark.slow
def test_report_command_on_the_industrial_rig(tmp_path):
    # The whole study through the CLI (22 runs, about 20 - 60 s): exit 0, the report and its
    # four figures and diagnosis sections, the acceptance lines printed. Oracle for the
    # spin-up line: Table 3.5 within 30 %.
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-m", "onboard.cli", "report", RIG, "--out",
                          str(tmp_path), "--no-progress"], capture_output=True, text=True,
                         cwd=ROOT)
    assert out.returncode == 0, out.stderr
    text = (tmp_path / "industrial_rig.md").read_text()
    for section in ("the reading of the first-rebound height", "one-factor sensitivity",
                    "the clearance split", "the orderings"):
        assert f"## Diagnosis: {section}" in text, section
    assert len(list((tmp_path / "industrial_rig_figures").glob("*.png"))) == 4
    lines = [line for line in out.stdout.splitlines() if "time to full speed" in line]
    assert len(lines) == 2 and all(line.startswith("PASS") for line in lines)
