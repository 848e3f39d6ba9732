"""A small TOML writer for the fuzz tests: parsed example files (dicts from tomllib) back to
text, including the values a mutation puts in (NaN, inf, empty tables, mixed arrays).

tomllib cannot write and no writer is a dependency of the project; this one covers what
tomllib reads from our files: strings, booleans, integers, floats (nan, inf), arrays,
tables, arrays of tables. Round trip ``tomllib.loads(dumps(d)) == d`` is tested in
tests/test_reliability_fuzz.py on every example file.
"""

from __future__ import annotations

import json
import math
import re

_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def _key(key: str) -> str:
    return key if _BARE_KEY.match(key) else json.dumps(key)


def _is_array_of_tables(value) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(v, dict) for v in value)


def value_text(value) -> str:
    """One TOML value, inline (tables as inline tables)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        text = repr(value)
        return text if any(c in text for c in ".en") else text + ".0"
    if isinstance(value, str):
        return json.dumps(value)  # JSON string escapes are valid TOML basic-string escapes
    if isinstance(value, list):
        return "[" + ", ".join(value_text(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_key(k)} = {value_text(v)}" for k, v in value.items()) + "}"
    raise TypeError(f"cannot write {type(value).__name__} as TOML")


def _table(data: dict, prefix: str, lines: list) -> None:
    for key, value in data.items():
        if not isinstance(value, dict) and not _is_array_of_tables(value):
            lines.append(f"{_key(key)} = {value_text(value)}")
    for key, value in data.items():
        name = prefix + _key(key)
        if isinstance(value, dict):
            lines.append("")
            lines.append(f"[{name}]")
            _table(value, name + ".", lines)
        elif _is_array_of_tables(value):
            for item in value:
                lines.append("")
                lines.append(f"[[{name}]]")
                _table(item, name + ".", lines)


def dumps(data: dict) -> str:
    """TOML text of ``data``."""
    lines: list[str] = []
    _table(data, "", lines)
    return "\n".join(lines) + "\n"
