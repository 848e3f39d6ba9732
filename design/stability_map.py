"""Stability-map specifications (TOML) and their evaluation.

A specification names a model (path relative to the specification file), a spin speed and
one map kind::

    model = "../models/benchmark_amb_rotor.toml"
    kind = "base_rotation"            # or "controller"
    speed = "9500 rpm"

    [base_rotation]                    # largest Floquet multiplier over (f, a)
    axis = "x"                         # omega_x, omega_y or omega_z
    frequency = { start = "10 Hz", stop = "200 Hz", points = 50 }
    amplitude = { start = "0 rad/s", stop = "20 rad/s", points = 50 }
    method = "magnus4"                 # optional: "magnus4" (default) or "rk4"
    steps = 32                         # optional: Magnus steps per base period
    courant = 0.5                      # optional, rk4 only: h |lambda|_max
    angle_limit = "4 deg"              # optional: draw a = 2 pi f x limit (a base that
                                       # turns by at most this angle lies below the line)

    [controller]                       # spectral abscissa over two parameters
    x = { parameter = "controllers.augmented_pid.proportional_gain", start = 3000, stop = 12000, points = 40 }
    y = { parameter = "controllers.augmented_pid.derivative_gain", start = 1, stop = 10, points = 40 }

    [overrides]                        # optional: parameter values (SI numbers)
    "reduction.damping_ratio" = 0.005

Every value is SI unless written with a unit. Errors are one-line InputErrors.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr

from onboard.errors import InputError
from onboard.codegen.fields import POSITIVE, Spec, check_value, read_toml_file
from onboard.codegen.units import to_si
from onboard.simulate.results import check_output_path

from . import floquet
from .base_rotation import HarmonicBaseRotation, QuadraticBaseRotation

KINDS = ("base_rotation", "controller")
#: [base_rotation] angle_limit: the base angle amplitude a / (2 pi f) (rad) drawn on the map
ANGLE_LIMIT = Spec("angle", bound=POSITIVE)


@dataclass
class Axis:
    parameter: str
    values: np.ndarray


@dataclass
class MapSpec:
    file: Path
    model: Path
    kind: str
    speed: float                      # rad/s
    overrides: dict = field(default_factory=dict)
    axis: str = "x"                   # base rotation
    frequencies: np.ndarray | None = None   # Hz
    amplitudes: np.ndarray | None = None    # rad/s
    courant: float = 0.5
    method: str = "magnus4"
    steps: int = 32
    angle_limit: float | None = None        # rad: base angle amplitude a / (2 pi f) drawn
    x: Axis | None = None             # controller map
    y: Axis | None = None


def _range(table, file, where, kind):
    if not isinstance(table, dict):
        raise InputError(file, where, table, "a table {start, stop, points}")
    unknown = set(table) - {"start", "stop", "points", "parameter"}
    if unknown:
        raise InputError(file, f"{where}.{sorted(unknown)[0]}", "<unknown key>",
                         "only start, stop, points (and parameter)")
    for key in ("start", "stop", "points"):
        if key not in table:
            raise InputError(file, f"{where}.{key}", "<missing>", "a value")
    points = table["points"]
    if not isinstance(points, int) or points < 1:
        raise InputError(file, f"{where}.points", points, "a positive integer")
    start = to_si(table["start"], kind, file=file, field=f"{where}.start") if kind else \
        float(table["start"])
    stop = to_si(table["stop"], kind, file=file, field=f"{where}.stop") if kind else \
        float(table["stop"])
    return np.linspace(start, stop, points)


def load_spec(path) -> MapSpec:
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "spec", str(path), "an existing stability-map TOML file")
    _, data = read_toml_file(path, "stability-map file")
    allowed = {"model", "kind", "speed", "base_rotation", "controller", "overrides"}
    for key in data:
        if key not in allowed:
            raise InputError(path, key, "<unknown key>", f"one of {sorted(allowed)}")
    if "model" not in data:
        raise InputError(path, "model", "<missing>", "the path of a model TOML file")
    model = (path.parent / data["model"]).resolve()
    if not model.is_file():
        raise InputError(path, "model", data["model"], "an existing model file (relative to the spec)")
    kind = data.get("kind", "base_rotation")
    if kind not in KINDS:
        raise InputError(path, "kind", kind, f"one of {KINDS}")
    speed = to_si(data.get("speed", 0.0), "angular_speed", file=path, field="speed")
    overrides = {}
    for name, value in (data.get("overrides") or {}).items():
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            raise InputError(path, f"overrides.{name}", value, "a number in SI units")
        overrides[name] = float(value)
    spec = MapSpec(file=path, model=model, kind=kind, speed=speed, overrides=overrides)
    if kind not in data:
        raise InputError(path, kind, "<missing>", f"a [{kind}] table")
    table = data[kind]
    if kind == "base_rotation":
        for key in table:
            if key not in ("axis", "frequency", "amplitude", "courant", "method", "steps",
                           "angle_limit"):
                raise InputError(path, f"base_rotation.{key}", "<unknown key>",
                                 "axis, frequency, amplitude, method, steps, courant or "
                                 "angle_limit")
        spec.axis = str(table.get("axis", "x"))
        if spec.axis not in ("x", "y", "z"):
            raise InputError(path, "base_rotation.axis", spec.axis, "x, y or z")
        spec.frequencies = _range(table.get("frequency"), path, "base_rotation.frequency",
                                  "frequency")
        if np.any(spec.frequencies <= 0):
            raise InputError(path, "base_rotation.frequency.start", spec.frequencies[0],
                             "a positive frequency")
        spec.amplitudes = _range(table.get("amplitude"), path, "base_rotation.amplitude",
                                 "angular_speed")
        spec.method = str(table.get("method", "magnus4"))
        if spec.method not in ("magnus4", "rk4"):
            raise InputError(path, "base_rotation.method", spec.method, "'magnus4' or 'rk4'")
        spec.steps = table.get("steps", 32)
        if not isinstance(spec.steps, int) or spec.steps < 4:
            raise InputError(path, "base_rotation.steps", spec.steps, "an integer >= 4")
        if "angle_limit" in table:
            spec.angle_limit = check_value(table["angle_limit"], ANGLE_LIMIT, file=path,
                                           field="base_rotation.angle_limit")
        spec.courant = float(table.get("courant", 0.5))
        if not (0 < spec.courant < 2.78):
            raise InputError(path, "base_rotation.courant", spec.courant,
                             "0 < courant < 2.78 (RK4 stability on the real axis)")
    else:
        for key in ("x", "y"):
            if key not in table or "parameter" not in table[key]:
                raise InputError(path, f"controller.{key}.parameter", "<missing>",
                                 "a parameter name, e.g. controllers.pid.proportional_gain")
        spec.x = Axis(str(table["x"]["parameter"]), _range(table["x"], path, "controller.x", None))
        spec.y = Axis(str(table["y"]["parameter"]), _range(table["y"], path, "controller.y", None))
    return spec


# ---- workers (module level: picklable; the engine is built once per process) -------------
_CACHE: dict = {}


def _linearizer(model_path: str):
    if model_path not in _CACHE:
        from .study import load
        _CACHE[model_path] = load(model_path)
    return _CACHE[model_path]


def _controller_point(model_path, speed, overrides, names, **point):
    _, system, linearizer = _linearizer(model_path)
    values = dict(overrides)
    for short, full in names.items():
        values[full] = point[short]
    lin = linearizer.linearise(values, speed=speed)
    lam = np.linalg.eigvals(lin.state_matrix)
    return {"spectral_abscissa": float(np.max(lam.real)),
            "min_damping_ratio": float(np.min(-lam.real / np.maximum(np.abs(lam), 1e-300)))}


class ProgressLines:
    """Plain progress lines for output that is not a terminal (issue 16): the sweep's bar
    protocol (``update(points)``, ``close()``), one line ``onboard stability-map: K/N points
    (P %), T s`` on stderr each time another ``every`` points are done (whole map rows:
    ``every`` is a multiple of ``row`` points, about ``lines`` lines per map)."""

    def __init__(self, total: int, row: int, lines: int = 20, command: str = "stability-map"):
        import time

        self.total, self.command = int(total), command
        row = max(1, int(row))
        self.every = row * max(1, math.ceil(self.total / max(1, lines) / row))
        self.done, self.next = 0, self.every
        self.start = time.perf_counter()

    def update(self, points: int) -> None:
        import time

        from onboard.simulate import progress

        self.done += int(points)
        if self.done >= min(self.next, self.total):
            progress.line(self.command, f"{self.done}/{self.total} points "
                          f"({100.0 * self.done / max(self.total, 1):.0f} %), "
                          f"{time.perf_counter() - self.start:.1f} s")
            while self.next <= self.done:
                self.next += self.every

    def close(self) -> None:
        pass


def _sweep_progress(progress, total: int, row: int):
    """The sweep's ``progress`` for :func:`run`'s: True/False as they are, "lines" ->
    :class:`ProgressLines`."""
    from onboard.simulate.progress import LINES

    return ProgressLines(total, row) if progress == LINES else bool(progress)


def run(spec: MapSpec, *, scheduler=None, workers=None, progress=True, output=None,
        resume: bool = False) -> xr.Dataset:
    """Evaluate a specification (see the module docstring). With ``output`` the sweep is
    checkpointed there and ``resume=True`` continues a partial file. ``progress``: True (a
    tqdm bar), False (silent) or ``"lines"`` (:class:`ProgressLines`: one line per block of
    map rows, for output that is not a terminal)."""
    from . import sweep
    from .study import load

    if spec.kind == "base_rotation":
        _, system, linearizer = load(spec.model, base_motion=HarmonicBaseRotation(spec.axis))
        for name in spec.overrides:
            system.parameter_index(name)
        lin = linearizer.linearise(spec.overrides, speed=spec.speed)
        sampler = QuadraticBaseRotation(system, linearizer, lin)
        rate = float(np.max(np.abs(np.linalg.eigvals(lin.state_matrix))))
        if spec.method == "magnus4":
            monodromy = floquet.Monodromy(sampler, steps=spec.steps, method="magnus4")
        else:
            monodromy = floquet.Monodromy(sampler, max_rate=rate, courant=spec.courant)
        data = floquet.base_rotation_map(monodromy, spec.frequencies, spec.amplitudes, [0.0, 0.0],
                                         frequency_index=0, amplitude_index=1,
                                         scheduler=scheduler, workers=workers,
                                         progress=_sweep_progress(
                                             progress, spec.frequencies.size *
                                             spec.amplitudes.size, spec.amplitudes.size),
                                         output=output, resume=resume)
        data.attrs.update({"axis": f"omega_{spec.axis}", "max_rate": rate,
                           "method": spec.method, "steps": spec.steps if spec.method ==
                           "magnus4" else -1, "courant": spec.courant,
                           "polynomial_check": sampler.check_error})
        if spec.angle_limit is not None:
            data.attrs["angle_limit_rad"] = spec.angle_limit
    else:
        _, system, _ = load(spec.model)
        for name in list(spec.overrides) + [spec.x.parameter, spec.y.parameter]:
            system.parameter_index(name)
        x_short, y_short = spec.x.parameter.split(".")[-1], spec.y.parameter.split(".")[-1]
        if x_short == y_short:
            x_short, y_short = spec.x.parameter, spec.y.parameter
        data = sweep.run_sweep(
            _controller_point, {x_short: spec.x.values, y_short: spec.y.values},
            fixed={"model_path": str(spec.model), "speed": spec.speed,
                   "overrides": spec.overrides,
                   "names": {x_short: spec.x.parameter, y_short: spec.y.parameter}},
            scheduler=scheduler, workers=workers,
            progress=_sweep_progress(progress, spec.x.values.size * spec.y.values.size,
                                     spec.y.values.size),
            output=output, resume=resume, description="spectral abscissa map")
        data["stable"] = data["spectral_abscissa"] < 0.0
        data.attrs.update({"x_parameter": spec.x.parameter, "y_parameter": spec.y.parameter})
        for short, axis in ((x_short, spec.x), (y_short, spec.y)):
            unit = system.parameter_units[system.parameter_index(axis.parameter)]
            data[short].attrs.update({"units": unit or "1", "long_name": axis.parameter})
    data.attrs.update({"model": str(spec.model), "spec": str(spec.file), "kind": spec.kind,
                       "speed_rad_s": spec.speed})
    describe(data)
    if output is not None:
        out = data.copy()
        out["done"] = out["done"].astype("int8")
        for name in ("unstable", "stable"):
            if name in out:
                out[name] = out[name].astype("int8")
        path = check_output_path(output)
        tmp = path.with_name(f".{path.name}.tmp")
        out.to_netcdf(tmp)
        os.replace(tmp, path)
    return data


#: (long_name, units) of the variables and coordinates of a stability map
DESCRIPTIONS = {
    "frequency": ("base-rotation frequency f", "Hz"),
    "amplitude": ("base-rotation amplitude a (angular rate)", "rad/s"),
    "largest_multiplier": ("largest Floquet multiplier modulus |mu| over one base period", "1"),
    "growth_rate": ("Floquet growth rate f ln|mu|", "1/s"),
    "unstable": ("parametrically unstable: |mu| > 1", "1"),
    "spectral_abscissa": ("closed-loop spectral abscissa max Re(lambda)", "1/s"),
    "min_damping_ratio": ("smallest damping ratio -Re(lambda)/|lambda| of the closed loop", "1"),
    "stable": ("asymptotically stable: spectral abscissa < 0", "1"),
    "done": ("point evaluated", "1"),
    "error": ("error message of a failed point (empty when it succeeded)", "1"),
}


def describe(data: xr.Dataset) -> xr.Dataset:
    """Give every variable and coordinate of a stability map a ``long_name`` and ``units``
    (:data:`DESCRIPTIONS`; a controller axis keeps the parameter name and unit set by
    :func:`run`), in place; returns ``data``."""
    for name in list(data.data_vars) + list(data.coords):
        long_name, unit = DESCRIPTIONS.get(name, (name.replace("_", " "), "1"))
        data.variables[name].attrs.setdefault("long_name", long_name)
        data.variables[name].attrs.setdefault("units", unit)
    return data


def _axis_label(data, dim) -> str:
    attrs = data[dim].attrs
    return f"{attrs.get('long_name', dim)} ({attrs.get('units', '1')})"


def _colour_norm(finite):
    """A diverging norm centred on 0, symmetric (equal colour per 1/s on both sides). Linear,
    unless the largest |rate| is more than 30 times the median |rate| (a flat stable
    background under a few steep tongues would then be one white): then symmetric-log,
    linear within +- the median |rate|. Returns (norm, words for the colour-bar label)."""
    from matplotlib.colors import Normalize, SymLogNorm

    extent = float(np.max(np.abs(finite))) if finite.size else 1.0
    extent = extent if extent > 0 else 1.0
    typical = float(np.median(np.abs(finite))) if finite.size else 0.0
    if typical > 0 and extent > 30 * typical:
        return (SymLogNorm(linthresh=typical, vmin=-extent, vmax=extent, base=10),
                f"\nsymmetric log scale, linear within +-{typical:.2g} 1/s")
    return Normalize(-extent, extent), ""


def _angle_limit(ax, data, handles) -> None:
    """The line a = 2 pi f theta_max of a base that turns by at most theta_max (attribute
    ``angle_limit_rad``): below it the base angle amplitude a / (2 pi f) is smaller."""
    from matplotlib.lines import Line2D

    limit = data.attrs.get("angle_limit_rad")
    if limit is None or "frequency" not in data.dims:
        return
    f = data["frequency"].values
    shown = ax.get_ylim()          # the map's own limits: the line does not extend them
    ax.plot(f, 2 * np.pi * f * float(limit), "k--", lw=1.1)
    ax.set_ylim(shown)
    handles.append(Line2D([], [], color="k", ls="--", lw=1.1,
                          label=f"base angle amplitude a/(2 pi f) = {np.degrees(limit):.3g} deg "
                                "(below: within reach)"))


def plot(data: xr.Dataset, path=None):
    """The map's growth rate f ln|mu| (base rotation) or spectral abscissa (controller), in
    1/s, on a diverging colour scale centred on zero (blue stable, red unstable; see
    :func:`_colour_norm`), the stability boundary (rate 0, i.e. |mu| = 1) as a black contour,
    the base-angle limit line if the map has one (:func:`_angle_limit`), and, when no point
    is unstable, a note saying so with the range of the rate. Axis labels carry the units.
    f ln|mu| rather than |mu|: |mu| = exp(alpha / f) of a stable loop tends to 1 as f grows,
    which hides the tongues; the growth rate is period-independent. Saved to ``path`` at
    simulate.plots.DPI if given; returns the Figure."""
    from matplotlib.lines import Line2D

    from onboard.simulate.plots import plt, save_figure

    base = data.attrs.get("kind") == "base_rotation"
    name = "growth_rate" if base else "spectral_abscissa"
    field = data[name]
    xdim, ydim = field.dims
    z = field.values.T
    finite = z[np.isfinite(z)]
    norm, scale_words = _colour_norm(finite)
    fig, ax = plt.subplots(figsize=(7.5, 5.8))
    mesh = ax.pcolormesh(data[xdim].values, data[ydim].values, z, shading="auto",
                         cmap="RdBu_r", norm=norm)
    label = "growth rate f ln|mu| (1/s)" if base else "spectral abscissa max Re(lambda) (1/s)"
    fig.colorbar(mesh, ax=ax, label=label + ", > 0 unstable" + scale_words)
    handles = []
    if finite.size and np.min(finite) < 0.0 < np.max(finite):
        ax.contour(data[xdim].values, data[ydim].values, z, levels=[0.0], colors="k",
                   linewidths=1.4)
        what = "|mu| = 1 (growth rate 0)" if base else "spectral abscissa 0"
        handles.append(Line2D([], [], color="k", lw=1.4,
                              label=f"stability boundary: {what}; inside red: unstable"))
    elif finite.size and np.max(finite) < 0.0:
        ax.text(0.5, 0.5, f"no instability in this map\nrate from {np.min(finite):.5g} to "
                f"{np.max(finite):.5g} 1/s\n(spread {np.ptp(finite):.3g} 1/s)",
                transform=ax.transAxes, ha="center", va="center", fontsize=9,
                bbox={"boxstyle": "round", "fc": "white", "ec": "0.5", "alpha": 0.9})
    if base:
        _angle_limit(ax, data, handles)
    failed = int(data.attrs.get("failed_points", 0))
    if failed:
        handles.append(Line2D([], [], color="none", label=f"{failed} failed point(s): blank"))
    if handles:
        ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(0.0, -0.13))
    ax.set_xlabel(_axis_label(data, xdim))
    ax.set_ylabel(_axis_label(data, ydim))
    speed = float(data.attrs.get("speed_rad_s", 0.0)) * 30.0 / np.pi
    what = f"Floquet map, base rotation {data.attrs.get('axis', '')}" if base else \
        "closed-loop stability over two controller parameters"
    ax.set_title(f"{what} at {speed:.0f} rpm\n{Path(data.attrs.get('model', '')).name}",
                 fontsize=9)
    return save_figure(fig, path, close=True)
