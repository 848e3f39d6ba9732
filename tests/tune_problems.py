"""Design problems shared by the tuning tests (not a test module): the academic rig's
problem-file text, built from its sections."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RIG_MODEL = ROOT / "examples/academic_rig/model.toml"
RIG_SHOCK = ROOT / "examples/academic_rig/scenarios/shock_9500rpm.toml"


def _toml(value) -> str:
    """A quantity string is quoted, a plain number written as is."""
    return f'"{value}"' if isinstance(value, str) else repr(value)


def rig_problem(*sections: str) -> str:
    """Problem-file text on the academic rig model: the model line, then the sections."""
    return f'\nmodel = "{RIG_MODEL}"\n' + "".join(sections)


def variable(name: str, lower, upper, scale: str | None = None) -> str:
    """A ``[[variables]]`` table; quantities as strings ("2000 A/m"), ratios as numbers."""
    text = f'[[variables]]\nname = "{name}"\nlower = {_toml(lower)}\nupper = {_toml(upper)}\n'
    return text + (f'scale = "{scale}"\n' if scale else "")


def shock_case(end: str = "1.03 s", window: tuple = ("0.995 s", "1.03 s")) -> str:
    """The ``shock`` load case: the rig's 3.1 G shock scenario at 9500 rpm, run to ``end``,
    scored in ``window``."""
    return (f'[[load_cases]]\nname = "shock"\nscenario = "{RIG_SHOCK}"\nend = "{end}"\n'
            f'window = ["{window[0]}", "{window[1]}"]\n')


def objective(kind: str, reference: str, *, tdb: str | None = None,
              weight: float | None = None) -> str:
    """An ``[[objectives]]`` table on the shock load case."""
    text = f'[[objectives]]\nkind = "{kind}"\nload_case = "shock"\n'
    if tdb is not None:
        text += f'tdb = "{tdb}"\n'
    if weight is not None:
        text += f"weight = {weight!r}\n"
    return text + f'reference = "{reference}"\n'


def two_variable_shock_problem(generations: int) -> str:
    """Proportional gain (bounds containing the baseline 1950 A/m) and TDB clearance ratio
    of the academic rig against the peak DE contact load of a 35 ms window of the 3.1 G shock
    case; population 3 x 2 = 6 points per generation, fixed seed 7."""
    return rig_problem(
        variable("controllers.augmented_pid.proportional_gain", "1900 A/m", "4000 A/m", "log"),
        variable("tdb_clearance_ratio", 0.2, 0.5),
        shock_case(),
        objective("peak_contact_load", "100 N", tdb="DE"),
        f'''[constraints]
speeds = ["9500 rpm", "9500 rpm"]
speed_points = 1
current_saturation = "report"
[global_search]
seed = 7
population = 3
generations = {generations}
''')


def shock_problem_file(tmp_path, case: str, scenario=RIG_SHOCK, name="problem.toml"):
    """A one-variable (K_P) problem file on the rig's shock scenario with the load-case
    fields ``case``, DE and NDE peak-load objectives (100 N references) and the linear
    screen at 9500 rpm; written to ``tmp_path / name``."""
    text = rig_problem(
        variable("controllers.augmented_pid.proportional_gain", "1500 A/m", "2700 A/m", "log"),
        f'[[load_cases]]\nname = "shock"\nscenario = "{scenario}"\n{case}',
        objective("peak_contact_load", "100 N", tdb="DE"),
        objective("peak_contact_load", "100 N", tdb="NDE"),
        '[constraints]\nspeeds = ["9500 rpm", "9500 rpm"]\nspeed_points = 1\n')
    path = tmp_path / name
    path.write_text(text)
    return path
