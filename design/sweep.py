"""One executor for every grid, map and Monte Carlo study.

``run_sweep(function, grid=...)`` evaluates ``function(**point, **fixed)`` at every point of a
Cartesian grid (or of a list of samples) and gathers the results into one xarray Dataset with
the grid as coordinates:

- local processes by default (``concurrent.futures.ProcessPoolExecutor``, one per core),
  ``scheduler="serial"`` to run in this process, a Dask distributed scheduler when given an
  address (``scheduler="tcp://host:8786"``) or a ``dask.distributed.Client``;
- points are sent in chunks (several per task) so that cheap points are not dominated by the
  task overhead; a tqdm progress bar counts points;
- a point that raises is reported, not fatal: its outputs are NaN and the ``error`` variable
  holds ``"ExceptionType: message"`` (empty string for a good point); ``done`` marks the
  evaluated points;
- the ordering is deterministic (results are placed by grid index, whatever the completion
  order), so every executor gives the same Dataset;
- with ``output=FILE.nc`` the Dataset is written to netCDF (and checkpointed every
  ``checkpoint_seconds`` while running); ``resume=True`` reads a partial file and evaluates
  only the points not yet done;
- Ctrl-C (SIGINT) and SIGTERM stop the sweep: pending points are cancelled, running local
  workers are terminated, everything finished so far is written with the attribute
  ``status = "partial"`` (``"completed"`` when every point is done) and KeyboardInterrupt is
  raised to the caller (the command line exits 130). Resume from the file. The signals go
  through :mod:`simulate.interrupt`: while the main process waits for workers (no CasADi
  here) the handler raises to break off the wait; while it evaluates points itself (serial)
  or writes a checkpoint it only records the request, which is honoured after the point
  (a ``KeyboardInterrupt`` raised inside a CasADi call would become a RuntimeError, caught
  as a failed point, and the interrupt would be lost). The point that was running when the
  signal came is not marked done (its value may come from a run the stop cut short). A
  request already pending in an enclosing ``stop_requests`` block (a tuning run) stops the
  sweep before its first point.

``function`` returns a number, or a dict of numbers / numpy arrays of fixed shape. For the
process pool and Dask it must be picklable (a module-level function, a functools.partial of
one, or an object with picklable state).
"""

from __future__ import annotations

import itertools
import math
import os
import signal
import time
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np
import xarray as xr
from threadpoolctl import threadpool_limits

from onboard.errors import InputError
from onboard.simulate import interrupt

SAMPLE_DIM = "sample"


def _evaluate_chunk(function, fixed, chunk):
    """Run one chunk of (flat index, point) pairs in a worker; never raises."""
    out = []
    for index, point in chunk:
        try:
            value = function(**point, **fixed)
            out.append((index, True, _normalise(value)))
        except Exception as error:  # reported per point, the sweep goes on
            message = " ".join(f"{type(error).__name__}: {error}".split())
            out.append((index, False, message))
    return out


def _normalise(value) -> dict:
    if isinstance(value, Mapping):
        return {str(k): np.asarray(v, dtype=float) for k, v in value.items()}
    return {"value": np.asarray(value, dtype=float)}


def _points(grid, samples):
    if (grid is None) == (samples is None):
        raise InputError(None, "grid", "<missing>" if grid is None else "grid and samples",
                         "exactly one of grid= (Cartesian) or samples= (list)")
    if grid is not None:
        names = list(grid)
        axes = []
        for name in names:
            values = np.asarray(grid[name]).ravel()
            if values.size == 0:
                raise InputError(None, f"grid.{name}", list(values), "at least one value")
            axes.append(values)
        shape = tuple(len(a) for a in axes)
        points = [{n: _scalar(a[i]) for n, a, i in zip(names, axes, idx)}
                  for idx in itertools.product(*[range(len(a)) for a in axes])]
        coords = {n: a for n, a in zip(names, axes)}
        return names, shape, points, coords
    names = list(samples)
    columns = [np.asarray(samples[n]).ravel() for n in names]
    lengths = {len(c) for c in columns}
    if len(lengths) != 1 or 0 in lengths:
        raise InputError(None, "samples", {n: len(c) for n, c in zip(names, columns)},
                         "columns of one common, non-zero length")
    n = lengths.pop()
    points = [{name: _scalar(c[i]) for name, c in zip(names, columns)} for i in range(n)]
    coords = {SAMPLE_DIM: np.arange(n)}
    coords.update({name: (SAMPLE_DIM, c) for name, c in zip(names, columns)})
    return [SAMPLE_DIM], (n,), points, coords


def _scalar(value):
    return value.item() if isinstance(value, np.generic) else value


class _Results:
    """Accumulates point results into fixed-shape arrays."""

    def __init__(self, dims, shape, output_dims):
        self.dims, self.shape = dims, shape
        self.size = int(np.prod(shape))
        self.output_dims = dict(output_dims or {})
        self.values: dict[str, np.ndarray] = {}
        self.errors = np.array([""] * self.size, dtype=object)
        self.done = np.zeros(self.size, dtype=bool)

    def _allocate(self, result):
        for key, value in result.items():
            self.values[key] = np.full((self.size,) + value.shape, np.nan)

    def add(self, index, ok, result):
        self.done[index] = True
        if not ok:
            self.errors[index] = result
            return
        if not self.values:
            self._allocate(result)
        if set(result) != set(self.values) or any(
                result[k].shape != self.values[k].shape[1:] for k in result):
            self.errors[index] = ("InconsistentOutput: keys/shapes "
                                  f"{ {k: v.shape for k, v in result.items()} } differ from "
                                  f"{ {k: v.shape[1:] for k, v in self.values.items()} }")
            return
        for key, value in result.items():
            self.values[key][index] = value
        self.errors[index] = ""

    def load(self, data: xr.Dataset):
        done = data["done"].values.ravel().astype(bool)
        self.done[:] = done
        self.errors[:] = np.asarray(data["error"].values, dtype=object).ravel()
        self.errors[~done] = ""
        listed = data.attrs.get("sweep_outputs")
        names = [k for k in str(listed).split(",") if k] if listed is not None else \
            [k for k in data.data_vars if k not in ("done", "error")]
        for key in names:
            array = data[key].values.reshape((self.size,) + data[key].shape[len(self.dims):])
            self.values[key] = np.asarray(array, dtype=float).copy()

    def dataset(self, coords, attrs) -> xr.Dataset:
        variables = {}
        for key, flat in self.values.items():
            extra = flat.shape[1:]
            names = tuple(self.output_dims.get(key, ())) or tuple(
                f"{key}_dim{k}" for k in range(len(extra)))
            if len(names) != len(extra):
                raise InputError(None, f"output_dims.{key}", names,
                                 f"{len(extra)} dimension names")
            variables[key] = (tuple(self.dims) + names, flat.reshape(self.shape + extra))
        variables["error"] = (tuple(self.dims), self.errors.astype(str).reshape(self.shape))
        variables["done"] = (tuple(self.dims), self.done.reshape(self.shape))
        data = xr.Dataset(variables, coords=coords, attrs=attrs)
        data.attrs["sweep_outputs"] = ",".join(self.values)
        data.attrs["failed_points"] = int(np.sum(self.errors != ""))
        data.attrs["done_points"] = int(np.sum(self.done))
        return data


def _write(data: xr.Dataset, path: Path):
    from onboard.simulate.results import check_output_path

    check_output_path(path)              # never replace a link, a device or a directory
    tmp = path.with_name(path.name + ".partial")
    out = data.copy()
    out["done"] = out["done"].astype("int8")
    out.to_netcdf(tmp)
    os.replace(tmp, path)


def read(path) -> xr.Dataset:
    """Read a sweep file written by :func:`run_sweep` (``done`` back to bool)."""
    with xr.open_dataset(path) as data:
        data = data.load()
    data["done"] = data["done"].astype(bool)
    return data


def _worker_init(blas_threads: int) -> None:
    """Local pool workers: Ctrl-C of the terminal (sent to the whole process group) is the
    main process's to handle, and SIGTERM (inherited as KeyboardInterrupt through fork)
    ends a worker at once when the main process stops the pool."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    # one point per worker at a time: a multi-threaded BLAS in every worker would
    # oversubscribe the cores (and make the serial run look parallel)
    threadpool_limits(limits=blas_threads, user_api="blas")


def _completed(futures, as_completed):
    """Results of ``futures`` in completion order; the waits are interruptible
    (:func:`simulate.interrupt.raising`), what the caller does with a result is not."""
    with interrupt.raising():
        iterator = iter(as_completed(futures))
    while True:
        with interrupt.raising():
            try:
                future = next(iterator)
            except StopIteration:
                return
            result = future.result()
        yield result


def _stop_pool(pool, workers) -> None:
    """Cancel the pending chunks of a process pool and terminate its running ``workers``
    (multiprocessing.Process; their points are not done, a resume evaluates them)."""
    pool.shutdown(wait=False, cancel_futures=True)
    for process in workers:
        try:
            process.terminate()
        except Exception:  # pragma: no cover - already gone
            pass
    for process in workers:
        process.join(timeout=5)


def _chunks(items, size):
    for start in range(0, len(items), size):
        yield items[start:start + size]


def run_sweep(function: Callable[..., Any], grid: Mapping | None = None, *,
              samples: Mapping | None = None, fixed: Mapping | None = None,
              scheduler=None, workers: int | None = None, chunk_size: int | None = None,
              progress: bool = True, output=None, resume: bool = False,
              checkpoint_seconds: float = 30.0, output_dims: Mapping | None = None,
              attrs: Mapping | None = None, description: str = "sweep",
              blas_threads: int = 1) -> xr.Dataset:
    """Evaluate ``function`` over a grid or samples (module docstring).

    Parameters
    ----------
    function : callable(**point, **fixed) -> number or dict of numbers/arrays
    grid : dict name -> 1-D values (Cartesian product, C order, dims in dict order)
    samples : dict name -> 1-D values of one length (dim ``sample``), e.g. Monte Carlo draws
    fixed : dict of keyword arguments passed unchanged to every call
    scheduler : None (local processes), "serial", "processes", "tcp://..." or a
        dask.distributed.Client
    workers : processes of the local pool (default: all cores)
    chunk_size : points per task (default: about 8 tasks per worker)
    output : path of a netCDF file to write (and checkpoint)
    resume : read ``output`` if it exists and evaluate only the points not done
    output_dims : dict output name -> names of its extra dimensions
    progress : True (a tqdm bar), False, or an object with ``update(points)`` and
        ``close()`` (e.g. plain progress lines) told of every finished chunk
    blas_threads : BLAS threads in each local worker process (default 1: one point per core)
    """
    dims, shape, points, coords = _points(grid, samples)
    fixed = dict(fixed or {})
    results = _Results(dims, shape, output_dims)
    path = Path(output) if output is not None else None
    if resume and path is not None and path.exists():
        _load_previous(results, path, dims, coords)
    todo = [(i, p) for i, p in enumerate(points) if not results.done[i]]
    kind = _executor_kind(scheduler)
    n_workers = workers or os.cpu_count() or 1
    if chunk_size is None:
        chunk_size = max(1, math.ceil(len(todo) / (8 * n_workers)))
    chunks = list(_chunks(todo, chunk_size))
    base_attrs = {"description": description, "executor": kind if isinstance(kind, str)
                  else "dask.distributed.Client"}
    base_attrs.update(attrs or {})
    bar = None
    if hasattr(progress, "update"):   # a caller's reporter: update(points), close()
        bar = progress
    elif progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=len(points), initial=len(points) - len(todo), desc=description,
                   unit="pt", leave=False)
    consume = _Consumer(results, bar, path, coords, base_attrs, checkpoint_seconds)
    interrupted = False
    with interrupt.stop_requests():
        try:
            interrupt.check()           # a request pending in an enclosing block
            if not chunks:
                pass
            elif kind == "serial" or (kind == "processes" and n_workers == 1):
                _run_serial(function, fixed, todo, consume)
            elif kind == "processes":
                _run_processes(function, fixed, chunks, consume, n_workers, blas_threads)
            else:
                _run_dask(kind, function, fixed, chunks, consume)
        except KeyboardInterrupt:
            interrupted = True
            raise
        finally:
            if bar is not None:
                bar.close()
            data = _final_dataset(results, coords, base_attrs, interrupted, path)
    return data


def _load_previous(results: _Results, path: Path, dims, coords) -> None:
    """Load a partial sweep file into ``results``; its grid must be the sweep's."""
    previous = read(path)
    for name in dims:
        old = np.asarray(previous[name].values)
        new = np.asarray(coords[name] if not isinstance(coords[name], tuple)
                         else coords[name][1])
        if old.shape != new.shape or not np.array_equal(old, new):
            raise InputError(path, f"coords.{name}", old.tolist()[:5],
                             "the same grid as the sweep being resumed")
    results.load(previous)


def _executor_kind(scheduler):
    """"serial", "processes", a scheduler address or a dask.distributed.Client."""
    kind = "processes" if scheduler is None else scheduler
    if isinstance(kind, str) and kind not in ("serial", "processes") and \
            not kind.startswith(("tcp://", "tls://", "inproc://", "ucx://")):
        raise InputError(None, "scheduler", kind,
                         "'serial', 'processes', a scheduler address tcp://host:port or a "
                         "dask.distributed.Client")
    return kind


class _Consumer:
    """Adds each chunk's results, advances the progress bar and writes a checkpoint
    (``status = "partial"``) when ``checkpoint_seconds`` have passed since the last write."""

    def __init__(self, results, bar, path, coords, base_attrs, checkpoint_seconds):
        self.results, self.bar, self.path = results, bar, path
        self.coords, self.base_attrs = coords, base_attrs
        self.checkpoint_seconds = checkpoint_seconds
        self.last_write = time.monotonic()

    def __call__(self, chunk_result) -> None:
        for index, ok, value in chunk_result:
            self.results.add(index, ok, value)
        if self.bar is not None:
            self.bar.update(len(chunk_result))
        if self.path is not None and \
                time.monotonic() - self.last_write > self.checkpoint_seconds:
            with interrupt.shielded():
                _write(self.results.dataset(self.coords, dict(self.base_attrs,
                                                              status="partial")), self.path)
            self.last_write = time.monotonic()


def _run_serial(function, fixed, todo, consume) -> None:
    """Evaluate the points one by one in this process; a stop request is honoured after a
    point (whose result is then dropped) and after a checkpoint write."""
    for item in todo:
        evaluated = _evaluate_chunk(function, fixed, [item])
        # a signal during the point: its result may come from a run cut short
        interrupt.check()
        consume(evaluated)
        interrupt.check()   # a signal during the checkpoint write


def _run_processes(function, fixed, chunks, consume, n_workers, blas_threads) -> None:
    """Evaluate the chunks on a local process pool; on any exit but completion the pending
    chunks are cancelled and the running workers terminated."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    before = set(multiprocessing.active_children())
    pool = ProcessPoolExecutor(max_workers=n_workers, initializer=_worker_init,
                               initargs=(blas_threads,))
    try:
        with interrupt.raising():
            futures = [pool.submit(_evaluate_chunk, function, fixed, c) for c in chunks]
        for result in _completed(futures, as_completed):
            consume(result)
            interrupt.check()
        with interrupt.raising():
            pool.shutdown(wait=True)
    except BaseException:
        # the pool's workers: the child processes started since the pool was made
        _stop_pool(pool, [p for p in multiprocessing.active_children() if p not in before])
        raise


def _run_dask(kind, function, fixed, chunks, consume) -> None:
    """Evaluate the chunks on a Dask scheduler (an address, whose client is closed at the
    end, or a Client); on any exit but completion the pending futures are cancelled."""
    from dask.distributed import Client, as_completed

    futures = []
    with interrupt.raising():
        client = kind if not isinstance(kind, str) else Client(kind)
    try:
        with interrupt.raising():
            futures = [client.submit(_evaluate_chunk, function, fixed, c, pure=False)
                       for c in chunks]
        for result in _completed(futures, as_completed):
            consume(result)
            interrupt.check()
    except BaseException:
        client.cancel(futures)
        raise
    finally:
        if isinstance(kind, str):
            client.close()


def _final_dataset(results, coords, base_attrs, interrupted, path) -> xr.Dataset:
    """The sweep's Dataset, ``status`` completed or partial, written to ``path`` if given (the
    last write is not interrupted: a second Ctrl-C waits for it)."""
    attributes = dict(base_attrs)
    attributes["status"] = "completed" if bool(results.done.all()) else "partial"
    if interrupted:
        attributes["message"] = "interrupted (Ctrl-C or SIGTERM); resume=True continues"
    data = results.dataset(coords, attributes)
    if path is not None:
        with interrupt.shielded():
            _write(data, path)
    return data
