"""The study loop: every run of a plan under a progress bar (or one plain line per finished
run when stderr is not a terminal), stopped cleanly by a signal.

SIGINT and SIGTERM are recorded (:mod:`simulate.interrupt`) and honoured between runs; a run
in flight stops after its chunk; the finished runs come back in a :class:`StudyResults`
marked ``partial``. A complete study adds the static figures of the model file
(:func:`validation.static.static_figures`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from .plans import Run, plan
from .runs import _Builds, run_metrics, simulate_run
from .static import static_figures


@dataclass
class StudyResults:
    rig_dir: Path
    full: bool
    metrics: dict                     # run name -> run_metrics
    runs: list                        # the Run objects
    datasets: dict                    # run name -> Dataset (runs with keep=True)
    wall_times: dict                  # run name -> s
    statuses: dict                    # run name -> status
    static: dict                      # Table 4.1 / 4.3 / lever rule, :func:`static_figures`
    total_wall_time: float = 0.0
    partial: bool = False             # interrupted (SIGINT/SIGTERM): only finished runs kept

    def group(self, name: str) -> list:
        """The runs of one group of the plan, in plan order."""
        return [r for r in self.runs if r.group == name]


def run_study(rig_dir, *, full: bool = False, runs: list[Run] | None = None,
              progress: bool | None = None, static: bool = True) -> StudyResults:
    """Run the plan (or ``runs``) and return the figures. ``progress``: True (a tqdm bar over
    the runs), False (silent), None (the bar on a terminal, else one line per finished run
    on stderr; :func:`simulate.progress.mode`)."""
    from onboard.simulate import interrupt
    from onboard.simulate import progress as progress_lines

    rig_dir = Path(rig_dir)
    runs = plan(full) if runs is None else runs
    builds = _Builds()
    metrics, datasets, walls, statuses = {}, {}, {}, {}
    start = time.perf_counter()
    mode = progress_lines.mode(progress)
    bar = _bar(runs, mode is True)

    # SIGINT/SIGTERM are recorded (simulate.interrupt) and honoured between runs; a run in
    # flight stops after its chunk and comes back "partial": the finished runs are reported
    finished, partial = [], False
    with interrupt.stop_requests():
        try:
            for run in bar:
                bar.set_postfix_str(run.name)
                if interrupt.requested():
                    partial = True
                    break
                ds, wall, status = simulate_run(run, rig_dir, builds)
                if status == "partial" or interrupt.requested():
                    partial = True
                    break
                metrics[run.name] = run_metrics(ds, run.start_time)
                walls[run.name] = wall
                statuses[run.name] = status
                if run.keep:
                    datasets[run.name] = ds
                finished.append(run)
                if mode == progress_lines.LINES:
                    progress_lines.line("report", f"run {len(finished)}/{len(runs)} "
                                        f"{run.name}: {status}, {wall:.1f} s")
        except KeyboardInterrupt:     # a second Ctrl-C: stop at once, keep what finished
            partial = True
    bar.close()
    if partial:
        return StudyResults(rig_dir, full, metrics, finished, datasets, walls, statuses, {},
                            time.perf_counter() - start, partial=True)
    if static and mode == progress_lines.LINES:
        progress_lines.line("report", "static figures of the model file (Tables 4.1, 4.3)")
    figures = static_figures(rig_dir / "model.toml") if static else {}
    return StudyResults(rig_dir, full, metrics, runs, datasets, walls, statuses, figures,
                        time.perf_counter() - start)


def _bar(runs: list[Run], enabled: bool):
    """The tqdm bar over the runs on stderr (a silent pass-through when not enabled)."""
    import sys

    from tqdm import tqdm

    return tqdm(runs, desc="onboard report", unit="run", disable=not enabled, file=sys.stderr,
                dynamic_ncols=True)
