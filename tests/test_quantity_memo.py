"""The signed memo of quantity conversions (codegen/quantity_memo.py, codegen/units.py).

Oracles: pint itself, in a process without a memo (a cache root that is not private, so no
memo file is read or written) for the bit-for-bit equality of every memoised float; exact
definitions for a few values (1 G = 9.80665 m/s^2, 3000 rpm = 100 pi rad/s, 1 inch =
25.4 mm); the file's own bytes for the tampering cases (an edited value with the old HMAC, a
payload signed with another key, a file others may write), each of which must be refused
with one CacheWarning line and converted by pint again, never trusted.
"""

from __future__ import annotations

import hashlib
import hmac
import json
import math
import os
import subprocess
import sys

import pytest

from onboard.codegen import cache, quantity_memo

#: (text, kind) pairs as model and scenario files write them
TEXTS = [("8.7 mm", "length"), ("3000 rpm", "angular_speed"), ("1.1 G", "acceleration"),
         ("20 Hz", "frequency"), ("9500 rpm", "frequency"), ("17 g mm", "mass_radius"),
         ("210 GPa", "modulus"), ("1e5 A/(m s)", "integral_gain"), ("45 deg", "angle"),
         ("1 inch", "length"), ("0.3", "dimensionless"), ("-104.8 N/A", "current_stiffness")]

PROBE = r"""
import json, sys, warnings
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    from onboard.codegen.units import to_si, to_base_si
    values = [repr(to_si(text, kind)) for text, kind in %r]
    values.append(repr(to_base_si("3000 rpm")))
print(json.dumps({"values": values, "pint": "pint" in sys.modules,
                  "warnings": [str(w.message) for w in caught
                               if w.category.__name__ == "CacheWarning"]}))
""" % (TEXTS,)


def convert(env: dict) -> dict:
    result = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True,
                            env=env, timeout=120)
    assert result.returncode == 0, result.stderr[-2000:]
    return json.loads(result.stdout.splitlines()[-1])


@pytest.fixture
def env(tmp_path):
    environment = dict(os.environ)
    environment["ONBOARD_CACHE_DIR"] = str(tmp_path / "cache")
    environment["ONBOARD_CACHE_KEY_FILE"] = str(tmp_path / "config" / "cache_key")
    return environment


def memo_file(tmp_path):
    (path,) = (tmp_path / "cache" / ".units").glob("*.json")
    return path


def pint_only(tmp_path) -> list:
    """The conversions of a process with no memo: its cache root is writable by others."""
    shared = tmp_path / "shared"
    shared.mkdir()
    os.chmod(shared, 0o777)
    environment = dict(os.environ, ONBOARD_CACHE_DIR=str(shared),
                       ONBOARD_CACHE_KEY_FILE=str(tmp_path / "other" / "cache_key"))
    report = convert(environment)
    assert report["pint"] and not list(shared.glob(".units/*"))
    return report["values"]


def test_warm_memo_gives_pints_floats_without_importing_pint(env, tmp_path):
    cold = convert(env)
    assert cold["pint"] and cold["warnings"] == []
    warm = convert(env)
    assert not warm["pint"], "a run whose texts are all memoised imported pint"
    assert warm["values"] == cold["values"] == pint_only(tmp_path)     # repr: bit for bit
    values = dict(zip([t for t, _ in TEXTS], map(float, warm["values"])))
    assert values["1.1 G"] == pytest.approx(1.1 * 9.80665, rel=1e-15)
    assert values["3000 rpm"] == pytest.approx(100.0 * math.pi, rel=1e-15)
    assert values["9500 rpm"] == pytest.approx(9500.0 / 60.0, rel=1e-15)   # Hz
    assert values["1 inch"] == pytest.approx(0.0254, rel=1e-15)
    assert stat_mode(memo_file(tmp_path)) == 0o600


def stat_mode(path) -> int:
    return os.stat(path).st_mode & 0o777


def rewrite(path, edit) -> None:
    record = json.loads(path.read_text())
    edit(record)
    path.write_text(json.dumps(record))
    os.chmod(path, 0o600)


def edited_value(record):
    payload = json.loads(record["payload"])
    payload["length\0" + "8.7 mm"] = 1.0             # the old HMAC is kept
    record["payload"] = json.dumps(payload, sort_keys=True)


def other_key(record, name):
    payload = json.loads(record["payload"])
    payload["length\0" + "8.7 mm"] = 1.0
    record["payload"] = json.dumps(payload, sort_keys=True)
    mac = hmac.new(b"k" * 32, cache.HMAC_CONTEXT + quantity_memo.CONTEXT.encode() + b"\0"
                   + name.encode() + b"\0", hashlib.sha256)
    mac.update(record["payload"].encode())
    record["hmac"] = mac.hexdigest()


@pytest.mark.parametrize("tamper", ["edited_value", "other_key", "writable_by_others",
                                    "truncated"])
def test_tampered_memo_is_refused_and_rebuilt(env, tmp_path, tamper):
    cold = convert(env)
    path = memo_file(tmp_path)
    if tamper == "edited_value":
        rewrite(path, edited_value)
    elif tamper == "other_key":
        rewrite(path, lambda record: other_key(record, path.name))
    elif tamper == "writable_by_others":
        os.chmod(path, 0o666)
    else:
        path.write_bytes(path.read_bytes()[:100])
    again = convert(env)
    assert again["values"] == cold["values"], "a tampered memo value was used"
    assert again["pint"]
    (message,) = again["warnings"]
    assert "\n" not in message and str(path) in message and "rebuilding" in message
    final = convert(env)                      # rebuilt: valid again, read without pint
    assert final["values"] == cold["values"] and not final["pint"]
    assert final["warnings"] == [] and stat_mode(path) == 0o600


def test_memo_keeps_only_this_process_texts_beyond_its_cap(tmp_path, monkeypatch):
    monkeypatch.setenv("ONBOARD_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setenv("ONBOARD_CACHE_KEY_FILE", str(tmp_path / "config" / "cache_key"))
    monkeypatch.setattr(quantity_memo, "MAX_ENTRIES", 3)
    code = tmp_path / "code.py"
    code.write_text("# the converting code\n")
    first = quantity_memo.QuantityMemo([code])
    for k in range(4):
        first.put("length", f"{k} mm", k * 1e-3)
    first.save()
    assert len(json.loads(json.loads(first._path.read_text())["payload"])) == 3
    second = quantity_memo.QuantityMemo([code])
    assert second.get("length", "3 mm") == 3e-3
    second.put("length", "9 mm", 9e-3)
    second.save()
    payload = json.loads(json.loads(second._path.read_text())["payload"])
    assert payload == {"length\0" + "3 mm": 3e-3, "length\0" + "9 mm": 9e-3}
    code.write_text("# changed converting code\n")       # another key: a new memo
    assert quantity_memo.QuantityMemo([code]).get("length", "3 mm") is None
