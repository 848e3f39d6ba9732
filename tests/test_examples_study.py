"""The one-command redesign study (examples/pid_redesign.py) in its --quick form: every stage
runs and writes its outputs, and acceptance.md carries the figures of acceptance.json (the
committed design's ten-shock peaks are the baseline's of the search). A few minutes on 2
cores: marker `long` (run by .ci/run)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.long
def test_quick_study_runs_every_stage(tmp_path):
    out = tmp_path / "study"
    run = subprocess.run([sys.executable, str(ROOT / "examples" / "pid_redesign.py"), "--quick",
                          "--out", str(out)], capture_output=True, text=True, timeout=1500)
    assert run.returncode == 0, run.stderr[-3000:]
    results = json.loads((out / "acceptance.json").read_text())
    for stage in ("acceptance", "pareto", "clearance", "feedforward", "times"):
        assert stage in results, stage
    for path in ("tuning/iterations.csv", "tuning/model_tuned.toml", "pareto/pareto_front.csv",
                 "clearance/clearance_tradeoff.nc", "acceptance.md"):
        assert (out / path).is_file(), path
    committed = results["acceptance"]["committed"]["shocks"]
    assert len(committed["shocks"]) == 10
    text = (out / "acceptance.md").read_text()
    assert f"| peak DE load, ten shocks (N) | {committed['max']['DE']:.1f} |" in text
    assert "smoke run, not a result" in text
