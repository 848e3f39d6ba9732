"""The design commands end to end (model file -> engine -> linearisation -> analysis -> CLI
output) on the rigid rotor on linear AMBs of test_design_linearise, against its closed forms.

Gyroscopic tilt (spin Omega about +y, polar inertia Ip, diametral Id, bearings at +-a):
    Id theta'' - Ip Omega phi' + 2 a^2 H theta = 0,  Id phi'' + Ip Omega theta' + 2 a^2 H phi = 0
A forward circular whirl has phi = j theta (design.modal's convention, tested there), so
    forward:  Id s^2 - j Ip Omega s + 2 a^2 H(s) = 0
whose roots with Im > 0 are the forward modes and whose roots with Im < 0 are the conjugates
of the backward ones. With H(s) (1 + s/w_d)(1 + s/w_a) a polynomial this is exact.
"""

import contextlib
import io
import json
import math

import numpy as np
import pytest

from conftest import FLOQUET_SPEC
from onboard.cli import main
from test_design_linearise import (DIAMETRAL, FA, FD, HALF_SPAN, KD, KP, MASS, MODEL,
                                   analytic_poles)

POLAR = MASS * 0.025**2 / 2


def write_model(tmp_path, gravity=False, integral=0.0):
    path = tmp_path / "model.toml"
    path.write_text(MODEL.replace("GRAVITY", "true" if gravity else "false")
                    .replace("INTEGRAL", repr(integral)))
    return path


def run_cli(*argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main([str(a) for a in argv])
    return code, out.getvalue(), err.getvalue()


def stiffnesses(path):
    from onboard.codegen import amb
    from onboard.codegen.model.load import load_model
    magnet = load_model(path).ambs[0].electromagnet
    return float(amb.current_stiffness(magnet, 1.0)), float(amb.negative_stiffness(magnet, 1.0))


def bearing_polynomial(k_i, k_x, kp=KP, kd=KD):
    wd, wa = 2 * math.pi * FD, 2 * math.pi * FA
    fd, fa = np.array([1 / wd, 1.0]), np.array([1 / wa, 1.0])
    h = np.polysub(-k_i * np.polyadd(kp * fd, [kd, 0.0]), k_x * np.polymul(fd, fa))
    return h, np.polymul(fd, fa)


def test_campbell_command_matches_the_gyroscopic_closed_form(tmp_path):
    path = write_model(tmp_path)
    k_i, k_x = stiffnesses(path)
    code, out, err = run_cli("campbell", path, "--speeds", "0:30000:4", "--json",
                             "--max-frequency", "1000", "--plot", tmp_path / "c.png")
    assert code == 0, err
    doc = json.loads(out)
    h, filters = bearing_polynomial(k_i, k_x)
    for entry in doc["speeds"]:
        speed = entry["speed_rad_s"]
        p = np.polyadd(np.polymul([DIAMETRAL, -1j * POLAR * speed, 0.0], filters),
                       2 * HALF_SPAN**2 * h)
        roots = np.roots(p)
        forward = np.sort(roots[roots.imag > 2 * np.pi * 1.0].imag / (2 * np.pi))
        backward = np.sort(-roots[roots.imag < -2 * np.pi * 1.0].imag / (2 * np.pi))
        f = np.array(entry["frequencies_hz"])
        whirl = np.array(entry["whirl"])
        got_forward = np.sort(f[(whirl == "forward") & (f > 1.0)])
        got_backward = np.sort(f[(whirl == "backward") & (f > 1.0)])
        # tilt modes (translation modes carry no gyroscopic term): the closed form's roots
        # must be among the whirl-labelled frequencies; 1e-5 = rigid-body idealisation
        for value in forward:
            assert np.min(np.abs(got_forward - value)) < 1e-5 * value, (speed, value, got_forward)
        for value in backward:
            assert np.min(np.abs(got_backward - value)) < 1e-5 * value, (speed, value, got_backward)
        if speed > 0:
            assert forward[-1] > backward[-1]   # gyroscopic stiffening of the forward mode
    assert (tmp_path / "c.png").stat().st_size > 10_000


def test_modal_command_gives_the_analytic_closed_loop_frequencies(tmp_path):
    path = write_model(tmp_path)
    k_i, k_x = stiffnesses(path)
    code, out, err = run_cli("modal", path, "--speed", 0, "--json")
    assert code == 0, err
    doc = json.loads(out)
    poles = analytic_poles(k_i, k_x)
    oscillatory = poles[poles.imag > 0]
    expected = np.sort(oscillatory.imag / (2 * np.pi))
    zeta = -oscillatory.real / np.abs(oscillatory)
    zeta = zeta[np.argsort(oscillatory.imag)]
    f = np.array(doc["frequencies_hz"])
    z = np.array(doc["damping_ratios"])
    low = f < 1000.0
    # each analytic mode appears twice (x and z planes / forward and backward at standstill)
    np.testing.assert_allclose(np.sort(f[low])[::2], expected, rtol=1e-5)
    np.testing.assert_allclose(np.sort(f[low])[1::2], expected, rtol=1e-5)
    np.testing.assert_allclose(z[low][np.argsort(f[low])][::2], zeta, rtol=1e-4)
    code, text, _ = run_cli("modal", path, "--speed", 0)
    assert code == 0 and "whirl" in text


def test_sensitivity_command_json_and_zone(tmp_path):
    from onboard.design import sensitivity as sn
    path = write_model(tmp_path)
    code, out, err = run_cli("sensitivity", path, "--speed", 0, "--json",
                             "--plot", tmp_path / "s.png")
    assert code == 0, err
    doc = json.loads(out)
    assert sorted(doc["lines"]) == ["left.left_135", "left.left_45", "right.right_135",
                                    "right.right_45"]
    for line in doc["lines"].values():
        assert line["zone"] == sn.iso_zone(line["peak"])
        assert line["peak_db"] == pytest.approx(20 * math.log10(line["peak"]), rel=1e-12)
    # symmetric rotor, identical lines: the four peaks are equal (1e-6: round-off of eig)
    peaks = [line["peak"] for line in doc["lines"].values()]
    assert max(peaks) == pytest.approx(min(peaks), rel=1e-6)
    # the largest singular value of the MIMO sensitivity bounds each SISO one from above
    assert doc["mimo_peak"] >= max(peaks) * (1 - 1e-9)
    # equivalent stiffness and damping at 1X (Figure 2.13): closed form of the PD line
    k_i, k_x = stiffnesses(path)
    code, out, err = run_cli("sensitivity", path, "--speed", 6000, "--json")
    line = json.loads(out)["lines"]["left.left_45"]
    w = 2 * math.pi * 100.0   # 6000 rpm
    h = (-k_i * (KP + KD * 1j * w / (1 + 1j * w / (2 * math.pi * FD)))
         / (1 + 1j * w / (2 * math.pi * FA)) - k_x)
    assert line["stiffness_at_1x_N_per_m"] == pytest.approx(h.real, rel=1e-10)
    assert line["damping_at_1x_N_s_per_m"] == pytest.approx(h.imag / w, rel=1e-10)


def test_stability_map_command_controller_map_matches_the_analytic_abscissa(tmp_path):
    path = write_model(tmp_path)
    k_i, k_x = stiffnesses(path)
    spec = tmp_path / "map.toml"
    spec.write_text(f"""
model = "{path.name}"
kind = "controller"
speed = "0 rpm"
[controller]
x = {{ parameter = "controllers.pd.proportional_gain", start = 2500, stop = 9000, points = 3 }}
y = {{ parameter = "controllers.pd.derivative_gain", start = -1.0, stop = 6.0, points = 3 }}
""")
    code, out, err = run_cli("stability-map", spec, "--scheduler", "serial", "--no-progress",
                             "--out", tmp_path / "map.nc", "--plot", tmp_path / "map.png")
    assert code == 0, err
    import xarray as xr
    with xr.open_dataset(tmp_path / "map.nc") as data:
        abscissa = data["spectral_abscissa"].values
        kp_values = data["proportional_gain"].values
        kd_values = data["derivative_gain"].values
    for i, kp in enumerate(kp_values):
        for j, kd in enumerate(kd_values):
            h, filters = bearing_polynomial(k_i, k_x, kp, kd)
            poles = []
            for inertia, arm in ((MASS, 1.0), (DIAMETRAL, HALF_SPAN)):
                poles += list(np.roots(np.polyadd(np.polymul([inertia, 0, 0], filters),
                                                  2 * arm**2 * h)))
            # the integrators of K_I = 0 (poles at 0) and the undamped flexible modes (Re = 0)
            # make the abscissa at least 0; eig of this stiff A (|A| ~ 1e14 1/s^2 entries from
            # the 1e7 rad/s bending modes) has round-off ~1e-3 1/s on those: abs = 1e-2
            expected = max(max(np.real(poles)), 0.0)
            assert abscissa[i, j] == pytest.approx(expected, rel=1e-6, abs=1e-2), (kp, kd)
    # the grid holds unstable points (K_D < 0 or K_P too low), where the check is sharp
    assert np.sum(abscissa > 1.0) >= 3
    # --resume: forget one row of the file, resume, get the same map back
    from onboard.design import sweep
    partial = sweep.read(tmp_path / "map.nc")
    partial["done"][0, :] = False
    partial["spectral_abscissa"][0, :] = np.nan
    partial["done"] = partial["done"].astype("int8")
    partial.to_netcdf(tmp_path / "map.nc")
    code, out, err = run_cli("stability-map", spec, "--scheduler", "serial", "--no-progress",
                             "--out", tmp_path / "map.nc", "--resume")
    assert code == 0, err
    with xr.open_dataset(tmp_path / "map.nc") as data:
        np.testing.assert_array_equal(data["spectral_abscissa"].values, abscissa)


def test_stability_map_command_base_rotation_at_zero_amplitude(tmp_path):
    # with no base rotation A is constant, Phi(T) = expm(A T) and the largest multiplier is
    # exp(alpha T) with alpha the spectral abscissa (Magnus is exact for constant A: 1e-8)
    path = write_model(tmp_path, integral=2.0e4)
    spec = tmp_path / "floquet.toml"
    spec.write_text(FLOQUET_SPEC.format(model=path.name))
    code, out, err = run_cli("stability-map", spec, "--workers", 2, "--no-progress",
                             "--out", tmp_path / "f.nc", "--plot", tmp_path / "f.png")
    assert code == 0, err
    from onboard.design.base_rotation import HarmonicBaseRotation
    from onboard.design.study import load
    _, system, linearizer = load(path, base_motion=HarmonicBaseRotation("y"))
    alpha = np.max(np.linalg.eigvals(linearizer.linearise({}, speed=6000 * math.pi / 30)
                                     .state_matrix).real)
    import xarray as xr
    with xr.open_dataset(tmp_path / "f.nc") as data:
        mu = data["largest_multiplier"].values
        f = data["frequency"].values
    np.testing.assert_allclose(mu[:, 0], np.exp(alpha / f), rtol=1e-8)
    assert np.all(np.isfinite(mu))


def test_bad_input_gives_one_line_and_exit_code_2(tmp_path):
    code, out, err = run_cli("campbell", tmp_path / "missing.toml", "--speeds", "0:1000:3")
    assert code == 2 and err.count("\n") == 1 and "missing.toml" in err
    path = write_model(tmp_path)
    code, out, err = run_cli("campbell", path, "--speeds", "0:1000")
    assert code == 2 and "START:STOP:N" in err
    code, out, err = run_cli("modal", path, "--speed", 0, "--set", "no.such.parameter=1")
    assert code == 2 and "no.such.parameter" in err
    spec = tmp_path / "bad.toml"
    spec.write_text(f'model = "{path.name}"\nkind = "banana"\n')
    code, out, err = run_cli("stability-map", spec)
    assert code == 2 and "kind" in err
