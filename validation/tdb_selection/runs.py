"""The runs of the TDB model-selection study: each TDB variant of the study file on each
drop scenario of the rig folder (seed 3.3.2 at rest, 3.3.3 at 6 500 rpm).

One build and compilation per (scenario, variant): the variant's TDB tables replace the
model's in memory (:meth:`Variant.tdb_tables`) and are validated by codegen.tdb.config when
the system is built, like the model file's own. Runs start like ``onboard simulate``, from
the scenario's initial state (levitated on the linearised AMBs).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from pathlib import Path

#: scenario files of the rig folder, in the report's order: (name, file, rotor speed label)
SCENARIOS = (("drop_at_rest", "drop_at_rest.toml"), ("drop_6500rpm", "drop_6500rpm.toml"))


@dataclass(frozen=True)
class Run:
    """One simulation: a scenario file of the rig folder with one TDB variant."""

    scenario: str          # name (SCENARIOS)
    file: str              # file name in <rig>/scenarios
    variant: str           # name in the study file
    duration: float | None = None   # s; None: the scenario's (a quick check may shorten it)
    tag: str = ""                   # a diagnosis run: its name's suffix
    tdb_fields: tuple = ()          # ((TDB, field, raw value), ...) set after the variant's

    @property
    def name(self) -> str:
        return f"{self.scenario}_{self.variant}" + (f"_{self.tag}" if self.tag else "")


#: diagnosis of the clearance split (the seed gives no clearance; the file reads "the rotor
#: drops from 50 % higher" at DE as DE 300 um, NDE 200 um): model 1 at rest with equal
#: clearances and with the split reversed. Not in the acceptance.
CLEARANCE_DIAGNOSIS = (("equal_clearances", (("DE", "clearance", "300 um"),
                                             ("NDE", "clearance", "300 um"))),
                       ("reversed_clearances", (("DE", "clearance", "200 um"),
                                                ("NDE", "clearance", "300 um"))))


@dataclass(frozen=True)
class Scaled:
    """A TDB field set to ``factor`` times the variant's own value of it (SI)."""

    factor: float


#: seed 3.1.3.2: c_rd "measured with logarithmic decrement technique, is set to 0.16". The
#: model file reads 0.16 as a damping ratio zeta (c = 2 zeta sqrt(k m)); read as a loss factor
#: eta = 2 zeta the same 0.16 gives half that c; read as a logarithmic decrement delta,
#: zeta = delta / sqrt(4 pi^2 + delta^2) (eq. of the free decay), a c LOG_DECREMENT_SHARE times
#: the file's
RIBBON_READING = 0.16
LOG_DECREMENT_SHARE = RIBBON_READING / math.sqrt(4 * math.pi ** 2 + RIBBON_READING ** 2) / RIBBON_READING


def _both(field, value):
    return (("DE", field, value), ("NDE", field, value))


#: one-factor sensitivity of model 1 at rest to the assumed TDB values (not in the
#: acceptance): (tag, factor, reading, fields set on both TDBs). Each is one assumption of
#: model.toml changed to another reading the seed leaves open (the file's header says why
#: the file's own reading was kept).
SENSITIVITY = (
    ("damping_loss_factor", "ribbon damping c_rd", "0.16 a loss factor: c_rd / 2",
     _both("ribbon_damping", Scaled(0.5))),
    ("damping_log_decrement", "ribbon damping c_rd", "0.16 a log decrement: "
     f"c_rd x {LOG_DECREMENT_SHARE:.3f}", _both("ribbon_damping", Scaled(LOG_DECREMENT_SHARE))),
    ("dashpots", "series damping c_eq (eq. 3.5)", "the two dashpots in series",
     _both("series_damping", "dashpots")),
    ("crushing_half", "ribbon crushing capacity", "50 um (file 100 um)",
     _both("ribbon_crushing", Scaled(0.5))),
    ("crushing_double", "ribbon crushing capacity", "200 um (file 100 um)",
     _both("ribbon_crushing", Scaled(2.0))),
    ("ribbon_soft", "ribbon stiffness k_rd", "1e7 N/m (file 2e7 N/m)",
     _both("ribbon_stiffness", Scaled(0.5))),
    ("ribbon_stiff", "ribbon stiffness k_rd", "4e7 N/m (file 2e7 N/m)",
     _both("ribbon_stiffness", Scaled(2.0))),
    ("hertz_bearing", "ball-bearing law", "Hertz K_b delta^1.5 in series (file: k_brg "
     "linearised at the weight share)", _both("bearing_model", "hertz")),
)

#: one-factor runs of the other variants at rest, for the orderings (not in the acceptance):
#: (variant, tag, label, fields set on both TDBs). Model 2: the Hunt-Crossley rotor / inner
#: race and outer race / housing constants x 100, to measure what the contacts' compliance in
#: series with k_brg takes off model 2's load (seed 3.3.2: models 1 and 2 "close" because these
#: stiffnesses are "much greater" than the ribbon's). Model 3: the assumed slipping threshold
#: mu F_N (study.toml, 1 500 N) halved and doubled, beta unchanged; beta halved (the stuck
#: stiffness 2 beta mu F_N from 5 to 2.5 k_rd).
VARIANT_DIAGNOSIS = (
    ("model_2", "stiff_contacts", "Hunt-Crossley K x 100 (rotor / race and race / housing)",
     _both("contact_stiffness", Scaled(100.0)) + _both("housing_stiffness", Scaled(100.0))),
    ("model_3", "slip_half", "mu F_N / 2 (750 N)", _both("dahl_slip_threshold", Scaled(0.5))),
    ("model_3", "slip_double", "mu F_N x 2 (3 000 N)", _both("dahl_slip_threshold", Scaled(2.0))),
    ("model_3", "beta_half", "beta / 2 (stuck stiffness 2.5 k_rd)",
     _both("dahl_beta", Scaled(0.5))),
)


def plan(variants, duration: float | None = None, diagnosis: bool = True) -> list[Run]:
    """Every variant on every scenario of :data:`SCENARIOS`, then (``diagnosis``) model 1 at
    rest under :data:`CLEARANCE_DIAGNOSIS` and :data:`SENSITIVITY`, then
    the runs of :data:`VARIANT_DIAGNOSIS`."""
    out = [Run(name, file, variant, duration) for name, file in SCENARIOS for variant in variants]
    rest = ("drop_at_rest", "drop_at_rest.toml")
    if diagnosis and "model_1" in variants:
        out += [Run(*rest, "model_1", duration, tag, fields)
                for tag, fields in CLEARANCE_DIAGNOSIS]
        out += [Run(*rest, "model_1", duration, tag, fields)
                for tag, _, _, fields in SENSITIVITY]
    if diagnosis:
        out += [Run(*rest, variant, duration, tag, fields)
                for variant, tag, _, fields in VARIANT_DIAGNOSIS if variant in variants]
    return out


def prepare_run(run: Run, rig_dir, study):
    """The :class:`simulate.prepared.Simulation` of a run (its variant's TDBs in memory)."""
    from onboard.simulate.prepared import prepare
    from onboard.simulate.scenario import load_scenario

    scenario = load_scenario(Path(rig_dir) / "scenarios" / run.file)
    from types import MappingProxyType

    variant = study.variants[run.variant]
    tables = {k: dict(v) for k, v in variant.tdb_tables(scenario.model.tdb_tables).items()}
    for tdb, key, value in run.tdb_fields:
        if isinstance(value, Scaled):
            from onboard.codegen.tdb.config import parse_tdb

            value = value.factor * parse_tdb(tdb, tables[tdb], scenario.model.file)[key]
        tables[tdb][key] = value
    model = dataclasses.replace(scenario.model, tdb_tables={
        k: MappingProxyType(v) for k, v in tables.items()})
    return prepare(dataclasses.replace(scenario, model=model))


def variant_tdbs(simulation) -> dict:
    """{name: TdbConfig} of the TDBs the simulation runs (validated tables)."""
    from onboard.codegen.tdb.config import parse_tdb

    model = simulation.scenario.model
    return {name: parse_tdb(name, table, model.file) for name, table in model.tdb_tables.items()}


def simulate_run(run: Run, simulation):
    """Integrate one run: (Dataset, wall time s, status)."""
    import numpy as np

    scenario = simulation.scenario
    duration = scenario.duration if run.duration is None else run.duration
    count = int(round(duration / scenario.output_step))
    t_out = np.linspace(0.0, count * scenario.output_step, count + 1)
    start = time.perf_counter()
    result = simulation.run({}, x0=simulation.initial_state({}), t=t_out,
                            attributes={"scenario_name": run.name})
    return result.dataset, time.perf_counter() - start, result.status
