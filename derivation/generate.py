"""Write (or check) the generated numeric code in ``derivation/generated`` and the listing.

``onboard derive`` calls :func:`write`; ``onboard derive --check`` calls :func:`check`;
``onboard derive --latex FILE`` calls :func:`listing`. The generated files are plain Python
+ numpy, deterministic (same bytes on every run: sorted names, SymPy's canonical printing).
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import sympy as sp

from . import disc, naming, shaft, shaft_timoshenko, unbalance

GENERATED_DIR = Path(__file__).resolve().parent / "generated"

HEADER = '''"""{title}

GENERATED FILE - DO NOT EDIT. Made by ``onboard derive`` (derivation/generate.py) from the
SymPy derivation in derivation/; regenerate with ``onboard derive`` and check with
``onboard derive --check``.
"""

# fmt: off
# flake8: noqa
'''

ELEMENTS = {
    "shaft": (shaft, "Two-node Timoshenko shaft element on a moving base: matrices and force vectors."),
    "shaft_timoshenko": (shaft_timoshenko, "Consistent two-node Timoshenko shaft element (shear-dependent shape "
                         "functions in every term) on a moving base: matrices and force vectors."),
    "disc": (disc, "Rigid symmetric disc on a moving base: matrices and force vectors."),
    "unbalance": (unbalance, "Discrete unbalance on a moving base: force vectors."),
}


def _rename(expr, arguments):
    # xreplace: an exact symbol-for-symbol swap (subs' simultaneous substitution gives the
    # same tree and took most of the time on the large entries)
    return expr.xreplace({sym: sp.Symbol(name, real=True) for sym, name in arguments.items()})


def _source(expr, form=sp.factor):
    """Python text of one entry; ``form`` the canonical form (a module's SOURCE_FORM)."""
    text = sp.sstr(form(expr) if expr != 0 else expr)
    return text


def _element_source(key):
    module, title = ELEMENTS[key]
    terms, _ = module.derive()
    args = list(module.ARGUMENTS.values())
    # local variables computed first from the arguments (e.g. the shear factor), if any
    local_values = getattr(module, "LOCALS", ())
    names = dict(module.ARGUMENTS)
    names.update({symbol: name for symbol, name, _ in local_values})
    lines = [HEADER.format(title=title), "import numpy as np", "from numpy import cos, sin", "", ""]
    lines.append(f"def {key}_terms({', '.join(args)}):")
    lines.append(f'    """Named terms of the {key} element (see derivation.elements); arguments in SI units."""')
    for _, name, expr in local_values:
        lines.append(f"    {name} = {_source(_rename(expr, module.ARGUMENTS))}")
    form = getattr(module, "SOURCE_FORM", sp.factor)
    lines.append("    out = {}")
    for name in sorted(terms):
        mat = _rename(terms[name], names)
        rows = []
        for i in range(mat.rows):
            entries = ", ".join(_source(mat[i, j], form) for j in range(mat.cols))
            rows.append(f"        [{entries}],")
        if mat.cols == 1:
            entries = ", ".join(_source(mat[i, 0], form) for i in range(mat.rows))
            lines.append(f"    out[{name!r}] = np.array([{entries}], dtype=float)")
        else:
            lines.append(f"    out[{name!r}] = np.array([")
            lines.extend(rows)
            lines.append("    ], dtype=float)")
    lines.append("    return out")
    lines.append("")
    return "\n".join(lines)


def _coefficients_source():
    matrix_coeffs = {}
    force_coeffs = {}
    for key, (module, _) in ELEMENTS.items():
        terms, coeff = module.derive()
        for name, mono in coeff.items():
            expr = naming.monomial_expression(mono)
            table = force_coeffs if name.startswith("F_") else matrix_coeffs
            if table.get(name, expr) != expr:
                raise RuntimeError(f"{name}: two coefficients {table[name]} and {expr}")
            table[name] = expr
    for power in range(3):
        matrix_coeffs.pop(f"K_geo_{power}", None)
    args = ["x0", "y0", "z0", "x0_dot", "y0_dot", "z0_dot", "x0_ddot", "y0_ddot", "z0_ddot",
            "omega_x", "omega_y", "omega_z", "omega_x_dot", "omega_y_dot", "omega_z_dot",
            "Omega", "Omega_dot", "cos_psi", "sin_psi", "gravity_x", "gravity_y", "gravity_z"]
    lines = [HEADER.format(title="Scalars multiplying each derived matrix and force vector (eq. A.1)."), ""]
    lines.append("MATRIX_COEFFICIENTS = {")
    for name in sorted(matrix_coeffs):
        lines.append(f"    {name!r}: {matrix_coeffs[name]!r},")
    lines.append("}")
    lines.append("")
    lines.append("FORCE_COEFFICIENTS = {")
    for name in sorted(force_coeffs):
        lines.append(f"    {name!r}: {force_coeffs[name]!r},")
    lines.append("}")
    lines.append("")
    lines.append("")
    lines.append(f"def matrix_coefficients({', '.join(args)}):")
    lines.append('    """Scalar multiplying each matrix (+ - * only)."""')
    lines.append("    return {")
    for name in sorted(matrix_coeffs):
        lines.append(f"        {name!r}: {matrix_coeffs[name]},")
    lines.append("    }")
    lines.append("")
    lines.append("")
    lines.append(f"def force_coefficients({', '.join(args)}):")
    lines.append('    """Scalar multiplying each force vector (+ - * only)."""')
    lines.append("    return {")
    for name in sorted(force_coeffs):
        lines.append(f"        {name!r}: {force_coeffs[name]},")
    lines.append("    }")
    lines.append("")
    return "\n".join(lines)


@lru_cache(maxsize=None)
def _sources():
    out = {f"{key}.py": _element_source(key) for key in ELEMENTS}
    out["coefficients.py"] = _coefficients_source()
    out["__init__.py"] = HEADER.format(title="Generated numeric element code (no SymPy at run time).")
    return tuple(out.items())


def sources():
    """{file name: text} of every generated file (derived once per process)."""
    return dict(_sources())


def write(directory=GENERATED_DIR):
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for name, text in sources().items():
        path = directory / name
        if not path.exists() or path.read_text() != text:
            path.write_text(text)
            written.append(path)
    return written


def check(directory=GENERATED_DIR):
    """Names of the files in ``directory`` that differ from (or lack) a fresh derivation."""
    directory = Path(directory)
    differ = []
    for name, text in sources().items():
        path = directory / name
        if not path.exists() or path.read_text() != text:
            differ.append(str(path))
    return differ


def listing():
    """Markdown + LaTeX listing of every derived matrix and vector."""
    out = ["# Derived element matrices (generated by `onboard derive --latex`)", "",
           "Equations M q_dd + C q_d + K q = F (eq. 2.4 / A.1). Each matrix multiplies the "
           "scalar given with it; DOF order (u1, w1, theta1, phi1, u2, w2, theta2, phi2) "
           "for the shaft, (u, w, theta, phi) for the disc and the unbalance. "
           "Shaft symbols: l, rho, S, I (diametral second moment of area), E, G, k_S, "
           "y_i (axial position of node 1). Disc: m, I_d, I_p, y_d. Unbalance: m_u_r_u, eta, y_u. "
           "See docs/errata.md for the comparison with Appendix A.", ""]
    for key, (module, title) in ELEMENTS.items():
        terms, coeff = module.derive()
        out += [f"## {key}", "", title, ""]
        for name in sorted(terms):
            mono = coeff.get(name)
            scal = "" if mono is None else f" (times ${sp.latex(mono)}$)"
            out += [f"### `{name}`{scal}", "", "$$", sp.latex(terms[name]), "$$", ""]
    return "\n".join(out)
