"""Symbolic force vectors of a discrete unbalance (eq. A.2 - A.10).

A point mass m_u at radius r_u in the spinning section at axial position y_u (m), at the
phase eta (rad) measured like the spin angle psi from the base z axis towards x (the mass is
at (r_u sin(psi + eta), y_u, r_u cos(psi + eta)) for a centred rotor, eq. A.3). Only the
product m_u r_u (kg m) enters (see :mod:`derivation.energies`).

The derived forces replace eq. A.2 (which lacks the tangential Omega_dot force of a variable
spin speed) and complete A.4 - A.10 (which lack the theta/phi moments of the axial inertial
load on the eccentric mass); see docs/errata.md.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from . import naming, section

mass_radius, eta, y_u = sp.symbols("m_u_r_u eta y_u", real=True)
ARGUMENTS = {mass_radius: "mass_radius", eta: "phase", y_u: "position"}


@lru_cache(maxsize=None)
def derive():
    matrices, forces = section.unbalance_section()
    assert not matrices, "the unbalance model contributes forces only"
    subs = {section.mass_radius: mass_radius, section.phase: eta, section.y: y_u}
    out, coeff = {}, {}
    for mono, vec in forces.items():
        name = naming.force_name(mono, unbalance=True)
        out[name] = vec.subs(subs).applyfunc(sp.factor)
        coeff[name] = mono
    return out, coeff
