"""The built model: :class:`System` (CasADi Functions and the layouts of x, p and the outputs)
(its ``output_layout`` is a list of :class:`codegen.forces.Output`, one per output of the
``outputs`` Function, in order).

:func:`codegen.rhs.build` makes them; see :mod:`codegen.rhs` for the layouts of x and p and
the equation (eq. 2.5) that ``rhs`` evaluates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import casadi
import numpy as np

from onboard.errors import InputError


@dataclass
class System:
    """A built model: CasADi Functions and the layouts of x, p and the outputs."""

    rhs: casadi.Function
    outputs: casadi.Function
    state_names: list
    state_units: list
    state_initial: np.ndarray
    parameter_names: list
    parameter_defaults: np.ndarray
    parameter_units: list
    output_layout: list
    structure_key: str
    n_modes: int
    assembled: Any = None
    basis: Any = None
    stations: dict = field(default_factory=dict)      # name -> position (m)
    station_rows: dict = field(default_factory=dict)  # name -> (4, n) modal rows
    elements: list = field(default_factory=list)
    symbols: tuple = ()   # (t, x, u, p, xdot) SX, for the Jacobian and parameters_read
    #: model parameter fields that are not in p (structure: a rebuild changes them)
    model_values: dict = field(default_factory=dict)
    _jacobian: Any = None
    _parameters_read: Any = None

    def parameters_read(self) -> frozenset:
        """Names of the entries of p that the rhs or the outputs read (``casadi.symvar`` of
        their expressions, so a parameter used only in a condition, e.g. a shutdown time,
        counts). Built for every p entry by construction; computed once."""
        if self._parameters_read is None:
            t, x, u, p, x_dot = self.symbols
            expressions = [x_dot] + list(self.outputs.call([t, x, u, p]))
            used = set()
            for expression in expressions:
                used |= {v.name() for v in casadi.symvar(expression)}
            self._parameters_read = frozenset(
                name for j, name in enumerate(self.parameter_names) if p[j].name() in used)
        return self._parameters_read

    @property
    def jacobian(self) -> casadi.Function:
        """``jac_rhs(t, x, u, p) -> d xdot / d x`` (SX), built on first use (seconds for
        hundreds of states)."""
        if self._jacobian is None:
            t, x, u, p, x_dot = self.symbols
            self._jacobian = casadi.Function("jac_rhs", [t, x, u, p],
                                             [casadi.jacobian(x_dot, x)],
                                             ["t", "x", "u", "p"], ["jac_xdot_x"])
        return self._jacobian

    @property
    def nx(self) -> int:
        return len(self.state_names)

    @property
    def np(self) -> int:
        return len(self.parameter_names)

    @property
    def nu(self) -> int:
        return self.rhs.numel_in(2)

    def parameter_index(self, name: str) -> int:
        try:
            return self.parameter_names.index(name)
        except ValueError:
            raise InputError(None, "parameters", name,
                             f"one of the parameter names {self.parameter_names}") from None

    def state_index(self, name: str) -> int:
        try:
            return self.state_names.index(name)
        except ValueError:
            raise InputError(None, "state", name, "one of the state names") from None

    def parameter_vector(self, overrides: dict | None = None) -> np.ndarray:
        """Defaults with ``overrides`` {name: value (SI)} applied. Setting ``speed`` without
        ``speed_final`` sets both (constant speed)."""
        p = self.parameter_defaults.copy()
        overrides = dict(overrides or {})
        if "speed" in overrides and "speed_final" not in overrides:
            overrides["speed_final"] = overrides["speed"]
        for name, value in overrides.items():
            value = float(value)
            if not math.isfinite(value):
                raise InputError(None, f"parameters.{name}", value, "a finite number")
            p[self.parameter_index(name)] = value
        return p

    def initial_state(self, q=None, q_dot=None, element_states: dict | None = None,
                      spin_angle: float = 0.0, displacement: dict | None = None) -> np.ndarray:
        """Initial x: modal ``q``, ``q_dot`` (arrays of n), element states by full name, or
        ``displacement`` {station: (x, z)} (m), fitted in least squares on the modes."""
        x = self.state_initial.copy()
        n = self.n_modes
        if q is not None:
            x[:n] = np.asarray(q, dtype=float)
        if displacement:
            rows, values = [], []
            for station, (dx, dz) in displacement.items():
                if station not in self.station_rows:
                    raise InputError(None, "initial.displacement", station,
                                     f"one of the stations {sorted(self.station_rows)}")
                rows += [self.station_rows[station][0], self.station_rows[station][1]]
                values += [float(dx), float(dz)]
            x[:n] = np.linalg.lstsq(np.array(rows), np.array(values), rcond=None)[0]
        if q_dot is not None:
            x[n:2 * n] = np.asarray(q_dot, dtype=float)
        for name, value in (element_states or {}).items():
            x[self.state_index(name)] = float(value)
        x[-1] = float(spin_angle)
        return x

    def output_slices(self) -> dict:
        """{output name: (index of the output of ``outputs``)} in layout order."""
        return {spec.name: i for i, spec in enumerate(self.output_layout)}
