"""Symbolic derivation layer: energies of on-board rotor elements -> Lagrange -> matrices.

Run-time users import ``derivation.elements`` only, which wraps the generated numeric
code in ``derivation/generated`` (no SymPy import at run time). The symbolic modules are
used by ``onboard derive`` to regenerate that code.

Modules (one concept each):

- ``kinematics``: frames, base motion (eq. 2.1), section orientation, truncation in q.
- ``energies``: kinetic energy of a rigid section / shaft slice, unbalance cross term, gravity.
- ``lagrange``: Lagrange's equations (eq. 2.2) and their sorting into named terms.
- ``shape_functions``: Hermite (eq. A.33 - A.34) and interdependent Timoshenko functions.
- ``section``, ``shaft``, ``disc``, ``unbalance``: the symbolic element terms.
- ``shaft_timoshenko``: the consistent Timoshenko shaft element (shear-dependent shape
  functions in every term; ``[shaft] element = "timoshenko"``, docs/timoshenko_element.md).
- ``naming``: names of the terms (eq. 2.4 / A.1) from the base-motion monomials.
- ``generate``: writes / checks ``derivation/generated`` and the LaTeX listing
  (``onboard derive``, ``--check``, ``--latex``).
- ``elements`` (run time): the API over the generated code; ``axial_force`` (run time):
  axial tension of a shaft on a moving base for the geometric stiffness (replaces eq. A.51).

The comparison with the seed's Appendix A is in docs/errata.md.
"""
