"""PID redesign study of the academic rig: one augmented PID for the four action lines.

The seed draws its controller (Figure 4.5) but gives no numbers (4.1.2). This script designs
one, the way a user would redesign a rig's controller, and is meant to be copied:

    C(s) = [K_P + K_I / s + K_D s / (1 + s / w_d)] * lead(s) * low_pass(s)
    lead(s)     = (1 + s / w_z) / (1 + s / w_p),  w_z < w_p   ("first_order_lag" filter)
    low_pass(s) = w_l^2 / (s^2 + 2 zeta_l w_l s + w_l^2)      (order-2 "low_pass" filter)

on the plant of ``rig_plant.py`` (reduced FE rotor of model.toml, k_i = -104.8 N/A and
k_x = 2.18e5 N/m per line from the file's electromagnets, first-order 2 kHz amplifiers,
non-collocated sensors, gyroscopic coupling at speed). Requirements:

1. stable closed loop from 0 to 12 600 rpm (checked every 600 rpm);
2. damping on the rigid modes: zeta >= 0.10 for the four rigid-mode whirls;
3. bending modes not destabilised: every other mode keeps zeta >= 0.001 (half the 0.2 %
   structural damping of the file) -- the NDE nodes of bending 3 and 4 between sensor and
   actuator invert the sign of the loop there, so the controller must have rolled off
   (gain) rather than lead phase at 1.1 and 2.1 kHz;
4. ISO 14839-3: peak |S| of every line < 3 (zone A), with all loops closed, at 0 and
   12 600 rpm;
5. direct stiffness Re H (H = -k_i A C - k_x, design.sensitivity) near 8e5 N/m over
   60 - 160 Hz (the value of Table 4.1);
6. the seed's Table 4.8 harmonic tests imply |H(20 Hz)| of about 2e5 - 3e5 N/m per bearing
   (academic_rig.md, last note): the design puts a stiffness dip there (target 2.5e5 N/m).

Tuning: Nelder-Mead on the logarithms of the eight numbers from a hand design (below),
with the cost of :func:`cost` (squared misses of 5 and 6, penalties on 1 - 4); at most
``--evaluations`` (default 600, about 2 minutes of one core). ``--write`` puts the result
into model.toml between the CONTROLLER_BEGIN / CONTROLLER_END markers; without options the
script only reports the design committed in DESIGN (a few seconds).

Usage::

    python3 examples/academic_rig/tune_pid.py                 # report DESIGN
    python3 examples/academic_rig/tune_pid.py --tune --write  # redesign and store it
"""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
import time

if __name__ == "__main__":          # run as a script: one thread (the machine is shared);
    os.environ.setdefault("OMP_NUM_THREADS", "1")      # imported (tests): leave the
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # environment of the caller alone

import numpy as np  # noqa: E402
from scipy.optimize import minimize  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import rig_plant  # noqa: E402

from onboard.codegen.model import load_model  # noqa: E402
from onboard.codegen.model.schema import Controller, Filter  # noqa: E402
from onboard.design.modal import modal_analysis  # noqa: E402
from onboard.design.sensitivity import (closed_loop_transfer, equivalent_stiffness_damping,  # noqa: E402
                                iso_zone, peak)

MODEL_FILE = os.path.join(HERE, "model.toml")
RPM = 2.0 * math.pi / 60.0
REPORT_SPEEDS_RPM = (0.0, 9500.0, 12600.0)
STABILITY_SPEEDS_RPM = tuple(np.arange(0.0, 12600.0 + 1.0, 600.0))
TARGET_STIFFNESS = 8e5          # N/m, 60 - 160 Hz
STIFFNESS_BAND = (60.0, 160.0)  # Hz
DIP_FREQUENCY = 20.0            # Hz
DIP_TARGET = 2.5e5              # N/m
RIGID_DAMPING = 0.10
RIGID_LIMIT = 150.0             # Hz: closed-loop modes below are "rigid" (bending 1: 200 Hz)
BENDING_DAMPING = 0.001
SENSITIVITY_LIMIT = 3.0         # zone A
FREQUENCY_GRID = np.geomspace(1.0, 5000.0, 300)
COARSE_GRID = np.geomspace(1.0, 5000.0, 150)      # inside the tuning loop

#: admissible ranges: the roll-off must act below the 16 kept modes (up to about 5 kHz)
#: and not far above the 2 kHz amplifier, so that spillover and noise stay bounded
BOUNDS = dict(derivative_filter_frequency=(200.0, 3000.0), low_pass=(500.0, 3000.0),
              low_pass_damping=(0.3, 1.0), lead_zero_damping=(0.2, 1.5),
              lead_pole_damping=(0.2, 1.5))

#: the committed design (names as in model.toml; Hz for frequencies): ``--tune --write``
#: from FORMER_DESIGN on the refitted rotor of issue 5 (600 evaluations, 27 s)
DESIGN = dict(proportional_gain=1950.0, integral_gain=424000.0, derivative_gain=1.58,
              derivative_filter_frequency=2570.0, lead_zero=20.2, lead_pole=44.0,
              lead_zero_damping=0.568, lead_pole_damping=0.554, low_pass=1220.0,
              low_pass_damping=0.713)
#: the design before issue 5's refit (on the former geometry); the refit's linear 20 Hz
#: estimate (reconstruct_geometry.BearingLaw) uses it, so that the refit does not depend on
#: the controller it precedes
FORMER_DESIGN = dict(proportional_gain=2600.0, integral_gain=482000.0, derivative_gain=1.5,
                     derivative_filter_frequency=3000.0, lead_zero=24.0, lead_pole=47.4,
                     lead_zero_damping=0.535, lead_pole_damping=0.654, low_pass=1420.0,
                     low_pass_damping=0.648)
NAMES = tuple(DESIGN)


def lead_filter(d) -> Filter:
    """First-order lead when the design has no lead damping ratios, second-order otherwise."""
    if "lead_zero_damping" in d:
        return Filter(kind="lead_lag", zero_frequency=d["lead_zero"],
                      pole_frequency=d["lead_pole"], zero_damping=d["lead_zero_damping"],
                      pole_damping=d["lead_pole_damping"])
    return Filter(kind="first_order_lag", zero_frequency=d["lead_zero"],
                  pole_frequency=d["lead_pole"])


def controller_of(design) -> Controller:
    d = dict(design)
    return Controller(
        name="augmented_pid", proportional_gain=d["proportional_gain"],
        integral_gain=d["integral_gain"], derivative_gain=d["derivative_gain"],
        derivative_filter_frequency=d["derivative_filter_frequency"],
        filters=(lead_filter(d),
                 Filter(kind="low_pass", order=2, frequency=d["low_pass"],
                        damping_ratio=d["low_pass_damping"])))


def line_sensitivities(rig, controller, spin_speed, frequencies=FREQUENCY_GRID):
    """|S_jj(f)| of every line with all loops closed (n_f, 4), design.sensitivity."""
    a, b, c = rig_plant.closed_loop(rig, controller, spin_speed)
    s = closed_loop_transfer(2j * np.pi * np.asarray(frequencies), a, b, c)
    return np.abs(np.einsum("kii->ki", s))


def rotor_modes(rig, controller, spin_speed):
    """design.modal.Modes of the closed loop with the whirl at the rotor nodes."""
    a, _, _ = rig_plant.closed_loop(rig, controller, spin_speed)
    xr, zr = rig_plant.lateral_rows(rig, rig.assembled.node_positions, a.shape[0])
    return modal_analysis(a, xr, zr, spin_direction=1.0)


def split_modes(modes):
    """Indices of the rotor's oscillatory modes (lateral motion), the first four = rigid."""
    idx = [k for k in range(len(modes)) if modes.oscillatory[k] and modes.whirl[k] != "none"
           and modes.frequencies[k] > 1.0]
    return idx[:4], idx[4:]


def metrics(rig, controller, speeds_rpm=STABILITY_SPEEDS_RPM, sensitivity_speeds=(0.0, 12600.0),
            grid=FREQUENCY_GRID):
    out = dict(abscissa=-np.inf, rigid_zeta=np.inf, bending_zeta=np.inf, s_peak=0.0)
    for rpm in speeds_rpm:
        a, _, _ = rig_plant.closed_loop(rig, controller, rpm * RPM)
        lam = np.linalg.eigvals(a)
        out["abscissa"] = max(out["abscissa"], float(lam.real.max()))
        osc = lam[lam.imag > 2 * np.pi * 1.0]
        zeta = -osc.real / np.abs(osc)
        f = osc.imag / (2 * np.pi)
        order = np.argsort(f)
        f, zeta = f[order], zeta[order]
        # below 150 Hz: the rigid whirls (moved and coupled with the controller's integral and
        # lead poles); above: bending modes and the filters' own poles
        low = f < RIGID_LIMIT
        if np.any(low):
            out["rigid_zeta"] = min(out["rigid_zeta"], float(zeta[low].min()))
        out["bending_zeta"] = min(out["bending_zeta"], float(zeta[~low].min()))
    for rpm in sensitivity_speeds:
        # the grid plus the damped frequencies of the lightly damped closed-loop poles, where
        # narrow sensitivity peaks sit
        a, _, _ = rig_plant.closed_loop(rig, controller, rpm * RPM)
        lam = np.linalg.eigvals(a)
        light = lam[(lam.imag > 0) & (-lam.real < 0.2 * np.abs(lam))]
        f = np.unique(np.concatenate([grid, light.imag / (2 * np.pi)]))
        f = f[(f >= grid[0]) & (f <= grid[-1])]
        out["s_peak"] = max(out["s_peak"],
                            float(line_sensitivities(rig, controller, rpm * RPM, f).max()))
    h = equivalent_stiffness_damping(np.geomspace(*STIFFNESS_BAND, 12), controller_of_tf(controller),
                                     rig.current_stiffness, rig.negative_stiffness,
                                     rig_plant.amplifier_transfer(rig))
    out["stiffness_band"] = h["stiffness"].values
    dip = equivalent_stiffness_damping([DIP_FREQUENCY], controller_of_tf(controller),
                                       rig.current_stiffness, rig.negative_stiffness,
                                       rig_plant.amplifier_transfer(rig))
    out["dip"] = float(dip["magnitude"].values[0])
    return out


def controller_of_tf(controller):
    return rig_plant.controller_transfer(controller)


def cost(x, rig, log=None):
    design = dict(zip(NAMES, np.exp(x)))
    for name, (low, high) in BOUNDS.items():
        if name in design and not low <= design[name] <= high:
            return 1e6
    if not design["lead_zero"] < design["lead_pole"]:
        return 1e6
    try:
        m = metrics(rig, controller_of(design), speeds_rpm=(0.0, 6300.0, 12600.0),
                    grid=COARSE_GRID)
    except (np.linalg.LinAlgError, ValueError):
        return 1e6
    c = np.mean((m["stiffness_band"] / TARGET_STIFFNESS - 1.0) ** 2)
    c += (m["dip"] / DIP_TARGET - 1.0) ** 2
    c += 100.0 * max(0.0, m["abscissa"] + 1.0) ** 2
    c += 1e3 * max(0.0, RIGID_DAMPING * 1.2 - m["rigid_zeta"]) ** 2
    c += 1e5 * max(0.0, BENDING_DAMPING * 1.5 - m["bending_zeta"]) ** 2
    c += 10.0 * max(0.0, m["s_peak"] - 0.93 * SENSITIVITY_LIMIT) ** 2
    if log is not None:
        log.append((c, design))
    return c


def tune(rig, start=DESIGN, evaluations=600):
    global NAMES
    NAMES = tuple(start)
    x0 = np.log([start[n] for n in NAMES])
    log = []
    t = time.time()
    res = minimize(cost, x0, args=(rig, log), method="Nelder-Mead",
                   options=dict(maxfev=evaluations, xatol=1e-3, fatol=1e-6, adaptive=True))
    best = dict(zip(NAMES, np.exp(res.x)))
    print(f"Nelder-Mead: {res.nfev} evaluations, {time.time() - t:.0f} s, cost {res.fun:.4g}")
    return best


def rounded(design):
    """Three significant digits (what goes into the file)."""
    return {k: float(f"{v:.3g}") for k, v in design.items()}


def controller_toml(design, figures=None) -> str:
    d = design
    summary = []
    if figures is not None:
        band = figures["stiffness_band"]
        summary = [f"# measured by tune_pid.py: |H(20 Hz)| = {figures['dip']:.3g} N/m; Re H = "
                   f"{band.min():.3g} - {band.max():.3g} N/m over {STIFFNESS_BAND[0]:g} - "
                   f"{STIFFNESS_BAND[1]:g} Hz;",
                   f"# peak |S| = {figures['s_peak']:.2f} (ISO 14839-3 zone {iso_zone(figures['s_peak'])}); "
                   f"stable 0 - 12 600 rpm (max Re {figures['abscissa']:.3g} 1/s); zeta >= "
                   f"{figures['rigid_zeta']:.3f} below {RIGID_LIMIT:g} Hz, >= {figures['bending_zeta']:.4f} above"]
    return "\n".join([
        "# CONTROLLER_BEGIN (written by examples/academic_rig/tune_pid.py; the seed gives no numbers)"]
        + summary + [
        "[controllers.augmented_pid]          # identical on the four lines (seed 4.1.2)",
        f'proportional_gain = "{d["proportional_gain"]:.6g} A/m"',
        f'integral_gain = "{d["integral_gain"]:.6g} A/(m s)"',
        f'derivative_gain = "{d["derivative_gain"]:.6g} A s/m"',
        f'derivative_filter_frequency = "{d["derivative_filter_frequency"]:.6g} Hz"',
        "",
        "[[controllers.augmented_pid.filters]]   # lead: the stiffness rises from the 20 Hz dip",
        ('kind = "lead_lag"' if "lead_zero_damping" in d else 'kind = "first_order_lag"'),
        f'zero_frequency = "{d["lead_zero"]:.6g} Hz"',
        f'pole_frequency = "{d["lead_pole"]:.6g} Hz"']
        + ([f'zero_damping = {d["lead_zero_damping"]:.6g}',
            f'pole_damping = {d["lead_pole_damping"]:.6g}'] if "lead_zero_damping" in d else [])
        + ["",
        "[[controllers.augmented_pid.filters]]   # roll-off: bending 3 and 4 (nodes between sensor and AMB)",
        'kind = "low_pass"',
        "order = 2",
        f'frequency = "{d["low_pass"]:.6g} Hz"',
        f'damping_ratio = {d["low_pass_damping"]:.6g}',
        "# CONTROLLER_END"])


def write_controller(design, figures=None, path=MODEL_FILE):
    text = open(path).read()
    new = re.sub(r"# CONTROLLER_BEGIN.*?# CONTROLLER_END",
                 lambda _: controller_toml(design, figures), text, flags=re.S)
    open(path, "w").write(new)


def file_design(model):
    """DESIGN-style dict of the controller stored in the model file."""
    c = model.controllers["augmented_pid"]
    lead, low = c.filters
    d = dict(proportional_gain=c.proportional_gain, integral_gain=c.integral_gain,
             derivative_gain=c.derivative_gain,
             derivative_filter_frequency=c.derivative_filter_frequency,
             lead_zero=lead.zero_frequency, lead_pole=lead.pole_frequency)
    if lead.kind == "lead_lag":
        d.update(lead_zero_damping=lead.zero_damping, lead_pole_damping=lead.pole_damping)
    d.update(low_pass=low.frequency, low_pass_damping=low.damping_ratio)
    return d


def harmonic_response(rig, controller, frequency=20.0, acceleration=0.1 * 9.80665,
                      spin_speed=0.0, positions=None):
    """Linear vertical response (m, amplitude) at ``positions`` to a vertical base
    acceleration ``acceleration`` (m/s^2) at ``frequency`` (Hz), no contact, no gravity.

    In the base frame the rotor feels the inertial load -M r_z z0'' (r_z: rigid translation
    along z, w = 1 at every node; seed eq. 2.4 base-motion term F_bm_z0_ddot for a pure
    translation), projected on the modes."""
    positions = positions or {}
    a, _, _ = rig_plant.closed_loop(rig, controller, spin_speed)
    n = rig.basis.n_modes
    M = rig.assembled.matrices["M"]
    r_z = np.zeros(M.shape[0])
    r_z[1::4] = 1.0
    force = -rig.basis.modes.T @ (M @ r_z)
    b = np.zeros(a.shape[0])
    b[n:2 * n] = np.linalg.solve(rig.basis.mass, force)
    x = np.linalg.solve(2j * np.pi * frequency * np.eye(a.shape[0]) - a, b * acceleration)
    out = {}
    for name, y in positions.items():
        T = rig.assembled.interpolation(y) @ rig.basis.modes
        out[name] = abs(T[1] @ x[:n])
    return out


def report(rig, design):
    controller = controller_of(design)
    print("design: " + ", ".join(f"{k} = {v:.4g}" for k, v in design.items()))
    m = metrics(rig, controller)
    print(f"stability 0 - 12 600 rpm (every 600 rpm): max Re(lambda) = {m['abscissa']:.3g} 1/s; "
          f"min zeta rigid whirls {m['rigid_zeta']:.3f}, other modes {m['bending_zeta']:.4f}")
    tf = controller_of_tf(controller)
    amp = rig_plant.amplifier_transfer(rig)
    freqs = [5, 10, 20, 30, 50, 75, 92, 120, 160, 200, 300, 500, 1000, 2000]
    h = equivalent_stiffness_damping(freqs, tf, rig.current_stiffness, rig.negative_stiffness, amp)
    print(f"{'f (Hz)':>8s} {'k (N/m)':>10s} {'c (N s/m)':>10s} {'|H| (N/m)':>10s} {'phase':>7s}")
    for k, f in enumerate(freqs):
        print(f"{f:8.0f} {h['stiffness'].values[k]:10.3g} {h['damping'].values[k]:10.3g} "
              f"{h['magnitude'].values[k]:10.3g} {h['phase'].values[k]:7.1f}")
    for rpm in REPORT_SPEEDS_RPM:
        modes = rotor_modes(rig, controller, rpm * RPM)
        print(f"closed-loop poles at {rpm:.0f} rpm (rotor modes, Hz / zeta / whirl):")
        rows = [k for k in range(len(modes)) if modes.oscillatory[k] and modes.whirl[k] != "none"
                and modes.frequencies[k] > 1.0 and modes.damping_ratios[k] < 0.999][:22]
        print("  " + "; ".join(f"{modes.frequencies[k]:.1f} / {modes.damping_ratios[k]:.3f} / "
                               f"{modes.whirl[k][0]}" for k in rows))
        other = [k for k in range(len(modes)) if k not in rows]
        slow = [k for k in other if abs(modes.eigenvalues[k]) < 2 * np.pi * 5000]
        print(f"  max Re over all {len(modes)} poles: {modes.eigenvalues.real.max():.3g} 1/s; "
              f"controller/amplifier poles below 5 kHz: " + ", ".join(
                  f"{modes.eigenvalues[k].real:.0f}{modes.eigenvalues[k].imag:+.0f}j" for k in slow[:8]))
    for rpm in (0.0, 9500.0, 12600.0):
        speed = rpm * RPM
        peaks = []
        for j, name in enumerate(rig.line_names):
            p, fp = peak(lambda f, j=j: line_sensitivities(rig, controller, speed, f)[:, j],
                         1.0, 5000.0, points=400)
            peaks.append((name, p, fp))
        print(f"sensitivity at {rpm:.0f} rpm: " + "; ".join(
            f"{n} {p:.2f} ({20 * np.log10(p):.1f} dB) at {fp:.0f} Hz, zone {iso_zone(p)}"
            for n, p, fp in peaks))
    model = rig.model
    stations = {"sensor DE": model.sensor("DE").position, "sensor NDE": model.sensor("NDE").position,
                "AMB DE": model.ambs[0].position, "AMB NDE": model.ambs[1].position}
    for name, table in model.tdb_tables.items():
        stations[f"TDB {name}"] = float(rig_plant.to_si_length(table["position"]))
    for level in (0.1, 0.3, 0.5):
        r = harmonic_response(rig, controller, 20.0, level * 9.80665, 0.0, stations)
        print(f"linear response to {level} G at 20 Hz, standstill (um): " + ", ".join(
            f"{k} {1e6 * v:.1f}" for k, v in r.items()))
    return m


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--tune", action="store_true", help="run the Nelder-Mead redesign")
    parser.add_argument("--write", action="store_true", help="store the design in model.toml")
    parser.add_argument("--from-file", action="store_true", help="report the file's controller")
    parser.add_argument("--evaluations", type=int, default=600)
    parser.add_argument("--from-former", action="store_true",
                        help="start from FORMER_DESIGN (how DESIGN was obtained: --from-former --tune)")
    parser.add_argument("--second-order-lead", action="store_true",
                        help="start the redesign from a second-order lead_lag instead")
    args = parser.parse_args(argv)
    model = load_model(MODEL_FILE)
    rig = rig_plant.linear_rig(model)
    print(f"plant: {rig.basis.n_modes} modes, k_i = {rig.current_stiffness:.2f} N/A, "
          f"k_x = {rig.negative_stiffness:.4g} N/m, amplifier {rig.amplifier_bandwidth:.0f} Hz, "
          f"lines {', '.join(rig.line_names)}")
    design = file_design(model) if args.from_file else dict(DESIGN)
    if args.from_former:
        design = dict(FORMER_DESIGN)
    if args.second_order_lead and "lead_zero_damping" not in design:
        design = dict(list(design.items())[:6] + [("lead_zero_damping", 0.7), ("lead_pole_damping", 0.7)]
                      + list(design.items())[6:])
    if args.tune:
        design = rounded(tune(rig, design, args.evaluations))
    figures = report(rig, design)
    if args.write:
        write_controller(design, figures)
        print(f"written to {MODEL_FILE}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
