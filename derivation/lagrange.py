"""Lagrange's equations (eq. 2.2) of a section Lagrangian, sorted into named terms.

For a Lagrangian density L(f, f_dot, t) that is at most quadratic in the section fields
f = (u, w, theta, phi), the Lagrange operator
``E(f) = d/dt(dT/df_dot) - dT/df + dU/df`` is linear in (f_ddot, f_dot, f) plus a forcing
term. With the equations written M q_dd + C q_d + K q = F (docs/ARCHITECTURE.md), this
module returns, for each monomial of the base-motion scalars (Omega, omega_y, omega_x^2,
...), the 4x4 coefficient matrices of f_ddot, f_dot and f, and the forcing
F = -E(0) split into monomials of the base kinematics.

Because the shape functions of an element do not depend on time, the element equations are
``integral N(y)^T E(N(y) q) dy``: each density matrix A becomes integral N^T A N dy and each
density force vector becomes integral N^T a(y) dy (see :mod:`derivation.shaft`).
"""

from __future__ import annotations

import sympy as sp

from . import kinematics as kin

# Plain symbols that replace the functions of time after differentiation.
Omega, Omega_dot = sp.symbols("Omega Omega_dot", real=True)
wx, wy, wz = sp.symbols("omega_x omega_y omega_z", real=True)
wx_dot, wy_dot, wz_dot = sp.symbols("omega_x_dot omega_y_dot omega_z_dot", real=True)
X0 = sp.symbols("x0 y0 z0", real=True)
X0_dot = sp.symbols("x0_dot y0_dot z0_dot", real=True)
X0_ddot = sp.symbols("x0_ddot y0_ddot z0_ddot", real=True)
cos_psi, sin_psi = sp.symbols("cos_psi sin_psi", real=True)

#: the scalar symbols of the base kinematics, in the order of ``force_coefficients``
BASE_SYMBOLS = (*X0, *X0_dot, *X0_ddot, wx, wy, wz, wx_dot, wy_dot, wz_dot,
                Omega, Omega_dot, cos_psi, sin_psi)

q_sym = sp.symbols("f_u f_w f_theta f_phi", real=True)
qd_sym = sp.symbols("fd_u fd_w fd_theta fd_phi", real=True)
qdd_sym = sp.symbols("fdd_u fdd_w fdd_theta fdd_phi", real=True)


def _to_plain(expr):
    t = kin.t
    rep = {}
    for f, s, sd, sdd in zip(kin.SECTION_DOFS, q_sym, qd_sym, qdd_sym):
        rep[f.diff(t, 2)] = sdd
        rep[f.diff(t)] = sd
        rep[f] = s
    for f, s, sd, sdd in zip((kin.x0, kin.y0, kin.z0), X0, X0_dot, X0_ddot):
        rep[f.diff(t, 2)] = sdd
        rep[f.diff(t)] = sd
        rep[f] = s
    for f, s, sd in zip((kin.omega_x, kin.omega_y, kin.omega_z), (wx, wy, wz),
                        (wx_dot, wy_dot, wz_dot)):
        rep[f.diff(t)] = sd
        rep[f] = s
    rep[kin.spin_angle.diff(t, 2)] = Omega_dot
    rep[kin.spin_angle.diff(t)] = Omega
    rep[kin.spin_speed.diff(t)] = Omega_dot
    rep[kin.spin_speed] = Omega
    rep[sp.cos(kin.spin_angle)] = cos_psi
    rep[sp.sin(kin.spin_angle)] = sin_psi
    # substitute highest derivatives first
    ordered = sorted(rep.items(), key=lambda kv: -sp.count_ops(kv[0]))
    out = expr
    for old, new in ordered:
        out = out.subs(old, new)
    return sp.expand(out)


def lagrange_operator(kinetic, potential=0):
    """E_i = d/dt(dT/df_i_dot) - dT/df_i + dU/df_i for the four section fields (plain symbols)."""
    t = kin.t
    out = []
    for f in kin.SECTION_DOFS:
        fd = f.diff(t)
        e = sp.diff(sp.diff(kinetic, fd), t) - sp.diff(kinetic, f) + sp.diff(potential, f)
        out.append(_to_plain(e))
    return out


def _monomials(expr, gens):
    """Split ``expr`` (polynomial in ``gens``) into {monomial: coefficient}."""
    if expr == 0:
        return {}
    poly = sp.Poly(expr, *gens)
    out = {}
    for powers, coeff in poly.terms():
        mono = sp.Mul(*[g**p for g, p in zip(gens, powers)])
        out[mono] = out.get(mono, 0) + coeff
    return out


def classify(equations):
    """Sort the section equations into matrices and forces.

    Returns ``(matrices, forces)``. ``matrices[(kind, monomial)]`` is a 4x4 sympy Matrix
    (kind: 'qdd', 'qd' or 'q'; monomial: a product of base symbols, 1 for none) such that
    E contains ``monomial * matrix * f^(kind)``. ``forces[monomial]`` is a 4x1 Matrix with
    F = -E(f = 0) = sum monomial * vector.
    """
    gens_state = (*qdd_sym, *qd_sym, *q_sym)
    matrices: dict = {}
    forces: dict = {}
    for i, e in enumerate(equations):
        by_state = _monomials(e, gens_state)
        for state_mono, coeff in by_state.items():
            if state_mono == 1:
                for bm, c in _monomials(coeff, BASE_SYMBOLS + (
                        sp.Symbol("g_x", real=True), sp.Symbol("g_y", real=True),
                        sp.Symbol("g_z", real=True))).items():
                    vec = forces.setdefault(bm, sp.zeros(4, 1))
                    vec[i] -= c
                continue
            (sym,) = state_mono.free_symbols
            if sym in qdd_sym:
                kind, j = "qdd", qdd_sym.index(sym)
            elif sym in qd_sym:
                kind, j = "qd", qd_sym.index(sym)
            else:
                kind, j = "q", q_sym.index(sym)
            assert sp.degree(state_mono, sym) == 1, "equations must be linear in the DOFs"
            for bm, c in _monomials(coeff, BASE_SYMBOLS).items():
                mat = matrices.setdefault((kind, bm), sp.zeros(4, 4))
                mat[i, j] += c
    matrices = {k: v.applyfunc(sp.expand) for k, v in matrices.items() if v != sp.zeros(4, 4)}
    forces = {k: v.applyfunc(sp.expand) for k, v in forces.items() if v != sp.zeros(4, 1)}
    return matrices, forces
