"""Model files (TOML) -> validated, frozen dataclasses in SI units.

``load_model(path) -> Model``; the dataclasses are in :mod:`codegen.model.schema`, each
field declared once (unit kind, default, bound, role; :mod:`codegen.fields`).

For scenario overrides of model parameters: ``model.parameter_kinds()`` gives the unit
kind of every name of ``model.parameters()`` (``{"controllers.DE.proportional_gain":
"proportional_gain", ...}``) and ``check_override(model, name, value, file=, field=)``
converts one override to SI and checks it against the field's declaration (unit kind and
bound), raising the one-line InputError.
"""

from onboard.codegen.fields import check_override  # noqa: F401

from onboard.codegen.model.schema import (  # noqa: F401
    AMB, FILTER_KINDS, FORCE_LAWS, LINEAR, NONLINEAR, ActionLine, AddedMass, Controller, Disc,
    Electromagnet, Filter, LinearBearing, Material, Model, ModalReduction, Sensor, Shaft,
    ShaftSection, Unbalance,
)


def load_model(path):
    """Load and validate a TOML model file; see :mod:`codegen.model.load`."""
    from onboard.codegen.model.load import load_model as _load

    return _load(path)
