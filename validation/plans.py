"""The runs of the study (:class:`Run`) and its two plans (:func:`plan`).

Levels of a test series are parameter overrides of one compiled build
(``harmonic.amplitude``, ``shocks.peak`` in m/s^2), so the series costs one compilation.

Two plans (:func:`plan`):

- fast (default; measured 22 s with the compiled libraries cached, 28 s from an empty
  cache, 23 runs, of which the AMBs-off ensemble's 4 extra runs take 4.3 s and the dashpot
  drop 0.4 s plus one build): the drop at rest; the harmonic 20 Hz standstill series at
  the seed's six levels with the seed's 5 s per level; the shock series at 9 500 rpm with
  the first three of the ten shocks per level; AMBs off under 1.1 G for 1 s after
  the 0.5 s ramp, as an ensemble of :data:`AMB_OFF_MEMBERS` runs (below); and a diagnosis of
  the contact loads: the drop, the 3.1 G shocks and the AMBs-off test again with the rotor
  kept rigid (4 modes, one more build), and the drop with the seed's series-dashpot reading
  of eq. 3.5's c_eq (``series_damping = "dashpots"`` applied to the model in memory, one more
  build; the acceptance stays on the model file);
- full (``--full``): the seed's durations (ten shocks, AMBs off 3 s under 1.1 G) plus the
  harmonic 1.1 G runs at 3 000, 6 000 and 9 500 rpm of the scenario files.

The AMBs-off test is chaotic (seed 4.6.1): its single peak load changes with rounding (the
same commit gave 707 N with one Python and 680 N with another). It runs as an ensemble:
member k (k = 0 .. :data:`AMB_OFF_MEMBERS` - 1) starts from the levitated equilibrium
displaced by k x :data:`AMB_OFF_PERTURBATION` (1 nm) along x at the DE TDB (the minimum-norm
combination of the modes kept; member 0 is the unperturbed run), and the acceptance judges
the **median** of the members' peak loads (min and max reported): it is the typical run,
the counterpart of the seed's single simulation, and does not follow one member's excursion.
Measured on the fast study's 2.5 s, 30 runs: members k = 0 .. 19, and k = 0 .. 4 again with
every offset shifted by 1e-13 m and by 1e-16 m (rounding-sized): single peaks 680 - 880 N
(29 % spread; 17 of the 30 are 679.9 N); medians of six 5-run ensembles (k = 0-4, 5-9,
10-14, 15-19 and the two shifted ones) 726.1, 679.9, 683.1, 679.9, 679.9, 679.9 N (7 %
spread). The minimum was 679.9 N in all six (the most reproducible figure, but a lower bound
of the runs, not a typical one). Every one of the 30 peaks misses the 900 - 2 100 N band.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .seed import G, SEED

#: AMBs-off ensemble (module docstring): members, initial x displacement step (m) and where
AMB_OFF_MEMBERS = 5
AMB_OFF_PERTURBATION = 1e-9
PERTURBATION_STATION = "tdb.DE"

#: the seed's other reading of eq. 3.5's c_eq, applied to every TDB table in memory (diagnosis)
SERIES_DASHPOTS = {"series_damping": "dashpots"}


@dataclass
class Run:
    """One simulation of the study: a scenario file, overrides of p (SI), a duration."""

    name: str
    group: str
    scenario: str                      # file name in <rig>/scenarios
    overrides: dict = field(default_factory=dict)
    duration: float | None = None      # s; None: the scenario's
    output_step: float | None = None   # s; None: the scenario's
    level: float | None = None         # G
    start_time: float = 0.0            # s, from which displacement maxima count
    keep: bool = False                 # keep the Dataset (figures)
    modes: int | None = None           # modes kept (None: the model file's); a diagnosis
    tdb_options: dict = field(default_factory=dict)  # raw fields set in every [tdb.*] table
    perturbation: float = 0.0          # m: initial x displacement added at PERTURBATION_STATION


def plan(full: bool = False, harmonic_levels=None, shock_levels=None) -> list[Run]:
    """The runs of the fast (default) or full study (module docstring)."""
    harmonic_levels = SEED["harmonic_levels"] if harmonic_levels is None else harmonic_levels
    shock_levels = SEED["shock_levels"] if shock_levels is None else shock_levels
    runs = [Run("drop_at_rest", "drop", "drop_at_rest.toml", output_step=1e-5, start_time=0.9,
                keep=True)]
    for level in harmonic_levels:
        runs.append(Run(f"harmonic_0rpm_{level:g}G", "harmonic_0rpm", "harmonic_standstill.toml",
                        {"harmonic.amplitude": level * G}, level=level, start_time=0.5,
                        output_step=5e-5, keep=level == max(harmonic_levels)))
    shocks = 10 if full else 3
    for level in shock_levels:
        runs.append(Run(f"shock_9500rpm_{level:g}G", "shock_9500rpm", "shock_9500rpm.toml",
                        {"shocks.peak": level * G}, duration=1.0 + shocks - 0.1 if not full else None,
                        level=level, start_time=1.0, output_step=5e-5,
                        keep=level == max(shock_levels)))
    runs.append(Run("amb_off_1.1G", "amb_off", "amb_off_harmonic.toml",
                    duration=None if full else 2.5, output_step=2e-5, start_time=1.0, keep=True))
    for k in range(1, AMB_OFF_MEMBERS):     # the ensemble (module docstring)
        runs.append(Run(f"amb_off_1.1G_dx{k}nm", "amb_off", "amb_off_harmonic.toml",
                        duration=None if full else 2.5, output_step=2e-5, start_time=1.0,
                        perturbation=k * AMB_OFF_PERTURBATION))
    # diagnosis of the contact loads (docs/validation/drop_investigation.md): the same file
    # with the rotor kept rigid (4 modes: rigid-body translations and tilts)
    runs += [Run("rigid_drop_at_rest", "rigid", "drop_at_rest.toml", output_step=1e-5,
                 start_time=0.9, modes=4),
             Run("rigid_shock_9500rpm_3.1G", "rigid", "shock_9500rpm.toml",
                 {"shocks.peak": 3.1 * G}, duration=1.0 + shocks - 0.1 if not full else None,
                 level=3.1, start_time=1.0, output_step=5e-5, modes=4),
             Run("rigid_amb_off_1.1G", "rigid", "amb_off_harmonic.toml",
                 duration=None if full else 2.5, output_step=2e-5, start_time=1.0, modes=4)]
    # the drop with the seed's series-dashpot reading of c_eq (drop_investigation.md, 6)
    runs.append(Run("dashpots_drop_at_rest", "series_dashpots", "drop_at_rest.toml",
                    output_step=1e-5, start_time=0.9, tdb_options=dict(SERIES_DASHPOTS)))
    if full:
        for rpm in (3000, 6000, 9500):
            # 71 - 100 s simulated: a 0.5 ms output grid keeps the results near 100 MB (the
            # loads of these runs are then sampled coarsely; they are not in the acceptance)
            runs.append(Run(f"harmonic_{rpm}rpm_1.1G", "harmonic_speed", f"harmonic_{rpm}rpm.toml",
                            level=1.1, start_time=1.0, output_step=5e-4, keep=rpm == 9500))
    return runs
