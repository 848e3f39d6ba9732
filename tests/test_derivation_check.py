"""``onboard derive --check``: passes on the checked-in tree, fails (exit 1, names the file)
after a generated file is altered. Works on a temporary copy; the tree is never modified.
Also: a fresh derivation is byte-identical to the checked-in code (determinism), and the
run-time API does not import SymPy."""

import shutil
import subprocess
import sys
from pathlib import Path

from onboard.derivation import generate
from onboard.cli import main


def test_check_passes_on_checked_in_code(capsys):
    assert main(["derive", "--check"]) == 0
    assert "up to date" in capsys.readouterr().out


def test_check_fails_and_names_altered_file(tmp_path, capsys):
    copy = tmp_path / "generated"
    shutil.copytree(generate.GENERATED_DIR, copy)
    target = copy / "disc.py"
    target.write_text(target.read_text().replace("mass", "mass*1.0001", 1))
    assert main(["derive", "--check", "--directory", str(copy)]) == 1
    err = capsys.readouterr().err
    assert str(target) in err
    assert "shaft.py" not in err
    # a missing file is reported too
    (copy / "shaft.py").unlink()
    assert main(["derive", "--check", "--directory", str(copy)]) == 1
    assert "shaft.py" in capsys.readouterr().err


def test_write_regenerates_identical_bytes(tmp_path):
    written = generate.write(tmp_path)
    assert {p.name for p in written} == set(generate.sources())
    for path in written:
        assert path.read_bytes() == (generate.GENERATED_DIR / path.name).read_bytes()
    assert generate.write(tmp_path) == []   # second run: nothing changes


def test_generated_files_carry_the_header():
    for path in Path(generate.GENERATED_DIR).glob("*.py"):
        text = path.read_text()
        assert "GENERATED FILE - DO NOT EDIT" in text and "onboard derive" in text, path


def test_elements_does_not_import_sympy():
    code = "import sys, derivation.elements; print('sympy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_latex_listing(tmp_path):
    target = tmp_path / "derivation.md"
    assert main(["derive", "--check", "--latex", str(target)]) == 0
    text = target.read_text()
    for name in ("K_bm_wxwz", "C_g", "K_e", "F_mu_Omega2_cos_psi", "K_geo_2"):
        assert f"`{name}`" in text
