"""The tuned model file: read back by load_model it has the tuned values, per-TDB clearances
and the split controllers as real tables, and it keeps the source file's comments."""

from pathlib import Path

import pytest

from onboard.codegen.model.load import load_model
from onboard.design.optimise.model_writer import write_tuned_model

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "examples/academic_rig/model.toml"
#: comments of the source file: the header, a trailing value comment, a table comment,
#: the controller block's markers and the TDB block's introduction
COMMENTS = ("# The academic rotor-AMB rig of the seed, chapter 4",
            "# journal radius", "# Table 4.5", "# identical on the four lines (seed 4.1.2)",
            "# lead: the stiffness rises from the 20 Hz dip", "# CONTROLLER_BEGIN",
            "# CONTROLLER_END", "# Touchdown bearings (seed 4.1.3, Tables 4.4 - 4.6)")

CHANGES = {"controllers.augmented_pid_DE.proportional_gain": 2210.0,
           "controllers.augmented_pid_NDE.filters.0.zero_frequency": 23.5,
           "controllers.augmented_pid_NDE.derivative_gain": 1.71,
           "tdb.DE.clearance": 1.3e-4, "tdb.NDE.clearance": 1.1e-4}
UNITS = {"controllers.augmented_pid_DE.proportional_gain": "A/m",
         "controllers.augmented_pid_NDE.filters.0.zero_frequency": "Hz",
         "controllers.augmented_pid_NDE.derivative_gain": "A*s/m",
         "tdb.DE.clearance": "m", "tdb.NDE.clearance": "m"}


@pytest.mark.parametrize("split", [{"augmented_pid": ["DE", "NDE"]}, None])
def test_split_design_read_back_with_comments(tmp_path, split):
    """Given or read from the names (split None), the copies are tables of their own: each
    AMB's lines use its copy, the tuned fields have their values, every other field of a
    copy is the original's; the TDB clearances are per TDB; the comments are all there."""
    path = write_tuned_model(MODEL, CHANGES, UNITS, tmp_path / "tuned.toml", note="test",
                             split_controllers=split)
    tuned, original = load_model(path), load_model(MODEL)
    assert sorted(tuned.controllers) == ["augmented_pid_DE", "augmented_pid_NDE"]
    for amb in tuned.ambs:
        assert {line.controller for line in amb.action_lines} == {f"augmented_pid_{amb.name}"}
    expected = {}
    for name, value in original.parameters().items():
        if name.startswith("controllers.augmented_pid."):
            for copy in ("augmented_pid_DE", "augmented_pid_NDE"):
                expected[name.replace("augmented_pid", copy, 1)] = value
        else:
            expected[name] = value
    expected.update({k: v for k, v in CHANGES.items() if not k.startswith("tdb.")})
    assert tuned.parameters() == pytest.approx(expected, rel=1e-12)
    assert tuned.tdb_tables["DE"]["clearance"] == "0.00013 m"
    assert tuned.tdb_tables["NDE"]["clearance"] == "0.00011 m"
    text = path.read_text()
    for comment in COMMENTS:
        assert comment in text, comment
    assert text.count("# CONTROLLER_END") == 1
    assert 'rotor_radius = "17.4 mm"             # journal radius' in text


def test_unsplit_change_keeps_layout(tmp_path):
    """One changed value: every other line of the source is in the tuned file, in order
    (the header comments come first)."""
    path = write_tuned_model(MODEL, {"controllers.augmented_pid.proportional_gain": 2000.0},
                             {"controllers.augmented_pid.proportional_gain": "A/m"},
                             tmp_path / "tuned.toml")
    source = MODEL.read_text().splitlines()
    tuned = path.read_text().splitlines()
    body = tuned[tuned.index(source[0]):]
    changed = [k for k, (a, b) in enumerate(zip(source, body)) if a != b]
    assert len(body) == len(source)
    assert [body[k] for k in changed] == ['proportional_gain = "2000 A/m"']
    assert load_model(path).controllers["augmented_pid"].proportional_gain == 2000.0


def test_partial_split_keeps_the_original_for_the_other_amb(tmp_path):
    """A copy for the DE only: the NDE lines keep the original controller."""
    path = write_tuned_model(MODEL, {"controllers.augmented_pid_DE.integral_gain": 5e5},
                             {"controllers.augmented_pid_DE.integral_gain": "A/(m*s)"},
                             tmp_path / "tuned.toml")
    tuned = load_model(path)
    lines = {line.name: line.controller for amb in tuned.ambs for line in amb.action_lines}
    assert lines == {"DE_45": "augmented_pid_DE", "DE_135": "augmented_pid_DE",
                     "NDE_45": "augmented_pid", "NDE_135": "augmented_pid"}
    assert tuned.controllers["augmented_pid_DE"].integral_gain == pytest.approx(5e5)
    assert tuned.controllers["augmented_pid"].integral_gain == pytest.approx(4.24e5)
