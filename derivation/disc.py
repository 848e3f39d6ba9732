"""Symbolic matrices and force vectors of the rigid symmetric disc (eq. A.12 - A.28).

The disc is a rigid, axisymmetric section of mass m (kg), diametral inertia I_d and polar
inertia I_p (kg m^2) at the axial position y_d (m) of the base frame; its equations are the
section equations of :mod:`derivation.section` evaluated at y = y_d.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from . import naming, section

m, I_d, I_p, y_d = sp.symbols("m I_d I_p y_d", real=True)
ARGUMENTS = {m: "mass", I_d: "diametral_inertia", I_p: "polar_inertia", y_d: "position"}


@lru_cache(maxsize=None)
def derive():
    matrices, forces = section.rigid_section()
    subs = {section.mass: m, section.diametral: I_d, section.polar: I_p, section.y: y_d}
    out, coeff = {}, {}
    for (kind, mono), dens in matrices.items():
        name = naming.matrix_name(kind, mono)
        out[name] = dens.subs(subs).applyfunc(sp.factor)
        coeff[name] = mono
        if kind == "qdd":
            out["M_tr"] = dens.applyfunc(lambda e: e.coeff(section.mass)) * m
            out["M_ro"] = dens.applyfunc(lambda e: e.coeff(section.diametral)) * I_d
            coeff["M_tr"] = coeff["M_ro"] = mono
    for mono, vec in forces.items():
        name = naming.force_name(mono)
        out[name] = vec.subs(subs).applyfunc(sp.factor)
        coeff[name] = mono
    return out, coeff
