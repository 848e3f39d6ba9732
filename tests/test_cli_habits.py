"""CLI habits: where ``onboard report`` writes, its links, and the progress flags and lines.

Oracles: the file system (the report lands in out/<rig>, docs/validation is untouched, every
relative link of the report resolves to an existing file) and the phase names each command
promises in its docstring; the numbers of the runs are not at stake here (other tests).
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from onboard import validation
from onboard.cli import build_parser, main

ROOT = Path(__file__).resolve().parents[1]
RIG = ROOT / "examples" / "academic_rig"

# the drop at rest cut at 1.02 s, just past AMBs off at 1 s: a run of about a second
SHORT_DROP = validation.Run("drop_at_rest", "drop", "drop_at_rest.toml", duration=1.02,
                            output_step=1e-4, start_time=0.9, keep=True)


def _short_study(monkeypatch):
    """``onboard report`` runs SHORT_DROP only, without the static figures."""
    real = validation.run_study

    def short(rig, *, full=False, progress=None):
        return real(rig, full=full, runs=[SHORT_DROP], progress=progress, static=False)
    monkeypatch.setattr(validation, "run_study", short)


def _links(markdown: Path) -> list[str]:
    """The relative link targets (text links and images) of a Markdown file."""
    return [t for t in re.findall(r"\]\(([^)\s]+)\)", markdown.read_text())
            if "://" not in t]


def test_report_writes_to_out_rig_with_working_links_and_one_line_per_run(
        tmp_path, monkeypatch, capsys):
    _short_study(monkeypatch)
    committed = ROOT / "docs" / "validation" / "academic_rig.md"
    before = committed.stat().st_mtime_ns
    monkeypatch.chdir(tmp_path)
    assert main(["report", str(RIG)]) == 0
    report = tmp_path / "out" / "academic_rig" / "academic_rig.md"
    assert report.is_file()
    assert committed.stat().st_mtime_ns == before
    links = _links(report)
    assert any(t.endswith("drop_investigation.md") for t in links), links
    for target in links:
        assert (report.parent / target).is_file(), target
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith("onboard report: run 1/1 drop_at_rest: completed, ")
    assert err[1].startswith("onboard report: writing the report and its figures in out")


def test_report_in_docs_validation_links_by_name():
    assert validation.writer._docs_link(ROOT / "docs" / "validation", "drop_investigation.md") \
        == "[drop_investigation.md](drop_investigation.md)"


def test_report_no_progress_is_silent_on_stderr(tmp_path, monkeypatch, capsys):
    _short_study(monkeypatch)
    assert main(["report", str(RIG), "--out", str(tmp_path / "r"), "--no-progress"]) == 0
    assert capsys.readouterr().err == ""
    assert (tmp_path / "r" / "academic_rig.md").is_file()


SCENARIO = """model = "{model}"
duration = "20 ms"
output_step = "0.1 ms"
[speed]
profile = "constant"
speed = "3000 rpm"
"""


def test_simulate_names_each_phase_on_stderr_off_a_terminal(tmp_path, capsys):
    scenario = tmp_path / "habits.toml"
    scenario.write_text(SCENARIO.format(model=ROOT / "examples/models/benchmark_amb_rotor.toml"))
    out = tmp_path / "habits.nc"
    assert main(["simulate", str(scenario), "--out", str(out)]) == 0
    captured = capsys.readouterr()
    phases = [line.split(": ", 1)[1] for line in captured.err.splitlines()]
    assert phases[0].startswith("loading ") and phases[0].endswith("building its model")
    assert phases[1] == "checking the stability of the levitated closed loop"
    assert phases[2] == "compiling the right-hand side"
    assert phases[3] == "compiled library taken from the cache" or \
        phases[3].startswith("compiled in ")
    assert phases[4] == "integrating 0.02 s (simulated)"
    assert phases[5].startswith("integrated 0.02 s (simulated) in ")
    assert phases[6] == f"writing {out}" and len(phases) == 7
    assert out.is_file() and "completed" in captured.out
    assert main(["simulate", str(scenario), "--out", str(out), "--no-progress"]) == 0
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("command", ["report", "simulate", "stability-map", "tune"])
def test_long_commands_take_progress_and_no_progress(command):
    parser = build_parser()
    for flag, value in (("--progress", True), ("--no-progress", False), (None, None)):
        args = parser.parse_args([command, "x"] + ([flag] if flag else []))
        assert args.progress is value
