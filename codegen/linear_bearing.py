"""Plain linear bearing: a spring-damper between rotor and base at one station.

Force on the rotor (N), with d = (x, z) the rotor displacement relative to the base at the
station and v its rate (both in the base frame R, eq. 2.4's F_bearing is not affected by the
base motion because it depends only on the relative motion, seed 2.1.1):

    [fx]     [k_xx  k_xz] [x]   [c_xx  c_xz] [x_dot]
    [fz] = - [k_zx  k_zz] [z] - [c_zx  c_zz] [z_dot]

All eight coefficients are parameters (N/m, N s/m) so that one build serves a sweep; the
cross-coupled ones default to zero. Outputs: ``bearing_force`` (N) with dims
``("bearing_axis",)`` and labels ``NAME.x``, ``NAME.z``.
"""

from __future__ import annotations

from codegen.errors import InputError
from codegen.forces import (ElementResult, ForceElement, Output, Parameter, StationForce)
from codegen.stations import Station


class LinearBearing(ForceElement):
    """Linear spring-damper bearing at axial ``position`` (m)."""

    def __init__(self, name: str, position: float, stiffness_xx: float, stiffness_zz: float,
                 damping_xx: float = 0.0, damping_zz: float = 0.0,
                 stiffness_xz: float = 0.0, stiffness_zx: float = 0.0,
                 damping_xz: float = 0.0, damping_zx: float = 0.0):
        super().__init__(name)
        self.position = float(position)
        self.coefficients = {
            "k_xx": (float(stiffness_xx), "N/m"), "k_xz": (float(stiffness_xz), "N/m"),
            "k_zx": (float(stiffness_zx), "N/m"), "k_zz": (float(stiffness_zz), "N/m"),
            "c_xx": (float(damping_xx), "N*s/m"), "c_xz": (float(damping_xz), "N*s/m"),
            "c_zx": (float(damping_zx), "N*s/m"), "c_zz": (float(damping_zz), "N*s/m"),
        }
        for key, (value, _) in self.coefficients.items():
            if key in ("k_xx", "k_zz", "c_xx", "c_zz") and value < 0.0:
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
        return self.coefficients["k_xx"][0], self.coefficients["k_zz"][0]

    def evaluate(self, ctx):
        m = ctx.stations[self.name]
        p = ctx.parameters
        fx = -(p["k_xx"] * m.x + p["k_xz"] * m.z + p["c_xx"] * m.x_dot + p["c_xz"] * m.z_dot)
        fz = -(p["k_zx"] * m.x + p["k_zz"] * m.z + p["c_zx"] * m.x_dot + p["c_zz"] * m.z_dot)
        return ElementResult(forces={self.name: StationForce(fx, fz)},
                             outputs={"bearing_force": [fx, fz]})
