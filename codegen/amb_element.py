"""AMB force element: the complete action lines of one radial AMB (seed 2.2, Table 2.1).

Per action line (angle beta from the vertical, unit vector e = (sin beta, cos beta) in
(x, z), see :mod:`codegen.model.schema`):

1. sensor signal  s = u_s sin beta + w_s cos beta  at the *sensor* station (m), the rotor
   displacement relative to the base (the sensors are fixed to the base);
2. controller: the SISO augmented PID of :mod:`codegen.controller` as a state space whose
   matrices are CasADi expressions of the controller parameters (one build per structure),
   optionally in series with a [n/n] Pade approximant of the sampling delay (eq. of
   :func:`codegen.amb.pade_coefficients`; model ``delay_pade_order`` > 0), output the
   requested control current i_req (A);
   plus the base-acceleration feedforward K_ff a_e (controller field
   ``base_acceleration_gain``, A s^2/m, default 0 = off; in p only when the model file gives
   the field, structure ``base_acceleration_feedforward``): a_e = a_P . e, the acceleration of
   the housing point P at the actuator's axial position y_a, a_P = a_O + alpha x r +
   omega x (omega x r), r = (0, y_a, 0) in R, what an accelerometer on the housing along the
   line measures with gravity removed (the static weight is the bias / integral action's
   job). Closed form: on a rigid rotor the relative motion obeys m_share q'' = f - m_share a,
   f = k_i i_c + k_x q, so K_ff = m_share / k_i (negative with the seed's k_i < 0) cancels the
   inertial load up to the amplifier lag (tests/test_feedforward.py). With the controller's
   ``[controllers.C.accelerometer]`` table the feedforward reads the sensor's signal instead,
   a_m = (1 + gain_error) H_B H_D a_e + bias + n(t) (:mod:`codegen.accelerometer`: Butterworth
   low-pass, Pade delay, gain error, bias, seeded band-limited noise; one sensor per line,
   its states after the controller's; tests/test_accelerometer.py);
3. amplifier: first-order low-pass, di_c/dt = 2 pi f_b (i_req - i_c) (Table 2.1);
4. coil currents I0 - i_c and I0 + i_c, each clipped to [current_min, current_max]
   (:func:`codegen.amb.coil_currents`), all currents (bias included) multiplied by the
   shutdown factor (:func:`codegen.amb.shutdown_factor`: 1 before ``shutdown_time``, then 0 or
   an exponential decay of time constant ``shutdown_decay``);
5. force along +e at the *actuator* station, displacement a = u_a sin beta + w_a cos beta:
   ``nonlinear``: eq. 2.17 with the two clipped coil currents (:func:`codegen.amb.coil_force`);
   ``linear``: eq. 2.18, f = k_i i_eff + k_x a with i_eff = (i_lower - i_upper)/2 (equal to
   i_c inside the current limits), k_i and k_x of eq. 2.19, 2.20 at the (shut-down scaled)
   bias current;
6. projected back: (fx, fz) = f (sin beta, cos beta) at the actuator station.

Sign: the force law gives f = +k_x a (destabilising) and k_i < 0, so positive controller
gains restore (:mod:`codegen.amb`).

States per line: the controller's (2 for the filtered PID plus the filters' and the Pade
orders, unit m), the accelerometer's (filter_order + delay_pade_order, m/s^2, only with the
table), then the amplifier output i_c. Parameters: the model's ``ambs.NAME.*`` fields
(bias_current, current_min, current_max, amplifier_bandwidth; sampling_delay only with a
Pade section, weight_current only for the linear law), ``ambs.NAME.shutdown_time`` (s, default 1e9: never) and
``ambs.NAME.shutdown_decay`` (s, default 0: currents cut), and the controllers'
``controllers.C.*`` fields (shared by every line that uses controller C; the sensor's as
``controllers.C.accelerometer.*``). Outputs:
``control_current`` (action_line, A: the amplifier output i_c), ``requested_current``
(action_line, A), ``coil_current`` (action_line x coil (upper, lower), A), ``amb_force``
(action_line, N, along +e), ``amb_displacement`` (action_line, m, at the actuator along e),
and, when a line's controller has an accelerometer, ``measured_acceleration`` (action_line,
m/s^2: a_m, or the exact a_e on a line without a sensor).
"""

from __future__ import annotations

import math

import casadi

from onboard.codegen import accelerometer as accelerometer_module
from onboard.codegen import amb as amb_physics
from onboard.codegen import controller as controller_module
from onboard.errors import InputError
from onboard.codegen.forces import ElementResult, ForceElement, Output, Parameter, State, StationForce
from onboard.codegen.model.schema import LINEAR, NONLINEAR
from onboard.codegen.stations import Station

NEVER = 1e9  # s: default shutdown time


class AMBElement(ForceElement):
    """All action lines of one :class:`codegen.model.schema.AMB`."""

    def __init__(self, amb, sensor, controllers: dict, reduction_stiffness=None,
                 current_smoothing: float = 0.0):
        super().__init__(amb.name, prefix="")
        if amb.force_law not in (LINEAR, NONLINEAR):
            raise InputError(None, f"ambs.{amb.name}.force_law", amb.force_law,
                             f"one of {LINEAR!r}, {NONLINEAR!r}")
        self.amb = amb
        self.sensor = sensor
        self.controllers = {}
        for line in amb.action_lines:
            if line.controller not in controllers:
                raise InputError(None, f"ambs.{amb.name}.action_lines.{line.name}.controller",
                                 line.controller, f"one of {sorted(controllers)}")
            self.controllers[line.name] = controllers[line.controller]
        self.reduction_stiffness_value = reduction_stiffness
        self.current_smoothing = float(current_smoothing)
        self._orders = {}
        for line in amb.action_lines:
            realisation = controller_module.symbolic_state_space(
                self.controllers[line.name], extra_sections=self._delay_sections(None))
            self._orders[line.name] = realisation.order
        self._sensors = {line.name: self.controllers[line.name].accelerometer
                         for line in amb.action_lines}
        for line in amb.action_lines:
            controller = self.controllers[line.name]
            if (controller.accelerometer is not None
                    and not controller.base_acceleration_feedforward):
                raise InputError(None, f"controllers.{line.controller}.base_acceleration_gain",
                                 "<missing>", "a feedforward gain for the accelerometer to feed")

    def _sensor_order(self, line) -> int:
        sensor = self._sensors[line.name]
        return 0 if sensor is None else accelerometer_module.order(sensor)

    @property
    def has_accelerometer(self) -> bool:
        return any(sensor is not None for sensor in self._sensors.values())

    # ---- declarations -------------------------------------------------------------------
    @property
    def sensor_station(self) -> str:
        return f"sensor.{self.sensor.name}"

    @property
    def actuator_station(self) -> str:
        return f"amb.{self.amb.name}"

    def stations(self):
        return [Station(self.actuator_station, self.amb.position),
                Station(self.sensor_station, self.sensor.position)]

    def _p(self, field):
        return f"ambs.{self.amb.name}.{field}"

    def parameters(self):
        a = self.amb
        out = [Parameter(self._p("bias_current"), a.bias_current, "A"),
               Parameter(self._p("current_min"), a.current_min, "A"),
               Parameter(self._p("current_max"), a.current_max, "A"),
               Parameter(self._p("amplifier_bandwidth"), a.amplifier_bandwidth, "Hz"),
               Parameter(self._p("shutdown_time"), NEVER, "s"),
               Parameter(self._p("shutdown_decay"), 0.0, "s")]
        # only what evaluate() reads is in p (an entry that changes nothing would be a
        # silent default): the delay only through its Pade section, the weight current
        # I_W only in k_x of the linear law (eq. 2.20; the nonlinear law 2.17 carries the
        # weight with the currents the controller asks for)
        if a.delay_pade_order > 0:
            out.append(Parameter(self._p("sampling_delay"), a.sampling_delay, "s"))
        if a.force_law == LINEAR:
            out.append(Parameter(self._p("weight_current"), a.weight_current, "A"))
        seen = set()
        for line in a.action_lines:
            name = line.controller
            if name in seen:
                continue
            seen.add(name)
            for local, default, unit in controller_module.controller_parameters(
                    self.controllers[line.name]):
                out.append(Parameter(f"controllers.{name}.{local}", default, unit))
        return out

    def states(self):
        out = []
        for line in self.amb.action_lines:
            out += [State(f"{line.name}.controller.{k}", 0.0, "m")
                    for k in range(self._orders[line.name])]
            out += [State(f"{line.name}.accelerometer.{k}", 0.0, "m/s^2")
                    for k in range(self._sensor_order(line))]
            out.append(State(f"{line.name}.control_current", 0.0, "A"))
        return out

    def outputs(self):
        lines = tuple(line.name for line in self.amb.action_lines)
        coords = {"action_line": lines}
        return [Output("control_current", ("action_line",), coords, "A"),
                Output("requested_current", ("action_line",), coords, "A"),
                Output("coil_current", ("action_line", "coil"),
                       {"action_line": lines, "coil": ("upper", "lower")}, "A"),
                Output("amb_force", ("action_line",), coords, "N"),
                Output("amb_displacement", ("action_line",), coords, "m")] + (
            [Output("measured_acceleration", ("action_line",), coords, "m/s^2")]
            if self.has_accelerometer else [])

    def structure_options(self):
        sensors = ({"accelerometers": tuple(
            None if self._sensors[line.name] is None
            else accelerometer_module.structure(self._sensors[line.name])
            for line in self.amb.action_lines)} if self.has_accelerometer else {})
        return sensors | {"force_law": self.amb.force_law, "pade_order": self.amb.delay_pade_order,
                "smoothing": self.current_smoothing,
                "angles": tuple(line.angle for line in self.amb.action_lines),
                "controllers": tuple((line.controller, len(self.controllers[line.name].filters),
                                      tuple((f.kind, f.order) for f in
                                            self.controllers[line.name].filters))
                                     for line in self.amb.action_lines)}

    def static_stiffness(self):
        """Reduction stiffness (N/m, both directions): the given value, else the static
        closed-loop stiffness of the lines, sum over lines of (-k_i K_P - k_x) e e^T."""
        if self.reduction_stiffness_value is not None:
            k = float(self.reduction_stiffness_value)
            return k, k
        k_i = amb_physics.current_stiffness(self.amb.electromagnet, self.amb.bias_current)
        k_x = amb_physics.negative_stiffness(self.amb.electromagnet, self.amb.bias_current,
                                             self.amb.weight_current)
        kx_total = kz_total = 0.0
        for line in self.amb.action_lines:
            k = max(-k_i * self.controllers[line.name].proportional_gain - k_x, 0.0)
            kx_total += k * math.sin(line.angle) ** 2
            kz_total += k * math.cos(line.angle) ** 2
        return kx_total, kz_total

    # ---- physics ----------------------------------------------------------------------
    def _delay_sections(self, delay):
        order = int(self.amb.delay_pade_order)
        if order <= 0:
            return []
        value = self.amb.sampling_delay if delay is None else delay
        if not isinstance(value, (casadi.SX, casadi.MX)) and not value > 0:
            raise InputError(None, self._p("sampling_delay"), value,
                             "a positive delay in s when delay_pade_order > 0")
        return [amb_physics.pade_coefficients(value, order)]

    def _measured_acceleration(self, ctx, line, housing, states):
        """(a_m m/s^2, the sensor states' rates) of one line: the exact housing acceleration
        along the line without an accelerometer, else :func:`codegen.accelerometer.measured`
        of the sensor's filtered and delayed signal."""
        sensor = self._sensors[line.name]
        if sensor is None:
            return housing, []
        prefix = f"controllers.{line.controller}.accelerometer."
        values = {name: ctx.parameters[prefix + name] for name in sensor.used_fields()}
        realisation = accelerometer_module.state_space(sensor, values)
        rates = list(casadi.vertsplit(casadi.mtimes(realisation.A, states)
                                      + realisation.B * housing))
        filtered = (casadi.mtimes(realisation.C, states) + realisation.D * housing)[0]
        key = accelerometer_module.line_key(self.amb.name, line.name)
        return accelerometer_module.measured(sensor, filtered, ctx.t, values, key), rates

    def evaluate(self, ctx):
        a = self.amb
        P = ctx.parameters
        sensor = ctx.stations[self.sensor_station]
        actuator = ctx.stations[self.actuator_station]
        off = amb_physics.shutdown_factor(ctx.t, P[self._p("shutdown_time")],
                                          casadi.fmax(P[self._p("shutdown_decay")], 1e-12))
        bias = off * P[self._p("bias_current")]
        weight = off * P[self._p("weight_current")] if a.force_law == LINEAR else 0.0
        delay = P[self._p("sampling_delay")] if a.delay_pade_order > 0 else None
        housing_x, housing_z = housing_acceleration(ctx.base, a.position)
        fx = fz = 0.0
        derivatives = []
        outputs = {name: [] for name in ("control_current", "requested_current",
                                          "coil_current", "amb_force", "amb_displacement")
                   + (("measured_acceleration",) if self.has_accelerometer else ())}
        offset = 0
        for line in a.action_lines:
            s, c = math.sin(line.angle), math.cos(line.angle)
            signal = s * sensor.x + c * sensor.z
            gap_displacement = s * actuator.x + c * actuator.z
            order = self._orders[line.name]
            xc = ctx.states[offset:offset + order]
            sensor_order = self._sensor_order(line)
            sensor_states = ctx.states[offset + order:offset + order + sensor_order]
            current = ctx.states[offset + order + sensor_order]
            offset += order + sensor_order + 1
            values = {local: P[f"controllers.{line.controller}.{local}"] for local, _, _ in
                      controller_module.controller_parameters(self.controllers[line.name])}
            ss = controller_module.symbolic_state_space(
                self.controllers[line.name], values,
                extra_sections=self._delay_sections(delay))
            if order:
                derivatives += list(casadi.vertsplit(casadi.mtimes(ss.A, xc) + ss.B * signal))
                requested = (casadi.mtimes(ss.C, xc) + ss.D * signal)[0]
            else:
                requested = (ss.D * signal)[0]
            housing = s * housing_x + c * housing_z
            if self.controllers[line.name].base_acceleration_feedforward:
                feedforward = P[f"controllers.{line.controller}.base_acceleration_gain"]
                measured, sensor_rates = self._measured_acceleration(ctx, line, housing,
                                                                     sensor_states)
                requested = requested + feedforward * measured
                derivatives += sensor_rates
            else:
                measured = housing
            if self.has_accelerometer:
                outputs["measured_acceleration"].append(measured)
            derivatives.append(amb_physics.amplifier_rate(
                current, requested, P[self._p("amplifier_bandwidth")]))
            control = off * current
            upper, lower = amb_physics.coil_currents(
                bias, control, P[self._p("current_min")], P[self._p("current_max")],
                self.current_smoothing)
            if a.force_law == NONLINEAR:
                force = amb_physics.coil_force(a.electromagnet, upper, lower, gap_displacement)
            else:
                k_i = amb_physics.current_stiffness(a.electromagnet, bias)
                k_x = amb_physics.negative_stiffness(a.electromagnet, bias, weight)
                force = amb_physics.linear_force(k_i, k_x, 0.5 * (lower - upper),
                                                 gap_displacement)
            fx = fx + force * s
            fz = fz + force * c
            outputs["control_current"].append(current)
            outputs["requested_current"].append(requested)
            outputs["coil_current"] += [upper, lower]
            outputs["amb_force"].append(force)
            outputs["amb_displacement"].append(gap_displacement)
        return ElementResult(forces={self.actuator_station: StationForce(fx, fz)},
                             state_derivatives=derivatives, outputs=outputs)


def housing_acceleration(base, axial_position):
    """(a_x, a_z) (m/s^2, in R) of the base point (0, y, 0): a_O + alpha x r + omega x
    (omega x r) with r = (0, y, 0), from :class:`codegen.forces.BaseKinematics`; the radial
    components an accelerometer fixed to the housing at axial position y (m) measures
    (gravity excluded)."""
    ax, _, az = base.acceleration
    wx, wy, wz = base.angular_velocity
    alx, _, alz = base.angular_acceleration
    y = axial_position
    return ax - alz * y + wx * wy * y, az + alx * y + wz * wy * y


def amb_elements(model, reduction_stiffness: dict | None = None,
                 current_smoothing: float = 0.0) -> list[AMBElement]:
    """One :class:`AMBElement` per AMB of ``model``; ``reduction_stiffness`` {AMB name: N/m}
    overrides the basis stiffness (default: the static closed-loop stiffness)."""
    out = []
    for amb in model.ambs:
        try:
            sensor = model.sensor(amb.sensor)
        except KeyError:
            raise InputError(model.file, f"ambs.{amb.name}.sensor", amb.sensor,
                             f"one of the sensors {[s.name for s in model.sensors]}") from None
        out.append(AMBElement(amb, sensor, dict(model.controllers),
                              (reduction_stiffness or {}).get(amb.name), current_smoothing))
    return out
