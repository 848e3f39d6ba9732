"""Tuned model file round trip, penalised merit and the iteration log by hand."""

import math
from pathlib import Path

import pytest

from onboard.codegen.model.load import load_model
from onboard.design.optimise.evaluate import penalised
from onboard.design.optimise.model_writer import dumps, write_tuned_model

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "examples/academic_rig/model.toml"


def test_tuned_model_round_trip(tmp_path):
    """Only the changed fields differ after writing and re-reading the model (units kept)."""
    changes = {"controllers.augmented_pid.proportional_gain": 3100.0,
               "controllers.augmented_pid.filters.0.pole_frequency": 55.5,
               "tdb.DE.clearance": 2.0e-4}
    units = {"controllers.augmented_pid.proportional_gain": "A/m",
             "controllers.augmented_pid.filters.0.pole_frequency": "Hz", "tdb.DE.clearance": "m"}
    path = write_tuned_model(MODEL, changes, units, tmp_path / "tuned.toml", note="test")
    tuned, original = load_model(path), load_model(MODEL)
    expected = dict(original.parameters())
    expected.update({k: v for k, v in changes.items() if not k.startswith("tdb.")})
    assert tuned.parameters() == pytest.approx(expected, rel=1e-12)
    assert tuned.tdb_tables["DE"]["clearance"] == "0.0002 m"
    assert tuned.tdb_tables["NDE"] == original.tdb_tables["NDE"]


def test_toml_writer_quotes_and_arrays():
    import tomllib
    data = {"a": 1, "b": "x \"y\"", "c": [1.5, "2 A"], "t": {"k": True},
            "arr": [{"n": 1}, {"n": 2}]}
    assert tomllib.loads(dumps(data)) == data


def test_penalised_merit_by_hand():
    result = {"objective": 1.5, "constraints": {"a": -0.2, "b": 0.1, "c.shock": 0.5}}
    # e = 0.1 and 0.5: 1.5 + 10 (0.1 + 0.01 + 0.5 + 0.25)
    assert penalised(result, 10.0) == pytest.approx(1.5 + 10 * 0.86)
    # c.shock only reported: 1.5 + 10 (0.1 + 0.01)
    assert penalised(result, 10.0, lambda n: n != "c.shock") == pytest.approx(1.5 + 1.1)
    assert penalised({"objective": math.inf, "constraints": {}}, 10.0) == 1e12
