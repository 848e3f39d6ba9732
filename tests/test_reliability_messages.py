"""Messages that name the file, the field and the value, and never echo a foreign file's
text (issue 17 item 9; onboard/commands/simulate.py, codegen/base_motion_file.py)."""

from __future__ import annotations

import io
from contextlib import redirect_stderr, redirect_stdout

import pytest

from fuzz.mutations import EXAMPLES
from onboard.cli import main

MODEL = (EXAMPLES / "models" / "benchmark_amb_rotor.toml").as_posix()
TDB_MODEL = (EXAMPLES / "models" / "benchmark_amb_rotor_tdb.toml").as_posix()


@pytest.fixture(autouse=True)
def private_cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("ONBOARD_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "msg-cache"))


def cli(*args):
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = main(list(args))
    return code, out.getvalue(), err.getvalue()


def one_line(result):
    code, _, stderr = result
    lines = stderr.strip().splitlines()
    assert code == 2 and len(lines) == 1 and "Traceback" not in stderr, stderr
    prefix = "onboard simulate: error: "
    assert lines[0].startswith(prefix), lines[0]
    return lines[0][len(prefix):]


def scenario(directory, body, model=MODEL):
    path = directory / "s.toml"
    path.write_text(f'model = "{model}"\nduration = "3 ms"\noutput_step = "1 ms"\n' + body)
    return path


def test_override_refused_by_the_stability_check_names_field_and_value(tmp_path):
    """On main: ``overrides.controllers.augmented_pid.proportional_gain = augmented_pid: K_P
    = 1000 A/m`` (the field of an override, the value of a gain report)."""
    path = scenario(tmp_path, '[overrides]\n"controllers.augmented_pid.proportional_gain" = "1000 A/m"\n'
                              '"controllers.augmented_pid.integral_gain" = "0 A/(m s)"\n')
    line = one_line(cli("simulate", str(path), "--check"))
    assert line.startswith(f"{path}: overrides.controllers.augmented_pid.integral_gain = 0 A/(m s): "), line
    assert "overrides.controllers.augmented_pid.proportional_gain = 1000 A/m" in line


def test_negative_clearance_override_names_file_and_field(tmp_path):
    path = scenario(tmp_path, '[overrides]\n"tdb.DE.clearance" = "-10 um"\n', model=TDB_MODEL)
    line = one_line(cli("simulate", str(path), "--check"))
    assert line.startswith(f"{path}: overrides.tdb.DE.clearance = -10 um: "), line


def test_record_outside_the_project_is_not_echoed(tmp_path, monkeypatch):
    """A record neither under the scenario's directory nor under the working directory
    (on main: /etc/passwd's first line was printed)."""
    project, elsewhere = tmp_path / "project", tmp_path / "elsewhere"
    project.mkdir(), elsewhere.mkdir()
    (elsewhere / "secret.txt").write_text("SECRET-LINE:x:0:0\nmore\n")
    monkeypatch.chdir(project)
    path = scenario(project, '[[base_motion]]\ntype = "accelerogram"\nname = "q"\n'
                             f'file = "{(elsewhere / "secret.txt").as_posix()}"\n')
    line = one_line(cli("simulate", str(path), "--check"))
    assert "SECRET" not in line and "not shown" in line, line


def test_record_inside_the_project_still_shows_the_bad_cell(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "r.csv").write_text("time [s], z0_dd [G]\n0, 0\n0.001, 0\n")
    path = scenario(tmp_path, '[[base_motion]]\ntype = "accelerogram"\nname = "q"\nfile = "r.csv"\n')
    line = one_line(cli("simulate", str(path), "--check"))
    assert "z0_dd" in line


def test_empty_record_path_is_an_empty_name(tmp_path):
    """On main: ``base_motion[0].file = : expected a CSV file name`` (nothing shown)."""
    path = scenario(tmp_path, '[[base_motion]]\ntype = "accelerogram"\nname = "q"\nfile = ""\n')
    line = one_line(cli("simulate", str(path), "--check"))
    assert line == (f'{path}: base_motion[0].file = "": expected a non-empty CSV file name '
                    "(relative to the scenario)")


def test_record_path_that_is_a_directory_names_the_field(tmp_path):
    """``file = "."`` is the scenario's (temporary) directory: the field is named, not only
    the directory."""
    path = scenario(tmp_path, '[[base_motion]]\ntype = "accelerogram"\nname = "q"\nfile = "."\n')
    line = one_line(cli("simulate", str(path), "--check"))
    assert line.startswith(f"{path}: base_motion[0].file = "), line
