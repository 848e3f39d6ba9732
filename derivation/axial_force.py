"""Axial tension of a shaft on a moving base, for the geometric stiffness (replaces eq. A.51).

No SymPy at run time. A point of the shaft axis at y (q = 0) has the axial Galilean
acceleration (components in the base frame R, from a = r_dd + 2 w x r_d + w_d x r +
w x (w x r) of the base origin plus the point's own position)

    a_y(y) = a_Oy - y (omega_x^2 + omega_z^2),
    a_Oy = y0_ddot + 2 (omega_z x0_dot - omega_x z0_dot) + omega_z_dot x0 - omega_x_dot z0
           + omega_x omega_y x0 + omega_y omega_z z0 - y0 (omega_x^2 + omega_z^2),

so that with the gravity component g_y the axial line load on a shaft of mass mu = rho S per
unit length is f(y) = mu (g_y - a_y(y)) = mu (A + B y) (N/m) with the two scalars of
:func:`axial_load_factors`: A = g_y - a_Oy ("axial", m/s^2) and B = omega_x^2 + omega_z^2
("rotation", 1/s^2). Point masses m_p (discs) carry m_p (A + B y_p).

With the axial reaction at ``thrust_position`` (a node), the tension (positive in traction) is
N(y) = -Q(y) on the side y < thrust and N(y) = Q(end) - Q(y) on the side y > thrust,
Q(y) = total axial load on the part of the rotor left of y. Inside an element of length l,
N(s) = n0 + n1 s/l + n2 (s/l)^2 exactly, and its geometric stiffness is
n0 K_geo_0 + n1 K_geo_1 + n2 K_geo_2 (keys of :func:`derivation.elements.shaft`).
:func:`tension_coefficients` returns (n0, n1, n2) per element and per unit A and B.

Eq. A.51, rho S (l^2 - y^2)/2 M15 per omega_x^2 (and omega_z^2), is the special case of a
uniform shaft occupying 0 <= y <= l with l the *shaft* length (not the element length),
held axially at y = 0, no discs, no axial acceleration, and the tension taken constant over
each element at its first node (tests/test_derivation_geometric.py).
"""

from __future__ import annotations

from onboard.errors import InputError


def axial_load_factors(*, x0=0.0, y0=0.0, z0=0.0, x0_dot=0.0, z0_dot=0.0, y0_ddot=0.0,
                       omega_x=0.0, omega_y=0.0, omega_z=0.0, omega_x_dot=0.0,
                       omega_z_dot=0.0, gravity_y=0.0, **_ignored):
    """{"axial": g_y - a_Oy (m/s^2), "rotation": omega_x^2 + omega_z^2 (1/s^2)}; + - * only,
    so it works on floats and CasADi symbols. Keywords as derivation.elements.force_coefficients."""
    a_oy = (y0_ddot + 2 * (omega_z * x0_dot - omega_x * z0_dot) + omega_z_dot * x0
            - omega_x_dot * z0 + omega_x * omega_y * x0 + omega_y * omega_z * z0
            - y0 * (omega_x * omega_x + omega_z * omega_z))
    return {"axial": gravity_y - a_oy, "rotation": omega_x * omega_x + omega_z * omega_z}


def tension_coefficients(shaft_elements, point_masses=(), thrust_position=0.0):
    """Tension coefficients per element and per unit load factor.

    Parameters
    ----------
    shaft_elements : sequence of (position, length, mass_per_length) in m, m, kg/m, contiguous
        and sorted along y.
    point_masses : sequence of (position, mass) in m, kg, each at a node.
    thrust_position : axial position (m) of the axial reaction, at a node.

    Returns
    -------
    list of dicts {"axial": (n0, n1, n2), "rotation": (n0, n1, n2)}, N per unit A (kg) and
    per unit B (kg m), such that N(s) = A (n0 + n1 s/l + n2 (s/l)^2)_axial + B (...)_rotation.
    """
    elems = [(float(a), float(l), float(mu)) for a, l, mu in shaft_elements]
    if not elems:
        raise InputError(None, "shaft_elements", elems, "at least one shaft element")
    nodes = [elems[0][0]] + [a + l for a, l, _ in elems]
    tol = 1e-9 * max(1.0, max(abs(n) for n in nodes))
    for k, (a, l, mu) in enumerate(elems):
        if l <= 0 or mu < 0:
            raise InputError(None, f"shaft_elements[{k}]", (a, l, mu),
                             "a positive length and a non-negative mass per length")
        if abs(a - nodes[k]) > tol:
            raise InputError(None, f"shaft_elements[{k}].position", a,
                             f"contiguous elements (previous element ends at {nodes[k]} m)")

    def at_node(field, y):
        if min(abs(y - n) for n in nodes) > tol:
            raise InputError(None, field, y, "an axial position at a node of the shaft mesh")

    at_node("thrust_position", thrust_position)
    points = []
    for k, (y, m) in enumerate(point_masses):
        at_node(f"point_masses[{k}].position", float(y))
        points.append((float(y), float(m)))

    def load_left(y_node, family):
        """Q at a node y (point loads at y included when they are left of the next element)."""
        total = 0.0
        for a, l, mu in elems:
            b = min(a + l, y_node)
            if b > a:
                total += mu * ((b * b - a * a) / 2 if family == "rotation" else (b - a))
        for yp, m in points:
            if yp <= y_node + tol:
                total += m * (yp if family == "rotation" else 1.0)
        return total

    out = []
    for a, l, mu in elems:
        coeffs = {}
        for family in ("axial", "rotation"):
            # load left of the section at s (0 < s < l): Q(a) incl. point loads at a, plus
            # the element's own load: mu (a l xi + l^2 xi^2 / 2) or mu l xi
            q_a = load_left(a, family)
            q_end = load_left(nodes[-1], family)
            n1 = -(mu * a * l if family == "rotation" else mu * l)
            n2 = -(mu * l * l / 2 if family == "rotation" else 0.0)
            far_side = a >= thrust_position - tol
            n0 = (q_end - q_a) if far_side else -q_a
            coeffs[family] = (n0, n1, n2)
        out.append(coeffs)
    return out
