"""Impact of a rigid mass on a Hunt-Crossley contact (seed eq. 2.89 - 2.90).

The rebound velocity ratio of a mass m hitting f = k delta^n (1 + chi delta_dot) is
measured by integrating the impact (scipy DOP853, rtol 1e-10, separation event at
delta = 0) and compared with the coefficient of restitution e that chi was built from.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from onboard.codegen.tdb import normal_laws as nl


def rebound_ratio(restitution, impact_velocity, model, stiffness=1e10, mass=3.25,
                  exponent=1.5):
    chi = nl.restitution_damping_factor(restitution, impact_velocity, model)

    def rhs(t, y):
        return [y[1], -float(nl.hunt_crossley(y[0], y[1], stiffness, chi, exponent)) / mass]

    def separation(t, y):
        return y[0]
    separation.terminal, separation.direction = True, -1
    # contact duration scales as (m/k)^(2/5) v0^(-1/5) (Hertz); 20 of them is plenty
    t_end = 20 * (mass / stiffness) ** 0.4 * impact_velocity ** -0.2
    sol = solve_ivp(rhs, (0.0, t_end), [1e-15, impact_velocity], method="DOP853",
                    events=separation, rtol=1e-10, atol=1e-15)
    assert sol.status == 1, "no separation"
    return -sol.y_events[0][0][1] / impact_velocity


SPEEDS = (0.01, 0.05, 0.2, 0.5)   # m/s: the seed's range of validity (< 500 mm/s)


@pytest.mark.parametrize("restitution", [0.3, 0.5, 0.7, 0.9, 0.97])
@pytest.mark.parametrize("speed", SPEEDS)
def test_exact_model_reproduces_restitution(restitution, speed):
    """Default ('exact'): within 2 % (we measure < 1e-6) over e 0.3 - 0.97 and 0.01 - 0.5 m/s."""
    assert rebound_ratio(restitution, speed, "exact") == pytest.approx(restitution, rel=0.02)


def test_exact_model_independent_of_stiffness_exponent_and_mass():
    """The phase-plane solution does not involve k, n, m: check with other values."""
    for k, n, m in ((1e7, 1.0, 1.0), (3e9, 1.5, 20.0)):
        assert rebound_ratio(0.6, 0.1, "exact", k, m, n) == pytest.approx(0.6, rel=0.02)


@pytest.mark.parametrize("model, valid_from", [("hunt_crossley", 0.9),
                                               ("lankarani_nikravesh", 0.9),
                                               ("flores", 0.8)])
def test_which_approximation_reproduces_restitution(model, valid_from):
    """Which closed form reproduces e within 2 %? Measured rebound/e - 1:
    hunt_crossley (seed_notes' alpha = (1-e)/v0): +1.0 % at 0.9, +4.1 % at 0.8, +33 % at 0.5;
    lankarani_nikravesh (3(1-e^2)/(4 v0)): +1.5 % at 0.9, +5.9 % at 0.8, +45 % at 0.5;
    flores (8(1-e)/(5 e v0)): -0.7 % at 0.9, -1.4 % at 0.8, -2.4 % at 0.7, -5.9 % at 0.5.
    So each holds within 2 % only from ``valid_from`` up, and all err on one side; the test
    also checks that they fail below (so the table above stays true)."""
    for e in (valid_from, 0.95, 0.99):
        for v in (0.01, 0.5):
            assert rebound_ratio(e, v, model) == pytest.approx(e, rel=0.02)
    assert abs(rebound_ratio(0.5, 0.1, model) / 0.5 - 1.0) > 0.02


def test_rebound_never_pulls():
    """During the whole impact (e = 0.3, the most damped case) the force stays >= 0."""
    chi = nl.restitution_damping_factor(0.3, 0.5)
    for d in np.linspace(0.0, 1e-5, 50):
        for v in np.linspace(-0.5, 0.5, 21):
            assert float(nl.hunt_crossley(d, v, 1e10, chi)) >= 0.0
