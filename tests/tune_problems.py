"""Design problems shared by the tuning tests (not a test module)."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def two_variable_shock_problem(generations: int) -> str:
    """Proportional gain and TDB clearance ratio of the academic rig against the peak DE
    contact load of a 35 ms window of the 3.1 G shock case; population 3 x 2 = 6 points per
    generation, fixed seed 7."""
    return f'''
model = "{ROOT / 'examples/academic_rig/model.toml'}"
[[variables]]
name = "controllers.augmented_pid.proportional_gain"
lower = "2000 A/m"
upper = "4000 A/m"
scale = "log"
[[variables]]
name = "tdb_clearance_ratio"
lower = 0.2
upper = 0.5
[[load_cases]]
name = "shock"
scenario = "{ROOT / 'examples/academic_rig/scenarios/shock_9500rpm.toml'}"
end = "1.03 s"
window = ["0.995 s", "1.03 s"]
[[objectives]]
kind = "peak_contact_load"
load_case = "shock"
tdb = "DE"
reference = "100 N"
[constraints]
speeds = ["9500 rpm", "9500 rpm"]
speed_points = 1
current_saturation = "report"
[global_search]
seed = 7
population = 3
generations = {generations}
'''
