"""design/optimise/verify.py: the full shock train scored per shock window, and the fine
linear check, against the search's own evaluation of the same design."""

import numpy as np
import pytest

from onboard.design.optimise.evaluate import Evaluator
from onboard.design.optimise.problem import load_problem
from onboard.design.optimise.verify import fine_linear_check, shock_train_check
from tune_problems import RIG_SHOCK, objective, rig_problem, variable


@pytest.fixture(scope="module")
def evaluator(tmp_path_factory):
    text = rig_problem(
        variable("controllers.augmented_pid.proportional_gain", "1900 A/m", "2700 A/m"),
        f'[[load_cases]]\nname = "shock"\nscenario = "{RIG_SHOCK}"\nend = "3.1 s"\n'
        'shock_windows = "80 ms"\n',
        objective("peak_contact_load", "100 N", tdb="DE"),
        objective("peak_contact_load", "100 N", tdb="NDE"),
        '[constraints]\nspeeds = ["0 rpm", "9500 rpm"]\nspeed_points = 3\n'
        'current_saturation = "report"\namb_load_capacity = false\ntdb_static_capacity = false\n')
    f = tmp_path_factory.mktemp("verify") / "problem.toml"
    f.write_text(text)
    return Evaluator(load_problem(f))


def test_shock_train_matches_the_search_on_its_shocks(evaluator):
    """Shocks 1 - 3 of the 11 s train (settled start at 0) carry the same peaks as the 3.1 s
    load case scored by the search (both start from the levitated equilibrium at t = 0; the
    adaptive steps agree until 3.1 s, so to the solver's tolerance: 1e-6 relative); the train
    has ten shocks and the rig's unbalance phase repeats every three (158.33 rev between
    shocks: 1/3 rev advance), so shock k + 3 repeats shock k within 1 %."""
    values = {"controllers.augmented_pid.proportional_gain": 1950.0}
    check = shock_train_check(evaluator, "shock", values)
    assert check["status"] == "completed" and len(check["shocks"]) == 10
    objectives, _, _ = evaluator.transient(values)
    for tdb in ("DE", "NDE"):
        first_three = max(check["peaks"][tdb][:3])
        assert first_three == pytest.approx(objectives[f"peak_contact_load.shock.{tdb}"], rel=1e-6)
        peaks = np.asarray(check["peaks"][tdb])
        assert np.allclose(peaks[3:6], peaks[:3], rtol=0.01)
    low, high = check["coil_current"]
    assert 0.0 <= low <= high <= 3.0 + 1e-9          # the coils are clipped to their range


def test_fine_linear_check_equals_the_screen_on_its_grid(evaluator):
    values = {"controllers.augmented_pid.proportional_gain": 1950.0}
    g, details = evaluator.linear_constraints(values)
    fine = fine_linear_check(evaluator, values, [0.0, 4750.0, 9500.0])
    assert fine["sensitivity_peak"] == pytest.approx(details["sensitivity_peak"], rel=1e-9)
    assert fine["spectral_abscissa"] == pytest.approx(details["spectral_abscissa"], rel=1e-9)
    assert set(fine["line_peaks"]) == {"DE.DE_45", "DE.DE_135", "NDE.NDE_45", "NDE.NDE_135"}
