"""Provenance of a results file (issue 17 item 10; simulate/run.py ``provenance``,
``build_provenance``): the model text and its full hash, the compiler and its flags, the
thread settings. On main none of model_text, compiler, compiler_flags, threads existed."""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys

import pytest

from fuzz.mutations import EXAMPLES
from onboard.codegen.compile import compiler_version, default_flags, find_compiler
from onboard.simulate.results import read_netcdf

MODEL = EXAMPLES / "models" / "benchmark_amb_rotor.toml"


def run(tmp_path, threads: str, name: str):
    scenario = tmp_path / f"{name}.toml"
    scenario.write_text(f'model = "{MODEL.as_posix()}"\nduration = "3 ms"\noutput_step = "1 ms"\n')
    out = tmp_path / f"{name}.nc"
    env = dict(os.environ, ONBOARD_CACHE_DIR=str(tmp_path / "cache"), OMP_NUM_THREADS=threads)
    result = subprocess.run([sys.executable, "-m", "onboard.cli", "simulate", str(scenario),
                             "--out", str(out), "--no-progress", "--no-stability-check"],
                            capture_output=True, text=True, timeout=300, env=env)
    assert result.returncode == 0, result.stderr
    return read_netcdf(out)


@pytest.mark.long
def test_results_record_model_text_compiler_flags_and_threads(tmp_path):
    ds = run(tmp_path, "1", "one")
    text = MODEL.read_text()
    assert ds.attrs["model_text"] == text
    assert ds.attrs["model_file_hash"] == hashlib.sha256(MODEL.read_bytes()).hexdigest()
    threads = json.loads(ds.attrs["threads"])
    assert threads["OMP_NUM_THREADS"] == "1"
    assert threads["cpu_count"] == os.cpu_count()
    compiler = find_compiler()
    if compiler is None or not int(ds.attrs["compiled"]):
        assert ds.attrs["compiler"].startswith("none")
    else:
        assert ds.attrs["compiler"] == compiler
        assert ds.attrs["compiler_version"] == compiler_version(compiler)
        assert json.loads(ds.attrs["compiler_flags"]) == list(default_flags())


def test_large_model_text_is_not_copied(tmp_path):
    """Above 64 kB only the path and the full hash are recorded."""
    from onboard.simulate.run import MODEL_TEXT_LIMIT, provenance

    model = tmp_path / "model.toml"
    model.write_text(MODEL.read_text() + "#" * MODEL_TEXT_LIMIT + "\n")
    scenario = tmp_path / "s.toml"
    scenario.write_text(f'model = "{model.as_posix()}"\nduration = "3 ms"\noutput_step = "1 ms"\n')

    from types import SimpleNamespace

    from onboard.simulate.scenario import load_scenario

    prepared = SimpleNamespace(scenario=load_scenario(scenario))   # provenance reads only this
    attributes = provenance(prepared, scenario)
    assert attributes["model_text"].startswith("<not copied:")
    assert attributes["model_file_hash"] == hashlib.sha256(model.read_bytes()).hexdigest()
