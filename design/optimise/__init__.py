"""Optimisation layer: design problem files, objectives and constraints, a
gradient-based solver through the transient simulation (CasADi AD + IPOPT) and a
derivative-free global search (differential evolution on the sweep executor).
See docs/optimisation.md."""
