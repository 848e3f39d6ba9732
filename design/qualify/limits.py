"""Limits of a qualification study: which per-run figure (design.qualify.metrics), where, and
the threshold it must not exceed (a run exceeds when its figure > threshold)::

    [limits.contact]          quantity = "contact"          tdb = "any"   # load > 0.1 N
    [limits.de_load]          quantity = "peak_load"        tdb = "DE"    threshold = "300 N"
    [limits.de_capacity]      quantity = "peak_load"        tdb = "any"
                              fraction_of_static_capacity = 0.05   # x tdb.NAME.static_capacity
    [limits.time_on_tdbs]     quantity = "contact_time"     tdb = "any"   threshold = "50 ms"
    [limits.saturation]       quantity = "saturation_time"  amb = "any"   threshold = "10 ms"
    [limits.seal]             quantity = "displacement"     station = "tdb.DE"
                              threshold = "150 um"
    [limits.dry_whip]         quantity = "tdb_speed"        tdb = "DE"    threshold = "2000 rpm"

``tdb``/``amb`` = "any": exceeded when any TDB / AMB exceeds. Names are checked against the
run's coordinates when the study starts (:func:`check_names`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from onboard.errors import InputError
from onboard.codegen.fields import OPTIONAL, POSITIVE, NONNEGATIVE, Spec, read_table

from .metrics import CONTACT_THRESHOLD

#: quantity -> (metric of design.qualify.metrics, location key, threshold kind)
QUANTITIES = {
    "peak_load": ("peak_load", "tdb", "force"),
    "contact": ("peak_load", "tdb", None),
    "contact_time": ("contact_time", "tdb", "time"),
    "saturation_time": ("saturation_time", "amb", "time"),
    "displacement": ("max_displacement", "station", "length"),
    "tdb_speed": ("tdb_speed_max", "tdb", "angular_speed"),
}
_COMMON = {"quantity": Spec("choice", choices=tuple(QUANTITIES)),
           "description": Spec("string", default="")}


@dataclass(frozen=True)
class Limit:
    name: str
    quantity: str
    metric: str
    dim: str                 # tdb, amb or station
    where: str               # a name of that dimension, or "any"
    threshold: float | None  # SI; None with fraction (peak_load) 
    fraction: float | None = None   # of the bearing's static capacity C_s
    description: str = ""

    def thresholds(self, names, capacities: dict) -> np.ndarray:
        """The threshold (SI) of each location in ``names``."""
        if self.fraction is not None:
            return np.array([self.fraction * capacities[n] for n in names])
        return np.full(len(names), self.threshold)

    def words(self, unit_of: dict) -> str:
        """The limit in words for the report."""
        place = "any " + self.dim if self.where == "any" else f"{self.dim} {self.where}"
        if self.quantity == "contact":
            return f"contact ({place}: normal load > {CONTACT_THRESHOLD} N)"
        if self.fraction is not None:
            return f"peak normal load > {self.fraction:g} x C_s ({place})"
        unit, factor = unit_of.get(self.metric, ("", 1.0))
        return f"{self.metric.replace('_', ' ')} > {self.threshold / factor:.4g} {unit} ({place})"


def check_named_table(file, path: str, name: str, table, name_expected: str,
                      table_expected: str) -> None:
    """One-line InputError unless ``[PATH]`` (``path`` = "SECTION.NAME") has a name made of
    letters, digits and _ and is a table; ``*_expected`` say what was expected."""
    if not name.isidentifier():
        raise InputError(file, path, name, name_expected)
    if not isinstance(table, dict):
        raise InputError(file, path, table, table_expected)


def read_limit(name: str, table, *, file) -> Limit:
    """One ``[limits.NAME]`` table (module docstring)."""
    path = f"limits.{name}"
    check_named_table(file, path, name, table,
                      "a limit name of letters, digits and _ (it names the figure file and "
                      "the dataset's limit coordinate)",
                      "a table (quantity, tdb/amb/station, threshold)")
    quantity = read_table({"quantity": table.get("quantity")} if "quantity" in table else {},
                          {"quantity": _COMMON["quantity"]}, file=file, path=path)["quantity"]
    metric, dim, kind = QUANTITIES[quantity]
    specs = dict(_COMMON)
    specs[dim] = Spec("string", default="any" if dim != "station" else OPTIONAL)
    if kind is not None:
        specs["threshold"] = Spec(kind, bound=NONNEGATIVE, default=OPTIONAL)
    if quantity == "peak_load":
        specs["fraction_of_static_capacity"] = Spec("dimensionless", bound=POSITIVE,
                                                    default=OPTIONAL)
    values = read_table(table, specs, file=file, path=path)
    if dim not in values:
        raise InputError(file, f"{path}.{dim}", "<missing>", "an output station of the model, "
                         "e.g. tdb.DE or sensor.NDE")
    threshold, fraction = values.get("threshold"), values.get("fraction_of_static_capacity")
    if kind is not None and (threshold is None) == (fraction is None):
        expected = ("exactly one of threshold or fraction_of_static_capacity"
                    if quantity == "peak_load" else "a threshold")
        raise InputError(file, f"{path}.threshold",
                         "<missing>" if threshold is None else "given twice", expected)
    if quantity == "contact":
        threshold = CONTACT_THRESHOLD
    return Limit(name, quantity, metric, dim, values[dim], threshold, fraction,
                 values["description"])


def check_names(limits, coords: dict, *, file) -> None:
    """Each limit's location exists among the run's ``coords`` (dim -> names)."""
    for limit in limits:
        names = list(coords.get(limit.dim, ()))
        if limit.where != "any" and limit.where not in names:
            raise InputError(file, f"limits.{limit.name}.{limit.dim}", limit.where,
                             f"'any' or one of: {', '.join(map(str, names)) or '(none)'}")
        if not names:
            raise InputError(file, f"limits.{limit.name}.quantity", limit.quantity,
                             f"a quantity of the model (it has no {limit.dim})")


def exceeded(limit: Limit, data, capacities: dict) -> np.ndarray:
    """Per run of the ensemble Dataset ``data``: 1.0 exceeded, 0.0 not, NaN a failed run."""
    metric = data[limit.metric]
    names = list(data[limit.dim].values) if limit.where == "any" else [limit.where]
    values = metric.sel({limit.dim: names}).transpose("sample", limit.dim).values
    over = values > limit.thresholds(names, capacities)[None, :]
    out = over.any(axis=1).astype(float)
    out[~np.all(np.isfinite(values), axis=1)] = np.nan
    return out
