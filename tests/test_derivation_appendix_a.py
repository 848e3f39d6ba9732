"""Every Appendix A matrix and vector of the seed against the derivation.

The seed's matrices are typed here as printed (upper triangles, "SYM"/"ANTISYM" completion
as printed beside them). Where they agree the test asserts exact (symbolic) equality; where
they differ it asserts that the print differs and pins the derived form as the printed
formula with the correction written out, which docs/errata.md explains. The derived forms
are independently confirmed by tests/test_derivation_independent.py (Newton-Euler).
"""

import sympy as sp
import pytest

from onboard.derivation import disc as disc_sym
from onboard.derivation import lagrange as lg
from onboard.derivation import shaft as shaft_sym
from onboard.derivation import unbalance as unbalance_sym

L = shaft_sym.l
rho, S, I, y_i = shaft_sym.rho, shaft_sym.S, shaft_sym.I, shaft_sym.y_i


def upper(rows, symmetric=True):
    """8x8 from the printed upper triangle (row i starts at the diagonal)."""
    m = sp.zeros(8, 8)
    for i, row in enumerate(rows):
        for k, v in enumerate(row):
            m[i, i + k] = v
    for i in range(8):
        for j in range(i):
            m[i, j] = m[j, i] if symmetric else -m[j, i]
    return m


l2 = L**2
M2 = upper([[36, 0, 0, -3 * L, -36, 0, 0, -3 * L], [36, 3 * L, 0, 0, -36, 3 * L, 0],
            [4 * l2, 0, 0, -3 * L, -l2, 0], [4 * l2, 3 * L, 0, 0, -l2], [36, 0, 0, 3 * L],
            [36, -3 * L, 0], [4 * l2, 0], [4 * l2]]) / (30 * L)                      # A.53
M4 = upper([[0, 36, 3 * L, 0, 0, -36, 3 * L, 0], [0, 0, -3 * L, -36, 0, 0, -3 * L],
            [0, -4 * l2, -3 * L, 0, 0, l2], [0, 0, 3 * L, l2, 0], [0, 36, -3 * L, 0],
            [0, 0, 3 * L], [0, -4 * l2], [0]]) / (30 * L)                             # A.55 (SYM)
M5 = upper([[0, -36, -3 * L, 0, 0, 36, -3 * L, 0], [0, 0, -3 * L, -36, 0, 0, -3 * L],
            [0, -4 * l2, -3 * L, 0, 0, l2], [0, 0, -3 * L, -l2, 0], [0, -36, 3 * L, 0],
            [0, 0, 3 * L], [0, -4 * l2], [0]], symmetric=False) / (30 * L)            # A.56
M6 = upper([[0, 156, 22 * L, 0, 0, 54, -13 * L, 0], [0, 0, 22 * L, -54, 0, 0, -13 * L],
            [0, 4 * l2, -13 * L, 0, 0, -3 * l2], [0, 0, -13 * L, 3 * l2, 0], [0, 156, -22 * L, 0],
            [0, 0, -22 * L], [0, 4 * l2], [0]], symmetric=False) * L / 420            # A.57
M10 = upper([[0] * 8, [-156, -22 * L, 0, 0, -54, 13 * L, 0], [-4 * l2, 0, 0, -13 * L, 3 * l2, 0],
             [0] * 5, [0] * 4, [-156, 22 * L, 0], [-4 * l2, 0], [0]]) * L / 420        # A.61
M11_printed = upper([[-36, 0, 0, 3 * L, 36, 0, 0, 3 * L], [0] * 7, [0] * 6,
                     [-4 * l2, -3 * L, 0, 0, l2], [-36, 0, 0, -3 * L], [0] * 3, [0] * 2,
                     [0]]) / (30 * L)                                                  # A.62
M12 = upper([[-156, 0, 0, 22 * L, -54, 0, 0, -13 * L], [0] * 7, [0] * 6,
             [-4 * l2, 13 * L, 0, 0, 3 * l2], [-156, 0, 0, -22 * L], [0] * 3, [0] * 2,
             [-4 * l2]]) * L / 420                                                     # A.63
M13 = upper([[0] * 8, [-36, -3 * L, 0, 0, 36, -3 * L, 0], [-4 * l2, 0, 0, 3 * L, l2, 0],
             [0] * 5, [0] * 4, [-36, 3 * L, 0], [-4 * l2, 0], [0]]) / (30 * L)         # A.64
M14 = upper([[0, 156, 22 * L, 0, 0, 54, -13 * L, 0], [0, 0, -22 * L, 54, 0, 0, 13 * L],
             [0, -4 * l2, 13 * L, 0, 0, 3 * l2], [0, 0, -13 * L, 3 * l2, 0], [0, 156, -22 * L, 0],
             [0, 0, 22 * L], [0, -4 * l2], [0]]) * L / 420                             # A.65 (SYM)
M15 = upper([[36, 0, 0, -3 * L, -36, 0, 0, -3 * L], [36, 3 * L, 0, 0, -36, 3 * L, 0],
             [4 * l2, 0, 0, -3 * L, -l2, 0], [4 * l2, 3 * L, 0, 0, -l2], [36, 0, 0, 3 * L],
             [36, -3 * L, 0], [4 * l2, 0], [4 * l2]]) / (30 * L)                       # A.66


def is_zero(m):
    return m.applyfunc(sp.simplify) == sp.zeros(*m.shape)


@pytest.fixture(scope="module")
def shaft_terms():
    return shaft_sym.derive()[0]


@pytest.fixture(scope="module")
def M1(shaft_terms):
    # M1 (translational mass pattern) is not printed in the seed; L&F's matrix is checked in
    # tests/test_derivation_classical.py, so M_tr / (rho S) is used for A.48.
    return shaft_terms["M_tr"] / (rho * S)


@pytest.mark.parametrize("name, printed", [
    ("M_ro", lambda M1: rho * I * M2),                              # A.40
    ("C_g", lambda M1: 2 * rho * I * M5),                           # A.41
    ("C_bm_wy", lambda M1: 2 * rho * S * M6),                       # A.42
    ("K_Omega_dot", lambda M1: rho * I * M5 - rho * I * M4),        # A.44
    ("K_bm_wy_dot", lambda M1: rho * S * M6 - rho * I * M4),        # A.45
    ("K_bm_Omega_wy", lambda M1: 2 * rho * I * M2),                 # A.46
    ("K_bm_wy2", lambda M1: -(rho * S * M1 - rho * I * M2)),        # A.48
    ("K_bm_wz2", lambda M1: rho * S * M12 + rho * I * M13),         # A.49
    ("K_bm_wxwz", lambda M1: rho * S * M14 - rho * I * M4),         # A.50
])
def test_shaft_matrix_agrees_with_appendix_a(shaft_terms, M1, name, printed):
    assert is_zero(shaft_terms[name] - printed(M1)), name


def test_shaft_k_bm_wx2_a47_a62_misprint(shaft_terms):
    """A.47 with M11 as printed (A.62) has 0 at (8, 8); the derivation gives -4 l^2/(30 l)
    there, the phi2 counterpart of the -4 l^2 at (4, 4) (rotary inertia rho I times
    (I_d - I_p) / I_d = -1 on phi for a rotation about x, as on phi1)."""
    printed = rho * S * M10 + rho * I * M11_printed
    assert not is_zero(shaft_terms["K_bm_wx2"] - printed)
    corrected = M11_printed.copy()
    corrected[7, 7] = -4 * l2 / (30 * L)
    assert is_zero(shaft_terms["K_bm_wx2"] - (rho * S * M10 + rho * I * corrected))


def test_geometric_stiffness_unit_tension_is_m15(shaft_terms):
    """A.51 uses M15 (A.66) as the geometric stiffness per unit tension: it equals K_geo_0."""
    assert is_zero(shaft_terms["K_geo_0"] - M15)


def _seed_kinematics():
    x0, y0, z0 = lg.X0
    x0d, y0d, z0d = lg.X0_dot
    x0dd, y0dd, z0dd = lg.X0_ddot
    wx, wy, wz, wxd, wyd, wzd = lg.wx, lg.wy, lg.wz, lg.wx_dot, lg.wy_dot, lg.wz_dot
    ax = x0dd + 2 * z0d * wy - 2 * y0d * wz + z0 * (wyd + wx * wz) - y0 * (wzd - wx * wy) \
        - x0 * (wy**2 + wz**2)
    az = z0dd + 2 * y0d * wx - 2 * x0d * wy + y0 * (wxd + wy * wz) - x0 * (wyd - wx * wz) \
        - z0 * (wx**2 + wy**2)
    return ax, az, wx, wy, wz, wxd, wyd, wzd


def total(terms, coeff, prefix):
    out = None
    for name, vec in terms.items():
        if name.startswith(prefix):
            out = vec * coeff[name] if out is None else out + vec * coeff[name]
    return out


def test_shaft_force_a52_misprints():
    """A.52 as printed differs from the derivation in three ways; with them corrected the two
    agree exactly: (1) V3, V4 (A.69, A.70) are first moments about node 1, so the element's
    position y_i must add y_i V2, y_i V1; (2) the last term reads
    + I V6 (omega_z_dot + 2 Omega omega_z + omega_x omega_y) but is
    - rho I V6 (omega_z_dot + 2 Omega omega_x + omega_x omega_y); (3) V1 and V5 have 8
    entries, (6, 0, 0, -l, 6, 0, 0, l) l/12 and (0, -1, 0, 0, 0, 1, 0, 0)."""
    terms, coeff = shaft_sym.derive()
    ax, az, wx, wy, wz, wxd, wyd, wzd = _seed_kinematics()
    W = lg.Omega
    V1 = L / 12 * sp.Matrix([6, 0, 0, -L, 6, 0, 0, L])
    V2 = L / 12 * sp.Matrix([0, 6, L, 0, 0, 6, -L, 0])
    V3 = L**2 / 120 * sp.Matrix([0, 18, 4 * L, 0, 0, 42, -6 * L, 0])
    V4 = L**2 / 120 * sp.Matrix([18, 0, 0, -4 * L, 42, 0, 0, 6 * L])
    V5 = sp.Matrix([0, -1, 0, 0, 0, 1, 0, 0])
    V6 = sp.Matrix([1, 0, 0, 0, -1, 0, 0, 0])
    derived = total(terms, coeff, "F_bm_")
    printed = (-rho * S * V1 * ax - rho * S * V2 * az - rho * S * V3 * (wxd + wy * wz)
               + rho * S * V4 * (wzd - wx * wy) - rho * I * V5 * (wxd - 2 * W * wz - wy * wz)
               + I * V6 * (wzd + 2 * W * wz + wx * wy))
    assert not is_zero(derived - printed)
    corrected = (-rho * S * V1 * ax - rho * S * V2 * az
                 - rho * S * (V3 + y_i * V2) * (wxd + wy * wz)
                 + rho * S * (V4 + y_i * V1) * (wzd - wx * wy)
                 - rho * I * V5 * (wxd - 2 * W * wz - wy * wz)
                 - rho * I * V6 * (wzd + 2 * W * wx + wx * wy))
    assert is_zero((derived - corrected).applyfunc(sp.expand))


def test_disc_matrices_agree_with_appendix_a():
    terms, _ = disc_sym.derive()
    m, Id, Ip = disc_sym.m, disc_sym.I_d, disc_sym.I_p
    printed = {
        "M_tr": sp.diag(m, m, 0, 0),                                                  # A.17
        "M_ro": sp.diag(0, 0, Id, Id),                                                # A.18
        "C_g": sp.Matrix([[0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, -Ip], [0, 0, Ip, 0]]),  # A.19
        "C_bm_wy": sp.Matrix([[0, 2 * m, 0, 0], [-2 * m, 0, 0, 0],
                              [0, 0, 0, -(Ip - 2 * Id)], [0, 0, Ip - 2 * Id, 0]]),    # A.20
        "K_Omega_dot": sp.Matrix([[0] * 4, [0] * 4, [0] * 4, [0, 0, Ip, 0]]),         # A.21
        "K_bm_wy_dot": sp.Matrix([[0, m, 0, 0], [-m, 0, 0, 0], [0, 0, 0, Id],
                                  [0, 0, Ip - Id, 0]]),                               # A.22
        "K_bm_Omega_wy": sp.diag(0, 0, Ip, Ip),                                       # A.23
        "K_bm_wx2": sp.diag(0, -m, 0, -(Ip - Id)),                                    # A.24
        "K_bm_wy2": sp.diag(-m, -m, Ip - Id, Ip - Id),                                # A.25
        "K_bm_wz2": sp.diag(-m, 0, -(Ip - Id), 0),                                    # A.26
        "K_bm_wxwz": sp.Matrix([[0, m, 0, 0], [m, 0, 0, 0], [0, 0, 0, Ip - Id],
                                [0, 0, Ip - Id, 0]]),                                 # A.27
    }
    for name, mat in printed.items():
        assert is_zero(terms[name] - mat), name
    assert set(n for n in terms if not n.startswith("F_")) == set(printed) | {"M"}


def test_disc_force_agrees_with_a16():
    terms, coeff = disc_sym.derive()
    m, Id, Ip, yd = disc_sym.m, disc_sym.I_d, disc_sym.I_p, disc_sym.y_d
    ax, az, wx, wy, wz, wxd, wyd, wzd = _seed_kinematics()
    W = lg.Omega
    e = [sp.Matrix([1 if j == i else 0 for j in range(4)]) for i in range(4)]
    printed = (-m * e[0] * ax - m * e[1] * az - yd * m * e[1] * (wxd + wy * wz)
               + yd * m * e[0] * (wzd - wx * wy) - Id * e[2] * (wxd + wy * wz)
               - Id * e[3] * (wzd - wx * wy) - Ip * e[3] * (W * wx + wx * wy)
               + Ip * e[2] * (W * wz + wy * wz))                                       # A.16, A.28
    assert is_zero((total(terms, coeff, "F_bm_") - printed).applyfunc(sp.expand))


def test_unbalance_vectors_agree_with_a3_to_a10_in_u_w():
    """u, w entries of every unbalance vector equal A.3 and A.5 - A.10 (A.6's second label
    'c1' read as the sine vector); the derivation adds theta/phi entries (moments of the
    axial inertial load on the eccentric mass) that the seed omits, see errata."""
    terms, coeff = unbalance_sym.derive()
    mr, eta = unbalance_sym.mass_radius, unbalance_sym.eta
    c, s = sp.cos(eta), sp.sin(eta)
    W, Wd = lg.Omega, lg.Omega_dot
    wx, wy, wz, wyd = lg.wx, lg.wy, lg.wz, lg.wy_dot
    cp, sn = lg.cos_psi, lg.sin_psi
    seed = {  # scalar monomial: (cos vector, sin vector), u and w entries
        W**2: ((s, c), (c, -s)),                 # A.3
        wyd: ((-c, s), (s, c)),                  # A.5
        W * wy: ((2 * s, 2 * c), (2 * c, -2 * s)),  # A.6
        wx**2: ((0, c), (0, -s)),                # A.7
        wy**2: ((s, c), (c, -s)),                # A.8
        wz**2: ((s, 0), (c, 0)),                 # A.9
        wx * wz: ((-c, -s), (s, -c)),            # A.10
    }
    found = {}
    for name, vec in terms.items():
        mono = coeff[name]
        for trig, idx in ((cp, 0), (sn, 1)):
            if mono.has(trig):
                found.setdefault(sp.simplify(mono / trig), [None, None])[idx] = vec
    for mono, (vc, vs) in seed.items():
        assert mono in found, mono
        dc, ds = found[mono]
        assert is_zero(dc[:2, 0] - mr * sp.Matrix(vc)), (mono, "cos")
        assert is_zero(ds[:2, 0] - mr * sp.Matrix(vs)), (mono, "sin")
    # A.2 has no Omega_dot terms; the derivation has the tangential force of eq. A.5's form
    assert Wd in found
    assert is_zero(found[Wd][0][:2, 0] - mr * sp.Matrix([-c, s]))
    # the monomials beyond A.4 all carry the axial acceleration of the mass
    extra = set(found) - set(seed) - {Wd}
    base = tuple(str(coordinate) for coordinate in lg.X0)   # x0, y0, z0 and their rates
    assert extra
    for mono in extra:
        assert any(str(symbol).startswith(base) for symbol in mono.free_symbols), mono
        u_w = found[mono][0][:2, 0]
        assert is_zero(u_w), mono   # they act on theta, phi only
