"""The report's diagnosis sections (not in the acceptance): the three readings of the first
rebound's height, the one-factor sensitivity of model 1 to the assumed TDB values, and the
one-factor runs of models 2 and 3 behind the ordering misses, each figure computed from the
study's runs (validation.tdb_selection.runs: SENSITIVITY, VARIANT_DIAGNOSIS)."""

from __future__ import annotations

from .criteria import SIDES
from .seed import TABLE_3_4, TOLERANCE
from .study_file import VARIANTS

#: the three readings of the first rebound (metrics module docstring), the acceptance's first
READINGS = (("rebound", "above the first contact (acceptance)"),
            ("rebound_above_rest", "above the final resting level"),
            ("rebound_from_bottom", "from the bottom of the impact"),
            ("rebound_at_sensor", "above the first contact, at the sensor plane"))


def _f(value, digits=2):
    return "-" if value is None else f"{value:.{digits}f}"


def readings(results) -> list[str]:
    """Table 3.4 under the three readings, every variant at rest, against the seed."""
    out = ["## Diagnosis: the reading of the first-rebound height", "",
           "The seed does not say from which level Table 3.4's \"height of the first vertical "
           "rebound\" is measured. The acceptance measures it above the level of the first "
           "contact, the TDB surface (z = -c without misalignment): the seed's z / c figures "
           "show \"the predicted rebounds and the depth of penetration\" (3.3.2, Figure 3.15) as "
           "two quantities, the penetration below that level and the rebound above it, and the "
           "seed's clearances are \"the measured positions where the rotor enters in contact "
           "with the TDBs\" (4.1.3), so -1 on its normalised plots is the contact level. A probe "
           "signal gives two other levels: the rotor's final rest on the TDB under its weight, "
           "and the bottom of the first impact (a peak-to-peak reading, which counts the "
           "penetration in the rebound). The seed's displacements are measured at the sensors, "
           "not at the TDBs (\"Inductive sensors measured the rotor displacements at AMB DE and "
           "NDE\", 3.3.1): the last row is the acceptance's reading on z at the sensor plane. "
           "All, / clearance, drop at rest:", "",
           "| side | reading | measured | " + " | ".join(
               f"{v} seed / onboard" for v in VARIANTS) + " |", "|---" * (3 + len(VARIANTS)) + "|"]
    for side in SIDES:
        for key, label in READINGS:
            cells = [f"{TABLE_3_4[side][v]:.2f} / "
                     f"{_f(results.metric('drop_at_rest', v)[side][key])}" for v in VARIANTS]
            out.append(f"| {side} | {label} | {TABLE_3_4[side]['measured']:.2f} | "
                       + " | ".join(cells) + " |")
    return out + [""] + _readings_summary(results)


def _readings_summary(results) -> list[str]:
    """Model 1 against the seed's model 1 in each reading, and which fall within 30 %."""
    m1 = results.metric("drop_at_rest", "model_1")
    dev = {key: [_rel_seed(results, s, key) for s in SIDES] for key, _ in READINGS
           if None not in (m1[s][key] for s in SIDES)}
    tol = TOLERANCE["rebound_DE_model_1"]
    both = [label for key, label in READINGS if key in dev and all(abs(d) <= tol for d in dev[key])]
    return ["Model 1 against the seed's model 1 (DE / NDE): " + "; ".join(
        f"{label} " + " / ".join(f"{d:+.0%}" for d in dev[key])
        for key, label in READINGS if key in dev)
        + ". Within 30 % at both sides: " + (", ".join(both) if both else "no reading")
        + ". The acceptance's reading is the one the seed's text supports (above), not the one "
        "that matches; it stays at the TDB plane, where the clearance is defined, the sensor "
        "positions being assumed (model.toml).", "",
        "A negative height (here or below): the ribbon's force fell to zero (the rotor left it, "
        "the ribbon's damping pulling) before the rotor came back up to the contact level.", ""]


def _rel_seed(results, side, key):
    seed = TABLE_3_4[side]["model_1"]
    return (results.metric("drop_at_rest", "model_1")[side][key] - seed) / seed


def _row(results, run, label, reading):
    m = results.metrics[run]
    load = results.study.normalising_load
    return (f"| {label} | {reading} | " + " | ".join(
        f"{_f(m[s]['rebound'])} / {_f(m[s]['rebound_above_rest'])} / "
        f"{_f(m[s]['rebound_from_bottom'])}" for s in SIDES) + " | "
        + " | ".join(f"{m[s]['peak_load'] / load:.2f}" for s in SIDES) + " |")


_HEAD = ("| factor | value | DE rebound / c | NDE rebound / c | DE load | NDE load |",
         "|---|---|---|---|---|---|")


def sensitivity(results) -> list[str]:
    """Model 1 at rest, one assumed TDB value changed at a time (runs.SENSITIVITY)."""
    from .runs import SENSITIVITY

    rows = [(f"drop_at_rest_model_1_{tag}", factor, reading)
            for tag, factor, reading, _ in SENSITIVITY]
    rows = [r for r in rows if r[0] in results.metrics]
    if not rows or "drop_at_rest_model_1" not in results.metrics:
        return []
    out = ["## Diagnosis: one-factor sensitivity of model 1 (drop at rest)", "",
           "Each row changes one assumed value of `model.toml` on both TDBs to another reading "
           "the seed leaves open (the file's header says why its own was kept). Rebounds in the "
           "three readings above (above the contact / above the rest / from the bottom); loads "
           f"/ {results.study.normalising_load / 1e3:g} kN. Seed model 1: DE 0.62, NDE 0.72; "
           "measured DE 0.80, NDE 0.31.", "", *_HEAD,
           _row(results, "drop_at_rest_model_1", "as in the file", "c_rd = 2 x 0.16 sqrt(k_rd m)"
                ", crushing 100 um, k_rd 2e7 N/m, k_brg linearised, c_eq impedance")]
    out += [_row(results, run, factor, reading) for run, factor, reading in rows]
    return out + ["", _sensitivity_verdict(results, rows), ""]


def _sensitivity_verdict(results, rows) -> str:
    seed = TABLE_3_4["DE"]["model_1"]
    best = max(rows, key=lambda r: results.metrics[r[0]]["DE"]["rebound"])
    value = results.metrics[best[0]]["DE"]["rebound"]
    inside = abs(value - seed) <= TOLERANCE["rebound_DE_model_1"] * seed
    return (f"Highest DE rebound above the contact among these rows: {value:.2f} ({best[1]}: "
            f"{best[2]}), {(value - seed) / seed:+.0%} from the seed's {seed:.2f}: "
            + ("inside" if inside else "outside") + " the 30 % of the acceptance.")


def variant_runs(results) -> list[str]:
    """The one-factor runs of models 2 and 3 (runs.VARIANT_DIAGNOSIS) and the measured
    sentences on the ordering misses they explain."""
    from .runs import VARIANT_DIAGNOSIS

    rows = [(v, f"drop_at_rest_{v}_{tag}", label) for v, tag, label, _ in VARIANT_DIAGNOSIS]
    rows = [r for r in rows if r[1] in results.metrics]
    if not rows:
        return []
    out = ["## Diagnosis: the orderings (one-factor runs of models 2 and 3, drop at rest)", "",
           *_HEAD]
    for variant in dict.fromkeys(v for v, _, _ in rows):
        out.append(_row(results, f"drop_at_rest_{variant}", variant, "as in study.toml"))
        out += [_row(results, run, variant, label) for v, run, label in rows if v == variant]
    return out + [""] + [f"- {s}" for s in ordering_sentences(results)] + [""]


def ordering_sentences(results) -> list[str]:
    """One measured sentence per family of ordering misses (the figures from the runs)."""
    m = results.metrics
    at = {v: m[f"drop_at_rest_{v}"] for v in VARIANTS}
    out = []

    def load(run, side):
        return m[run][side]["peak_load"]

    if "drop_at_rest_model_2_stiff_contacts" in m:
        gap = {s: load("drop_at_rest_model_2", s) / load("drop_at_rest_model_1", s) - 1
               for s in SIDES}
        stiff = {s: load("drop_at_rest_model_2_stiff_contacts", s)
                 / load("drop_at_rest_model_1", s) - 1 for s in SIDES}
        out.append(
            "Models 1 and 2 (Table 3.3, DE; Tables 3.3 / 3.4, model 2 against the others): "
            f"model 2's peak loads are {gap['DE']:+.0%} (DE) and {gap['NDE']:+.0%} (NDE) from "
            "model 1's; with its Hunt-Crossley constants x 100 they are "
            f"{stiff['DE']:+.0%} and {stiff['NDE']:+.0%}: the gap is the compliance of the "
            "rotor / race and race / housing contacts in series with k_brg. They are much "
            "stiffer than the ribbon, as the seed says, but at the DE peak load F their tangent "
            f"stiffnesses 1.5 K^(2/3) F^(1/3) are {_tangent(results, 'contact_stiffness'):.1e} "
            f"and {_tangent(results, 'housing_stiffness'):.1e} N/m against k_brg = "
            f"{results.tdbs['drop_at_rest_model_2']['DE']['bearing_stiffness']:.1e} N/m. "
            "The rebounds of models 1 and 2 differ by "
            + ", ".join(f"{abs(at['model_2'][s]['rebound'] - at['model_1'][s]['rebound']):.2f} c "
                        f"({s})" for s in SIDES)
            + " in onboard, by 0.10 c and 0.30 c in the seed; the stiff contacts move model 2's "
            "rebounds to " + " / ".join(
                f"{m['drop_at_rest_model_2_stiff_contacts'][s]['rebound']:.2f}" for s in SIDES)
            + ", so the contacts' stiffness does not explain the seed's higher model 2 rebounds "
            "(its restitution and race masses are not given; study.toml assumes 0.8 and "
            "0.82 / 1.19 kg).")
    runs = {tag: f"drop_at_rest_model_3_{tag}" for tag in ("slip_half", "slip_double", "beta_half")}
    if all(r in m for r in runs.values()):
        norm = results.study.normalising_load

        def reb(run):
            return " / ".join(f"{m[run][s]['rebound']:.2f}" for s in SIDES)

        out.append(
            "Model 3 against models 1 and 2 (Table 3.3 NDE, Table 3.4 both sides): model 3's "
            f"rebounds (DE / NDE) are {reb('drop_at_rest_model_3')} with the assumed mu F_N = "
            f"1 500 N, {reb(runs['slip_half'])} with 750 N and {reb(runs['slip_double'])} with "
            f"3 000 N (model 1: {reb('drop_at_rest_model_1')}), and its NDE load "
            f"{load('drop_at_rest_model_3', 'NDE') / norm:.2f}, "
            f"{load(runs['slip_half'], 'NDE') / norm:.2f} and "
            f"{load(runs['slip_double'], 'NDE') / norm:.2f} (seed 0.31): whether model 3 "
            "flattens the rebounds and lowers the NDE load, as in the seed, turns on the "
            "slipping threshold of the seed's Figure 3.8 fit, which it does not print.")
        dev = max(abs(load(r, "DE") / load("drop_at_rest_model_3", "DE") - 1) for r in runs.values())
        out.append(
            "Models 2 and 3 at DE (Table 3.3): model 3's DE load moves by at most "
            f"{dev:.0%} under mu F_N / 2, x 2 and beta / 2, so the Dahl parameters do not set it; "
            "it stays at model 1's "
            f"({load('drop_at_rest_model_3', 'DE') / load('drop_at_rest_model_1', 'DE') - 1:+.0%}) "
            "while model 2 sits below through its contacts (first point).")
        top = all(at["model_3_modified"][s]["rebound"] >= max(at[v][s]["rebound"] for v in VARIANTS)
                  for s in SIDES)
        out.append(
            "Model 3 modified (Tables 3.3 / 3.4, NDE): its thresholds are model 3's / 30 (DE) "
            "and / 4 (NDE); in onboard a lower threshold raises the rebounds (mu F_N / 2: "
            f"{reb(runs['slip_half'])}), so model 3 modified rebounds at "
            f"{reb('drop_at_rest_model_3_modified')}"
            + (", the highest of the four at both sides," if top else "")
            + " where the seed has it near model 1 at NDE (0.74 against 0.72).")
    return out


def _tangent(results, key):
    """N/m: the tangent stiffness dF/d delta = 1.5 K^(2/3) F^(1/3) of a Hertz contact
    F = K delta^1.5 (eq. 2.89's elastic part) at model 2's DE peak load."""
    run = "drop_at_rest_model_2"
    return (1.5 * results.tdbs[run]["DE"][key] ** (2 / 3)
            * results.metrics[run]["DE"]["peak_load"] ** (1 / 3))
