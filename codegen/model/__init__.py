"""Model files (TOML) -> validated, frozen dataclasses in SI units.

``load_model(path) -> Model``; the dataclasses are in :mod:`codegen.model.schema`.
"""

from onboard.codegen.model.schema import (  # noqa: F401
    AMB, FILTER_KINDS, FORCE_LAWS, LINEAR, NONLINEAR, ActionLine, AddedMass, Controller, Disc,
    Electromagnet, Filter, LinearBearing, Material, Model, ModalReduction, Sensor, Shaft,
    ShaftSection, Unbalance,
)


def load_model(path):
    """Load and validate a TOML model file; see :mod:`codegen.model.load`."""
    from onboard.codegen.model.load import load_model as _load

    return _load(path)
