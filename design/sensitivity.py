"""AMB robustness: bearing dynamic stiffness (seed Figure 2.13) and ISO 14839-3 sensitivity.

Sign convention (seed eq. 2.17 - 2.19): the force of an action line on the rotor is
``f = k_i i_c + k_x x`` with the current stiffness k_i (N/A; negative in the seed's
orientation, eq. 2.19) and the negative (destabilising) stiffness k_x > 0 (N/m, eq. 2.20).
The controller maps the measured displacement x to the control current request,
``i_ref = C(s) x`` (A per m), and the amplifier gives ``i_c = A(s) i_ref``. Hence

    f = (k_i A(s) C(s) + k_x) x = -H(s) x,   H(s) = -k_i A(s) C(s) - k_x   (N/m)

is the bearing's dynamic stiffness (force on the rotor opposing the displacement). For a
spring-damper H = k + c s, so the equivalent stiffness and damping are

    k(w) = Re H(jw),    c(w) = Im H(jw) / w                         (seed Figure 2.13)

and a phase of H between 0 and 90 degrees means positive stiffness and damping. With the
seed's k_i < 0, a PD controller C = K_P + K_D s has positive gains; with k_i > 0 (the other
orientation) the gains are negative. Only the product k_i C matters.

Loop and sensitivity: the plant G(s) maps the control current request to the measured
displacement; the loop closes with ``i_ref = C x``, i.e. the algebraic loop gain is +G C and
the characteristic equation is 1 - G C = 0. In the usual negative-feedback form the open-loop
gain is L = -G C, and the sensitivity is

    S(s) = 1 / (1 + L(s)) = 1 / (1 - G(s) C(s)),

which is also the transfer from a disturbance d added to the controller input to the
controller input e = x + d (ISO 14839-3 measures S that way). For the full closed loop
(several action lines, gyroscopic rotor) :func:`sensitivity_closed_loop` evaluates that
transfer, ``S_j = 1 + c_j (jw I - A)^-1 b_j``, with the loop broken at the input of line j
and all the other lines closed; :func:`sensitivity_mimo` gives the largest singular value of
``I + C (jw I - A)^-1 B`` over all lines. ISO 14839-3 zones on the peak |S|: A below 3
(9.5 dB), B below 4 (12 dB), C below 5 (14 dB), D above.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
import xarray as xr
from scipy.optimize import minimize_scalar

from onboard.errors import InputError

#: ISO 14839-3 zone limits on the peak of |S| (linear magnitude).
ISO_14839_3_LIMITS = (("A", 3.0), ("B", 4.0), ("C", 5.0))


def evaluate(transfer, s) -> np.ndarray:
    """Evaluate a transfer function at complex s.

    ``transfer`` may be a python-control LTI system (TransferFunction or StateSpace, SISO),
    a number (a static gain), or a callable of complex s.
    """
    s = np.asarray(s, dtype=complex)
    if transfer is None:
        return np.ones_like(s)
    if np.isscalar(transfer) or isinstance(transfer, (int, float, complex, np.number)):
        return np.full_like(s, complex(transfer))
    if hasattr(transfer, "ninputs") and hasattr(transfer, "noutputs"):  # python-control LTI
        if transfer.ninputs != 1 or transfer.noutputs != 1:
            raise InputError(None, "transfer", f"{transfer.noutputs}x{transfer.ninputs}",
                             "a SISO system")
        return np.asarray(transfer(np.atleast_1d(s)), dtype=complex).reshape(s.shape)
    if callable(transfer):
        return np.asarray(transfer(s), dtype=complex) * np.ones_like(s)
    raise InputError(None, "transfer", type(transfer).__name__,
                     "a python-control system, a number or a callable of s")


def bearing_dynamic_stiffness(s, controller, current_stiffness: float, position_stiffness: float,
                              amplifier=None) -> np.ndarray:
    """H(s) = -k_i A(s) C(s) - k_x in N/m (module docstring).

    Parameters
    ----------
    s : complex array (rad/s)
    controller : transfer function, displacement (m) -> current request (A)
    current_stiffness : k_i in N/A (eq. 2.19)
    position_stiffness : k_x in N/m (eq. 2.20), positive for the usual negative stiffness
    amplifier : transfer function current request -> coil current (1), default ideal
    """
    return (-current_stiffness * evaluate(amplifier, s) * evaluate(controller, s)
            - position_stiffness)


def equivalent_stiffness_damping(frequencies, controller, current_stiffness: float,
                                 position_stiffness: float, amplifier=None) -> xr.Dataset:
    """Equivalent stiffness and damping of one action line against frequency (Figure 2.13).

    Parameters
    ----------
    frequencies : array, Hz (> 0)
    controller, current_stiffness, position_stiffness, amplifier : see
        :func:`bearing_dynamic_stiffness`.

    Returns
    -------
    Dataset on ``frequency`` (Hz): stiffness k = Re H (N/m), damping c = Im H / w (N s/m),
    magnitude |H| (N/m), phase of H (deg), controller gain |C| (A/m) and phase (deg).
    """
    f = np.asarray(frequencies, dtype=float).ravel()
    if f.size == 0 or np.any(f <= 0) or not np.all(np.isfinite(f)):
        raise InputError(None, "frequencies", f, "positive frequencies in Hz")
    w = 2 * np.pi * f
    h = bearing_dynamic_stiffness(1j * w, controller, current_stiffness, position_stiffness,
                                  amplifier)
    c = evaluate(controller, 1j * w)
    return xr.Dataset(
        {"stiffness": ("frequency", h.real, {"units": "N/m"}),
         "damping": ("frequency", h.imag / w, {"units": "N s/m"}),
         "magnitude": ("frequency", np.abs(h), {"units": "N/m"}),
         "phase": ("frequency", np.degrees(np.angle(h)), {"units": "deg"}),
         "controller_gain": ("frequency", np.abs(c), {"units": "A/m"}),
         "controller_phase": ("frequency", np.degrees(np.angle(c)), {"units": "deg"})},
        coords={"frequency": ("frequency", f, {"units": "Hz"})},
        attrs={"convention": "H = -k_i A C - k_x; k = Re H, c = Im H / w (seed Figure 2.13)"})


def sensitivity_siso(s, plant, controller) -> np.ndarray:
    """S = 1 / (1 - G C) for the loop ``x = G i_ref``, ``i_ref = C x`` (module docstring)."""
    return 1.0 / (1.0 - evaluate(plant, s) * evaluate(controller, s))


def _check_state_space(a, b, c):
    a = np.asarray(a, dtype=float)
    b = np.atleast_2d(np.asarray(b, dtype=float))
    c = np.atleast_2d(np.asarray(c, dtype=float))
    n = a.shape[0]
    if a.shape != (n, n):
        raise InputError(None, "state_matrix", a.shape, "a square matrix")
    if b.shape[0] != n and b.shape[1] == n:
        b = b.T
    if b.shape[0] != n:
        raise InputError(None, "input_matrix", b.shape, f"{n} rows")
    if c.shape[1] != n:
        raise InputError(None, "output_matrix", c.shape, f"{n} columns")
    if c.shape[0] != b.shape[1]:
        raise InputError(None, "output_matrix", c.shape,
                         f"as many rows as the input matrix has columns ({b.shape[1]})")
    return a, b, c


def closed_loop_transfer(s, a, b, c, feedthrough=None) -> np.ndarray:
    """D + C (sI - A)^-1 B at every s; returns (len(s), m, m)."""
    a, b, c = _check_state_space(a, b, c)
    n, m = b.shape
    d = np.eye(m) if feedthrough is None else np.atleast_2d(feedthrough)
    s = np.atleast_1d(np.asarray(s, dtype=complex))
    out = np.empty((len(s), c.shape[0], m), dtype=complex)
    identity = np.eye(n)
    for k, sk in enumerate(s):
        out[k] = d + c @ np.linalg.solve(sk * identity - a, b)
    return out


def sensitivity_closed_loop(s, a, b, c) -> np.ndarray:
    """S_j(s) = 1 + c_j (sI - A)^-1 b_j of one action line, loop broken at its controller
    input, the other lines closed.

    Parameters
    ----------
    a : (n, n) closed-loop state matrix (1/s)
    b : (n,) column: state derivative per unit disturbance added to the controller input of
        line j (the controller's input matrix column times its input scaling)
    c : (n,) row: the measured displacement at line j (the controller input without the
        disturbance) as a function of the state.
    """
    return closed_loop_transfer(s, a, np.reshape(b, (-1, 1)), np.reshape(c, (1, -1)))[:, 0, 0]


def sensitivity_mimo(s, a, b, c) -> np.ndarray:
    """Largest singular value of S(s) = I + C (sI - A)^-1 B over all action lines."""
    matrices = closed_loop_transfer(s, a, b, c)
    return np.array([np.linalg.svd(m, compute_uv=False)[0] for m in matrices])


def peak(magnitude_of_frequency: Callable[[np.ndarray], np.ndarray], f_min: float,
         f_max: float, points: int = 2000) -> tuple[float, float]:
    """Peak of a magnitude |S(f)| over [f_min, f_max] Hz: a log grid, then a bounded scalar
    refinement between the neighbours of the grid maximum.

    Returns (peak magnitude, frequency of the peak in Hz).
    """
    if not (0 < f_min < f_max):
        raise InputError(None, "frequency_range", (f_min, f_max), "0 < f_min < f_max in Hz")
    grid = np.geomspace(f_min, f_max, points)
    values = np.asarray(magnitude_of_frequency(grid), dtype=float)
    k = int(np.nanargmax(values))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, points - 1)]
    best_f, best = grid[k], values[k]
    if hi > lo:
        result = minimize_scalar(lambda lf: -float(np.asarray(
            magnitude_of_frequency(np.array([np.exp(lf)])))[0]),
            bounds=(np.log(lo), np.log(hi)), method="bounded",
            options={"xatol": 1e-10})
        if -result.fun > best:
            best, best_f = -result.fun, float(np.exp(result.x))
    return float(best), float(best_f)


def iso_zone(peak_magnitude: float) -> str:
    """ISO 14839-3 zone of a sensitivity peak (linear magnitude): A < 3, B < 4, C < 5, else D."""
    if not np.isfinite(peak_magnitude) or peak_magnitude <= 0:
        raise InputError(None, "sensitivity_peak", peak_magnitude, "a positive finite magnitude")
    for zone, limit in ISO_14839_3_LIMITS:
        if peak_magnitude < limit:
            return zone
    return "D"


def to_db(magnitude):
    """20 log10 |.|"""
    return 20.0 * np.log10(np.abs(magnitude))


def sensitivity_report(frequencies, sensitivity_of_s: Callable[[np.ndarray], np.ndarray],
                       names=None) -> xr.Dataset:
    """|S| on a frequency grid with its peak, frequency of the peak and ISO zone.

    ``sensitivity_of_s(s)`` returns an array (len(s),) or (len(s), n_lines).
    """
    f = np.asarray(frequencies, dtype=float).ravel()
    values = np.asarray(sensitivity_of_s(2j * np.pi * f))
    if values.ndim == 1:
        values = values[:, None]
    n_lines = values.shape[1]
    names = list(names) if names is not None else [f"line{k}" for k in range(n_lines)]
    peaks, at, zones = [], [], []
    for k in range(n_lines):
        magnitude = lambda ff, k=k: np.abs(np.asarray(sensitivity_of_s(2j * np.pi * ff))
                                           .reshape(len(ff), -1)[:, k])
        p, fp = peak(magnitude, f[0], f[-1], points=max(len(f), 200))
        peaks.append(p)
        at.append(fp)
        zones.append(iso_zone(p))
    return xr.Dataset(
        {"magnitude": (("frequency", "line"), np.abs(values), {"units": "1"}),
         "magnitude_db": (("frequency", "line"), to_db(values), {"units": "dB"}),
         "phase": (("frequency", "line"), np.degrees(np.angle(values)), {"units": "deg"}),
         "peak": ("line", np.array(peaks), {"units": "1"}),
         "peak_db": ("line", to_db(np.array(peaks)), {"units": "dB"}),
         "peak_frequency": ("line", np.array(at), {"units": "Hz"}),
         "zone": ("line", np.array(zones, dtype=str))},
        coords={"frequency": ("frequency", f, {"units": "Hz"}), "line": names},
        attrs={"standard": "ISO 14839-3: A < 3 (9.5 dB), B < 4, C < 5, D above"})


def close_loop(plant_a, plant_b, plant_c, controller_a, controller_b, controller_c,
               controller_d, amplifier=None):
    """Closed-loop state matrix of ``x_p' = A_p x_p + B_p i``, ``y = C_p x_p``, with the
    controller ``x_c' = A_c x_c + B_c y``, ``i = C_c x_c + D_c y`` (positive interconnection,
    module docstring), optionally an amplifier (A_a, B_a, C_a) between controller and plant.

    Returns (A_cl, b_disturbance, c_measured): the closed-loop matrix on the stacked state
    (x_p, x_c[, x_a]), the input matrix of a disturbance added to the controller input, and
    the rows of the measured outputs y.
    """
    ap = np.atleast_2d(np.asarray(plant_a, float))
    bp = np.asarray(plant_b, float).reshape(ap.shape[0], -1)
    cp = np.asarray(plant_c, float).reshape(-1, ap.shape[0])
    ny, nu = cp.shape[0], bp.shape[1]
    nc = 0 if controller_a is None else np.atleast_2d(controller_a).shape[0]
    ac = np.zeros((nc, nc)) if nc == 0 else np.atleast_2d(np.asarray(controller_a, float))
    bc = np.zeros((nc, ny)) if nc == 0 else np.asarray(controller_b, float).reshape(nc, ny)
    cc = np.zeros((nu, nc)) if nc == 0 else np.asarray(controller_c, float).reshape(nu, nc)
    dc = np.asarray(controller_d, float).reshape(nu, ny)
    if amplifier is None:
        aa, ba, ca = np.zeros((0, 0)), np.zeros((0, nu)), np.zeros((nu, 0))
        da = np.eye(nu)
    else:
        aa, ba, ca = (np.atleast_2d(np.asarray(m, float)) for m in amplifier)
        ba, ca = ba.reshape(aa.shape[0], nu), ca.reshape(nu, aa.shape[0])
        da = np.zeros((nu, nu))
    npl, na = ap.shape[0], aa.shape[0]
    # controller output u_c = C_c x_c + D_c (y + d); coil current i = C_a x_a + D_a u_c
    n = npl + nc + na
    a = np.zeros((n, n))
    b = np.zeros((n, ny))
    sp, sc, sa = slice(0, npl), slice(npl, npl + nc), slice(npl + nc, n)
    # i = C_a x_a + D_a (C_c x_c + D_c C_p x_p + D_c d)
    a[sp, sp] = ap + bp @ da @ dc @ cp
    a[sp, sc] = bp @ da @ cc
    a[sp, sa] = bp @ ca
    b[sp] = bp @ da @ dc
    a[sc, sp] = bc @ cp
    a[sc, sc] = ac
    b[sc] = bc
    if na:
        a[sa, sp] = ba @ dc @ cp
        a[sa, sc] = ba @ cc
        a[sa, sa] = aa
        b[sa] = ba @ dc
    c = np.zeros((ny, n))
    c[:, sp] = cp
    return a, b, c


#: shading of the ISO 14839-3 zones on the |S| panel (A green to D red)
_ZONE_COLOURS = {"A": "#d9f0d3", "B": "#fff2c2", "C": "#fdd9b5", "D": "#f7c4c4"}
_LINE_STYLES = ("-", "--", "-.", ":")


def _stiffness_panels(ax_k, ax_phase, stiffness):
    """Seed Figure 2.13 of one action line: k = Re H and c w = Im H (MN/m, linear) and the
    phase of H (deg) with the band 0 - 90 deg (k > 0 and c > 0) shaded."""
    f = stiffness["frequency"].values
    ax_k.semilogx(f, stiffness["stiffness"].values * 1e-6, label="stiffness k = Re H")
    ax_k.semilogx(f, stiffness["damping"].values * 2 * np.pi * f * 1e-6, "--",
                  label="damping x frequency c w = Im H")
    ax_k.axhline(0, color="k", lw=0.5)
    ax_k.set_ylabel("dynamic stiffness (MN/m)")
    ax_k.legend(fontsize=7, loc="upper left")
    phase = np.degrees(np.unwrap(np.radians(stiffness["phase"].values)))  # no 360 deg jumps
    ax_phase.semilogx(f, phase)
    ax_phase.axhspan(0, 90, color="0.9", label="k > 0 and c > 0")
    low, high = min(-180.0, float(np.nanmin(phase))), max(180.0, float(np.nanmax(phase)))
    ax_phase.set_ylim(low, high)
    ax_phase.set_yticks(np.arange(90 * np.ceil(low / 90), high + 1, 90))
    ax_phase.set_ylabel("phase of H (deg)")
    ax_phase.legend(fontsize=7, loc="lower left")


def _sensitivity_panel(ax, sensitivity):
    """|S| (dB) of every action line with its peak marked, on the ISO 14839-3 zones."""
    f = sensitivity["frequency"].values
    top = max(float(np.nanmax(sensitivity["magnitude_db"].values)), to_db(5.0)) + 3.0
    bottom = float(np.nanmin(sensitivity["magnitude_db"].values)) - 2.0
    edges = [bottom] + [float(to_db(limit)) for _, limit in ISO_14839_3_LIMITS] + [top]
    for k, zone in enumerate("ABCD"):
        ax.axhspan(edges[k], edges[k + 1], color=_ZONE_COLOURS[zone], zorder=0)
        ax.annotate(f"zone {zone}", (1.0, min(edges[k + 1], top) - 0.4),
                    xycoords=("axes fraction", "data"), xytext=(-4, 0),
                    textcoords="offset points", ha="right", va="top", fontsize=7)
    for k, name in enumerate(sensitivity["line"].values):
        colour = f"C{k % 10}"
        ax.semilogx(f, sensitivity["magnitude_db"].values[:, k], _LINE_STYLES[k % 4],
                    color=colour, lw=1.1,
                    label=f"{name}: peak {float(sensitivity['peak_db'][k]):.1f} dB at "
                          f"{float(sensitivity['peak_frequency'][k]):.0f} Hz, zone "
                          f"{sensitivity['zone'].values[k]}")
        ax.plot(float(sensitivity["peak_frequency"][k]), float(sensitivity["peak_db"][k]),
                "v", color=colour, ms=5)
    ax.set_ylim(bottom, top)
    ax.set_ylabel("sensitivity |S| (dB)")
    ax.legend(fontsize=7, loc="lower right", title="action line (loop broken at its input)",
              title_fontsize=7)


def plot(stiffness: xr.Dataset | None = None, sensitivity: xr.Dataset | None = None, path=None,
         *, title: str = "AMB robustness"):
    """Seed Figure 2.13 of one action line (k and c w in MN/m, phase of H in deg; H from
    :func:`bearing_dynamic_stiffness`) and |S| in dB of every action line on the ISO 14839-3
    zones (A < 9.5 dB, B < 12 dB, C < 14 dB, D above), each peak marked, against frequency
    (Hz). The stiffness panels name their action line (``stiffness["line"]``) in the title.
    Saved to ``path`` at simulate.plots.DPI if given."""
    from onboard.simulate.plots import plt, save_figure

    rows = (stiffness is not None) * 2 + (sensitivity is not None)
    fig, axes = plt.subplots(max(rows, 1), 1, figsize=(8, 2.8 * max(rows, 1)), squeeze=False,
                             sharex=True)
    axes = list(axes[:, 0])
    if stiffness is not None:
        ax_k, ax_phase = axes[0], axes[1]
        _stiffness_panels(ax_k, ax_phase, stiffness)
        line = stiffness["line"].values if "line" in stiffness.coords else None
        if line is not None and np.ndim(line) == 0:
            ax_k.set_title(f"bearing dynamic stiffness H of action line {line} "
                           "(seed Figure 2.13)", fontsize=9)
    if sensitivity is not None:
        _sensitivity_panel(axes[-1], sensitivity)
        axes[-1].set_title("sensitivity function, ISO 14839-3 zones", fontsize=9)
    for ax in fig.get_axes():
        ax.grid(True, which="both", alpha=0.25)
    axes[-1].set_xlabel("frequency (Hz)")
    fig.suptitle(title, fontsize=10)
    return save_figure(fig, path, close=True)
