"""Symbolic derivation layer: energies of on-board rotor elements -> Lagrange -> matrices.

Run-time users import ``derivation.elements`` only, which wraps the generated numeric
code in ``derivation/generated`` (no SymPy import at run time). The symbolic modules are
used by ``onboard derive`` to regenerate that code.
"""
