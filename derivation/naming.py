"""Names of the derived terms (eq. 2.4 / A.1) from the monomials of the base-motion scalars.

Matrices: the coefficient of q_ddot is ``M``; of q_dot, Omega -> ``C_g`` and any other
monomial -> ``C_bm_<monomial>``; of q, Omega_dot -> ``K_Omega_dot`` and any other monomial
-> ``K_bm_<monomial>``. Monomial tokens: omega_x -> wx (wy, wz), omega_x_dot -> wx_dot,
Omega, Omega_dot; products of base angular velocities are written together (omega_x
omega_z -> ``wxwz``, omega_x^2 -> ``wx2``), other factors are joined by ``_``, so the seed's
names come out: C_bm_wy, K_bm_wy_dot, K_bm_Omega_wy, K_bm_wx2, K_bm_wxwz, ...

Forces: the forcing of one monomial of the base kinematics is a vector ``F_<family>_<monomial>``
with family ``g`` (gravity), ``bm`` (base motion), ``mu`` (unbalance, spin only) and
``mu_bm`` (unbalance with base motion); e.g. ``F_bm_x0_ddot`` multiplies x0_ddot.
"""

from __future__ import annotations

import sympy as sp

_TOKENS = {
    "omega_x": "wx", "omega_y": "wy", "omega_z": "wz",
    "omega_x_dot": "wx_dot", "omega_y_dot": "wy_dot", "omega_z_dot": "wz_dot",
    "Omega": "Omega", "Omega_dot": "Omega_dot",
    "g_x": "gx", "g_y": "gy", "g_z": "gz",
}
_ORDER = ["Omega", "Omega_dot", "omega_x", "omega_y", "omega_z", "omega_x_dot", "omega_y_dot",
          "omega_z_dot", "x0", "y0", "z0", "x0_dot", "y0_dot", "z0_dot", "x0_ddot", "y0_ddot",
          "z0_ddot", "cos_psi", "sin_psi", "g_x", "g_y", "g_z"]


def monomial_factors(mono):
    """[(symbol name, power)] of a monomial of base symbols, in a fixed order."""
    powers = mono.as_powers_dict() if mono != 1 else {}
    items = [(str(k), int(v)) for k, v in powers.items()]
    return sorted(items, key=lambda kv: _ORDER.index(kv[0]))


def monomial_name(mono):
    parts = []
    rates = ""
    for name, power in monomial_factors(mono):
        tok = _TOKENS.get(name, name)
        if name in ("omega_x", "omega_y", "omega_z"):
            rates += tok + ("2" if power == 2 else "") if power <= 2 else tok + str(power)
            continue
        if rates:
            parts.append(rates)
            rates = ""
        parts.append(tok + (str(power) if power > 1 else ""))
    if rates:
        parts.append(rates)
    return "_".join(parts)


def monomial_expression(mono):
    """The monomial as Python source in the argument names of force_coefficients."""
    if mono == 1:
        return "1"
    out = []
    for name, power in monomial_factors(mono):
        arg = {"g_x": "gravity_x", "g_y": "gravity_y", "g_z": "gravity_z"}.get(name, name)
        out.append(arg if power == 1 else f"{arg}**{power}")
    return "*".join(out)


def matrix_name(kind, mono):
    if kind == "qdd":
        assert mono == 1, mono
        return "M"
    if kind == "qd":
        return "C_g" if mono == sp.Symbol("Omega", real=True) else "C_bm_" + monomial_name(mono)
    if mono == 1:
        return "K_e"
    if mono == sp.Symbol("Omega_dot", real=True):
        return "K_Omega_dot"
    return "K_bm_" + monomial_name(mono)


def force_name(mono, unbalance=False):
    names = {n for n, _ in monomial_factors(mono)}
    if names & {"g_x", "g_y", "g_z"}:
        family = "g"
    elif unbalance:
        family = "mu" if names <= {"Omega", "Omega_dot", "cos_psi", "sin_psi"} else "mu_bm"
    else:
        family = "bm"
    return f"F_{family}_" + monomial_name(mono)
