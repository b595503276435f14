"""Sweeps: many FEM solves, run in parallel, cached by the content of what was solved.

A sweep is a list of :class:`SweepPoint` (a scene plus solver options, tagged
with the study it belongs to and the parameter values it stands for).
:func:`run_sweep` looks every point up in a cache directory first, sends the
missing ones to a ``concurrent.futures``-style executor (a local process pool
by default, a Dask cluster through :func:`executor_for`), and writes each
result to the cache the moment it arrives. Cache entries are written to a
temporary file in the same directory and renamed into place, so an
interrupted sweep keeps every finished point, never leaves a half-written
entry, and a rerun solves only what is missing.

One JSON file per point, named by :func:`point_key`: a SHA-256 over the
scene's content (mesh counts always written out, so a scene that leaves
them implicit and one that spells them out share an entry), the solver
options and :data:`CACHE_VERSION`. A point whose solve fails is cached too,
as an error entry: the failure is a property of the scene and the solver,
and repeating it would cost the same again.
"""

import concurrent.futures
from dataclasses import dataclass, replace
import hashlib
import json
import numbers
import os
from pathlib import Path
import re
import signal
import sys
import time
import types
import warnings
import weakref

import threadpoolctl

from platetheory.errors import GelsheetsError, ParameterError
from platetheory.files import atomic_write_text, writable_directory

from fem3d.options import check_imperfection

from .results import PointError
from .scene import Scene, scene_from_dict, scene_hash, scene_to_dict

__all__ = ["CACHE_VERSION", "SOLVER_OPTIONS", "SYMMETRIES", "SweepPoint", "point_to_dict",
           "solve_point", "point_key", "run_sweep", "executor_for", "check_jobs", "CLUSTER_HINT"]

CACHE_VERSION = 2
"""Version of the meaning of a cached result; bump it when a solver change alters results."""

SOLVER_OPTIONS = types.MappingProxyType({"bent_start": True, "continuation": True, "stability": True, "maxiter": 60})
"""Options of :func:`fem3d.solve_steady_state` fixed for every sweep (part of the cache key)."""

SYMMETRIES = ("auto", "full")
"""Accepted :attr:`SweepPoint.symmetry` values ("quarter" is what "auto" picks when exact)."""

CLUSTER_HINT = 'pip install "gelsheets[cluster]"'
_CONNECT_TIMEOUT = "10s"
_ADDRESS = re.compile(r"[a-z][a-z0-9+.-]*://\S+")


@dataclass(frozen=True)
class SweepPoint:
    """One solve of a sweep.

    Parameters
    ----------
    study : str
        Name of the study the point belongs to (e.g. ``"fig1"``).
    params : dict
        The swept values this point stands for, e.g. ``{"alpha": 0.5}``;
        JSON-ready scalars. Copied on construction.
    scene : Scene
        Plate, bath and mesh to solve.
    imperfection : float
        Amplitude of the cylindrical start perturbation of
        :func:`fem3d.solve_steady_state`, in [0, 1] (units of ``L2``).
    symmetry : {"auto", "full"}
        ``"auto"``: a quarter model whenever it is exact; ``"full"``: the whole plate.
    """

    study: str
    params: dict
    scene: Scene
    imperfection: float = 0.0
    symmetry: str = "auto"

    def __post_init__(self):
        if not isinstance(self.study, str) or not self.study:
            raise ParameterError("study", self.study, "a non-empty string")
        if not isinstance(self.params, dict):
            raise ParameterError("params", self.params, "a dict of the swept values")
        object.__setattr__(self, "params", dict(self.params))
        if not isinstance(self.scene, Scene):
            raise ParameterError("scene", self.scene, "a comparison.scene.Scene")
        object.__setattr__(self, "imperfection", check_imperfection("imperfection", self.imperfection))
        if self.symmetry not in SYMMETRIES:
            raise ParameterError("symmetry", self.symmetry, " or ".join(SYMMETRIES))

    @property
    def options(self):
        """Solver options of this point (plain data, part of its cache key)."""
        return {"imperfection": self.imperfection, "symmetry": self.symmetry, **SOLVER_OPTIONS}


def point_to_dict(point: "SweepPoint") -> dict:
    """The plain-data form of ``point`` that :func:`solve_point` takes (picklable, JSON-ready).

    Parameters
    ----------
    point : SweepPoint

    Returns
    -------
    dict
        Keys ``study``, ``params``, ``scene`` (:func:`~comparison.scene.scene_to_dict`) and ``options``.
    """
    return {"study": point.study, "params": dict(point.params), "scene": scene_to_dict(point.scene),
            "options": point.options}


def solve_point(point_dict: dict) -> dict:
    """Solve one sweep point by 3D FEM: the worker that :func:`run_sweep` sends to an executor.

    Top-level and fed plain data (:func:`point_to_dict`), so it pickles by
    reference to any process pool or Dask worker that can import gelsheets.

    Parameters
    ----------
    point_dict : dict
        As returned by :func:`point_to_dict`.

    Returns
    -------
    dict
        ``{"study", "params", "scene", "options", "fem", "error"}``
        (:class:`comparison.results.PointResult` reads it): ``fem`` is
        :meth:`fem3d.SteadyState.to_dict` with the deformed surface and
        ``error`` is None; when the solve raises any
        :class:`~platetheory.errors.GelsheetsError` (non-convergence, a failed
        stability analysis...) ``fem`` is None and ``error`` is
        :meth:`comparison.results.PointError.to_dict`, so one failed point
        never aborts a sweep or a report.
    """
    import fem3d

    scene = scene_from_dict(point_dict["scene"])
    options = dict(point_dict["options"])
    mesh = replace(scene.mesh, symmetry=options.pop("symmetry"))
    result = {key: point_dict[key] for key in ("study", "params", "scene", "options")}
    try:
        state = fem3d.solve_steady_state(scene.plate, scene.bath, mesh, **options)
    except GelsheetsError as exc:  # non-convergence, a failed stability analysis, a mesh refused...
        result["fem"] = None
        result["error"] = PointError.from_exception(exc).to_dict()
    else:
        result["fem"] = state.to_dict(surface=True)
        result["error"] = None
    return result


def point_key(point: "SweepPoint") -> str:
    """Cache key of ``point``: SHA-256 (hex) of what is solved and how.

    Covers :func:`~comparison.scene.scene_hash` of the scene (its mesh
    counts always written out, defaults included), the solver options
    (:attr:`SweepPoint.options`) and :data:`CACHE_VERSION`; not the study
    name nor ``params``, so equal solves in different studies share a result.

    Parameters
    ----------
    point : SweepPoint

    Returns
    -------
    str
        64 lowercase hexadecimal digits.
    """
    if not isinstance(point, SweepPoint):
        raise ParameterError("point", point, "a SweepPoint")
    payload = {"cache_version": CACHE_VERSION, "scene": scene_hash(point.scene),
               "options": point.options}
    text = json.dumps(payload, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("ascii")).hexdigest()


# ---------------------------------------------------------------- cache
def _prepare_cache_dir(cache_dir):
    """``cache_dir`` as a Path, created if missing; ParameterError unless it is writable."""
    return Path(writable_directory(cache_dir, "cache_dir"))


def _cache_path(cache_dir, key):
    return cache_dir / f"{key}.json"


def _read_entry(cache_dir, key):
    """The cached result for ``key``, or None on a miss; an unusable entry warns and counts as a miss."""
    path = _cache_path(cache_dir, key)
    try:
        with open(path, encoding="utf-8") as f:
            entry = json.load(f)
    except FileNotFoundError:
        return None
    except (OSError, ValueError) as exc:
        warnings.warn(f"cache entry {path} is unreadable ({exc}); solving it again", RuntimeWarning)
        return None
    result = entry.get("result") if isinstance(entry, dict) else None
    if (not isinstance(result, dict) or entry.get("key") != key or entry.get("cache_version") != CACHE_VERSION
            or not {"fem", "error"} <= result.keys()):
        warnings.warn(f"cache entry {path} does not hold the result of its key; solving it again",
                      RuntimeWarning)
        return None
    return result


def _write_entry(cache_dir, key, result):
    """Write the entry for ``key`` atomically, also on KeyboardInterrupt: no partial entry survives."""
    atomic_write_text(_cache_path(cache_dir, key),
                      json.dumps({"key": key, "cache_version": CACHE_VERSION, "result": result}))


# ---------------------------------------------------------------- progress
def _clock(seconds):
    seconds = int(round(seconds))
    return f"{seconds // 3600}:{seconds // 60 % 60:02d}:{seconds % 60:02d}"


class _Progress:
    """One ``\\r``-updated status line on stderr: done/total, cached, elapsed, ETA."""

    def __init__(self, total, enabled):
        self.total, self.enabled = total, enabled
        self.done = self.cached = self.solved = 0
        self.start = time.perf_counter()
        self.width = 0

    def update(self, solved=0, cached=0):
        self.solved += solved
        self.cached += cached
        self.done += solved + cached
        if not self.enabled:
            return
        elapsed = time.perf_counter() - self.start
        if self.solved:
            eta = _clock(elapsed / self.solved * (self.total - self.done))
        else:
            eta = "--:--" if self.done < self.total else _clock(0)
        line = (f"sweep: {self.done}/{self.total} points ({self.cached} cached), "
                f"elapsed {_clock(elapsed)}, ETA {eta}")
        sys.stderr.write("\r" + line.ljust(self.width))
        sys.stderr.flush()
        self.width = len(line)

    def close(self):
        if self.enabled and self.width:
            sys.stderr.write("\n")
            sys.stderr.flush()


# ---------------------------------------------------------------- running
def check_jobs(jobs, name="jobs"):
    """``jobs`` as an int (None stays None: one worker per CPU); a ParameterError named ``name`` unless a positive integer.

    >>> check_jobs(2), check_jobs(None)
    (2, None)
    """
    if jobs is None:
        return None
    if isinstance(jobs, bool) or not isinstance(jobs, numbers.Integral) or jobs < 1:
        raise ParameterError(name, jobs, "a positive integer (None: one per CPU)")
    return int(jobs)


def _labelled(result, point, point_dict):
    """``result`` re-labelled for ``point`` (a shared cache entry may come from another study)."""
    return {**result, "study": point.study, "params": dict(point.params), "scene": point_dict["scene"],
            "options": point_dict["options"]}


def run_sweep(points, cache_dir, *, executor=None, jobs=None, progress=None, solver=solve_point):
    """Solve every point, from the cache where possible, in parallel otherwise.

    Parameters
    ----------
    points : sequence of SweepPoint
    cache_dir : str or os.PathLike
        Directory of the cache (created if missing); one ``<key>.json`` per point.
    executor : concurrent.futures.Executor, optional
        Where to run the missing points, e.g. :func:`executor_for`'s Dask
        executor; left running on return. Default: a process pool of
        ``jobs`` workers, shut down on return.
    jobs : int, optional
        Worker processes of the default pool (default: one per CPU); 1 runs
        the points in this process, without a pool. Ignored with ``executor``.
    progress : bool, optional
        Status line on stderr; default: only when stderr is a terminal.
    solver : callable
        ``solver(point_dict) -> result dict`` (:func:`solve_point`); must be
        picklable for a pool. Replaceable for tests.

    Returns
    -------
    list of dict
        One result per point, in the order of ``points`` (see :func:`solve_point`).

    Raises
    ------
    platetheory.errors.ParameterError
        ``cache_dir`` cannot be created or written, ``jobs`` is invalid, or an
        entry of ``points`` is not a SweepPoint: before anything is solved.

    Notes
    -----
    Points with equal keys are solved once. Each result is written to the
    cache as it arrives; on an exception (including KeyboardInterrupt) the
    pending points are cancelled, the finished ones stay cached, and the
    exception propagates.
    """
    points = list(points)
    for i, point in enumerate(points):
        if not isinstance(point, SweepPoint):
            raise ParameterError(f"points[{i}]", point, "a SweepPoint")
    jobs = check_jobs(jobs)
    cache = _prepare_cache_dir(cache_dir)
    show = sys.stderr.isatty() if progress is None else bool(progress)
    bar = _Progress(len(points), show)
    dicts = [point_to_dict(p) for p in points]
    results = [None] * len(points)
    missing = {}  # key -> indices of the points that need it
    for i, point in enumerate(points):
        key = point_key(point)
        if key in missing:
            missing[key].append(i)
            continue
        cached = _read_entry(cache, key)
        if cached is None:
            missing[key] = [i]
        else:
            results[i] = _labelled(cached, point, dicts[i])
            bar.update(cached=1)

    def finish(key, result):
        _write_entry(cache, key, result)
        for i in missing[key]:
            results[i] = _labelled(result, points[i], dicts[i])
        bar.update(solved=len(missing[key]))

    try:
        if missing and executor is None and jobs == 1:
            for key, indices in missing.items():
                finish(key, solver(dicts[indices[0]]))
        elif missing and executor is None:
            workers = min(jobs or os.cpu_count() or 1, len(missing))
            pool = concurrent.futures.ProcessPoolExecutor(max_workers=workers, initializer=_ignore_interrupt)
            try:
                _drain(pool, solver, missing, dicts, finish)
            except BaseException:
                _terminate(pool)
                raise
            pool.shutdown()
        elif missing:
            _drain(executor, solver, missing, dicts, finish)
    finally:
        bar.close()
    return results


def _one_thread():
    """A pool worker's BLAS on one thread: the workers share the cores already, and two workers each running
    two OpenBLAS threads on two cores ran the plate rung's dense products five times slower (measured: two
    plate bifurcations side by side, 39 s each, against 8 s one thread each)."""
    threadpoolctl.threadpool_limits(1)


def _ignore_interrupt():
    """Pool workers leave Ctrl-C to the parent, which stops them (:func:`_terminate`): no traceback per worker."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _one_thread()


def _terminate(pool):
    """Stop ``pool`` now: pending tasks cancelled, running solves killed (they are not cached, so nothing is lost)."""
    # ProcessPoolExecutor has no public way to kill its workers before Python 3.14's terminate_workers().
    workers = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in workers:
        process.terminate()
    for process in workers:
        process.join()


def _drain(executor, solver, missing, dicts, finish):
    """Submit one task per missing key and ``finish`` each as it completes; cancel the rest on error."""
    futures = {executor.submit(solver, dicts[indices[0]]): key for key, indices in missing.items()}
    try:
        for future in concurrent.futures.as_completed(futures):
            finish(futures[future], future.result())
    except BaseException:
        for future in futures:
            future.cancel()
        raise


def executor_for(scheduler=None, jobs=None):
    """The executor a sweep runs on: a local process pool, or a Dask cluster.

    Parameters
    ----------
    scheduler : str, optional
        Address of a running Dask scheduler, e.g. ``"tcp://10.0.0.5:8786"``.
        Needs the optional extra ``gelsheets[cluster]``. Default: local processes.
    jobs : int, optional
        Workers of the local pool (default: one per CPU); ignored with a
        scheduler, whose cluster has its own workers.

    Returns
    -------
    concurrent.futures.Executor
        A ``ProcessPoolExecutor``, or ``distributed.Client(scheduler).get_executor()``;
        the Dask client is closed when the executor is garbage-collected.
        Pass it to :func:`run_sweep` and call its ``shutdown()`` when done.

    Raises
    ------
    platetheory.errors.ParameterError
        ``jobs`` invalid; ``scheduler`` not an address, ``distributed`` not
        installed, or no scheduler answering there.
    """
    jobs = check_jobs(jobs)
    if scheduler is None:
        return concurrent.futures.ProcessPoolExecutor(max_workers=jobs or os.cpu_count() or 1, initializer=_one_thread)
    if not isinstance(scheduler, str) or not _ADDRESS.fullmatch(scheduler):
        raise ParameterError("scheduler", scheduler, "a Dask scheduler address such as tcp://HOST:PORT")
    try:
        import distributed
    except ImportError:
        raise ParameterError("scheduler", scheduler,
                             f"a Dask scheduler address, usable once Dask is installed: {CLUSTER_HINT}") from None
    try:
        client = distributed.Client(scheduler, timeout=_CONNECT_TIMEOUT)
    except (OSError, TimeoutError) as exc:
        raise ParameterError("scheduler", scheduler, f"the address of a running Dask scheduler ({exc})") from exc
    executor = client.get_executor()
    weakref.finalize(executor, client.close)
    return executor
