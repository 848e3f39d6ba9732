"""Interrupted ``onboard tune``: SIGTERM / Ctrl-C keep the iteration log and write the best
design so far, marked partial (exit 130); ``--resume`` reuses the logged global-search
evaluations (exact decision vectors) and evaluates only the points not in the log, and the
resumed run ends with the same design and merit as an uninterrupted run (the search has a
fixed seed, so the same points recur; the memo returns the logged numbers, which round-trip
exactly through the CSV, so equality is exact, tolerance 0).

The tuning run is a real subprocess; the parent waits until the log has the baseline row and
the first generation, then signals it once."""

from __future__ import annotations

import csv
import math
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from tune_problems import two_variable_shock_problem

ROOT = Path(__file__).resolve().parents[1]

# two variables, population 3 x 2 = 6 points per generation, initial + 2 generations
PROBLEM = two_variable_shock_problem(generations=2)
PER_GENERATION = 6
GLOBAL_ROWS = 3 * PER_GENERATION


def _command(problem, out, *extra):
    return [sys.executable, "-m", "onboard.cli", "tune", str(problem), "--out", str(out),
            "--scheduler", "serial", "--no-gradient", "--no-figures", *extra]


def _rows(path: Path) -> list[dict]:
    with path.open(newline="") as handle:
        return [row for row in csv.DictReader(handle)]


def _line_count(path: Path) -> int:
    return path.read_text().count("\n") if path.exists() else 0


@pytest.mark.slow
@pytest.mark.parametrize("signal_number", [signal.SIGTERM, signal.SIGINT])
def test_signalled_tune_is_partial_and_resumes_without_recomputing(tmp_path, signal_number):
    problem = tmp_path / "problem.toml"
    problem.write_text(PROBLEM)
    out = tmp_path / "out"
    log = out / "iterations.csv"
    process = subprocess.Popen(_command(problem, out), stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    deadline = time.time() + 300
    # header + baseline + the initial population
    while _line_count(log) < 2 + PER_GENERATION:
        if process.poll() is not None:
            raise AssertionError(process.communicate()[1][-2000:])
        assert time.time() < deadline, "no log rows"
        time.sleep(0.05)
    process.send_signal(signal_number)
    stdout, stderr = process.communicate(timeout=300)
    assert process.returncode == 130, stderr[-2000:]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["partial"] is True and summary["interrupted"] is True
    assert (out / "report.md").read_text().splitlines()[2].startswith("**PARTIAL")
    first = [r for r in _rows(log) if r["solver"] == "global"]
    assert PER_GENERATION <= len(first) < GLOBAL_ROWS     # stopped mid-search
    assert summary["evaluations"] == len(first) + 1       # + baseline
    logged = {(r["x.controllers.augmented_pid.proportional_gain"], r["x.tdb_clearance_ratio"])
              for r in first}

    # resume from the out dir's log
    resumed = subprocess.run(_command(problem, out, "--resume"), capture_output=True,
                             text=True, cwd=tmp_path, timeout=600)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    summary_resumed = json.loads((out / "summary.json").read_text())
    assert summary_resumed["partial"] is False
    rows = [r for r in _rows(log) if r["solver"] == "global"]
    assert len(rows) == GLOBAL_ROWS
    recurring = sum((r["x.controllers.augmented_pid.proportional_gain"],
                     r["x.tdb_clearance_ratio"]) in logged for r in rows)
    # every logged point recurs (fixed seed) and is reused, the rest is computed
    assert summary_resumed["reused_evaluations"] == recurring == len(first)
    assert summary_resumed["computed_evaluations"] == 1 + GLOBAL_ROWS - len(first)

    # an uninterrupted run gives the same design, merit and log
    fresh_out = tmp_path / "fresh"
    fresh = subprocess.run(_command(problem, fresh_out), capture_output=True, text=True,
                           cwd=tmp_path, timeout=600)
    assert fresh.returncode == 0, fresh.stderr[-2000:]
    summary_fresh = json.loads((fresh_out / "summary.json").read_text())
    assert summary_fresh["reused_evaluations"] == 0
    assert summary_fresh["tuned"]["values"] == summary_resumed["tuned"]["values"]
    assert summary_fresh["tuned"]["merit"] == summary_resumed["tuned"]["merit"]
    fresh_rows = [r for r in _rows(fresh_out / "iterations.csv") if r["solver"] == "global"]
    keys = ("x.controllers.augmented_pid.proportional_gain", "x.tdb_clearance_ratio", "merit")
    assert [[r[k] for k in keys] for r in fresh_rows] == [[r[k] for k in keys] for r in rows]


def test_resume_of_missing_log_is_one_line_error(tmp_path):
    problem = tmp_path / "problem.toml"
    problem.write_text(PROBLEM)
    result = subprocess.run(_command(problem, tmp_path / "out", "--resume",
                                     str(tmp_path / "nothing.csv")),
                            capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert result.returncode != 0
    assert "Traceback" not in result.stderr
    assert "--resume" in result.stderr


@pytest.mark.long
def test_signalled_report_keeps_finished_runs(tmp_path):
    """``onboard report`` under SIGTERM: the runs finished so far are written, marked partial
    at the top, exit 130. The signal goes once the progress bar shows 2 finished runs; the
    first run's metrics in the file equal an in-process run of the same plan entry to the
    6 significant digits the file prints (relative 5e-6)."""
    import re
    import threading

    from onboard.validation import plan

    rig = ROOT / "examples/academic_rig"
    out = tmp_path / "report"
    process = subprocess.Popen([sys.executable, "-m", "onboard.cli", "report", str(rig),
                                "--out", str(out), "--progress"], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    buffer = []
    reader = threading.Thread(target=lambda: buffer.extend(iter(lambda: process.stderr.read(1), "")),
                              daemon=True)
    reader.start()
    deadline = time.time() + 120
    while not re.search(r"\| ([2-9]|1[0-7])/\d+ ", "".join(buffer)):
        assert process.poll() is None, "".join(buffer)[-2000:]
        assert time.time() < deadline, "no progress"
        time.sleep(0.05)
    process.send_signal(signal.SIGTERM)
    stdout, err_tail = process.communicate(timeout=120)
    reader.join(timeout=10)
    assert process.returncode == 130, ("".join(buffer) + (err_tail or ""))[-3000:]
    assert "interrupted" in stdout
    text = (out / "academic_rig.md").read_text()
    lines = text.splitlines()
    assert lines[2].startswith("**PARTIAL")
    names = [line[3:] for line in lines if line.startswith("## ")]
    runs = plan(False)
    assert 2 <= len(names) < len(runs)
    assert names == [r.name for r in runs[:len(names)]]        # in the plan's order
    # the reference run goes in a subprocess with the same environment as the signalled one:
    # importing some example scripts sets OPENBLAS_NUM_THREADS=1 in this process's os.environ
    # (inherited by subprocesses) after numpy started with more threads, and the thread count
    # changes LAPACK rounding in the levitated-equilibrium solve (measured 7e-6 on the peak)
    script = ("import json, math, sys\n"
              "from pathlib import Path\n"
              "from onboard.validation import plan, run_metrics, simulate_run\n"
              "run = plan(False)[0]\n"
              "ds, _, status = simulate_run(run, Path(sys.argv[1]))\n"
              "metrics = {k: v for k, v in run_metrics(ds, run.start_time).items()\n"
              "           if isinstance(v, (int, float)) and math.isfinite(v)}\n"
              "print(json.dumps(metrics))\n")
    reference = subprocess.run([sys.executable, "-c", script, str(rig)], capture_output=True,
                               text=True, cwd=tmp_path, timeout=300)
    assert reference.returncode == 0, reference.stderr[-2000:]
    expected = json.loads(reference.stdout.strip().splitlines()[-1])
    section = text.split(f"## {runs[0].name}\n", 1)[1].split("\n## ", 1)[0]
    written = dict(re.findall(r"^\| (\S+) \| (\S+) \|$", section, re.M))
    checked = 0
    for key, value in expected.items():
        if isinstance(value, (int, float)) and key in written and math.isfinite(value):
            assert float(written[key]) == pytest.approx(value, rel=5e-6, abs=1e-300), key
            checked += 1
    assert checked >= 3
