"""Plain linear bearing: a spring-damper between rotor and base at one station.

Force on the rotor (N), with d = (x, z) the rotor displacement relative to the base at the
station and v its rate (both in the base frame R, eq. 2.4's F_bearing is not affected by the
base motion because it depends only on the relative motion, seed 2.1.1):

    [fx]     [k_x   k_xz] [x]   [c_x   c_xz] [x_dot]
    [fz] = - [k_zx  k_z ] [z] - [c_zx  c_z ] [z_dot]

All eight coefficients are parameters (N/m, N s/m; names ``stiffness_x``, ``stiffness_xz``,
``stiffness_zx``, ``stiffness_z``, ``damping_x`` ... as in the model's
``linear_bearings.NAME``) so that one build serves a sweep; the cross-coupled ones default to
zero. Outputs: ``bearing_force`` (N) with dims
``("bearing_axis",)`` and labels ``NAME.x``, ``NAME.z``.
"""

from __future__ import annotations

from onboard.errors import InputError
from onboard.codegen.forces import (ElementResult, ForceElement, Output, Parameter, StationForce)
from onboard.codegen.stations import Station


class LinearBearing(ForceElement):
    """Linear spring-damper bearing at axial ``position`` (m)."""

    def __init__(self, name: str, position: float, stiffness_x: float, stiffness_z: float,
                 damping_x: float = 0.0, damping_z: float = 0.0,
                 stiffness_xz: float = 0.0, stiffness_zx: float = 0.0,
                 damping_xz: float = 0.0, damping_zx: float = 0.0, prefix: str | None = None):
        super().__init__(name, prefix)
        self.position = float(position)
        self.coefficients = {
            "stiffness_x": (float(stiffness_x), "N/m"),
            "stiffness_xz": (float(stiffness_xz), "N/m"),
            "stiffness_zx": (float(stiffness_zx), "N/m"),
            "stiffness_z": (float(stiffness_z), "N/m"),
            "damping_x": (float(damping_x), "N*s/m"),
            "damping_xz": (float(damping_xz), "N*s/m"),
            "damping_zx": (float(damping_zx), "N*s/m"),
            "damping_z": (float(damping_z), "N*s/m"),
        }
        for key, (value, _) in self.coefficients.items():
            if key in ("stiffness_x", "stiffness_z", "damping_x", "damping_z") and value < 0.0:
                raise InputError(None, f"bearing.{name}.{key}", value,
                                 "a direct coefficient >= 0")

    def stations(self):
        return [Station(self.name, self.position)]

    def parameters(self):
        return [Parameter(k, v, u, f"bearing coefficient {k}")
                for k, (v, u) in self.coefficients.items()]

    def outputs(self):
        return [Output("bearing_force", ("bearing_axis",),
                       {"bearing_axis": (f"{self.name}.x", f"{self.name}.z")}, "N")]

    def static_stiffness(self):
        """(k_xx, k_zz) defaults, N/m: the bearing's share of the reduction stiffness."""
        return self.coefficients["stiffness_x"][0], self.coefficients["stiffness_z"][0]

    def evaluate(self, ctx):
        m = ctx.stations[self.name]
        p = ctx.parameters
        fx = -(p["stiffness_x"] * m.x + p["stiffness_xz"] * m.z
               + p["damping_x"] * m.x_dot + p["damping_xz"] * m.z_dot)
        fz = -(p["stiffness_zx"] * m.x + p["stiffness_z"] * m.z
               + p["damping_zx"] * m.x_dot + p["damping_z"] * m.z_dot)
        return ElementResult(forces={self.name: StationForce(fx, fz)},
                             outputs={"bearing_force": [fx, fz]})
