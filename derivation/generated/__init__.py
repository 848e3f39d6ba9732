"""Generated numeric element code (no SymPy at run time).

GENERATED FILE - DO NOT EDIT. Made by ``onboard derive`` (derivation/generate.py) from the
SymPy derivation in derivation/; regenerate with ``onboard derive`` and check with
``onboard derive --check``.
"""

# fmt: off
# flake8: noqa
