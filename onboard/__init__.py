"""onboard: nonlinear transient dynamics and optimal design of on-board rotors on AMBs.

This package is the thin public face of the toolkit. The physics lives in the layers
``derivation`` (symbolic element matrices), ``codegen`` (model files, assembly, compiled
right-hand side), ``simulate`` (scenarios, integration, results) and ``design`` (linear
analysis, stability maps, optimisation). The command line is ``onboard.cli``.
"""

from importlib.metadata import PackageNotFoundError, version as _version

try:
    __version__ = _version("onboard")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"

__all__ = ["__version__"]
