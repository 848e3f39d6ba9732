"""The force-element protocol: how AMBs, linear bearings and TDBs plug into the rotor model.

The rotor model (:mod:`codegen.rhs`) knows only the FE rotor, its modal reduction, gravity,
unbalance and base motion. Everything that pushes on the rotor at a point, the terms F_amb
and F_c of eq. 2.4, is a *force element*. An element is a Python object (subclass
:class:`ForceElement`) that declares, once, at build time:

``name``, ``prefix``
    ``name`` is unique in the model (e.g. ``"DE"``, ``"tdb.NDE"``); its states are named
    ``name.state``. Its parameters appear in p as ``prefix.parameter`` (``prefix`` defaults
    to ``name``; ``prefix=""`` makes the declared names absolute, so that several elements
    can share one parameter, e.g. the gains of a controller used on two action lines: a
    shared name must then have the same default and unit everywhere).
``stations()``
    list of :class:`codegen.stations.Station`: the axial positions (m, base frame) where it
    reads the rotor motion and applies its forces. An AMB has two (``sensor``, ``actuator``);
    a bearing or a TDB one. Station names are global; two elements may share one.
``states()``
    list of :class:`State` (name, initial value, unit): the element's own ODE states, e.g.
    controller and amplifier states of an AMB, ball-bearing inner-race position and spin of a
    TDB. They are appended to the rotor state vector, in order.
``parameters()``
    list of :class:`Parameter` (name, default, unit): every design quantity of the element
    (gains, corners, clearances, friction). They become entries of the parameter vector p of
    the compiled function, so changing them needs no rebuild. Defaults come from the model.
``outputs()``
    list of :class:`Output` (name, dims, coords, unit): named signals for the results file,
    e.g. ``amb_force`` with dims ``("action_line",)`` and coords ``{"action_line":
    ("DE.v", "DE.w")}``; values flattened in C order. Several elements may give the same
    output name, dims and unit: :mod:`codegen.rhs` concatenates them along the first
    dimension (the labels of the other dimensions must match), e.g. ``coil_current`` with
    dims ``("action_line", "coil")`` from two AMBs. Dimension names shared by different
    outputs must use the same labels (they become one coordinate of the results Dataset).
``static_stiffness()`` (optional)
    ``(k_x, k_z)`` in N/m at its (first) station for the reduction basis of
    :mod:`codegen.reduction`, or None (the default: no contribution).
``evaluate(context) -> ElementResult``
    called once with CasADi symbols (SX) while the right-hand side is built. ``context`` is a
    :class:`Context`: the displacement and velocity of the rotor at each of the element's
    stations (:class:`StationMotion`: x, z, theta, phi and their rates, relative to the base,
    expressed in the base frame R, m and rad), the time t, the spin speed Omega, its rate and
    the spin angle, the base kinematics (translations, their rates, angular velocity and its
    rate, all in R), the gravity vector in R, the element's own state vector and a mapping
    parameter name -> symbol.
    It returns an :class:`ElementResult`: the force on the rotor at each station
    (:class:`StationForce`: fx, fz in N along x and z of R, optional moments mx about x and mz
    about z in N m), the time derivatives of its states (same order as ``states()``) and the
    values of its outputs (each a list of scalars of length prod(dims)).

All expressions must be written with CasADi operations (``casadi.if_else``, ``casadi.fmax``,
``casadi.sqrt``, ...), never Python ``if`` on a symbol, so that the same code works on SX
symbols (compiled right-hand side) and on floats. An element must not keep symbolic state
between calls of ``evaluate``; the builder may call it more than once.

``structure_key()`` names everything that changes the *structure* of the generated code
(class, stations, number and names of states/parameters/outputs, switches such as the force
law). Parameter values are never part of it. The compile cache uses it.

The generalised forces are applied to the FE DOFs with the transpose of the Hermite
interpolation row at the station (:mod:`codegen.stations`), i.e. by virtual work:
F_global += T_u^T fx + T_w^T fz + T_theta^T mx + T_phi^T mz.

Example (a linear spring, see :mod:`codegen.linear_bearing` for the full element)::

    class Spring(ForceElement):
        def __init__(self, name, position, stiffness):
            super().__init__(name)
            self.position, self.stiffness = position, stiffness
        def stations(self):
            return [Station(self.name, self.position)]
        def parameters(self):
            return [Parameter("k", self.stiffness, "N/m")]
        def evaluate(self, ctx):
            m = ctx.stations[self.name]
            k = ctx.parameters["k"]
            return ElementResult(forces={self.name: StationForce(-k * m.x, -k * m.z)})
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

from onboard.errors import InputError
from onboard.codegen.stations import Station


def _check_name(kind: str, name: str):
    if not isinstance(name, str) or not name or any(c.isspace() for c in name):
        raise InputError(None, f"{kind}.name", name, "a non-empty name without spaces")


@dataclass(frozen=True)
class Parameter:
    """A design quantity of an element, an entry of p: name, default value (SI), unit."""

    name: str
    default: float
    unit: str
    description: str = ""

    def __post_init__(self):
        _check_name("parameter", self.name)
        if not isinstance(self.default, (int, float)) or not math.isfinite(self.default):
            raise InputError(None, f"parameter.{self.name}", self.default, "a finite number")


@dataclass(frozen=True)
class State:
    """An ODE state of an element: name, initial value (SI), unit."""

    name: str
    initial: float
    unit: str
    description: str = ""

    def __post_init__(self):
        _check_name("state", self.name)
        if not isinstance(self.initial, (int, float)) or not math.isfinite(self.initial):
            raise InputError(None, f"state.{self.name}", self.initial, "a finite number")


@dataclass(frozen=True)
class Output:
    """A named output signal: ``dims`` (tuple of dimension names), ``coords`` (dimension
    name -> labels), ``unit``. Values are given flattened in C order."""

    name: str
    dims: tuple = ()
    coords: Mapping[str, Sequence[str]] = field(default_factory=dict)
    unit: str = ""

    def __post_init__(self):
        _check_name("output", self.name)
        for d in self.dims:
            if d not in self.coords:
                raise InputError(None, f"output.{self.name}.coords", dict(self.coords),
                                 f"labels for dimension {d!r}")

    @property
    def size(self) -> int:
        n = 1
        for d in self.dims:
            n *= len(self.coords[d])
        return n


@dataclass
class StationMotion:
    """Rotor motion at a station relative to the base, in R: m, rad, m/s, rad/s."""

    x: Any
    z: Any
    theta: Any
    phi: Any
    x_dot: Any
    z_dot: Any
    theta_dot: Any
    phi_dot: Any


@dataclass
class StationForce:
    """Force on the rotor at a station, in R: fx, fz (N); mx about x, mz about z (N m)."""

    fx: Any = 0.0
    fz: Any = 0.0
    mx: Any = 0.0
    mz: Any = 0.0


@dataclass
class BaseKinematics:
    """Motion of the base frame R (eq. 2.1), all components expressed in R.

    ``translation``, ``velocity``, ``acceleration``: (x0, y0, z0) and their first and second
    time derivatives (m, m/s, m/s^2); ``angular_velocity`` (omega_x, omega_y, omega_z) in
    rad/s and ``angular_acceleration`` its time derivative (rad/s^2).
    """

    translation: tuple = (0.0, 0.0, 0.0)
    velocity: tuple = (0.0, 0.0, 0.0)
    acceleration: tuple = (0.0, 0.0, 0.0)
    angular_velocity: tuple = (0.0, 0.0, 0.0)
    angular_acceleration: tuple = (0.0, 0.0, 0.0)


@dataclass
class Context:
    """What an element sees when its forces are built (all CasADi SX or floats, SI)."""

    t: Any
    speed: Any                   # Omega, rad/s
    speed_rate: Any              # dOmega/dt, rad/s^2
    spin_angle: Any              # rad
    base: BaseKinematics
    stations: Mapping[str, StationMotion]
    states: Any                  # the element's own state vector (SX column) or list
    parameters: Mapping[str, Any]
    #: gravity vector in R (m/s^2): (0, 0, -g) with the p entry ``gravity``, or turned with
    #: the base when the system is built with ``gravity_follows_base``
    gravity: tuple = (0.0, 0.0, 0.0)


@dataclass
class ElementResult:
    """What an element returns: forces per station name, state derivatives, outputs."""

    forces: Mapping[str, StationForce] = field(default_factory=dict)
    state_derivatives: Sequence[Any] = ()
    outputs: Mapping[str, Sequence[Any]] = field(default_factory=dict)


class ForceElement:
    """Base class of the force elements; see the module docstring for the protocol."""

    #: True for an element that pushes only in contact (a TDB, a rub): out of its clearance
    #: it carries no force, so its states keep their initial values in the levitated
    #: equilibrium (:mod:`simulate.prepared`), and a run with the AMBs on starts levitated,
    #: so that contact comes from the scenario rather than from the AMBs catching the rotor
    contact: bool = False

    def __init__(self, name: str, prefix: str | None = None):
        _check_name("element", name)
        self.name = name
        #: parameters appear in p as ``prefix.local_name`` ("" for absolute names, which
        #: lets several elements share one parameter, e.g. a controller's gains)
        self.prefix = name if prefix is None else prefix

    def full_parameter_name(self, local: str) -> str:
        return f"{self.prefix}.{local}" if self.prefix else local

    def stations(self) -> list[Station]:
        raise NotImplementedError(f"{type(self).__name__} must declare its stations")

    def states(self) -> list[State]:
        return []

    def parameters(self) -> list[Parameter]:
        return []

    def outputs(self) -> list[Output]:
        return []

    def evaluate(self, context: Context) -> ElementResult:
        raise NotImplementedError(f"{type(self).__name__} must implement evaluate")

    def static_stiffness(self):
        """(k_x, k_z) N/m for the modal-reduction basis, or None."""
        return None

    def structure_key(self) -> str:
        """Everything that changes the generated code's structure (no parameter values)."""
        parts = [type(self).__module__ + "." + type(self).__qualname__, self.name]
        parts += [f"station:{s.name}@{s.position!r}" for s in self.stations()]
        parts += [f"state:{s.name}" for s in self.states()]
        parts += [f"param:{self.full_parameter_name(p.name)}" for p in self.parameters()]
        parts += [f"output:{o.name}{o.dims}{[tuple(o.coords[d]) for d in o.dims]}"
                  for o in self.outputs()]
        parts += [f"{k}={v!r}" for k, v in sorted(self.structure_options().items())]
        return "|".join(parts)

    def structure_options(self) -> dict:
        """Switches that change the generated code (e.g. the force law); override."""
        return {}


def check_element_result(element: ForceElement, result: ElementResult):
    """Check what ``evaluate`` returned against the element's declarations."""
    names = {s.name for s in element.stations()}
    for station in result.forces:
        if station not in names:
            raise InputError(None, f"{element.name}.forces", station,
                             f"one of the element's stations {sorted(names)}")
    n_states = len(element.states())
    if len(result.state_derivatives) != n_states:
        raise InputError(None, f"{element.name}.state_derivatives",
                         len(result.state_derivatives), f"{n_states} derivatives")
    for output in element.outputs():
        values = result.outputs.get(output.name)
        if values is None or len(values) != output.size:
            raise InputError(None, f"{element.name}.outputs.{output.name}",
                             None if values is None else len(values),
                             f"{output.size} values")
