"""Building the atlas: cells and stations through the sweep machinery, then tables, figures and atlas.json."""

from dataclasses import dataclass
import json
import os
import time

import numpy as np

from platetheory.errors import ParameterError
from platetheory.files import atomic_write_text, writable_directory
from platetheory.models import Bath

from .. import rows as row_io
from ..scene import Scene
from ..sweep import SweepPoint, check_jobs, executor_for, run_sweep
from .cells import PLATE_INTERVALS, PLATE_TOL, _task_dir, plate_bounds, solve_boundary, solve_cell, solve_plate_boundary
from .config import BOUNDARY_BOUNDS, FULL, NO_STABLE_STATE, PREDICTIONS, QUICK, atlas_maps
from .grid import AdaptiveGrid
from .reduced import reduced_critical_values
from .results import PLATE_MODEL, AtlasMap, AtlasResult, BoundaryStation, critical_table, scaling_fits, scaling_points

__all__ = ["HeadlineRow", "headline_rows", "build_atlas"]

# ---------------------------------------------------------------- the driver
def _cell_points(spec, grid, nodes, mesh):
    points = []
    for node in nodes:
        tx, ty = grid.fraction(node)
        x, y = spec.x.at(tx), spec.y.at(ty)
        points.append(SweepPoint(f"atlas-{spec.name}", {"kind": "cell", "x": x, "y": y},
                                 Scene(spec.plate_at(x, y), mesh=mesh)))
    return points


def _region(kind):
    """The class as the refinement sees it: ``flat`` (only at alpha = 1, no mismatch) is the dome's limit,
    so the line alpha = 1 is not a boundary to refine."""
    return "dome" if kind == "flat" else kind


def _cell(point, entry):
    fem = entry["fem"]
    base = {"x": point.params["x"], "y": point.params["y"]}
    if fem is None:
        return {**base, "shape_class": "failed", "state_class": None, "stable": None, "kappa_1": None,
                "kappa_2": None, "energy": None, "switched": None, "stable_states": [],
                "error": entry["error"]["message"]}
    cell = {**base, **{k: fem[k] for k in ("shape_class", "stable", "kappa_1", "kappa_2", "energy", "switched")},
            "error": None}
    # Every stable state found, with its energy: those the switch reached, or the symmetric state itself.
    if fem["switched"]:
        cell["stable_states"] = fem["stable_states"]
    elif fem["stable"]:
        cell["stable_states"] = [{"mode_class": None, "sign": 0, "energy": fem["energy"],
                                  "shape_class": fem["shape_class"]}]
    else:
        cell["stable_states"] = []
    # the two rolls of a mirror-symmetric plate are mirror images of equal energy: one class
    if cell["shape_class"] == "roll along y" and point.scene.plate.xy_symmetric:
        cell["shape_class"] = "roll along x"
    cell["state_class"] = cell["shape_class"]
    if fem["stable"] is False and cell["shape_class"] != "self-contact":
        cell["shape_class"] = NO_STABLE_STATE
    return cell


class _Runner:
    """Runs batches of tasks through :func:`run_sweep` on one executor and counts what was solved."""

    def __init__(self, cache_dir, executor, jobs, progress):
        self.cache_dir, self.executor, self.jobs, self.progress = cache_dir, executor, jobs, progress
        self.solved = 0

    def __call__(self, points, directory, solver):
        before = len(os.listdir(directory)) if os.path.isdir(directory) else 0
        results = run_sweep(points, directory, executor=self.executor, jobs=self.jobs, progress=self.progress,
                            solver=solver)
        self.solved += len(os.listdir(directory)) - before
        return results


def _boundaries(specs, config, mesh, run, solver):
    """BoundaryStation lists of every map (one batch per ``follow`` flag; equal scenes solved once)."""
    out = {s.name: {} for s in specs}
    for follow in (False, True):
        params = {"bounds": list(BOUNDARY_BOUNDS), "tol": config.tol, "intervals": config.intervals,
                  "classes": None if config.classes is None else list(config.classes),
                  "mesh_check": config.mesh_check, "follow": follow}
        tasks = [(s, y) for s in specs for y in s.stations if (y in s.follow) == follow]
        if not tasks:
            continue
        points = [SweepPoint(f"atlas-{s.name}", {"kind": "boundary", "y": y, **params},
                             Scene(s.station_plate(y), mesh=mesh)) for s, y in tasks]
        for (s, y), entry in zip(tasks, run(points, _task_dir(run.cache_dir, "boundary", params), solver)):
            out[s.name][y] = BoundaryStation.from_result(y, entry)
    return {name: [stations[y] for y in sorted(stations)] for name, stations in out.items()}


def _plate_boundaries(specs, stations, config, mesh, run, solver):
    """The plate model's crossings at every isotropic station with a 3D one: ``(map, y)`` -> result entry.

    The plate model's search is centred on the 3D critical value (:func:`~comparison.atlas.cells.plate_bounds`),
    so its cache directory is keyed by the atlas configuration that produced that value.
    """
    params = {"tol": PLATE_TOL, "intervals": PLATE_INTERVALS, "refinements": config.plate_refinements}
    tasks = [(s, st) for s in specs if s.plate.architecture == "isotropic" for st in stations[s.name] if st.first]
    if not tasks:
        return {}
    points = [SweepPoint(f"atlas-{s.name}", {"kind": "plate-boundary", "y": st.y,
                                              "bounds": list(plate_bounds(st.first["value"])), **params},
                         Scene(s.station_plate(st.y), mesh=mesh)) for s, st in tasks]
    directory = _task_dir(run.cache_dir, "plate-boundary", {**params, "config": config.name})
    return {(s.name, st.y): entry for (s, st), entry in zip(tasks, run(points, directory, solver))}


def _threshold_lines(spec, model, count=9, bath=Bath()):
    ys = [spec.y.at(t) for t in np.linspace(0.0, 1.0, count)]
    lines = {p: {"y": ys, "alpha": []} for p in PREDICTIONS}
    for y in ys:
        for prediction, roots in reduced_critical_values(spec.station_plate(y, bath), bath, model).items():
            lines[prediction]["alpha"].append(roots[0] if roots else None)
    return lines


def _write_tables(result, out):
    tabdir = writable_directory(os.path.join(out, "tables"), "out")
    paths = [os.path.join(tabdir, f) for f in ("critical.csv", "critical.json", "critical.md", "critical.html",
                                                 "scaling.csv")]
    row_io.write_csv(result.critical, paths[0])
    row_io.write_json(result.critical, paths[1])
    headline = headline_rows(result.critical)
    atomic_write_text(paths[2], row_io.to_markdown(headline) + "\n")
    atomic_write_text(paths[3], row_io.to_html(headline) + "\n")
    row_io.write_csv([f.to_dict() for f in result.scaling], paths[4])
    path = os.path.join(out, "atlas.json")
    atomic_write_text(path, json.dumps(result.to_dict(), indent=1, allow_nan=False))
    return paths + [path]


@dataclass(frozen=True)
class HeadlineRow:
    """One row of the headline critical-value table (:func:`headline_rows`): a 3D critical alpha and a prediction.

    Attributes
    ----------
    family, station, mode_class : str
        The plate family, the station (``"AR 1"``) and the critical mode's reflection class.
    fem, fem_error : float
        The 3D critical alpha and its error bar.
    prediction : str
        The reduced threshold (:data:`~comparison.atlas.config.PREDICTIONS`).
    reduced : float or None
        Its critical alpha nearest the 3D one (None: no root).
    rel_diff : float or None
        ``reduced / fem - 1``.
    """

    family: str
    station: str
    mode_class: str
    fem: float
    fem_error: float
    prediction: str
    reduced: float | None
    rel_diff: float | None


def headline_rows(critical) -> list[HeadlineRow]:
    """The critical-value table with its first natural-curvature model only, and the plate rung (the report's
    headline).

    ``critical``: the rows of :func:`~comparison.atlas.results.critical_table`, dicts as in ``atlas.json``.
    """
    first = critical[0]["model"] if critical else None
    return [row_io.from_dict(HeadlineRow, r) for r in critical if r["model"] in (first, PLATE_MODEL)]


def build_atlas(out, *, quick=False, jobs=None, scheduler=None, cache_dir=None, progress=None, maps=None,
                models=None, figures=True, cell_solver=solve_cell, boundary_solver=solve_boundary,
                plate_solver=solve_plate_boundary):
    """Compute the atlas (maps, boundaries, scaling test, critical-value table) and write it into ``out``.

    Parameters
    ----------
    out : str
        Output directory: ``atlas.json``, ``tables/`` (critical values as CSV, JSON, Markdown,
        HTML; scaling fits as CSV) and ``figures/`` (PNG).
    quick : bool
        :data:`QUICK` (8 per side, 4 x 3 coarse nodes, one refinement, few stations) instead of :data:`FULL`.
    jobs, scheduler
        Local worker processes, or a Dask scheduler address (:func:`comparison.sweep.executor_for`).
    cache_dir : str, optional
        Task cache (default ``out/cache``); a killed run restarts where it stopped.
    progress : bool, optional
        Progress line on stderr (default: when it is a terminal).
    maps : sequence of str, optional
        Names of a subset of :func:`atlas_maps`.
    models : sequence of str, optional
        Natural-curvature models of the critical-value table (default: all, the default
        model first); the first also gives the maps' threshold lines and the scaling test.
    figures : bool
        Draw the PNGs (:mod:`comparison.atlas.plot`).
    cell_solver, boundary_solver, plate_solver : callable
        ``point_dict -> result dict`` workers (:func:`solve_cell`, :func:`solve_boundary`,
        :func:`solve_plate_boundary`: the plate rung's critical alpha at each isotropic station with a 3D
        crossing); replaceable, e.g. by cheap fakes in tests; ``plate_solver=None`` leaves the plate rung out.

    Returns
    -------
    AtlasResult
    """
    from platetheory.curvature import CURVATURE_MODELS, DEFAULT_MODEL

    t0 = time.perf_counter()
    models = tuple(models or (DEFAULT_MODEL, *(m for m in CURVATURE_MODELS if m != DEFAULT_MODEL)))
    for model in models:
        if model not in CURVATURE_MODELS:
            raise ParameterError("models", model, f"one of {', '.join(CURVATURE_MODELS)}")
    config = QUICK if quick else FULL
    specs = atlas_maps(config)
    if maps is not None:
        names = [s.name for s in specs]
        for name in maps:
            if name not in names:
                raise ParameterError("maps", name, f"one of {', '.join(names)}")
        specs = [s for s in specs if s.name in maps]
    jobs = check_jobs(jobs)  # before anything is written
    out = writable_directory(out, "out")
    cache_dir = writable_directory(cache_dir or os.path.join(out, "cache"), "cache_dir")
    from fem3d.options import MeshOptions

    mesh = MeshOptions(elements_per_side=config.elements_per_side)
    executor = executor_for(scheduler, jobs) if (scheduler or (jobs or os.cpu_count() or 1) > 1) else None
    run = _Runner(cache_dir, executor, 1 if executor is None else jobs, progress)
    try:
        stations = _boundaries(specs, config, mesh, run, boundary_solver)
        plates = {} if plate_solver is None else _plate_boundaries(specs, stations, config, mesh, run, plate_solver)
        grids = {s.name: AdaptiveGrid(config.nx, config.ny, s.levels) for s in specs if s.cells}
        cells = {s.name: {} for s in specs}
        celldir = _task_dir(cache_dir, "cell", {})
        rounds = max((g.levels for g in grids.values()), default=0)
        for level in range(rounds + 1):
            batch = []
            for s in (s for s in specs if s.cells):
                nodes = grids[s.name].pending()
                batch += zip([s] * len(nodes), nodes, _cell_points(s, grids[s.name], nodes, mesh))
            for (s, node, point), entry in zip(batch, run([p for _, _, p in batch], celldir, cell_solver)):
                cells[s.name][node] = _cell(point, entry)
                grids[s.name].update([node], [_region(cells[s.name][node]["shape_class"])])
            if level < rounds and not sum(g.refine() for g in grids.values() if level < g.levels):
                break
    finally:
        if executor is not None:
            executor.shutdown()
    built = []
    for s in specs:
        g = grids.get(s.name)
        leaves = []
        for cell in g.leaves if g else ():
            (i0, j0), (i1, j1) = cell[:2], (cell[0] + cell[2], cell[1] + cell[2])
            leaves.append({"x0": s.x.at(i0 / g.shape[0]), "x1": s.x.at(i1 / g.shape[0]),
                           "y0": s.y.at(j0 / g.shape[1]), "y1": s.y.at(j1 / g.shape[1]), "mixed": g._mixed(cell)})
        built.append(AtlasMap(s, [cells[s.name][n] for n in sorted(cells[s.name])], leaves, stations[s.name],
                              _threshold_lines(s, models[0]), len(cells[s.name])))
    points = scaling_points(built, model=models[0])
    diagrams = {}
    for m in built:
        for st in m.stations:
            if st.y in m.spec.follow and st.result is not None and st.result.get("critical"):
                diagrams.setdefault(m.spec.family, st.result)
    critical = critical_table(built, models=models, plates=plates)
    result = AtlasResult(config, built, points, scaling_fits(points), critical, diagrams, solves=run.solved)
    result.wall_time_s = time.perf_counter() - t0
    result.files = _write_tables(result, out)
    if figures:
        from . import plot

        result.files += plot.draw_atlas(result, writable_directory(os.path.join(out, "figures"), "out"))
    result.wall_time_s = time.perf_counter() - t0
    atomic_write_text(os.path.join(out, "atlas.json"), json.dumps(result.to_dict(), indent=1, allow_nan=False))
    return result
