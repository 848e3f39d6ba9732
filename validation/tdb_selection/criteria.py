"""The acceptance lines of the TDB model-selection study (issue 13) and the seed's conclusions
of 3.3.2 - 3.3.4, each checked on onboard's runs.

Orderings: Tables 3.3 and 3.4 compare four models per side. An ordering is judged pairwise:
for each of the six pairs of models, the relation (lower, close, higher) in the seed's table
and in onboard's figures, "close" when the two differ by at most :data:`TIE` of the larger
(the seed prints two digits: 0.48 against 0.49 is 2 %, and calls models 1 and 2 "close").
An ordering line passes when all six relations agree; the report lists the pairs that do not.
"""

from __future__ import annotations

from itertools import combinations

from .seed import TABLE_3_3, TABLE_3_4, TABLE_3_5, TOLERANCE
from .study_file import VARIANTS

#: relative difference under which two figures count as equal in an ordering
TIE = 0.05
#: models 1 and 2 "close" (seed 3.3.2): loads within 15 %, rebounds within 0.1 clearance
CLOSE_LOAD = 0.15
CLOSE_REBOUND = 0.10
#: seed 3.3.4: "TDBs reach full speed in about 0.11 - 0.13 s"
FULL_SPEED_BAND = (0.11, 0.13)
SIDES = ("DE", "NDE")


def relation(a: float, b: float, tie: float = TIE) -> str:
    """'<', '~' or '>' of a against b (module docstring)."""
    if abs(a - b) <= tie * max(abs(a), abs(b)):
        return "~"
    return "<" if a < b else ">"


def ordering_misses(seed: dict, onboard: dict) -> list[str]:
    """The pairs of models whose relation differs, as 'model_i ? model_j: seed R, onboard R'."""
    misses = []
    for a, b in combinations(VARIANTS, 2):
        rs, ro = relation(seed[a], seed[b]), relation(onboard[a], onboard[b])
        if rs != ro:
            misses.append(f"{a} {rs} {b} in the seed, {ro} in onboard")
    return misses


def table_values(results, side: str, key: str, scenario: str = "drop_at_rest") -> dict:
    """{variant: figure} of one side (key: 'normalised_load' or a metrics key)."""
    out = {}
    for v in VARIANTS:
        m = results.metric(scenario, v)[side]
        out[v] = (m["peak_load"] / results.study.normalising_load if key == "normalised_load"
                  else m[key])
    return out


def _rel(value, reference):
    return (value - reference) / reference


def acceptance(results) -> list[dict]:
    """Rows {criterion, onboard, seed, verdict, note} (PASS / MISS)."""
    rows = []
    m1 = results.metric("drop_at_rest", "model_1")["DE"]
    seed = TABLE_3_4["DE"]["model_1"]
    tol = TOLERANCE["rebound_DE_model_1"]
    rel = _rel(m1["rebound"], seed)
    rows.append({"criterion": "Table 3.4, first rebound / clearance, model 1, DE, within 30 %",
                 "onboard": f"{m1['rebound']:.2f} ({rel:+.0%})", "seed": f"{seed:.2f}",
                 "verdict": "PASS" if abs(rel) <= tol else "MISS",
                 "note": "other readings: above the final rest "
                         f"{m1['rebound_above_rest']:.2f} ({_rel(m1['rebound_above_rest'], seed):+.0%}), "
                         f"from the impact's bottom {m1['rebound_from_bottom']:.2f} "
                         f"({_rel(m1['rebound_from_bottom'], seed):+.0%}); measured 0.80"})
    for table, key, title in ((TABLE_3_3, "normalised_load", "Table 3.3 (drop loads)"),
                              (TABLE_3_4, "rebound", "Table 3.4 (first rebound)")):
        for side in SIDES:
            ours = table_values(results, side, key)
            seed_row = {v: table[side][v] for v in VARIANTS}
            misses = ordering_misses(seed_row, ours)
            rows.append({"criterion": f"{title} ordering of the four models, {side}",
                         "onboard": " / ".join(f"{ours[v]:.2f}" for v in VARIANTS),
                         "seed": " / ".join(f"{seed_row[v]:.2f}" for v in VARIANTS),
                         "verdict": "MISS" if misses else "PASS",
                         "note": "; ".join(misses) or "all six pairs agree"})
    spin = {s: results.metric("drop_6500rpm", "model_1")[s]["spin_up_time"] for s in SIDES}
    order = relation(spin["DE"], spin["NDE"], tie=0.0) if None not in spin.values() else "?"
    seed_order = relation(TABLE_3_5["DE"]["measured"], TABLE_3_5["NDE"]["measured"], tie=0.0)
    rows.append({"criterion": "Table 3.5 ordering: the DE TDB reaches full speed first",
                 "onboard": _seconds(spin["DE"]) + " / " + _seconds(spin["NDE"]),
                 "seed": f"{TABLE_3_5['DE']['measured']} / {TABLE_3_5['NDE']['measured']} s",
                 "verdict": "PASS" if order == seed_order else "MISS", "note": "DE / NDE"})
    for side in SIDES:
        t, ref = spin[side], TABLE_3_5[side]
        ok = t is not None and abs(_rel(t, ref["measured"])) <= TOLERANCE["spin_up"]
        rows.append({"criterion": f"Table 3.5 time to full speed, {side}, within 30 %",
                     "onboard": _seconds(t) + (f" ({_rel(t, ref['measured']):+.0%})" if t else ""),
                     "seed": f"{ref['measured']} s measured",
                     "verdict": "PASS" if ok else "MISS",
                     "note": (f"seed's model {ref['model']} s: "
                              + (f"{_rel(t, ref['model']):+.0%}" if t else "-"))})
    return rows


def _seconds(t):
    return "none" if t is None else f"{t:.3f} s"


def conclusions(results) -> list[dict]:
    """The seed's conclusions, each {claim, measure, verdict} (HOLDS / DOES NOT HOLD)."""
    at = {v: results.metric("drop_at_rest", v) for v in VARIANTS}
    out = []
    load_gap = {s: abs(_rel(at["model_2"][s]["peak_load"], at["model_1"][s]["peak_load"])) for s in SIDES}
    reb_gap = {s: abs(at["model_2"][s]["rebound"] - at["model_1"][s]["rebound"]) for s in SIDES}
    close = all(load_gap[s] <= CLOSE_LOAD and reb_gap[s] <= CLOSE_REBOUND for s in SIDES)
    out.append({"claim": "Models 1 and 2 close (the rotor / inner race and outer race / housing "
                         "stiffnesses are much greater than the ribbon's), 3.3.2",
                "measure": "; ".join(f"{s}: loads {load_gap[s]:.0%} apart, rebounds "
                                     f"{reb_gap[s]:.2f} c apart" for s in SIDES)
                + f" (close: <= {CLOSE_LOAD:.0%}, <= {CLOSE_REBOUND} c)", "holds": close})
    flat = {s: at["model_3"][s]["rebound"] < at["model_1"][s]["rebound"] for s in SIDES}
    measure = "; ".join(f"{s}: {at['model_3'][s]['rebound']:.2f} against model 1 "
                        f"{at['model_1'][s]['rebound']:.2f}" for s in SIDES)
    double = results.metrics.get("drop_at_rest_model_3_slip_double")
    if double:                   # the diagnosis run with the assumed mu F_N doubled
        measure += (" (with the assumed mu F_N doubled: " + "; ".join(
            f"{s} {double[s]['rebound']:.2f}" for s in SIDES) + ", orderings section)")
    out.append({"claim": "Model 3 (generalised Dahl) flattens the rebounds, 3.3.2",
                "measure": measure, "holds": all(flat.values())})
    back = {s: at["model_3_modified"][s]["rebound"] > at["model_3"][s]["rebound"] for s in SIDES}
    out.append({"claim": "The reduced slipping threshold brings the rebounds back, 3.3.2",
                "measure": "; ".join(f"{s}: {at['model_3_modified'][s]['rebound']:.2f} against "
                                     f"model 3 {at['model_3'][s]['rebound']:.2f}" for s in SIDES),
                "holds": all(back.values())})
    higher = {v: at[v]["DE"]["peak_load"] > at[v]["NDE"]["peak_load"] for v in VARIANTS}
    out.append({"claim": "DE drop loads higher than NDE (measured 0.48 against 0.15), Table 3.3",
                "measure": "; ".join(f"{v}: DE/NDE = {at[v]['DE']['peak_load'] / at[v]['NDE']['peak_load']:.2f}"
                                     for v in VARIANTS), "holds": all(higher.values())})
    spin = {s: results.metric("drop_6500rpm", "model_1")[s]["spin_up_time"] for s in SIDES}
    lo, hi = FULL_SPEED_BAND
    inside = all(t is not None and lo <= round(t, 2) <= hi for t in spin.values())
    out.append({"claim": "The TDBs reach full speed in about 0.11 - 0.13 s (model 1), 3.3.3 - 3.4",
                "measure": "; ".join(f"{s}: {_seconds(spin[s])}" for s in SIDES), "holds": inside})
    return out
