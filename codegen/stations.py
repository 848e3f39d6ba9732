"""Axial stations of the rotor: Hermite interpolation of the FE displacement field.

Sensors, AMB actuators, TDB planes, discs and unbalances sit at axial positions y (m, in the
base frame R, measured from its origin O) that need not coincide with FE nodes. The rotor
displacement at any y is interpolated inside the element that contains y with the cubic
Hermite shape functions of the seed, eq. A.32 - A.34:

    u(s)     =  N1 u1 + N2 phi1 + N3 u2 + N4 phi2            (F^u of eq. A.33)
    w(s)     =  N1 w1 - N2 theta1 + N3 w2 - N4 theta2        (F^w of eq. A.33)
    theta(s) =  dw/ds,    phi(s) = -du/ds                    (eq. A.32)

with s = y - y_i the local abscissa in an element of length l. These are the Euler-Bernoulli
Hermite functions (the seed uses them also for its Timoshenko element); they are exact at
the nodes and C1 between elements, so a station that falls on a node gives the nodal DOFs.

The mesh of :mod:`codegen.assembly` also inserts nodes at the positions of discs, added
masses, unbalances and stations where that does not create a short element (see there), so
most stations are nodes; the interpolation keeps the others exact to the element's order.

Node DOF order is (u, w, theta, phi); node k owns global DOFs 4k .. 4k+3 (docs/ARCHITECTURE.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from onboard.errors import InputError

DOFS_PER_NODE = 4
#: row index of each component in the (4, n_dof) interpolation matrix
COMPONENTS = ("u", "w", "theta", "phi")


def hermite_functions(s: float, length: float) -> tuple[np.ndarray, np.ndarray]:
    """Values and first derivatives of N1..N4 of eq. A.34 at local abscissa ``s`` (m).

    Returns ``(N, dN)``, each of shape (4,); dN is d/ds (1/m for N1, N3; dimensionless for
    N2, N4).
    """
    l = float(length)
    N = np.array([
        1.0 - 3.0 * s**2 / l**2 + 2.0 * s**3 / l**3,
        -s + 2.0 * s**2 / l - s**3 / l**2,
        3.0 * s**2 / l**2 - 2.0 * s**3 / l**3,
        s**2 / l - s**3 / l**2,
    ])
    dN = np.array([
        -6.0 * s / l**2 + 6.0 * s**2 / l**3,
        -1.0 + 4.0 * s / l - 3.0 * s**2 / l**2,
        6.0 * s / l**2 - 6.0 * s**2 / l**3,
        2.0 * s / l - 3.0 * s**2 / l**2,
    ])
    return N, dN


def element_rows(s: float, length: float) -> np.ndarray:
    """(4, 8) matrix giving (u, w, theta, phi) at local abscissa ``s`` from the element DOFs
    (u1, w1, theta1, phi1, u2, w2, theta2, phi2) (eq. A.32 - A.33)."""
    N, dN = hermite_functions(s, length)
    rows = np.zeros((4, 8))
    # u row: <N1 0 0 N2 N3 0 0 N4>
    rows[0, [0, 3, 4, 7]] = [N[0], N[1], N[2], N[3]]
    # w row: <0 N1 -N2 0 0 N3 -N4 0>
    rows[1, [1, 2, 5, 6]] = [N[0], -N[1], N[2], -N[3]]
    # theta = dw/ds
    rows[2, [1, 2, 5, 6]] = [dN[0], -dN[1], dN[2], -dN[3]]
    # phi = -du/ds
    rows[3, [0, 3, 4, 7]] = [-dN[0], -dN[1], -dN[2], -dN[3]]
    return rows


def element_interpolation(node_positions, position: float, *, field: str = "position",
                          tolerance: float = 1e-9) -> tuple[int, np.ndarray]:
    """``(element, rows)``: the element that contains axial ``position`` (m) and its (4, 8)
    Hermite rows (eq. A.32 - A.33), so (u, w, theta, phi)(y) = rows @ delta[4 e : 4 e + 8].

    ``node_positions`` (m) must be strictly increasing. A position outside the rotor (beyond
    ``tolerance`` m) raises :class:`InputError` naming ``field``.
    """
    nodes = np.asarray(node_positions, dtype=float)
    if nodes.ndim != 1 or nodes.size < 2 or np.any(np.diff(nodes) <= 0.0):
        raise InputError(None, "mesh.node_positions", nodes.tolist(),
                         "at least two strictly increasing node positions in m")
    y = float(position)
    if not np.isfinite(y) or y < nodes[0] - tolerance or y > nodes[-1] + tolerance:
        raise InputError(None, field, y,
                         f"an axial position on the rotor, between {nodes[0]:g} and "
                         f"{nodes[-1]:g} m")
    y = min(max(y, nodes[0]), nodes[-1])
    element = int(np.searchsorted(nodes, y, side="right") - 1)
    element = min(max(element, 0), nodes.size - 2)
    length = nodes[element + 1] - nodes[element]
    return element, element_rows(y - nodes[element], length)


def interpolation_matrix(node_positions, position: float, *, field: str = "position",
                         tolerance: float = 1e-9) -> np.ndarray:
    """(4, 4 n_nodes) matrix T with (u, w, theta, phi)(y) = T @ delta at axial ``position``
    (m): the rows of :func:`element_interpolation` in the columns of their element."""
    element, rows = element_interpolation(node_positions, position, field=field,
                                          tolerance=tolerance)
    T = np.zeros((4, DOFS_PER_NODE * np.asarray(node_positions).size))
    T[:, DOFS_PER_NODE * element: DOFS_PER_NODE * element + 8] = rows
    return T


@dataclass(frozen=True)
class Station:
    """A named axial position where a force element reads motion and applies force.

    ``name`` is unique in a model (e.g. ``"DE.sensor"``), ``position`` in m along y.
    """

    name: str
    position: float

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise InputError(None, "station.name", self.name, "a non-empty name")
        if not np.isfinite(float(self.position)):
            raise InputError(None, f"station.{self.name}.position", self.position,
                             "a finite axial position in m")
