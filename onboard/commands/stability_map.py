"""``onboard stability-map SPEC.toml [--plot FILE] [--out FILE.nc] [--scheduler ADDR]``.

Floquet map (largest multiplier over base-rotation frequency and amplitude) or closed-loop
spectral-abscissa map over two controller parameters; see design.stability_map for SPEC.
Progress: a tqdm bar over the points on a terminal, otherwise plain lines on stderr: one
when the map starts, one per block of map rows (about 20 per map, with the points done and
the time) and one when it is done; ``--progress`` forces the bar, ``--no-progress``
silences them.
"""

from __future__ import annotations

import time

from ._sweep_options import add_sweep_arguments

NAME = "stability-map"
HELP = "Floquet stability map for harmonic base rotation, or spectral abscissa over two gains"


def add_arguments(parser):
    parser.add_argument("spec", help="stability-map TOML specification")
    parser.add_argument("--plot", metavar="FILE",
                        help="write the map (PNG, PDF...): growth rate or spectral abscissa "
                             "in 1/s on a colour scale centred on zero, stability boundary")
    parser.add_argument("--out", metavar="FILE.nc",
                        help="write the map to netCDF (checkpointed while it runs; see "
                             "--resume)")
    add_sweep_arguments(parser, items="points",
                        resume_help="continue a partial --out file (points already done are kept)",
                        progress_tail=": start, about 20 while the map runs, end")


def run(args) -> int:
    import numpy as np

    from onboard.design import stability_map
    from onboard.simulate import progress

    spec = stability_map.load_spec(args.spec)
    if args.out:
        from onboard.simulate.results import check_output_path
        check_output_path(args.out)            # before the map is computed
    mode = progress.mode(args.progress)
    if spec.kind == "base_rotation":
        points = len(spec.frequencies) * len(spec.amplitudes)
    else:
        points = len(spec.x.values) * len(spec.y.values)
    start = time.perf_counter()
    if mode == progress.LINES:
        progress.line(NAME, f"{points} points ({spec.kind.replace('_', ' ')} map)")
    data = stability_map.run(spec, scheduler=args.scheduler, workers=args.workers,
                             progress=mode, output=args.out, resume=args.resume)
    if mode == progress.LINES:
        progress.line(NAME, f"{points} points done in {time.perf_counter() - start:.1f} s")
    failed = int(data.attrs.get("failed_points", 0))
    if spec.kind == "base_rotation":
        mu = data["largest_multiplier"].values
        print(f"{spec.file}: {mu.size} points, largest multiplier {np.nanmax(mu):.4f}, "
              f"{int(np.nansum(mu > 1.0))} unstable, {failed} failed")
    else:
        a = data["spectral_abscissa"].values
        print(f"{spec.file}: {a.size} points, spectral abscissa from {np.nanmin(a):.4g} to "
              f"{np.nanmax(a):.4g} 1/s, {int(np.nansum(a < 0))} stable, {failed} failed")
    if args.plot:
        stability_map.plot(data, args.plot)
        print(f"wrote {args.plot}")
    if args.out:
        print(f"wrote {args.out}")
    return 0
