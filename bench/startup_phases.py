"""Phase split of a cached ``onboard simulate`` (process CPU time, s): docs/reliability.md
section 6.

Usage: ``python bench/startup_phases.py SCENARIO.toml`` (run it twice: the first run fills
the caches). Prints the CPU time of the imports and the parser, loading, the build (from the
build cache when warm), the stability check, the compiled library from the cache, the run,
the write, and the whole process; the results go to a temporary file. The phases are the
command's own (onboard/commands/simulate.py); the imports are those of the command's path.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path


def main(scenario: str) -> dict:
    start = time.process_time()
    from onboard.cli import build_parser
    from onboard.commands import simulate as command
    from onboard.simulate.prepared import prepare
    from onboard.simulate.results import write_netcdf
    from onboard.simulate.run import run_scenario
    from onboard.simulate.scenario import load_scenario

    out = Path(tempfile.mkdtemp()) / "phases.nc"
    args = build_parser().parse_args(["simulate", scenario, "--no-progress", "--out",
                                      str(out)])
    phases = {"imports+parser": time.process_time() - start}

    def tick(name, function, *arguments, **options):
        begin = time.process_time()
        value = function(*arguments, **options)
        phases[name] = time.process_time() - begin
        return value
    loaded = tick("load", load_scenario, Path(scenario))
    simulation = tick("build", prepare, loaded, build_cache=True)
    tick("stability", command.preflight, args, simulation)
    tick("library", lambda: simulation.compiled)
    result = tick("run", run_scenario, Path(scenario), progress=False, simulation=simulation)
    tick("write", write_netcdf, result.content, out)
    phases["integration wall"] = result.stats["wall_time"]
    phases["process"] = time.process_time()
    return phases


if __name__ == "__main__":
    print("  ".join(f"{k} {v:.3f}" for k, v in main(sys.argv[1]).items()))
