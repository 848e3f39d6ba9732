"""Brent's bounded scalar minimisation (golden section with parabolic steps), the algorithm
of scipy's ``minimize_scalar(method="bounded")`` (scipy 1.17.1,
``scipy/optimize/_optimize.py``, ``_minimize_scalar_bounded``, after Forsythe, Malcolm and
Moler's ``fmin``), step for step on plain floats: the same iterates and result, without the
per-call and per-iteration overhead (numpy scalar operations, option checks, the result
object), which dominated the linear screen's |S| peak refinement
(:meth:`design.optimise.constraints.ModalSensitivity.peaks`). tests/test_tune_restart.py
checks it against scipy's, bit for bit.
"""

from __future__ import annotations

import math

_SQRT_EPS = math.sqrt(2.2e-16)
_GOLDEN = 0.5 * (3.0 - math.sqrt(5.0))


def _sign(value: float) -> float:
    """np.sign(value) + (value == 0): +1 for 0."""
    return -1.0 if value < 0 else 1.0


def bounded_minimum(func, lower: float, upper: float, xatol: float = 1e-5,
                    maxiter: int = 500) -> tuple[float, float]:
    """(x, func(x)) of the minimum of ``func`` on [lower, upper] to ``xatol``."""
    a, b = lower, upper
    fulc = a + _GOLDEN * (b - a)
    nfc, xf = fulc, fulc
    rat = e = 0.0
    fx = func(xf)
    num = 1
    ffulc = fnfc = fx
    xm = 0.5 * (a + b)
    tol1 = _SQRT_EPS * abs(xf) + xatol / 3.0
    tol2 = 2.0 * tol1
    while abs(xf - xm) > (tol2 - 0.5 * (b - a)):
        golden = True
        if abs(e) > tol1:                         # parabolic fit
            golden = False
            r = (xf - nfc) * (fx - ffulc)
            q = (xf - fulc) * (fx - fnfc)
            p = (xf - fulc) * q - (xf - nfc) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = abs(q)
            r = e
            e = rat
            if abs(p) < abs(0.5 * q * r) and p > q * (a - xf) and p < q * (b - xf):
                rat = (p + 0.0) / q
                x = xf + rat
                if (x - a) < tol2 or (b - x) < tol2:
                    rat = tol1 * _sign(xm - xf)
            else:
                golden = True
        if golden:                                # golden-section step
            e = a - xf if xf >= xm else b - xf
            rat = _GOLDEN * e
        x = xf + _sign(rat) * max(abs(rat), tol1)
        fu = func(x)
        num += 1
        if fu <= fx:
            if x >= xf:
                a = xf
            else:
                b = xf
            fulc, ffulc = nfc, fnfc
            nfc, fnfc = xf, fx
            xf, fx = x, fu
        else:
            if x < xf:
                a = x
            else:
                b = x
            if fu <= fnfc or nfc == xf:
                fulc, ffulc = nfc, fnfc
                nfc, fnfc = x, fu
            elif fu <= ffulc or fulc == xf or fulc == nfc:
                fulc, ffulc = x, fu
        xm = 0.5 * (a + b)
        tol1 = _SQRT_EPS * abs(xf) + xatol / 3.0
        tol2 = 2.0 * tol1
        if num >= maxiter:
            break
    return xf, fx
