"""Write a model file with a tuned design: the source file with the design's parameters
replaced (controller gains, corners, damping ratios, TDB clearances, any dotted model field),
its comments and layout kept.

The source is edited as a TOML document (tomlkit, which keeps comments, blank lines, key order
and each value's trailing comment); a header of comments says where the file comes from.
Values are written as strings with the parameter's unit, e.g. ``"2480 A/m"``; dimensionless
ones as numbers. Per-TDB clearances go to their ``[tdb.NAME]`` tables. Controllers split per
AMB (:mod:`design.optimise.split`) become real ``[controllers.CONTROLLER_AMB]`` tables (copies
of the original table with its comments; the original is removed once no action line uses
it) and the AMBs' action lines name their copy; the split is given or read from the names
``controllers.CONTROLLER_AMB.*`` of the design that are not controllers of the file.
"""

from __future__ import annotations

import copy
import datetime
import math
from pathlib import Path

import tomlkit
from tomlkit.items import AoT, Comment, Table, Whitespace

from onboard.errors import InputError

from .split import copies_named, copy_name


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


def set_dotted(data, name: str, value, file=None) -> None:
    """data[a][b][0][c] = value for name "a.b.0.c" (the path must exist); on a tomlkit
    document the old value's indentation and trailing comment are kept."""
    parts = name.split(".")
    node = data
    for part in parts[:-1]:
        key = int(part) if part.isdigit() and isinstance(node, list) else part
        try:
            node = node[key]
        except (KeyError, IndexError, TypeError):
            raise InputError(file, name, value, "a field present in the model file") from None
    last = parts[-1]
    if not isinstance(node, dict):
        raise InputError(file, name, value, "a field of a table in the model file")
    old = node.get(last)
    if hasattr(old, "trivia"):
        new = tomlkit.item(value)
        for attribute in ("indent", "comment_ws", "comment", "trail"):
            setattr(new.trivia, attribute, getattr(old.trivia, attribute))
        value = new
    node[last] = value


def _ambs_of(data) -> dict:
    """{controller: [AMB names with an action line using it]} of a parsed model file."""
    out: dict = {}
    for amb, table in data.get("ambs", {}).items():
        for line in table.get("action_lines", []):
            users = out.setdefault(line.get("controller"), [])
            if amb not in users:
                users.append(amb)
    return out


def _strip_trailing_comments(table) -> None:
    """Remove the comments after the last key of a table (they introduce the next table)."""
    last = table
    for _, item in table.value.body:
        if isinstance(item, AoT) and item.body:
            last = item.body[-1]
        elif isinstance(item, Table):
            last = item
    body = last.value.body
    while body and body[-1][0] is None and isinstance(body[-1][1], (Comment, Whitespace)):
        body.pop()
    body.append((None, Whitespace("\n")))


def split_tables(data, split: dict, file=None) -> None:
    """Give each AMB of ``split`` {controller: [AMB, ...]} its copy of the controller table,
    right after the original, and point its action lines at it; the original goes when no
    line uses it any more (its trailing comments stay with the last copy)."""
    controllers = data.get("controllers", {})
    for controller, ambs in split.items():
        if controller not in controllers:
            raise InputError(file, f"controllers.{controller}", controller,
                             "a controller of the model file")
        original = controllers[controller]
        for amb in ambs:
            for line in data["ambs"][amb]["action_lines"]:
                if line.get("controller") == controller:
                    line["controller"] = copy_name(controller, amb)
        unused = controller not in _ambs_of(data)
        body = controllers.value.body
        at = next(i for i, (key, _) in enumerate(body) if key is not None and key.key == controller)
        for k, amb in enumerate(ambs):
            table = copy.deepcopy(original)
            if not (unused and k == len(ambs) - 1):
                _strip_trailing_comments(table)
            if at + 1 + k >= len(body):
                controllers.append(copy_name(controller, amb), table)
            else:
                controllers.value._insert_at(at + 1 + k, copy_name(controller, amb), table)
        if unused:
            del controllers[controller]


def write_tuned_model(model_path, overrides: dict, units: dict, out_path, note: str = "",
                      append_filters: dict | None = None,
                      split_controllers: dict | None = None) -> Path:
    """Copy of ``model_path`` (comments and layout kept) with ``overrides`` {dotted model
    name: SI value} written in ``units`` {name: unit text}; TDB clearances go to
    ``tdb.NAME.clearance``; ``append_filters`` {controller: [filter table]} adds filters (the
    coupled-mode section); ``split_controllers`` {controller: [AMB, ...]} (default: read from
    the names, module docstring) writes the per-AMB copies."""
    model_path = Path(model_path)
    data = tomlkit.parse(model_path.read_text())
    if split_controllers is None:
        names = list(overrides) + [f"controllers.{c}.filters" for c in (append_filters or {})]
        try:
            copies = copies_named(names, list(data.get("controllers", {})), _ambs_of(data))
        except ValueError as error:
            raise InputError(model_path, "controllers", str(error), "unambiguous copy names") from None
        split_controllers = {}
        for controller, amb in copies.values():
            split_controllers.setdefault(controller, []).append(amb)
    split_tables(data, split_controllers, model_path)
    for controller, tables in (append_filters or {}).items():
        try:
            target = data["controllers"][controller]
        except KeyError:
            raise InputError(model_path, f"controllers.{controller}", controller,
                             "a controller of the model file") from None
        if "filters" not in target:
            target["filters"] = tomlkit.aot()
        for t in tables:
            target["filters"].append(tomlkit.item(dict(t)))
    for name, value in overrides.items():
        unit = units.get(name, "1")
        text = float(value) if unit in ("1", "", None) else f"{float(value):.8g} {unit}"
        set_dotted(data, name, text, model_path)
    header = [f"# Tuned by onboard tune from {model_path.name} "
              f"({datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')}).",
              "# Changed: " + ", ".join(f"{k} = {v:.6g}" for k, v in overrides.items())]
    if split_controllers:
        header.append("# Split per AMB: " + ", ".join(
            f"{c} -> {', '.join(copy_name(c, a) for a in ambs)}" for c, ambs in split_controllers.items()))
    if note:
        header += [f"# {line}" for line in note.splitlines()]
    out = Path(out_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    # keep relative references working: the tuned file refers to the same files as the model
    out.write_text("\n".join(header) + "\n\n" + tomlkit.dumps(data))
    return out
