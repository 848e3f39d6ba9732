"""Results of a simulation as an ``xarray.Dataset`` written to netCDF.

The writer is generic over the named outputs the right-hand-side builder declares: every
output spec (``name``, ``dims``, ``coords``, ``unit``; e.g. ``displacement`` with dims
``("station", "axis")``, ``amb_force`` with ``("action_line",)``, later the TDB outputs)
becomes one variable with dims ``("time", *dims)``, its values taken from the stacked output
vector of the compiled ``outputs`` Function (each output flattened in C order). The unit is
the variable's ``units`` attribute. Outputs with a conventional display unit are converted
(``speed``: rad/s -> rpm), the conversion recorded in the attributes.

Variable attributes follow the CF conventions: every variable and coordinate has
``long_name`` and ``units`` (:data:`LONG_NAMES`; label coordinates such as ``station`` have
units "1"). The state vector (``state`` or ``final_state``, dim ``state_name``) mixes units:
its ``units`` says so and its ``state_units`` attribute (JSON list) gives the unit of each
state, in the order of ``state_name``. :func:`describe` fills in what a writer left out and
runs in :func:`write_netcdf`.

Provenance attributes (all strings or numbers, as netCDF requires): ``model_file_hash``,
``model_structure_hash``, ``scenario`` (the scenario text), ``solver`` (JSON of the solver
settings), ``onboard_version``, ``casadi_version``, ``status`` (completed / partial /
diverged), ``message``, ``created`` (UTC, ISO 8601), plus run statistics.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import json
import math
import os
import sys
import uuid
from pathlib import Path

import casadi
import numpy as np

from onboard import __version__
from onboard.errors import InputError

#: name -> (source unit, display unit, factor): converted when the builder gives the source unit
DISPLAY_UNITS = {"speed": ("rad/s", "rpm", 60.0 / (2.0 * math.pi))}

STATUSES = ("completed", "partial", "diverged")

#: long_name of the outputs and coordinates the builders declare; other names get their
#: own name with spaces for underscores
LONG_NAMES = {
    "time": "time",
    "displacement": "lateral rotor displacement at the station (x horizontal, z vertical)",
    "speed": "rotor spin speed",
    "spin_angle": "rotor spin angle",
    "base_acceleration": "acceleration of the base (the rotor's housing) in the base frame",
    "gravity": "gravitational acceleration in the base frame",
    "control_current": "control current i_c of the action line",
    "requested_current": "control current requested by the controller",
    "coil_current": "current in each coil of the action line",
    "amb_force": "AMB force of the action line on the rotor",
    "amb_displacement": "rotor displacement along the action line",
    "contact_force_normal": "TDB contact normal force",
    "contact_force_tangential": "TDB contact tangential (friction) force",
    "penetration": "TDB contact penetration",
    "tdb_speed": "TDB inner-race spin speed",
    "friction_coefficient": "TDB contact friction coefficient",
    "state": "state vector of the compiled model",
    "final_state": "state vector of the compiled model at the last output time",
    "station": "rotor station",
    "axis": "lateral axis (x horizontal, z vertical)",
    "base_axis": "axis of the base frame",
    "action_line": "AMB action line",
    "coil": "electromagnet coil of the action line",
    "tdb": "touchdown bearing",
    "state_name": "state of the compiled model",
}

#: ``units`` of a state vector variable, whose states have different units
MIXED_UNITS = "mixed: state_units[k] is the unit of state_name[k]"


@contextlib.contextmanager
def dask_hidden():
    """Within the block, xarray sees no dask when this process has not imported it: making
    a Dataset asks ``isinstance(data, dask.array.Array)`` of every variable and
    ``to_netcdf`` asks for dask's scheduler, each importing dask (and distributed) whenever
    they are installed, 0.4 - 0.7 s of a cached ``onboard simulate`` (docs/reliability.md)
    for arrays that cannot be dask arrays (dask is not even imported). ``sys.modules["dask"]``
    is None meanwhile (an import fails as if dask were absent); on exit xarray's cached
    answers about dask (``namedarray.pycompat``'s duck-array modules, the lru_cache of
    ``namedarray.utils.module_available``) are dropped, so that a later dask array is seen
    as one. Once dask is imported this does nothing."""
    if "dask" in sys.modules:
        yield
        return
    try:
        from xarray.namedarray import pycompat, utils
        cached = pycompat._cached_duck_array_modules
        available = utils.module_available
    except (ImportError, AttributeError):       # another xarray: leave it as it is
        cached, available = {}, None
    had = "dask" in cached

    def forget():
        if available is not None and hasattr(available, "cache_clear"):
            available.cache_clear()
    sys.modules["dask"] = None
    forget()                      # xarray's import asked module_available with dask visible
    try:
        yield
    finally:
        if sys.modules.get("dask", 0) is None:
            del sys.modules["dask"]
        if not had:
            cached.pop("dask", None)
        forget()


def _long_name(name: str) -> str:
    return LONG_NAMES.get(name, name.replace("_", " "))


def describe(dataset: "xr.Dataset") -> "xr.Dataset":
    """Give every variable and coordinate of a results Dataset a ``long_name`` and ``units``
    (label coordinates: "1"), and every state-vector variable (dim ``state_name``) the
    ``state_units`` list (from the dataset attribute of that name) with ``units``
    :data:`MIXED_UNITS`; in place, what is already there is kept. Returns ``dataset``."""
    state_units = dataset.attrs.get("state_units")
    for name in list(dataset.data_vars) + list(dataset.coords):
        describe_variable(name, dataset.variables[name].attrs,
                          name in dataset.data_vars and "state_name" in dataset[name].dims,
                          state_units, dataset.sizes.get("state_name"))
    return dataset


def describe_variable(name: str, attrs: dict, on_states: bool, state_units,
                      state_count) -> None:
    """The rule of :func:`describe` for one variable's ``attrs`` (in place): ``on_states``
    for a data variable along ``state_name`` (``state_count`` entries), ``state_units`` the
    dataset attribute (a JSON list) or None."""
    attrs.setdefault("long_name", _long_name(name))
    if on_states:
        if "state_units" not in attrs and state_units is not None \
                and len(json.loads(state_units)) == state_count:
            attrs["state_units"] = state_units
        if "state_units" in attrs:
            attrs["units"] = MIXED_UNITS
    attrs.setdefault("units", "1")


def software_versions() -> dict:
    """Versions of what produced the numbers (recorded in every results file, attribute
    ``versions``): Python, onboard, CasADi, numpy, scipy, xarray, netCDF4, pint, machine."""
    import platform
    import sys

    out = {"python": sys.version.split()[0], "onboard": __version__,
           "casadi": casadi.__version__, "numpy": np.__version__, "xarray": package_version("xarray"),
           "platform": platform.platform(), "machine": platform.machine()}
    for name in ("scipy", "netCDF4", "pint"):
        out[name] = package_version(name)
    return out


def package_version(name: str) -> str:
    """``name.__version__`` of an imported package, else its installed distribution's
    version (the same string, without importing it: pint costs 0.3 s), else "unknown"."""
    module = sys.modules.get(name)
    if module is not None and getattr(module, "__version__", None):
        return str(module.__version__)
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version(name)
    except PackageNotFoundError:  # pragma: no cover - optional in this writer
        return "unknown"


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


def build_dataset(t, y, output_layout, **options) -> "xr.Dataset":
    """Dataset from output times ``t`` (s), stacked outputs ``y`` (n_t, n_y) and the layout
    (:func:`results_content`, the same arguments)."""
    return results_content(t, y, output_layout, **options).to_dataset()


def results_content(t, y, output_layout, *, x=None, state_names=None, state_units=None,
                    attributes: dict | None = None, status: str = "completed"):
    """The :class:`simulate.results_file.ResultsContent` (variables, coordinates, attributes
    of the results Dataset) from output times ``t`` (s), stacked outputs ``y`` (n_t, n_y) and
    the layout. ``x`` (n_t, n_x) with ``state_names`` adds the raw states as variable
    ``state`` (dims time, state_name)."""
    from .results_file import ResultsContent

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
                coords[d] = (d, labels, {"long_name": _long_name(d), "units": "1"})
        variables[name] = (("time",) + dims, values,
                           {"long_name": _long_name(name), "units": unit or "1"})
    if x is not None and state_names is not None:
        x = np.asarray(x, dtype=float).reshape(len(t), len(state_names))
        coords["state_name"] = ("state_name", [str(s) for s in state_names],
                                {"long_name": _long_name("state_name"), "units": "1"})
        attrs = {"long_name": _long_name("state"), "units": "SI (each state in its own unit)"}
        if state_units is not None:
            attrs.update({"units": MIXED_UNITS, "state_units": json.dumps(list(state_units))})
        variables["state"] = (("time", "state_name"), x, attrs)
    attrs = {
        "status": status,
        "onboard_version": __version__,
        "casadi_version": casadi.__version__,
        "versions": json.dumps(software_versions(), sort_keys=True),
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
    }
    if conversions:
        attrs["unit_conversions"] = json.dumps(conversions)
    if state_units is not None:   # for a final_state added later (simulate.run)
        attrs["state_units"] = json.dumps([str(u) for u in state_units])
    for key, value in (attributes or {}).items():
        attrs[key] = _attribute_value(value)
    return ResultsContent(variables, coords, attrs)


def _attribute_value(value):
    if isinstance(value, (str, int, float, np.integer, np.floating)) and not isinstance(value, bool):
        return value
    if isinstance(value, bool):
        return int(value)
    return json.dumps(value, sort_keys=True, default=str)


def check_output_path(path, *, file=None, field: str = "--out") -> Path:
    """The path a results file may be written to: a new path or an existing regular file
    (replaced atomically). A directory, a symbolic link (its target would never be written:
    the link itself would be replaced), a device, FIFO or socket (``--out /dev/null`` would
    become a regular file) is refused with one line, before any run starts."""
    import stat

    path = Path(path)
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        parent = path.parent if str(path.parent) else Path(".")
        if parent.exists() and not parent.is_dir():
            raise InputError(file, field, str(path), "a path in a directory (the parent is a file)")
        return path
    if stat.S_ISLNK(mode):
        raise InputError(file, field, str(path), "a new file or a regular file, not a symbolic link")
    if stat.S_ISDIR(mode):
        raise InputError(file, field, str(path), "a file name, not a directory")
    if not stat.S_ISREG(mode):
        raise InputError(file, field, str(path), "a new file or a regular file, not a device, "
                                                 "FIFO or socket")
    return path


def write_netcdf(dataset, path) -> Path:
    """Write a results ``xarray.Dataset`` or :class:`simulate.results_file.ResultsContent`
    (the same file, without xarray) atomically (temporary file in the same directory, then
    ``os.replace``), with the attributes :func:`describe` completes, only onto a new path or
    a regular file (:func:`check_output_path`)."""
    from .results_file import ResultsContent

    content = isinstance(dataset, ResultsContent)
    if content:
        dataset.describe()
    else:
        with dask_hidden():
            describe(dataset)
    path = check_output_path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex[:8]}.tmp")
    try:
        if content:
            dataset.write(tmp)
        else:
            with dask_hidden():
                dataset.to_netcdf(tmp, engine="netcdf4")
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def read_netcdf(path) -> "xr.Dataset":
    """Load a results file fully into memory (the file is closed on return)."""
    import xarray as xr

    with xr.open_dataset(path, engine="netcdf4") as dataset:
        return dataset.load()
