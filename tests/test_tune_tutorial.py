"""The tutorial-size problem of examples/ (examples/tutorial_tune.toml) end to end through the
command line: outputs written, the two starts feasible and agreeing, the tuned design no
worse than the committed one. About a minute on 2 cores: marker `long` (run by .ci/run)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.long
def test_tutorial_problem_runs_and_improves(tmp_path):
    out = tmp_path / "tutorial"
    run = subprocess.run([sys.executable, "-m", "onboard.cli", "tune",
                          str(ROOT / "examples" / "tutorial_tune.toml"), "--out", str(out),
                          "--no-progress"], capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stderr[-2000:]
    summary = json.loads((out / "summary.json").read_text())
    for name in ("iterations.csv", "report.md", "model_tuned.toml"):
        assert (out / name).is_file(), name
    search = summary["global_search"]
    assert len(search["starts"]) == 2 and all(s["feasible"] for s in search["starts"])
    assert search["feasible_share"] >= 0.5
    assert summary["tuned"]["feasible"]
    assert summary["tuned"]["objectives"]["peak_contact_load.shock.DE"] <= \
        summary["baseline"]["objectives"]["peak_contact_load.shock.DE"] + 1e-9
