"""A results file's content as numpy arrays and dicts, written to netCDF without xarray.

:class:`ResultsContent` holds what :func:`simulate.results.build_dataset` puts into its
``xarray.Dataset`` (variables and coordinates as (dims, values, attrs), the global
attributes, later additions such as ``final_state``) and makes that Dataset on demand
(:meth:`ResultsContent.to_dataset`). :meth:`ResultsContent.write` writes the same file
``Dataset.to_netcdf(path, engine="netcdf4")`` writes, with the netCDF4 library directly, the
way xarray's netCDF4 backend does (xarray 2024 - 2026, backends/netCDF4_.py): global
attributes first, then the dimensions in the order the variables first use them, then every
variable in the Dataset's order with ``createVariable(zlib=False, complevel=4, shuffle=True,
fletcher32=False, contiguous=False, chunksizes=None, endian="native",
least_significant_digit=None, fill_value=...)``, ``_FillValue`` NaN for floating-point
variables (xarray's CF encoding), labels as variable-length strings, then ``setncatts``
and the values with auto mask-and-scale off. A cached ``onboard simulate`` so never imports
xarray and pandas (0.35 - 0.4 s, docs/reliability.md section 6);
tests/test_results_file.py compares the two files variable by variable and attribute by
attribute.
"""

from __future__ import annotations

import numpy as np


def _entry(dims, values, attrs=None) -> tuple:
    return (dims,) if isinstance(dims, str) else tuple(dims), np.asarray(values), \
        dict(attrs or {})


class ResultsContent:
    """Variables {name: (dims, values, attrs)}, coordinates (same form) and global ``attrs``
    of a results Dataset; ``late`` are the variables and coordinates added after the
    Dataset was made (:meth:`add_variable`, :meth:`add_coordinate`), kept in that order."""

    def __init__(self, variables: dict, coords: dict, attrs: dict):
        self.variables = {name: _entry(*value) for name, value in variables.items()}
        self.coords = {name: _entry(*value) for name, value in coords.items()}
        self.attrs = dict(attrs)
        self.late: list = []      # [(kind "variable" | "coordinate", name)]

    def add_variable(self, name: str, dims, values, attrs=None) -> None:
        self.variables[name] = _entry(dims, values, attrs)
        self.late.append(("variable", name))

    def add_coordinate(self, name: str, labels) -> None:
        """A dimension coordinate of labels (``Dataset.assign_coords(name=labels)``)."""
        self.coords[name] = _entry((name,), np.asarray(labels), {})
        self.late.append(("coordinate", name))

    def __contains__(self, name: str) -> bool:
        return name in self.variables or name in self.coords

    def values(self, name: str) -> np.ndarray:
        return (self.variables.get(name) or self.coords[name])[1]

    def ordered(self) -> list:
        """[(name, is_coordinate, (dims, values, attrs))] in the Dataset's variable order:
        the first data variables, the first coordinates, then the later additions."""
        late = {name for _, name in self.late}
        out = [(n, False, v) for n, v in self.variables.items() if n not in late]
        out += [(n, True, v) for n, v in self.coords.items() if n not in late]
        for kind, name in self.late:
            coord = kind == "coordinate"
            out.append((name, coord, (self.coords if coord else self.variables)[name]))
        return out

    @property
    def sizes(self) -> dict:
        sizes: dict = {}
        for _, _, (dims, values, _) in self.ordered():
            for dim, size in zip(dims, values.shape):
                sizes.setdefault(dim, int(size))
        return sizes

    def to_dataset(self):
        """The ``xarray.Dataset`` of this content (as :func:`simulate.results.build_dataset`
        made it before: its variables, then the later additions in order)."""
        import xarray as xr

        from .results import dask_hidden

        late = {name for _, name in self.late}
        with dask_hidden():
            dataset = xr.Dataset({n: v for n, v in self.variables.items() if n not in late},
                                 coords={n: v for n, v in self.coords.items() if n not in late})
            dataset.attrs.update(self.attrs)
            for kind, name in self.late:
                if kind == "coordinate":
                    dataset = dataset.assign_coords({name: list(self.coords[name][1])})
                else:
                    dataset[name] = self.variables[name]
        return dataset

    def describe(self) -> None:
        """:func:`simulate.results.describe` on this content (in place)."""
        from .results import describe_variable

        state_units = self.attrs.get("state_units")
        for name, is_coordinate, (dims, _, attrs) in self.ordered():
            describe_variable(name, attrs, not is_coordinate and "state_name" in dims,
                              state_units, self.sizes.get("state_name"))

    def write(self, path) -> None:
        """Write the file ``to_dataset().to_netcdf(path, engine="netcdf4")`` writes (module
        docstring); ``path`` is replaced."""
        import netCDF4

        with netCDF4.Dataset(path, mode="w", clobber=True, diskless=False, persist=False,
                             format="NETCDF4") as nc:
            for key, value in self.attrs.items():
                _set_attribute(nc, key, value)
            for dim, size in self.sizes.items():
                nc.createDimension(dim, size)
            for name, _, (dims, values, attrs) in self.ordered():
                _write_variable(nc, name, dims, values, attrs)


def _set_attribute(target, key: str, value) -> None:
    if isinstance(value, list) and value and all(isinstance(v, str) for v in value):
        target.setncattr_string(key, value)
    else:
        target.setncattr(key, value)


def _write_variable(nc, name: str, dims, values: np.ndarray, attrs: dict) -> None:
    if values.dtype.kind in "UO":
        datatype, fill = str, None
        values = values.astype(object) if values.dtype.kind == "U" else values
    elif values.dtype.kind == "f":
        datatype, fill = values.dtype, np.nan
    else:
        datatype, fill = values.dtype, None
    variable = nc.createVariable(varname=name, datatype=datatype, dimensions=dims, zlib=False,
                                 complevel=4, shuffle=True, fletcher32=False,
                                 contiguous=False, chunksizes=None, endian="native",
                                 least_significant_digit=None, fill_value=fill)
    variable.setncatts(attrs)
    variable.set_auto_maskandscale(False)
    variable.set_auto_chartostring(False)
    if values.size:
        variable[...] = values
