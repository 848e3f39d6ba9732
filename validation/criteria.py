"""The acceptance of the validation study: one line per criterion (onboard against the seed,
PASS or MISS) and the reason of each miss from the investigation
(docs/validation/drop_investigation.md).

The AMBs-off line is judged on the median of the ensemble's peaks (:func:`amb_off_peaks`;
the ensemble: :mod:`validation.plans`).
"""

from __future__ import annotations

import math

import numpy as np

from .runs import CONTACT_THRESHOLD
from .seed import SEED, TOLERANCE
from .study import StudyResults


def _rel(value, reference):
    return value / reference - 1.0 if reference else float("nan")


def series(results: StudyResults, group: str, key: str, scale: float = 1.0):
    """(levels G, values) of a test series, in the plan's order."""
    runs = results.group(group)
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


class _Lines:
    """The acceptance lines being collected (:func:`acceptance`)."""

    def __init__(self, results: StudyResults):
        self.results = results
        self.rows: list[dict] = []

    def add(self, key, criterion, onboard, seed, ok) -> None:
        self.rows.append({"key": key, "criterion": criterion, "onboard": onboard, "seed": seed,
                          "verdict": "PASS" if ok else "MISS",
                          "reason": "" if ok else REASONS.get(key, "")})

    def add_displacement(self, kind, group, title, table):
        """Max DE sensor displacement (um) of a level series against the seed's table;
        returns the series' levels (G)."""
        levels, z = series(self.results, group, "max_z_sensor.DE", 1e6)
        ref = _seed_at(levels, SEED[f"{kind}_levels"], SEED[f"{kind}_displacement_DE"])
        err = z / ref - 1.0
        bad = [f"{lv:g} G {100 * e:+.0f} %" for lv, e in zip(levels, err)
               if abs(e) > TOLERANCE[f"{kind}_displacement"]]
        self.add(f"{kind}_displacement",
                 f"{title}: max DE displacement within 20 % at every level",
                 "worst " + f"{100 * np.max(np.abs(err)):.0f} %"
                 + (f" ({', '.join(bad)})" if bad else ""), table, not bad)
        return levels


def acceptance(results: StudyResults) -> list[dict]:
    """The acceptance, one dict per line: key, criterion, onboard, seed, verdict (PASS or
    MISS) and reason of a miss; only the lines whose runs the study has."""
    lines = _Lines(results)
    for step in (_static_lines, _drop_lines, _harmonic_lines, _shock_lines, _amb_off_lines,
                 _current_and_whirl_lines):
        step(results, lines)
    return lines.rows


def _static_lines(results: StudyResults, lines: _Lines) -> None:
    """Table 4.1 (worst relative frequency error) and Table 4.3 (k_i N/A, k_x N/m)."""
    s = results.static
    if not s:
        return
    worst = max(abs(_rel(v, r)) for mode, seeds in SEED["table_4_1"].items()
                for v, r in zip(s["table_4_1"][mode], seeds))
    lines.add("table_4_1", "Table 4.1 within 3 %", f"worst {100 * worst:.2f} %", "Table 4.1",
              worst <= TOLERANCE["table_4_1"])
    ei = abs(_rel(s["current_stiffness"], SEED["current_stiffness"]))
    ex = abs(_rel(s["negative_stiffness"], SEED["negative_stiffness"]))
    lines.add("table_4_3", "Table 4.3 within 0.5 %",
              f"k_i {s['current_stiffness']:.2f} N/A ({100 * ei:.2f} %), k_x "
              f"{s['negative_stiffness']:.4g} N/m ({100 * ex:.2f} %)", "-104.8 N/A, 2.18e5 N/m",
              max(ei, ex) <= TOLERANCE["table_4_3"])


def _drop_lines(results: StudyResults, lines: _Lines) -> None:
    """Drop at rest: peak DE load (N; a miss names the series-dashpot run's figure) and the
    resting load of each TDB (N)."""
    m = results.metrics
    if "drop_at_rest" not in m:
        return
    d = m["drop_at_rest"]
    e = _rel(d["peak_load_DE"], SEED["drop_peak_DE"])
    lines.add("drop_peak", "drop at rest: peak DE load within 30 % of 370 N",
              f"{d['peak_load_DE']:.1f} N ({100 * e:+.0f} %)", "370 N",
              abs(e) <= TOLERANCE["drop_peak"])
    if lines.rows[-1]["verdict"] == "MISS" and "dashpots_drop_at_rest" in m:
        v = m["dashpots_drop_at_rest"]
        c = equivalent_dampings(results.rig_dir / "model.toml")
        lines.rows[-1]["reason"] += (
            f"; with the seed's series-dashpot reading of c_eq ({c['dashpots']['DE']:.0f} "
            f"instead of {c['impedance']['DE']:.0f} N s/m at DE) the same file gives "
            f"{v['peak_load_DE']:.1f} N "
            f"({100 * _rel(v['peak_load_DE'], SEED['drop_peak_DE']):+.0f} %; diagnosis "
            "below); the acceptance is on the file's first-order impedance")
    for tdb in ("DE", "NDE"):
        e = _rel(d[f"resting_load_{tdb}"], SEED["resting_load"])
        lines.add("resting", f"drop at rest: resting load {tdb} within 10 % of 30 N",
                  f"{d[f'resting_load_{tdb}']:.1f} N ({100 * e:+.0f} %)", "30 N",
                  abs(e) <= TOLERANCE["resting"])


def _harmonic_lines(results: StudyResults, lines: _Lines) -> None:
    """Harmonic 20 Hz standstill: the level (G) at which contact starts, the displacements."""
    if not results.group("harmonic_0rpm"):
        return
    levels, de = series(results, "harmonic_0rpm", "peak_load_DE")
    _, nde = series(results, "harmonic_0rpm", "peak_load_NDE")
    touching = levels[(de > CONTACT_THRESHOLD) | (nde > CONTACT_THRESHOLD)]
    first = float(touching.min()) if touching.size else float("nan")
    lines.add("contact_start", "harmonic standstill: contact starts between 0.5 and 0.7 G",
              f"{first:g} G" if touching.size else "no contact", "0.5 - 0.7 G",
              bool(touching.size) and 0.5 - 1e-9 <= first <= 0.7 + 1e-9)
    lines.add_displacement("harmonic", "harmonic_0rpm", "harmonic standstill", "Table 4.8 Num")


def _shock_lines(results: StudyResults, lines: _Lines) -> None:
    """Shocks at 9 500 rpm: the displacements and the DE load (N) at the top level, 3.1 G."""
    if not results.group("shock_9500rpm"):
        return
    levels = lines.add_displacement("shock", "shock_9500rpm", "shock 9 500 rpm",
                                    "Table 4.10 Num")
    _, loads = series(results, "shock_9500rpm", "peak_load_DE")
    top = int(np.argmax(levels))
    e = _rel(loads[top], SEED["shock_load_DE"][-1]) if abs(levels[top] - 3.1) < 1e-9 else math.nan
    lines.add("shock_load", "shock 9 500 rpm: max DE load at 3.1 G within 30 % of 582 N",
              f"{loads[top]:.1f} N at {levels[top]:g} G ({100 * e:+.0f} %)", "582 N",
              abs(e) <= TOLERANCE["shock_load"])


def _amb_off_lines(results: StudyResults, lines: _Lines) -> None:
    """AMBs off under 1.1 G: the median of the ensemble's peak loads (N); a miss says
    whether every member misses the band too."""
    peaks = amb_off_peaks(results)
    if not peaks:
        return
    median = float(np.median(peaks))
    e = _rel(median, SEED["amb_off_peak"])
    spread = (f" of {len(peaks)} runs (min {min(peaks):.0f}, max {max(peaks):.0f} N)"
              if len(peaks) > 1 else "")
    lines.add("amb_off", "AMBs off under 1.1 G: peak load within 40 % of 1 500 N (chaotic: "
              "median of the ensemble's peaks)",
              f"median {median:.0f} N{spread} ({100 * e:+.0f} %)", "about 1 500 N",
              abs(e) <= TOLERANCE["amb_off"])
    low, high = (SEED["amb_off_peak"] * (1 + f * TOLERANCE["amb_off"]) for f in (-1, 1))
    if lines.rows[-1]["verdict"] == "MISS" and len(peaks) > 1 and \
            all(not low <= peak <= high for peak in peaks):
        lines.rows[-1]["reason"] += (f"; every run of the ensemble misses too (peaks "
                                     f"{min(peaks):.0f} - {max(peaks):.0f} N, band "
                                     f"{low:.0f} - {high:.0f} N)")


def _current_and_whirl_lines(results: StudyResults, lines: _Lines) -> None:
    """Coil currents (A) of the harmonic tests inside (0, 3) A; no dry whip at speed (share
    of the last 10 % of a run in contact below 95 %)."""
    m = results.metrics
    harmonic = [r.name for r in results.runs if r.group in ("harmonic_0rpm", "harmonic_speed")]
    if harmonic:
        lo = min(m[n]["coil_current_min"] for n in harmonic)
        hi = max(m[n]["coil_current_max"] for n in harmonic)
        lines.add("currents", "currents inside [0, 3] A where the seed saw no saturation "
                  "(harmonic tests)", f"{lo:.2f} - {hi:.2f} A", "no saturation",
                  lo > 1e-3 and hi < 3 - 1e-3)
    spinning = [r.name for r in results.runs if r.group in ("shock_9500rpm", "harmonic_speed")]
    if spinning:
        worst = max(max(m[n]["late_contact_DE"], m[n]["late_contact_NDE"]) for n in spinning)
        lines.add("dry_whip", "no established dry whip (runs at speed: contact over the last "
                  "10 % of the run below 95 % of the time)",
                  f"largest late contact share {100 * worst:.0f} %", "no dry whip", worst < 0.95)


def amb_off_peaks(results: StudyResults) -> list:
    """Peak load max(DE, NDE) (N) of each finished member of the AMBs-off ensemble (group
    ``amb_off``), in the plan's order."""
    m = results.metrics
    return [max(m[r.name]["peak_load_DE"], m[r.name]["peak_load_NDE"])
            for r in results.runs if r.group == "amb_off" and r.name in m]


def equivalent_dampings(model_file) -> dict:
    """c_eq (N s/m) of eq. 3.5 of each contact-law TDB of the file in both readings:
    {"impedance": {NAME: c}, "dashpots": {NAME: c}} (codegen.tdb.normal_laws)."""
    from onboard.codegen.model import load_model
    from onboard.codegen.tdb.config import parse_tdb
    from onboard.codegen.tdb.normal_laws import SERIES_DAMPING, equivalent_damping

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
