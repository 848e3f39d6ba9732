"""Results of a simulation as an ``xarray.Dataset`` written to netCDF (issue 3, item 9).

The writer is generic over the named outputs the right-hand-side builder declares: every
output spec (``name``, ``dims``, ``coords``, ``unit``; e.g. ``displacement`` with dims
``("station", "axis")``, ``amb_force`` with ``("action_line",)``, later the TDB outputs)
becomes one variable with dims ``("time", *dims)``, its values taken from the stacked output
vector of the compiled ``outputs`` Function (each output flattened in C order). The unit is
the variable's ``units`` attribute. Outputs with a conventional display unit are converted
(``speed``: rad/s -> rpm), the conversion recorded in the attributes.

Provenance attributes (all strings or numbers, as netCDF requires): ``model_file_hash``,
``model_structure_hash``, ``scenario`` (the scenario text), ``solver`` (JSON of the solver
settings), ``onboard_version``, ``casadi_version``, ``status`` (completed / partial /
diverged), ``message``, ``created`` (UTC, ISO 8601), plus run statistics.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
import uuid
from pathlib import Path

import casadi
import numpy as np
import xarray as xr

#: name -> (source unit, display unit, factor): converted when the builder gives the source unit
DISPLAY_UNITS = {"speed": ("rad/s", "rpm", 60.0 / (2.0 * math.pi))}

STATUSES = ("completed", "partial", "diverged")


def _onboard_version() -> str:
    try:
        from onboard import __version__
        return __version__
    except Exception:  # pragma: no cover
        return "unknown"


def software_versions() -> dict:
    """Versions of what produced the numbers (recorded in every results file, attribute
    ``versions``): Python, onboard, CasADi, numpy, scipy, xarray, netCDF4, pint, machine."""
    import platform
    import sys

    out = {"python": sys.version.split()[0], "onboard": _onboard_version(),
           "casadi": casadi.__version__, "numpy": np.__version__, "xarray": xr.__version__,
           "platform": platform.platform(), "machine": platform.machine()}
    for name in ("scipy", "netCDF4", "pint"):
        try:
            out[name] = __import__(name).__version__
        except Exception:  # pragma: no cover - optional in this writer
            out[name] = "unknown"
    return out


def _spec_fields(spec):
    if isinstance(spec, dict):
        return spec["name"], tuple(spec.get("dims", ())), dict(spec.get("coords", {})), \
            spec.get("unit", "")
    return spec.name, tuple(spec.dims), dict(spec.coords), spec.unit


def output_shapes(output_layout) -> list:
    """[(name, dims, coords, unit, size)] for the stacked output vector, in order."""
    shapes = []
    for spec in output_layout:
        name, dims, coords, unit = _spec_fields(spec)
        size = 1
        for d in dims:
            size *= len(coords[d])
        shapes.append((name, dims, coords, unit, size))
    return shapes


def build_dataset(t, y, output_layout, *, x=None, state_names=None, state_units=None,
                  attributes: dict | None = None, status: str = "completed") -> xr.Dataset:
    """Dataset from output times ``t`` (s), stacked outputs ``y`` (n_t, n_y) and the layout.

    ``x`` (n_t, n_x) with ``state_names`` adds the raw states as variable ``state``
    (dims time, state_name).
    """
    if status not in STATUSES:
        raise ValueError(f"status {status!r} not one of {STATUSES}")
    t = np.asarray(t, dtype=float)
    shapes = output_shapes(output_layout)
    total = sum(s[-1] for s in shapes)
    y = np.asarray(y, dtype=float)
    y = y.reshape(len(t), y.size // len(t) if len(t) else total)
    if total != y.shape[1]:
        raise ValueError(f"outputs have {y.shape[1]} columns, the layout declares {total}")
    variables, coords = {}, {"time": ("time", t, {"units": "s", "long_name": "time"})}
    offset = 0
    conversions = {}
    for name, dims, spec_coords, unit, size in shapes:
        block = y[:, offset:offset + size]
        offset += size
        shape = (len(t),) + tuple(len(spec_coords[d]) for d in dims)
        values = block.reshape(shape)  # C order, as the builder flattens
        if name in DISPLAY_UNITS and DISPLAY_UNITS[name][0] == unit:
            _, unit, factor = DISPLAY_UNITS[name]
            values = values * factor
            conversions[name] = f"{DISPLAY_UNITS[name][0]} -> {unit} (x {factor!r})"
        for d in dims:
            labels = [str(c) for c in spec_coords[d]]
            if d in coords:
                if list(coords[d][1]) != labels:
                    raise ValueError(f"dimension {d!r} has different labels in two outputs; "
                                     "rename one of the dimensions")
            else:
                coords[d] = (d, labels)
        variables[name] = (("time",) + dims, values, {"units": unit})
    if x is not None and state_names is not None:
        x = np.asarray(x, dtype=float).reshape(len(t), len(state_names))
        coords["state_name"] = ("state_name", [str(s) for s in state_names])
        attrs = {"units": "SI (see state_units)"}
        if state_units is not None:
            attrs["state_units"] = json.dumps(list(state_units))
        variables["state"] = (("time", "state_name"), x, attrs)
    dataset = xr.Dataset(variables, coords=coords)
    attrs = {
        "status": status,
        "onboard_version": _onboard_version(),
        "casadi_version": casadi.__version__,
        "versions": json.dumps(software_versions(), sort_keys=True),
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
    }
    if conversions:
        attrs["unit_conversions"] = json.dumps(conversions)
    for key, value in (attributes or {}).items():
        attrs[key] = _attribute_value(value)
    dataset.attrs.update(attrs)
    return dataset


def _attribute_value(value):
    if isinstance(value, (str, int, float, np.integer, np.floating)) and not isinstance(value, bool):
        return value
    if isinstance(value, bool):
        return int(value)
    return json.dumps(value, sort_keys=True, default=str)


def write_netcdf(dataset: xr.Dataset, path) -> Path:
    """Write atomically (temporary file in the same directory, then ``os.replace``)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex[:8]}.tmp")
    try:
        dataset.to_netcdf(tmp, engine="netcdf4")
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def read_netcdf(path) -> xr.Dataset:
    """Load a results file fully into memory (the file is closed on return)."""
    with xr.open_dataset(path, engine="netcdf4") as dataset:
        return dataset.load()
