"""``onboard import-ross``: rotors saved by ROSS (``Rotor.save``, ROSS 2.3.0 and 3.1.0) become
onboard model files with the same lateral dynamics.

Oracle: ROSS's own natural frequencies wn (rad/s), computed by ROSS when the fixtures were
made (tests/data/ross/make_fixtures.py, run in throwaway environments with ROSS installed)
and stored next to each rotor file: ``wn`` of the saved rotor at 0 and 500 rad/s,
``wn_refined`` on ROSS's mesh refined 8 times, ``wn_without_shear`` of the same rotor with
ROSS's shear_effects = false. onboard's frequencies are |lambda| of the eigenvalues of the
state matrix of the imported model's engine linearised at the same speed
(codegen.rhs.build_system + simulate.linearise; the modes with Im lambda > 0), ascending, as
ROSS's wn = |lambda|. ROSS is not needed to run these tests.

Element formulation: with shear removed from both (ROSS's shear_effects = false, onboard's
shear coefficient 1e12) the two agree to 1e-8 on every stored mode, so geometry, materials,
inertias, bearings and axes are mapped exactly. With shear, onboard's Timoshenko element is
not ROSS's: on a simply supported 90 mm x 1 m solid steel shaft, onboard's 4th frequency
converges under mesh refinement to 1.27 % below the exact Timoshenko-beam value, ROSS's
to it (1.6e-4 at 80 elements); docs/ross_import.md has the table. So the 0.1 % comparison
covers the three lowest mode pairs (measured at most 3.7e-4, the stepped hollow rotor),
where the shear formulation costs less than that.
"""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from onboard.cli import main
from onboard.codegen.assembly import assemble_model
from onboard.errors import InputError
from onboard.codegen.model.load import model_from_dict
from onboard.codegen.model.ross_import import import_ross, ross_to_model_text
from onboard.codegen.rhs import build_system
from onboard.simulate.linearise import Linearizer

DATA = Path(__file__).parent / "data" / "ross"
CYLINDRICAL = ["ross2_example", "ross3_example", "ross2_stepped_hollow", "ross3_stepped_hollow"]
TAPERED = ["ross2_tapered", "ross3_tapered"]
LOWEST = 6  # the three lowest mode pairs (forward and backward whirl, or x and z)


def reference(stem: str) -> dict:
    return json.loads((DATA / f"{stem}.json").read_text())


def imported(stem: str, **options) -> dict:
    """The parsed onboard model file imported from the ROSS fixture ``stem``."""
    return tomllib.loads(import_ross(DATA / f"{stem}.toml", **options))


def onboard_frequencies(data: dict, speeds) -> dict[str, np.ndarray]:
    """{speed (rad/s) as ROSS's JSON key: ascending |lambda| (rad/s) of the modes with
    Im lambda > 0} of the engine of the model ``data``, linearised at each speed."""
    linearizer = Linearizer(build_system(model_from_dict(data)))
    out = {}
    for speed in speeds:
        eigenvalues = np.linalg.eigvals(linearizer.linearise(speed=float(speed)).state_matrix)
        out[speed] = np.sort(np.abs(eigenvalues[eigenvalues.imag > 1e-6]))
    return out


def undamped_frequencies(data: dict) -> np.ndarray:
    """Ascending sqrt of the eigenvalues (rad/s) of K x = omega^2 M x of the model ``data`` at
    rest: assembled shaft and discs (codegen.assembly) plus the bearing springs through the
    interpolation rows of their stations; exact for an undamped rotor at zero speed, and much
    cheaper than the engine for a fine mesh."""
    model = model_from_dict(data)
    rotor = assemble_model(model, extra_positions=[b.position for b in model.linear_bearings])
    stiffness = rotor.matrices["K_e"].copy()
    for bearing in model.linear_bearings:
        rows = rotor.interpolation(bearing.position)[:2]
        stiffness += rows.T @ np.diag([bearing.stiffness_x, bearing.stiffness_z]) @ rows
    eigenvalues = np.linalg.eigvals(np.linalg.solve(rotor.matrices["M"], stiffness))
    return np.sqrt(np.sort(eigenvalues.real))


@pytest.mark.parametrize("stem, oracle", [(stem, "wn") for stem in CYLINDRICAL]
                         + [(stem, "wn_refined") for stem in TAPERED])
def test_lowest_modes_equal_ross_within_a_tenth_of_a_percent(stem, oracle):
    # tolerance 0.1 % (issue 16) on the three lowest pairs, at 0 and 500 rad/s; measured at
    # most 3.3e-5 (rotor_example) and 3.7e-4 (stepped hollow). A tapered element becomes 8
    # cylindrical pieces (mid-length diameters); ROSS's own coarse mesh is 1.8 % off its 8
    # times refined mesh there, so the oracle is the refined one (measured at most 4.9e-4)
    ross = reference(stem)[oracle]
    ours = onboard_frequencies(imported(stem), ross)
    for speed, wn in ross.items():
        np.testing.assert_allclose(ours[speed][:LOWEST], wn[:LOWEST], rtol=1e-3)


@pytest.mark.parametrize("stem", CYLINDRICAL)
def test_every_stored_mode_equals_ross_with_the_consistent_element(stem):
    # the importer writes [shaft] element = "timoshenko" (ROSS's element, Nelson 1980: shear
    # in every matrix): every stored mode (16 - 18) at 0 and 500 rad/s within 0.1 % (issue
    # 16); measured 3.9e-9 (rotor_example) and 1.1e-9 (stepped hollow): the same element.
    # With element = "seed_hermite" the higher modes were 5.8e-3 and 1.8e-2 off.
    data = imported(stem)
    assert data["shaft"]["element"] == "timoshenko"
    ross = reference(stem)["wn"]
    ours = onboard_frequencies(data, ross)
    for speed, wn in ross.items():
        np.testing.assert_allclose(ours[speed][:len(wn)], wn, rtol=1e-6)


@pytest.mark.parametrize("stem", CYLINDRICAL)
def test_without_shear_every_mode_equals_ross(stem):
    # oracle: ROSS with shear_effects = false; onboard with shear coefficient 1e12 (its shear
    # factor 12 E I / (k_S G S l^2) becomes ~1e-12): same Euler-Bernoulli element with
    # rotary inertia and gyroscopy. Tolerance 1e-7; measured ~2e-9 (eigenvalue round-off)
    data = imported(stem)
    for section in data["shaft"]["sections"]:
        section["shear_coefficient"] = 1e12
    ross = reference(stem)["wn_without_shear"]
    ours = onboard_frequencies(data, ross)
    for speed, wn in ross.items():
        np.testing.assert_allclose(ours[speed][:len(wn)], wn, rtol=1e-7)


def timoshenko_simply_supported(n: int, length, diameter, density, young, shear, kappa) -> float:
    """n-th bending frequency (rad/s, lower branch) of a simply supported uniform solid
    Timoshenko beam: with k = n pi / L, S = pi d^2 / 4, I = pi d^4 / 64, omega^2 is the
    smaller root of (rho^2 I / (kappa G)) omega^4
    - (rho S + rho I k^2 (1 + E / (kappa G))) omega^2 + E I k^4 = 0."""
    k = n * math.pi / length
    area, moment = math.pi * diameter**2 / 4, math.pi * diameter**4 / 64
    roots = np.roots([density**2 * moment / (kappa * shear),
                      -(density * area + density * moment * k**2 * (1 + young / (kappa * shear))),
                      young * moment * k**4])
    return math.sqrt(min(roots.real))


def test_ross_converges_to_the_timoshenko_beam_and_onboard_meets_it_on_the_first_mode():
    # validates the oracle, and measures the element formulation difference of the module
    # docstring. 90 mm x 1 m solid steel (E 211 GPa, G 81.2 GPa, Cowper's kappa) on 1e13 N/m
    # end springs (rotations free). ROSS's mesh refined to 80 elements: at most 1.6e-4 off
    # the closed form for n = 1..4 (tolerance 3e-4). onboard on the same 80 elements: n = 1
    # -7.2e-5 (tolerance 1e-4); n = 2, 3, 4 measured -1.1e-3, -4.7e-3, -1.3e-2 and not
    # asserted (docs/ross_import.md): onboard's kinetic energy uses the Hermite slopes
    # (derivation/shaft.py), so its limit is not the Timoshenko beam. The fine mesh is solved
    # on the assembled M and K (undamped, at rest), checked against the engine on 10 elements.
    young, shear = 211e9, 81.2e9
    nu = young / (2 * shear) - 1
    exact = [timoshenko_simply_supported(n, 1.0, 0.09, 7810.0, young, shear,
                                         6 * (1 + nu) / (7 + 6 * nu)) for n in (1, 2, 3, 4)]
    record = reference("ross3_simply_supported")
    np.testing.assert_allclose(record["wn_refined"]["0"][:8:2], exact, rtol=3e-4)
    data = imported("ross3_simply_supported")
    data["shaft"]["sections"][0]["elements"] *= record["refine"]
    assert onboard_frequencies(imported("ross3_simply_supported"), ["0"])["0"][:8] == (
        pytest.approx(undamped_frequencies(imported("ross3_simply_supported"))[:8], rel=1e-9))
    ours = undamped_frequencies(data)
    assert ours[0] == pytest.approx(exact[0], rel=1e-4)
    assert ours[1] == pytest.approx(exact[0], rel=1e-4)


@pytest.mark.parametrize("stem", CYLINDRICAL + TAPERED)
def test_mesh_has_ross_nodes_and_items_sit_on_them(stem):
    ross = tomllib.loads((DATA / f"{stem}.toml").read_text())
    shaft = sorted((t for k, t in ross.items() if k.startswith("ShaftElement_")),
                   key=lambda t: t["n"])
    ross_nodes = np.concatenate([[0.0], np.cumsum([t["L"] for t in shaft])])
    model = model_from_dict(imported(stem))
    nodes = np.array(model.shaft.node_positions)
    tapered = sum(t["odl"] != t["odr"] or t["idl"] != t["idr"] for t in shaft)
    assert nodes.size == ross_nodes.size + 7 * tapered  # 8 pieces per tapered element
    for y in ross_nodes:
        assert np.min(np.abs(nodes - y)) < 1e-12
    items = list(model.discs) + list(model.linear_bearings)
    ross_items = [t for k, t in ross.items() if k.split("_")[0] in ("DiskElement", "BearingElement")]
    assert sorted(i.position for i in items) == sorted(ross_nodes[t["n"]] for t in ross_items)
    mass = sum(t["m"] for k, t in ross.items() if k.startswith("DiskElement_"))
    assert sum(d.mass for d in model.discs) == mass


def test_bearing_axes_map_ross_x_y_to_onboard_x_z():
    model = model_from_dict(imported("ross3_stepped_hollow"))
    bearing = model.linear_bearings[0]
    assert (bearing.stiffness_x, bearing.stiffness_z) == (6e7, 4e7)  # kxx, kyy
    assert (bearing.damping_x, bearing.damping_z) == (2e3, 1.5e3)  # cxx, cyy


@pytest.mark.parametrize("name", ["example", "stepped_hollow", "tapered"])
def test_ross_2_and_3_layouts_give_the_same_model(name):
    two = import_ross(DATA / f"ross2_{name}.toml", name="rotor").splitlines()
    three = import_ross(DATA / f"ross3_{name}.toml", name="rotor").splitlines()
    assert "ROSS 2.3.0" in two[0] and "ROSS 3.1.0" in three[0]
    assert two[1:] == three[1:]


def test_json_rotor_file_reads_as_its_toml(tmp_path):
    data = tomllib.loads((DATA / "ross3_stepped_hollow.toml").read_text())
    rotor = tmp_path / "ross3_stepped_hollow.json"
    rotor.write_text(json.dumps(data))
    assert import_ross(rotor) == import_ross(DATA / "ross3_stepped_hollow.toml").replace(
        "stepped_hollow.toml", "stepped_hollow.json")


@pytest.mark.parametrize("stem, field, words", [
    ("ross2_speed_dependent", "BearingElement_Bearing 0.kxx", "independent of speed"),
    ("ross3_speed_dependent", "BearingElement_Bearing 0.kxx", "independent of speed"),
    ("ross2_cross_coupled", "BearingElement_Bearing 0.kxy", "direct stiffness"),
    ("ross3_cross_coupled", "BearingElement_Bearing 0.kxy", "direct stiffness"),
    ("ross2_support_mass", "PointMass_Point Mass 0.n", "support node"),
    ("ross3_support_mass", "PointMass_Point Mass 0.n", "support node"),
])
def test_what_onboard_cannot_hold_is_refused_in_one_line(stem, field, words):
    with pytest.raises(InputError) as error:
        import_ross(DATA / f"{stem}.toml")
    assert error.value.field == field and words in error.value.expected
    assert "\n" not in str(error.value) and f"{stem}.toml" in str(error.value)


def _edited(edit):
    data = tomllib.loads((DATA / "ross3_example.toml").read_text())
    edit(data)
    return data


SHAFT0 = "ShaftElement_Shaft Element 0"


@pytest.mark.parametrize("edit, field", [
    (lambda d: d.update(ross_version="1.5.3"), "ross_version"),
    (lambda d: d["parameters"].update(alpha=0.5), "parameters.alpha"),
    (lambda d: d[SHAFT0].update(shear_effects=False), f"{SHAFT0}.shear_effects"),
    (lambda d: d[SHAFT0].update(rotary_inertia=False), f"{SHAFT0}.rotary_inertia"),
    (lambda d: d[SHAFT0].update(axial_force=1e3), f"{SHAFT0}.axial_force"),
    (lambda d: d[SHAFT0].update(idl=0.06), f"{SHAFT0}.idl"),
    (lambda d: d[SHAFT0].update(shear_method_calc="exact"), f"{SHAFT0}.shear_method_calc"),
    (lambda d: d["ShaftElement_Shaft Element 1"].update(n=0), "ShaftElement_Shaft Element 1.n"),
    (lambda d: d["ShaftElement_Shaft Element 5"].update(n=7), "ShaftElement_*.n"),
    (lambda d: d["DiskElement_Disk 0"].update(n=9), "DiskElement_Disk 0.n"),
    (lambda d: d["BearingElement_Bearing 1"].update(n_link=7), "BearingElement_Bearing 1.n_link"),
    (lambda d: d["BearingElement_Bearing 1"].update(myy=[2.0]), "BearingElement_Bearing 1.myy"),
    (lambda d: d["BearingElement_Bearing 1"].update(cyy=[-2.0]), "BearingElement_Bearing 1.cyy"),
    (lambda d: d["DiskElement_Disk 1"].update(m=0.0), "DiskElement_Disk 1.m"),
    (lambda d: d[SHAFT0]["material"].pop("E"), f"{SHAFT0}.material.E"),
    (lambda d: d["ShaftElement_Shaft Element 3"]["material"].update(rho=7850.0),
     "ShaftElement_Shaft Element 3.material.name"),
    (lambda d: d.update({"SealElement_seal": {"n": 3}}), "SealElement_seal"),
])
def test_unsupported_ross_input_is_one_line_naming_the_element(edit, field):
    with pytest.raises(InputError) as error:
        ross_to_model_text(_edited(edit), file="rotor.toml")
    assert error.value.field == field
    assert "\n" not in str(error.value) and str(error.value).startswith("rotor.toml: ")


def test_axial_bearing_coefficients_are_dropped_with_a_comment():
    def axial(data):
        data["BearingElement_Bearing 0"]["kzz"] = [1e6]
    text = ross_to_model_text(_edited(axial))
    assert "# axial kzz = 1000000.0, czz = 0.0, mzz = 0.0 not imported" in text
    model_from_dict(tomllib.loads(text))


def test_cli_writes_the_model_and_refuses_bad_input_with_exit_code_2(tmp_path, capsys):
    out = tmp_path / "model.toml"
    assert main(["import-ross", str(DATA / "ross2_example.toml"), "-o", str(out)]) == 0
    assert out.read_text() == import_ross(DATA / "ross2_example.toml")
    assert main(["import-ross", str(DATA / "ross3_cross_coupled.toml")]) == 2
    message = capsys.readouterr().err.strip().splitlines()
    assert message[-1].startswith("onboard import-ross: error: ") and "kxy" in message[-1]
    assert main(["import-ross", str(DATA / "ross3_example.toml")]) == 0
    assert capsys.readouterr().out == import_ross(DATA / "ross3_example.toml")


def test_the_model_file_goes_into_a_new_directory(tmp_path):
    """`onboard import-ross ROTOR -o out/model.toml` creates out/ (the README's example)."""
    target = tmp_path / "out" / "model.toml"
    assert main(["import-ross", str(DATA / "ross2_example.toml"), "-o", str(target)]) == 0
    assert target.is_file()
