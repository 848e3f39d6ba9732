"""A sweep point that compiles (or loads from the cache) and runs a short simulation, for the
concurrency and reproducibility tests (tests/test_reliability_*.py).

The model is examples/models/rigid_rotor_on_springs.toml (two linear bearings); the scenario
is a 40 ms constant-speed run with a 40 Hz vertical base sine, written next to the cache.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numpy as np

MODEL = Path(__file__).resolve().parents[2] / "examples" / "models" / "rigid_rotor_on_springs.toml"

SCENARIO = """model = "{model}"
duration = "40 ms"
output_step = "0.5 ms"
[speed]
profile = "constant"
speed = "{speed} rpm"
[[base_motion]]
type = "sine"
name = "shake"
component = "z0"
acceleration = "2 m/s^2"
frequency = "40 Hz"
"""


def write_scenario(directory, speed: float = 3000.0) -> Path:
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / f"scenario_{speed:g}.toml"
    if not path.exists():
        tmp = path.with_name(path.name + f".{os.getpid()}.tmp")
        tmp.write_text(SCENARIO.format(model=MODEL.as_posix(), speed=speed))
        os.replace(tmp, path)
    return path


def simulate_point(speed, amplitude, cache_dir, work_dir):
    """Run the scenario at ``speed`` (rpm) with the base amplitude overridden through p;
    returns the final state, the peak displacement and a digest of every output."""
    os.environ["ONBOARD_CACHE_DIR"] = str(cache_dir)
    from onboard.simulate.prepared import prepare

    simulation = prepare(write_scenario(work_dir, 3000.0))
    omega = speed * 2 * np.pi / 60
    result = simulation.run({"speed": omega, "speed_final": omega, "shake.amplitude": amplitude},
                            settings=simulation.scenario.solver.settings(), progress=False)
    y = np.ascontiguousarray(result.y)
    displacement = result.dataset["displacement"].values
    return {"final_state": result.x[-1], "peak": np.max(np.abs(displacement)),
            "digest": float(int(hashlib.sha256(y.tobytes()).hexdigest()[:12], 16))}
