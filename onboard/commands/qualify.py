"""``onboard qualify STUDY.toml [--scheduler ADDR] [--out DIR] [--resume]``.

Runs a qualification study (design.qualify, docs/qualification.md): the ensemble of its
scenario with sampled uncertain inputs on one compiled build (local processes, or Dask with
``--scheduler tcp://host:port``), checkpointed to ``DIR/runs.nc`` (``--resume`` continues
it; Ctrl-C keeps every finished run), then writes ``DIR/qualification.nc`` (the labelled
Dataset: per-run summary, exceedances, probabilities, fragility fits) and ``DIR/report.md``
with one figure per limit.
"""

from __future__ import annotations

import time
from pathlib import Path

from ._sweep_options import add_sweep_arguments

NAME = "qualify"
HELP = "Monte Carlo qualification study: probabilities of exceedance and fragility curves"


def add_arguments(parser):
    parser.add_argument("study", help="qualification study TOML file")
    parser.add_argument("--out", metavar="DIR", default=None,
                        help="output folder (default out/qualification/STUDY-NAME)")
    add_sweep_arguments(parser, items="runs",
                        resume_help="continue DIR/runs.nc (the runs already done are kept)")


def run(args) -> int:
    from onboard.design import qualify
    from onboard.design.qualify import report
    from onboard.design.stability_map import ProgressLines
    from onboard.simulate import progress
    from onboard.simulate.results import check_output_path

    start = time.perf_counter()
    context = qualify.load(args.study)
    study = context.study
    out = Path(args.out) if args.out else Path("out") / "qualification" / study.file.stem
    out.mkdir(parents=True, exist_ok=True)
    runs_file = check_output_path(out / "runs.nc")
    if runs_file.exists() and not args.resume:
        runs_file.unlink()        # a fresh study: the previous runs of this folder go
    mode = progress.mode(args.progress)
    bar = ProgressLines(study.realisations, 1, command=NAME) if mode == progress.LINES \
        else bool(mode)
    if mode == progress.LINES:
        progress.line(NAME, f"{study.realisations} runs of {study.scenario.name}")
        if args.resume and runs_file.exists():     # count the runs already done
            from onboard.design import sweep
            bar.done = int(sweep.read(runs_file)["done"].sum())
            progress.line(NAME, f"resuming: {bar.done} runs already done")
    data = qualify.run(study.file, scheduler=args.scheduler, workers=args.workers,
                       progress=bar, output=runs_file, resume=args.resume, context=context)
    result = qualify.qualification_dataset(data, context)
    wall = time.perf_counter() - start
    result.attrs["wall_time_s"] = wall
    _write(result, out / "qualification.nc")
    executor = "Dask " + args.scheduler if args.scheduler and args.scheduler.startswith(
        ("tcp://", "tls://")) else (args.scheduler or "local processes")
    path = report.write(result, context, out, wall_time=wall, executor=executor)
    for name in result["limit"].values:
        row = result.sel(limit=name)
        print(f"{name}: {int(row['exceedances'])}/{int(row['runs_used'])} exceed, "
              f"P = {float(row['probability']):.3f} [{float(row['probability_lower']):.3f}, "
              f"{float(row['probability_upper']):.3f}], fragility median "
              f"{float(row['fragility_median']) / study.intensity.factor:.4g} "
              f"{study.intensity.unit}, beta {float(row['fragility_beta']):.3g} "
              f"({row['fragility_status'].values})")
    print(f"wrote {out / 'qualification.nc'} and {path} ({wall:.1f} s)")
    return 0


def _write(data, path: Path) -> None:
    import os

    from onboard.simulate.results import check_output_path

    check_output_path(path)
    out = data.copy()
    out["done"] = out["done"].astype("int8")
    tmp = path.with_name(f".{path.name}.tmp")
    out.to_netcdf(tmp)
    os.replace(tmp, path)
