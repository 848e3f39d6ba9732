"""Physical checks across fields (issue 17 item 7; codegen/model/checks.py,
codegen/tdb/config.py, simulate/caps.py, simulate/divergence.py). Each was accepted on
main: the same action-line name on two AMBs (outputs [DE_45, DE_135, DE_45, NDE_135]) or
twice in one AMB ("singular values..."), a TDB race smaller than the rotor, a rotor that
nothing holds (2 s of free fall, exit 0), and a diverged run with a controller of the wrong
sign whose hint blamed a stiff contact.
"""

from __future__ import annotations

import io
import re
from contextlib import redirect_stderr, redirect_stdout

import pytest

from fuzz.mutations import EXAMPLES, load
from fuzz.toml_writer import dumps
from onboard.cli import main


@pytest.fixture(autouse=True)
def private_cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("ONBOARD_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "checks-cache"))


def cli(*args):
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = main(list(args))
    return code, out.getvalue(), err.getvalue()


def check(tmp_path, data, body=""):
    model = tmp_path / "model.toml"
    model.write_text(dumps(data))
    scenario = tmp_path / "s.toml"
    scenario.write_text(f'model = "{model.as_posix()}"\nduration = "3 ms"\noutput_step = "1 ms"\n'
                        + body)
    return model, cli("simulate", str(scenario), "--check")


def refused(result, *names):
    code, _, stderr = result
    lines = stderr.strip().splitlines()
    assert code == 2 and len(lines) == 1 and "Traceback" not in stderr, stderr
    for name in names:
        assert name in lines[0], lines[0]
    return lines[0]


def test_same_action_line_name_on_two_ambs(tmp_path):
    data = load(EXAMPLES / "models" / "benchmark_amb_rotor.toml")
    data["ambs"]["NDE"]["action_lines"][0]["name"] = "DE_45"
    model, result = check(tmp_path, data)
    line = refused(result, str(model), "ambs.NDE.action_lines[0].name = DE_45")
    assert "ambs.DE.action_lines[0].name" in line


def test_same_action_line_name_twice_in_one_amb(tmp_path):
    data = load(EXAMPLES / "models" / "benchmark_amb_rotor.toml")
    data["ambs"]["DE"]["action_lines"][1]["name"] = "DE_45"
    model, result = check(tmp_path, data)
    line = refused(result, str(model), "ambs.DE.action_lines[1].name = DE_45")
    assert "singular" not in line


def test_inner_race_radius_below_the_rotor_radius(tmp_path):
    data = load(EXAMPLES / "models" / "benchmark_amb_rotor_tdb.toml")
    data["tdb"]["DE"]["inner_race_radius"] = "15 mm"          # rotor_radius = 16 mm
    model, result = check(tmp_path, data)
    refused(result, str(model), "tdb.DE.inner_race_radius = 15 mm", "rotor_radius (16 mm)")


def test_inner_race_inside_the_shaft_steel(tmp_path):
    """rotor_radius 10 mm on the 32 mm journal: R_ir = 10 mm + 108 um < 16 mm, the shaft's
    outer radius at y = 25 mm (first section, 32 mm diameter)."""
    data = load(EXAMPLES / "models" / "benchmark_amb_rotor_tdb.toml")
    data["tdb"]["DE"]["rotor_radius"] = "10 mm"
    model, result = check(tmp_path, data)
    line = refused(result, str(model), "tdb.DE.rotor_radius = 10 mm")
    assert "10.108 mm" in line and "16 mm" in line


def unsupported(data):
    for key in ("ambs", "controllers", "electromagnets", "linear_bearings", "tdb"):
        data.pop(key, None)
    return data


def test_rotor_that_nothing_holds_is_refused(tmp_path):
    data = unsupported(load(EXAMPLES / "models" / "benchmark_amb_rotor_tdb.toml"))
    model, result = check(tmp_path, data)
    refused(result, str(model), "ambs = <none>", "gravity = false")


def test_rotor_that_nothing_holds_is_refused_by_run_scenario(tmp_path):
    from onboard.errors import InputError
    from onboard.simulate.run import run_scenario

    data = unsupported(load(EXAMPLES / "models" / "benchmark_amb_rotor_tdb.toml"))
    model = tmp_path / "model.toml"
    model.write_text(dumps(data))
    scenario = tmp_path / "s.toml"
    scenario.write_text(f'model = "{model.as_posix()}"\nduration = "3 ms"\noutput_step = "1 ms"\n')
    with pytest.raises(InputError, match="ambs = <none>"):
        run_scenario(scenario)


def test_free_rotor_without_gravity_and_a_drop_onto_tdbs_run(tmp_path):
    """Legitimate: no support but gravity off (a free rotor), and TDBs with no AMB (the
    rotor falls onto them)."""
    free = unsupported(load(EXAMPLES / "models" / "benchmark_amb_rotor_tdb.toml"))
    free["gravity"] = False
    _, (code, stdout, stderr) = check(tmp_path, free)
    assert code == 0 and "check passed" in stdout, stderr
    on_tdbs = load(EXAMPLES / "models" / "benchmark_amb_rotor_tdb.toml")
    for key in ("ambs", "controllers", "electromagnets"):
        on_tdbs.pop(key)
    (tmp_path / "tdbs").mkdir()
    _, (code, stdout, stderr) = check(tmp_path / "tdbs", on_tdbs)
    assert code == 0 and "check passed" in stdout, stderr


def test_divergence_hint_names_the_unstable_closed_loop(tmp_path):
    """The wrong sign of K_P with the TDBs in: the run stops on "step size below h_min" (on
    main the hint said "the system is stiff here (hard contact, ...)"). The hint names the
    unstable closed loop; its growth rate and frequency are those of the stability check's
    warning (design.levitation_check, computed before the run on a separate build)."""
    data = load(EXAMPLES / "models" / "benchmark_amb_rotor_tdb.toml")
    data["controllers"]["augmented_pid"]["proportional_gain"] = "-6850 A/m"
    model = tmp_path / "model.toml"
    model.write_text(dumps(data))
    scenario = tmp_path / "wrong_sign.toml"
    scenario.write_text(f'model = "{model.as_posix()}"\nduration = "0.2 s"\noutput_step = "0.1 ms"\n')
    code, stdout, stderr = cli("simulate", str(scenario), "--out", str(tmp_path / "w.nc"),
                               "--no-progress")
    assert code == 3, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    hint = re.search(r"hint: unstable closed loop \(max Re = ([0-9.e+-]+) 1/s at ([0-9.e+-]+) Hz",
                     lines[0])
    assert hint, lines[0]
    assert "stiff here" not in lines[0]
    warning = re.search(r"mode at ([0-9.e+-]+) Hz growing at ([0-9.e+-]+) 1/s", stdout)
    assert warning, stdout
    # same linearisation, printed to 4 significant digits by both
    assert float(hint[1]) == pytest.approx(float(warning[2]), rel=1e-3)
    assert float(hint[2]) == pytest.approx(float(warning[1]), rel=1e-3, abs=1e-3)
