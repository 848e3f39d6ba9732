"""Magnetic linearity map (seed Figure 2.10): where may the linear AMB law be used?

The relative deviation of a linear force law from a nonlinear one over (displacement,
control current) is

    deviation(x, i) = (f_lin(x, i) - f_nl(x, i)) / f_nl(x, i),

with the AMB "linear" where |deviation| <= 10 % (seed 2.2.1). :func:`deviation_map` works on
any pair of force functions; :func:`amb_linearity_map` applies it to eq. 2.18 against eq. 2.17
of an electromagnet (``codegen.amb``). Where f_nl = 0 the relative deviation is undefined:
it is 0 where f_lin = 0 too (e.g. at the origin), else +-inf (counted as nonlinear). The
zero-force curve of eq. 2.17 through the origin is where the two laws coincide to first order,
so the deviation is small there except near its ends.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
import xarray as xr

from onboard.errors import InputError

LIMIT = 0.10  # seed 2.2.1


def deviation_map(nonlinear_force: Callable, linear_force: Callable, displacements, currents,
                  *, limit: float = LIMIT) -> xr.Dataset:
    """Relative deviation of ``linear_force`` from ``nonlinear_force`` on a grid.

    Parameters
    ----------
    nonlinear_force, linear_force : callable(displacement [m], current [A]) -> force [N],
        vectorised over numpy arrays
    displacements : 1-D, m
    currents : 1-D, A
    limit : |deviation| below which the linear law is accepted (0.10 in the seed)

    Returns
    -------
    Dataset (current, displacement): nonlinear_force, linear_force (N), deviation (1),
    linear (bool, |deviation| <= limit).
    """
    x = np.asarray(displacements, dtype=float).ravel()
    i = np.asarray(currents, dtype=float).ravel()
    if x.size < 2 or i.size < 2:
        raise InputError(None, "grid", (x.size, i.size), "at least 2 displacements and 2 currents")
    if not (0 < limit < 1):
        raise InputError(None, "limit", limit, "a fraction between 0 and 1, e.g. 0.1")
    xx, ii = np.meshgrid(x, i)
    f_nl = np.asarray(nonlinear_force(xx, ii), dtype=float) * np.ones_like(xx)
    f_l = np.asarray(linear_force(xx, ii), dtype=float) * np.ones_like(xx)
    with np.errstate(divide="ignore", invalid="ignore"):
        deviation = np.where(f_nl != 0.0, (f_l - f_nl) / np.where(f_nl != 0.0, f_nl, 1.0),
                             np.where(f_l == 0.0, 0.0, np.sign(f_l) * np.inf))
    return xr.Dataset(
        {"nonlinear_force": (("current", "displacement"), f_nl, {"units": "N"}),
         "linear_force": (("current", "displacement"), f_l, {"units": "N"}),
         "deviation": (("current", "displacement"), deviation, {"units": "1"}),
         "linear": (("current", "displacement"), np.abs(deviation) <= limit)},
        coords={"displacement": ("displacement", x, {"units": "m"}),
                "current": ("current", i, {"units": "A"})},
        attrs={"limit": limit, "definition": "(f_lin - f_nl) / f_nl (seed Figure 2.10)"})


def amb_linearity_map(electromagnet, bias_current: float, displacements, currents, *,
                      weight_current: float = 0.0, limit: float = LIMIT) -> xr.Dataset:
    """Figure 2.10 for one action line: eq. 2.18 (k_i, k_x of eq. 2.19, 2.20 at I_W) against
    eq. 2.17, from ``codegen.amb`` (sign convention there: f along +e, k_i < 0)."""
    from onboard.codegen import amb

    k_i = float(amb.current_stiffness(electromagnet, bias_current))
    k_x = float(amb.negative_stiffness(electromagnet, bias_current, weight_current))
    data = deviation_map(
        lambda x, i: amb.nonlinear_force(electromagnet, bias_current, i, x),
        lambda x, i: amb.linear_force(k_i, k_x, i, x),
        displacements, currents, limit=limit)
    data.attrs.update({"current_stiffness": k_i, "negative_stiffness": k_x,
                       "bias_current": bias_current, "weight_current": weight_current})
    return data


def linear_range(data: xr.Dataset, current: float = 0.0) -> tuple[float, float]:
    """(most negative, most positive) displacement (m) of the linear zone along the grid line
    nearest to ``current``, grown outwards from the displacement nearest 0; linear
    interpolation of |deviation| - limit between grid points."""
    row = data["deviation"].sel(current=current, method="nearest").values
    x = data["displacement"].values
    limit = float(data.attrs["limit"])
    g = np.abs(row) - limit
    k0 = int(np.argmin(np.abs(x)))
    if g[k0] > 0:
        return (float("nan"), float("nan"))

    def walk(step):
        k = k0
        while 0 <= k + step < len(x) and g[k + step] <= 0:
            k += step
        if not (0 <= k + step < len(x)):
            return float(x[k])
        a, b = g[k], g[k + step]
        if not np.isfinite(b):
            return float(x[k])
        return float(x[k] + (x[k + step] - x[k]) * a / (a - b))

    return walk(-1), walk(+1)


def plot(data: xr.Dataset, path=None, *, title: str = "AMB linearity (seed Figure 2.10)"):
    """(a) deviation in % (clipped to +-50 %) with the +-limit contours; (b) linear zone grey;
    displacement in um, control current in A. Returns the Figure; with ``path`` it is also
    written at simulate.plots.DPI and closed (without, the caller lays it out and saves it:
    the academic-rig report does, at its own resolution)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = data["displacement"].values * 1e6
    i = data["current"].values
    dev = np.clip(data["deviation"].values, -0.5, 0.5) * 100
    limit = float(data.attrs["limit"]) * 100
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    mesh = ax1.pcolormesh(x, i, dev, shading="auto", cmap="RdBu_r", vmin=-50, vmax=50)
    fig.colorbar(mesh, ax=ax1, label="relative deviation (%)")
    ax1.contour(x, i, dev, levels=[-limit, limit], colors="k", linewidths=1.0)
    ax1.set_title("(a) deviation of eq. 2.18 from eq. 2.17")
    ax2.contourf(x, i, data["linear"].values.astype(float), levels=[0.5, 1.5], colors=["0.7"])
    ax2.contour(x, i, data["linear"].values.astype(float), levels=[0.5], colors="k")
    ax2.set_title(f"(b) linear zone (grey): |deviation| <= {limit:g} %")
    for ax in (ax1, ax2):
        ax.set_xlabel("displacement (um)")
        ax.set_ylabel("control current (A)")
    fig.suptitle(title)
    if path is not None:
        from onboard.simulate.plots import save_figure
        return save_figure(fig, path, close=True)
    fig.tight_layout()
    return fig
