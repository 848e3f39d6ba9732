"""The parameter vector p of a built system: its entries in order, with their defaults and units.

Order (see :mod:`codegen.rhs`): the engine's own parameters (:data:`ENGINE_PARAMETERS`),
``reduction.damping_ratio``, the unbalances' ``mass_radius`` and ``phase``, the base
motion's, then every force element's (full names, ``NAME.parameter`` or absolute). A name
declared twice (a shared parameter) must repeat its default and unit.
"""

from __future__ import annotations

from dataclasses import dataclass

from onboard.errors import InputError
from onboard.codegen.forces import Parameter

ENGINE_PARAMETERS = (
    Parameter("speed", 0.0, "rad/s", "spin speed at t = 0"),
    Parameter("speed_final", 0.0, "rad/s", "end of the speed ramp"),
    Parameter("speed_ramp_rate", 0.0, "rad/s^2", "speed ramp rate (0: constant speed)"),
    Parameter("speed_ramp_start", 0.0, "s", "time at which the ramp starts"),
    Parameter("gravity", 0.0, "m/s^2", "gravity along -z of the base"),
)


@dataclass
class ParameterTable:
    """The entries of p in order, their index by name, and the model fields not in p."""

    parameters: list
    index: dict
    model_values: dict

    def add(self, full_name, default, unit, owner):
        """Append a parameter; a name declared again must repeat its default and unit."""
        if full_name in self.index:
            old = self.parameters[self.index[full_name]]
            if old.unit != unit or abs(old.default - default) > 1e-12 * max(1.0, abs(default)):
                raise InputError(None, f"parameters.{full_name}", default,
                                 f"the same default and unit as {owner}'s first declaration "
                                 f"({old.default} {old.unit})")
            return
        self.index[full_name] = len(self.parameters)
        self.parameters.append(Parameter(full_name, float(default), unit))


def parameter_table(elements, base_motion, unbalances, damping_ratio, gravity,
                    model_parameters) -> ParameterTable:
    """The entries of p in the order of the module docstring: engine parameters (``gravity`` defaults to the
    given m/s^2), ``reduction.damping_ratio`` (1), the unbalances' ``mass_radius`` (kg m)
    and ``phase`` (rad), the base motion's and the elements' parameters.

    Model fields that no element declares (e.g. a sampling delay without a Pade section,
    the weight current of a nonlinear AMB) are not put in p: an entry of p that changes
    nothing would be a silent default. They are structure (``System.model_values``)."""
    table = ParameterTable([], {}, {})
    for prm in ENGINE_PARAMETERS:
        table.add(prm.name, gravity if prm.name == "gravity" else prm.default, prm.unit,
                  "engine")
    table.add("reduction.damping_ratio", damping_ratio, "1", "reduction")
    for ub in unbalances:
        table.add(f"unbalances.{ub.name}.mass_radius", float(ub.mass_radius), "kg*m",
                  "unbalance")
        table.add(f"unbalances.{ub.name}.phase", float(ub.phase), "rad", "unbalance")
    for prm in base_motion.parameters():
        table.add(prm.name, prm.default, prm.unit, "base motion")
    for e in elements:
        for prm in e.parameters():
            table.add(e.full_parameter_name(prm.name), prm.default, prm.unit, e.name)
    table.model_values = {name: float(value) for name, value in (model_parameters or {}).items()
                          if name not in table.index}
    return table
