"""Shape functions of the two-node shaft element, symbolic.

* :func:`hermite`: the cubic Hermite functions N1..N4 of eq. A.34 and the interpolation
  matrix of eq. A.32 - A.33 for the fields (u, w, theta, phi), theta = dw/dy, phi = -du/dy.
  Used for the kinetic energy, as in Lalanne & Ferraris (Rayleigh beam kinetic energy).
* :func:`timoshenko_plane`: the shear-deformable ("interdependent") interpolation of one
  bending plane. Deflection v(s) and section rotation beta(s) are independent fields; the
  shape functions are the exact solutions of the homogeneous static Timoshenko equations
  E I beta'' + k_S G S (v' - beta) = 0 and (k_S G S (v' - beta))' = 0 with the nodal values
  (v1, beta1, v2, beta2). Their limit for vanishing shear factor a = 12 E I /(k_S G S l^2)
  is the Hermite interpolation of eq. A.34 (tested). Inserted into the bending + shear strain
  energy 1/2 int (E I beta'^2 + k_S G S (v' - beta)^2) ds they give the Lalanne & Ferraris
  stiffness with the (4 + a), (2 - a) terms and 1/(1 + a) factor (eq. A.58, with the area S
  restored in the shear factor: A.58 prints 12 E I/(G k_S l^2), which is not dimensionless).
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

s = sp.Symbol("s", real=True)           # local axial coordinate, 0 <= s <= l (m)
l = sp.Symbol("l", positive=True)       # element length (m)


def hermite_functions():
    """N1..N4 of eq. A.34 (as printed: N2 = -s + 2 s^2/l - s^3/l^2)."""
    n1 = 1 - 3 * s**2 / l**2 + 2 * s**3 / l**3
    n2 = -s + 2 * s**2 / l - s**3 / l**2
    n3 = 3 * s**2 / l**2 - 2 * s**3 / l**3
    n4 = s**2 / l - s**3 / l**2
    return n1, n2, n3, n4


def hermite():
    """4x8 matrix N(s) with (u, w, theta, phi)(s) = N(s) q (eq. A.32, A.33), DOF order
    (u1, w1, theta1, phi1, u2, w2, theta2, phi2)."""
    n1, n2, n3, n4 = hermite_functions()
    f_u = sp.Matrix([[n1, 0, 0, n2, n3, 0, 0, n4]])
    f_w = sp.Matrix([[0, n1, -n2, 0, 0, n3, -n4, 0]])
    return sp.Matrix.vstack(f_u, f_w, f_w.diff(s), -f_u.diff(s))


def timoshenko_plane(shear_factor):
    """Interdependent Timoshenko shape functions of one plane, nodal order
    (v1, beta1, v2, beta2), beta the section rotation with beta = v' when shear vanishes.

    Returns (N_v, N_beta), two 1x4 matrices of polynomials in s (v cubic, beta quadratic).
    ``shear_factor`` is a = 12 E I / (k_S G S l^2).
    """
    a = sp.symbols("c0:4")
    b = sp.symbols("d0:3")
    v = sum(a[k] * s**k for k in range(4))
    beta = sum(b[k] * s**k for k in range(3))
    # E I beta'' + k G S (v' - beta) = 0 with E I / (k G S) = a l^2 / 12; and
    # (v' - beta)' = 0 follows from it for polynomial fields (v' - beta is constant).
    ratio = shear_factor * l**2 / 12
    eqs = sp.Poly(sp.expand(ratio * beta.diff(s, 2) + v.diff(s) - beta), s).all_coeffs()
    nodal = sp.symbols("v1 beta1 v2 beta2")
    eqs += [v.subs(s, 0) - nodal[0], beta.subs(s, 0) - nodal[1],
            v.subs(s, l) - nodal[2], beta.subs(s, l) - nodal[3]]
    sol = sp.solve(eqs, (*a, *b), dict=True)[0]
    v_sol = sp.expand(v.subs(sol))
    beta_sol = sp.expand(beta.subs(sol))
    n_v = sp.Matrix([[sp.factor(v_sol.diff(n)) for n in nodal]])
    n_b = sp.Matrix([[sp.factor(beta_sol.diff(n)) for n in nodal]])
    return n_v, n_b


def integrate(expr, length=l):
    """Integral over 0 <= s <= length of a polynomial in s (term by term via sympy.Poly);
    the coefficients may be any expressions free of s. Returned expanded."""
    expr = sp.expand(expr)
    if expr == 0:
        return sp.Integer(0)
    poly = sp.Poly(expr, s)
    total = 0
    for (k,), coeff in poly.terms():
        total += coeff * length ** (k + 1) / (k + 1)
    return sp.expand(total)


@lru_cache(maxsize=None)
def hermite_pair_integral(a, b):
    """int_0^l N_a(s)^T N_b(s) ds (8x8) for the field rows a, b of :func:`hermite`."""
    n = hermite()
    return (n[a, :].T * n[b, :]).applyfunc(integrate)


@lru_cache(maxsize=None)
def hermite_moment(a, power):
    """int_0^l N_a(s)^T s^power ds (8x1) for the field row a of :func:`hermite`."""
    n = hermite()
    return (n[a, :].T * s**power).applyfunc(integrate)

