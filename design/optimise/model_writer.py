"""Write a model file with a tuned design: the original TOML with the design's parameters
replaced (controller gains, corners, damping ratios, TDB clearances, any dotted model field).

The file is re-serialised from the parsed TOML (comments are not kept; a header says where
the file comes from). Values are written as strings with the parameter's unit, e.g.
``"2.48e+03 A/m"``; dimensionless ones as numbers.
"""

from __future__ import annotations

import datetime
import math
import tomllib
from pathlib import Path

from onboard.errors import InputError


def _format_key(key: str) -> str:
    return key if key.replace("_", "").replace("-", "").isalnum() else f'"{key}"'


def _format_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value) if isinstance(value, int) or math.isfinite(value) else "nan"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list):
        return "[" + ", ".join(_format_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_format_key(k)} = {_format_value(v)}" for k, v in value.items()) + "}"
    raise TypeError(type(value))


def dumps(data: dict) -> str:
    """Minimal TOML writer for model files: tables, arrays of tables, scalars, arrays."""
    lines: list[str] = []

    def is_table_array(v):
        return isinstance(v, list) and v and all(isinstance(i, dict) for i in v)

    def emit(table: dict, path: list[str]):
        scalars = {k: v for k, v in table.items() if not isinstance(v, dict) and not is_table_array(v)}
        for k, v in scalars.items():
            lines.append(f"{_format_key(k)} = {_format_value(v)}")
        for k, v in table.items():
            if isinstance(v, dict):
                lines.append("")
                lines.append("[" + ".".join(_format_key(p) for p in path + [k]) + "]")
                emit(v, path + [k])
            elif is_table_array(v):
                for item in v:
                    lines.append("")
                    lines.append("[[" + ".".join(_format_key(p) for p in path + [k]) + "]]")
                    emit(item, path + [k])

    emit(data, [])
    return "\n".join(lines).lstrip("\n") + "\n"


def set_dotted(data: dict, name: str, value, file=None) -> None:
    """data[a][b][0][c] = value for name "a.b.0.c" (the path must exist)."""
    parts = name.split(".")
    node = data
    for k, part in enumerate(parts[:-1]):
        key = int(part) if part.isdigit() and isinstance(node, list) else part
        try:
            node = node[key]
        except (KeyError, IndexError, TypeError):
            raise InputError(file, name, value, "a field present in the model file") from None
    last = parts[-1]
    if not isinstance(node, dict):
        raise InputError(file, name, value, "a field of a table in the model file")
    node[last] = value


def write_tuned_model(model_path, overrides: dict, units: dict, out_path, note: str = "",
                      append_filters: dict | None = None) -> Path:
    """Copy of ``model_path`` with ``overrides`` {dotted model name: SI value} written in
    ``units`` {name: unit text}; TDB clearances go to ``tdb.NAME.clearance``;
    ``append_filters`` {controller: [filter table]} adds filters (the coupled-mode section)."""
    model_path = Path(model_path)
    data = tomllib.loads(model_path.read_text())
    for controller, tables in (append_filters or {}).items():
        try:
            target = data["controllers"][controller]
        except KeyError:
            raise InputError(model_path, f"controllers.{controller}", controller,
                             "a controller of the model file") from None
        target.setdefault("filters", [])
        target["filters"] += [dict(t) for t in tables]
    for name, value in overrides.items():
        unit = units.get(name, "1")
        text = float(value) if unit in ("1", "", None) else f"{float(value):.8g} {unit}"
        set_dotted(data, name, text, model_path)
    header = [f"# Tuned by onboard tune from {model_path.name} "
              f"({datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')}).",
              "# Changed: " + ", ".join(f"{k} = {v:.6g}" for k, v in overrides.items())]
    if note:
        header += [f"# {line}" for line in note.splitlines()]
    out = Path(out_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    # keep relative references working: the tuned file refers to the same files as the model
    out.write_text("\n".join(header) + "\n\n" + dumps(data))
    return out
