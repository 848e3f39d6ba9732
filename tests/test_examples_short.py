"""The example scripts run as a user runs them, in a short form (a small grid).

Oracles: each script's own printed summary and the files it promises; the numbers behind
them are tested in tests/test_design_* against their own oracles.
"""

from __future__ import annotations

import runpy
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def _run(monkeypatch, tmp_path, script: Path, *argv: str) -> None:
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "argv", [str(script), *argv])
    runpy.run_path(str(script), run_name="__main__")


def test_campbell_script(tmp_path, monkeypatch, capsys):
    _run(monkeypatch, tmp_path, EXAMPLES / "campbell.py", "--out", "c.png", "--json", "c.json")
    out = capsys.readouterr().out
    assert "critical speed" in out and ("stable over the range" in out or "unstable" in out)
    assert (tmp_path / "c.png").is_file() and (tmp_path / "c.json").is_file()


def test_stability_map_script_on_a_small_grid(tmp_path, monkeypatch, capsys):
    spec = (EXAMPLES / "stability_map.toml").read_text()
    spec = spec.replace('model = "models/', f'model = "{(EXAMPLES / "models").as_posix()}/')
    spec = spec.replace("points = 30", "points = 3")
    (tmp_path / "small.toml").write_text(spec)
    _run(monkeypatch, tmp_path, EXAMPLES / "stability_map.py", "small.toml",
         "--scheduler", "serial")
    out = capsys.readouterr().out
    assert "Floquet map: 9 points" in out and "gain map: 144 points" in out
    for name in ("floquet_map.nc", "floquet_map.png", "gain_map.nc", "gain_map.png"):
        assert (tmp_path / name).is_file(), name
