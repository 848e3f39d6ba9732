"""The classified Lagrange equations of one rotor section (disc, shaft slice, unbalance).

Cached, because the disc, the shaft and the tests all start from the same section
equations; see :mod:`derivation.energies` for the energies and :mod:`derivation.lagrange`
for the sorting into matrices and force vectors.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from . import energies, lagrange

mass, diametral, polar, y = sp.symbols("m I_d I_p y", real=True)
mass_radius, phase = sp.symbols("m_u_r_u eta", real=True)


@lru_cache(maxsize=None)
def rigid_section():
    """(matrices, forces) of a rigid axisymmetric section of (m, I_d, I_p) at y, with gravity."""
    T = energies.section_kinetic_energy(mass, diametral, polar, y)
    U = energies.gravity_potential(mass, y)
    return lagrange.classify(lagrange.lagrange_operator(T, U))


@lru_cache(maxsize=None)
def unbalance_section():
    """(matrices, forces) of the unbalance cross term (matrices must be empty)."""
    T = energies.unbalance_kinetic_energy(mass_radius, phase, y)
    return lagrange.classify(lagrange.lagrange_operator(T))
