"""Linearity map (seed Figure 2.10) against closed forms.

Eq. 2.17 written here by hand (independent of codegen.amb), with D = L/mu_r + 2 g0,
c = cos(alpha), K = 4 c mu0 S N^2:
    f_nl = K [(I0 - i)^2 / (D - 2 x c)^2 - (I0 + i)^2 / (D + 2 x c)^2]
At i = 0, with r = 2 x c / D: f_nl = K I0^2 4 r / (D^2 (1 - r^2)^2) and k_x x = K I0^2 4 r / D^2,
so deviation = (1 - r^2)^2 - 1; |deviation| = 10 % at r = sqrt(1 - sqrt(0.9)).
At x = 0: f_nl = -4 K I0 i / D^2 = k_i i exactly, deviation 0.
"""

import math

import numpy as np
import pytest

from onboard.errors import InputError
from onboard.codegen.model.schema import Electromagnet
from onboard.design import linearity

# seed Table 4.2 (academic_rig.md)
MAGNET = Electromagnet(pole_angle=math.pi / 8, pole_area=233e-6, turns=138, air_gap=0.432e-3,
                       relative_permeability=5000.0, iron_path_length=0.114)
I0 = 1.0
D = MAGNET.iron_path_length / MAGNET.relative_permeability + 2 * MAGNET.air_gap
C = math.cos(MAGNET.pole_angle)
K = 4 * C * MAGNET.vacuum_permeability * MAGNET.pole_area * MAGNET.turns**2


def eq_2_17(x, i):
    return K * ((I0 - i)**2 / (D - 2 * x * C)**2 - (I0 + i)**2 / (D + 2 * x * C)**2)


def eq_2_18(x, i):
    k_i = -4 * K * I0 / D**2            # eq. 2.19
    k_x = 8 * C * K * I0**2 / D**3      # eq. 2.20, I_W = 0
    return k_i * i + k_x * x


def test_generic_map_on_a_cubic_spring():
    # f_nl = a x + b x^3, f_l = a x: deviation = -b x^2 / (a + b x^2), limit at x^2 = a / (9 b)
    a, b = 2.0e5, 4.0e12
    x = np.linspace(-1e-4, 1e-4, 401)
    data = linearity.deviation_map(lambda x, i: a * x + b * x**3 + 0 * i,
                                   lambda x, i: a * x + 0 * i, x, [-1.0, 0.0, 1.0])
    expected = -b * x**2 / (a + b * x**2)
    np.testing.assert_allclose(data["deviation"].values[1], expected, rtol=1e-12, atol=1e-15)
    lo, hi = linearity.linear_range(data, 0.0)
    # linear interpolation of a smooth function on a 0.5 um grid: 1e-3 relative
    assert hi == pytest.approx(math.sqrt(a / (9 * b)), rel=1e-3)
    assert lo == pytest.approx(-math.sqrt(a / (9 * b)), rel=1e-3)


def test_seed_rig_linearity_limits_through_codegen_amb(tmp_path):
    x = np.linspace(-150e-6, 150e-6, 601)
    currents = np.linspace(-2.0, 2.0, 81)
    data = linearity.amb_linearity_map(MAGNET, I0, x, currents)
    hand = linearity.deviation_map(eq_2_17, eq_2_18, x, currents)
    # codegen.amb implements the same equations: agreement to round-off
    np.testing.assert_allclose(data["deviation"].values, hand["deviation"].values,
                               rtol=1e-9, atol=1e-12)
    # the printed rig figures: k_i = -104.8 N/A, k_x = 2.18e5 N/m (academic_rig.md)
    assert data.attrs["current_stiffness"] == pytest.approx(-104.8, rel=1e-3)
    assert data.attrs["negative_stiffness"] == pytest.approx(2.18e5, rel=5e-3)
    # along i = 0: deviation = (1 - r^2)^2 - 1
    r = 2 * x * C / D
    row = data["deviation"].sel(current=0.0).values
    np.testing.assert_allclose(row, (1 - r**2)**2 - 1, rtol=1e-9, atol=1e-12)
    lo, hi = linearity.linear_range(data, 0.0)
    x_limit = D / (2 * C) * math.sqrt(1 - math.sqrt(0.9))
    assert hi == pytest.approx(x_limit, rel=1e-3)   # 0.5 um grid on ~109 um: interpolation
    assert lo == pytest.approx(-x_limit, rel=1e-3)
    assert x_limit == pytest.approx(108.7e-6, rel=1e-3)  # about the 100 um TDB clearance
    # along x = 0 the two laws coincide exactly
    column = data["deviation"].sel(displacement=0.0, method="nearest").values
    assert np.max(np.abs(column)) < 1e-12
    assert data["linear"].sel(displacement=0.0, method="nearest").values.all()
    path = tmp_path / "linearity.png"
    linearity.plot(data, path)
    assert path.stat().st_size > 10_000


def test_bad_input():
    with pytest.raises(InputError):
        linearity.deviation_map(eq_2_17, eq_2_18, [0.0], [0.0, 1.0])
    with pytest.raises(InputError):
        linearity.deviation_map(eq_2_17, eq_2_18, [0.0, 1e-5], [0.0, 1.0], limit=10.0)
