"""The seed's reference values and the acceptance tolerances of the validation study.

Seed figures (:data:`SEED`) are copied from the seed's tables (Tables 4.1, 4.3, 4.8, 4.10 and
4.2.2 / 4.6.1 text; /work/shared/reference/academic_rig.md): they are the reference, never
the engine's results.
"""

from __future__ import annotations

import math

G = 9.80665  # m/s^2, the unit "G" of the seed's levels
RPM = 2.0 * math.pi / 60.0

#: seed figures (units in the key or the comment); sources in the comments
SEED = {
    # Table 4.1, Hz: mode -> (0 rpm, 15 000 rpm backward, 15 000 rpm forward)
    "table_4_1": {"rigid 1": (75, 75, 75), "rigid 2": (92, 89, 94),
                  "bending 1": (203, 194, 213), "bending 2": (581, 563, 598),
                  "bending 3": (1142, 1036, 1260), "bending 4": (2103, 2088, 2119)},
    # Table 4.3: current stiffness N/A, negative stiffness N/m
    "current_stiffness": -104.8, "negative_stiffness": 2.18e5,
    # 4.2.2: drop at rest, peak DE normal load (N), resting load per TDB (N)
    "drop_peak_DE": 370.0, "resting_load": 30.0,
    # Table 4.8, numerical rows: harmonic 20 Hz standstill
    "harmonic_levels": (0.1, 0.3, 0.5, 0.7, 0.9, 1.1),
    "harmonic_displacement_DE": (18, 51, 85, 113, 130, 140),    # um
    "harmonic_displacement_NDE": (10, 28, 47, 70, 90, 108),     # um
    "harmonic_load_DE": (0, 0, 0, 31, 47, 50),                  # N
    "harmonic_load_NDE": (0, 0, 0, 0, 7, 35),                   # N
    # Table 4.10, numerical rows: shocks at 9 500 rpm
    "shock_levels": (0.5, 1.0, 1.4, 1.9, 2.3, 2.8, 3.1),
    "shock_displacement_DE": (54, 102, 110, 114, 140, 147, 150),
    "shock_displacement_NDE": (50, 86, 100, 104, 112, 126, 131),
    "shock_load_DE": (0, 45, 71, 230, 365, 490, 582),
    "shock_load_NDE": (0, 1, 71, 120, 163, 277, 312),
    # 4.6.1: AMBs off, 1.1 G 20 Hz: maximal normal load "almost 1 500 N"
    "amb_off_peak": 1500.0,
}

#: acceptance tolerances (relative)
TOLERANCE = {"table_4_1": 0.03, "table_4_3": 0.005, "drop_peak": 0.30, "resting": 0.10,
             "harmonic_displacement": 0.20, "shock_displacement": 0.20, "shock_load": 0.30,
             "amb_off": 0.40}
