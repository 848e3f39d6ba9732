"""The academic rig validation study: run the seed's scenarios, compare with the seed.

``onboard report examples/academic_rig`` (``onboard/commands/report.py``) calls
:func:`run_study` then :func:`write_report`. The study is one model file and one controller for
every scenario (``examples/academic_rig/model.toml`` and ``scenarios/*.toml``); nothing is tuned
per scenario. Levels of a test series are parameter overrides of one compiled build
(``harmonic.amplitude``, ``shocks.peak`` in m/s^2), so the series costs one compilation.

One module per concept; this package re-exports the names its users import:

- :mod:`.seed`: the seed's reference values (:data:`SEED`) and the acceptance tolerances;
- :mod:`.plans`: the runs (:class:`Run`), the fast and full plans (:func:`plan`) and the
  AMBs-off ensemble;
- :mod:`.runs`: one run: its build (:class:`_Builds`), integration (:func:`simulate_run`,
  :func:`perturbed_state`) and figures (:func:`run_metrics`);
- :mod:`.study`: the study loop under signals (:func:`run_study`, :class:`StudyResults`);
- :mod:`.static`: figures of the model file without a simulation (Tables 4.1, 4.3, lever
  rule, hand calculation of the drop; :func:`static_figures`);
- :mod:`.criteria`: the acceptance lines and the reasons of a miss (:func:`acceptance`);
- :mod:`.plots`: the PNG figures (:func:`make_figures`);
- :mod:`.writer`: the Markdown report, complete or partial (:func:`write_report`).
"""

from .criteria import REASONS, acceptance, amb_off_peaks, equivalent_dampings, series
from .plans import (AMB_OFF_MEMBERS, AMB_OFF_PERTURBATION, PERTURBATION_STATION,
                    SERIES_DASHPOTS, Run, plan)
from .plots import make_figures
from .runs import CONTACT_THRESHOLD, _Builds, perturbed_state, run_metrics, simulate_run
from .seed import G, RPM, SEED, TOLERANCE
from .static import drop_hand_calculation, lever_rule_loads, static_figures, table_4_1
from .study import StudyResults, run_study
from .writer import write_report

__all__ = ["AMB_OFF_MEMBERS", "AMB_OFF_PERTURBATION", "CONTACT_THRESHOLD", "G",
           "PERTURBATION_STATION", "REASONS", "RPM", "SEED", "SERIES_DASHPOTS", "TOLERANCE",
           "Run", "StudyResults", "_Builds", "acceptance", "amb_off_peaks",
           "drop_hand_calculation", "equivalent_dampings", "lever_rule_loads", "make_figures",
           "perturbed_state", "plan", "run_metrics", "run_study", "series", "simulate_run",
           "static_figures", "table_4_1", "write_report"]
