"""The atlas's tasks, sent to the sweep executor: one cell's stable state, one station's bifurcations."""

from dataclasses import replace
import hashlib
import json
import os
import time


from platetheory.errors import GelsheetsError

from ..paper import IMPERFECTION
from ..results import PointError
from ..scene import scene_from_dict
from .config import ATLAS_VERSION, shape_class

__all__ = ["solve_cell", "solve_boundary", "solve_plate_boundary", "plate_bounds", "PLATE_MARGIN", "PLATE_TOL",
           "PLATE_INTERVALS"]

PLATE_MARGIN = 0.15
"""Half-width of the alpha range the plate model searches around the 3D critical value (clipped to
[0.03, 0.99]): the plate's critical alpha was within 11 % of the 3D one at every atlas plate."""
PLATE_TOL = 1e-3
"""Relative tolerance of the plate model's crossings (its mesh bars are 1e-7 to 1e-3 of alpha there)."""
PLATE_INTERVALS = 3
"""Stations of the plate model's march over its range."""

# ---------------------------------------------------------------- workers (sent to the executor)
def _scene_and_mesh(point_dict):
    scene = scene_from_dict(point_dict["scene"])
    options = dict(point_dict["options"])
    return scene, replace(scene.mesh, symmetry=options.pop("symmetry")), options


def _result(point_dict, payload=None, exc=None):
    out = {key: point_dict[key] for key in ("study", "params", "scene", "options")}
    out["fem"] = payload
    out["error"] = None if exc is None else PointError.from_exception(exc).to_dict()
    return out


def solve_cell(point_dict):
    """One atlas cell: the lowest-energy stable state of a scene and its class (a :func:`run_sweep` solver).

    The symmetric state is solved with the sweep's options; when it is unstable,
    :func:`fem3d.branches.switch_branch` follows its lowest mode once (both signs,
    seed :data:`comparison.paper.IMPERFECTION`) to the stable state of lowest
    energy (when no candidate is stable: the lowest-energy one, ``stable`` False).
    ``fem`` of the result: ``shape_class``, ``stable``, curvatures, ``energy``,
    ``switched``, ``mode_class``, ``symmetric_stable``, ``stable_states`` (every distinct stable
    state the switch found: ``mode_class``, ``sign``, ``energy``, ``shape_class``, lowest energy
    first), ``solves``, ``wall_time_s``;
    on a :class:`~platetheory.errors.GelsheetsError` the error entry instead.
    """
    from fem3d import solve_steady_state
    from fem3d.branches import switch_branch

    t0 = time.perf_counter()
    scene, mesh, options = _scene_and_mesh(point_dict)
    try:
        symmetric = solve_steady_state(scene.plate, scene.bath, mesh, **options)
        state, solves, mode, found = symmetric, 1, None, []
        if not symmetric.stable:
            switch = switch_branch(symmetric, scene.plate, scene.bath, IMPERFECTION, depth=1)
            state, solves, mode = switch.selected, 1 + len(switch.candidates), switch.mode_class
            found = [{"mode_class": c.mode_class, "sign": c.sign, "energy": c.state.energy,
                      "shape_class": shape_class(c.state.kappa_1, c.state.kappa_2, c.state.principal_angle_deg,
                                                 c.state.gaussian_curvature, scene.plate.width,
                                                 c.state.self_contact)}
                     for c in switch.distinct_states()]
    except GelsheetsError as exc:
        return _result(point_dict, exc=exc)
    kind = shape_class(state.kappa_1, state.kappa_2, state.principal_angle_deg, state.gaussian_curvature,
                       scene.plate.width, state.self_contact)
    payload = {"shape_class": kind,
               "stable": state.stable, "kappa_1": state.kappa_1, "kappa_2": state.kappa_2,
               "principal_angle_deg": state.principal_angle_deg, "gaussian_curvature": state.gaussian_curvature,
               "energy": state.energy, "self_contact": state.self_contact, "switched": state is not symmetric,
               "mode_class": mode, "symmetric_stable": symmetric.stable, "symmetry": state.symmetry,
               "stable_states": found,
               "solves": solves, "wall_time_s": time.perf_counter() - t0}
    return _result(point_dict, payload)


def solve_boundary(point_dict):
    """Critical ``alpha`` of one station (a :func:`run_sweep` solver): :meth:`BifurcationResult.to_dict`.

    ``params`` carries ``bounds``, ``tol``, ``intervals``, ``classes``, ``mesh_check`` and
    ``follow`` (follow the bifurcated branches from the first critical point).
    """
    from fem3d.bifurcation import follow_bifurcated_branches, locate_bifurcations

    scene, mesh, _ = _scene_and_mesh(point_dict)
    p = point_dict["params"]
    try:
        r = locate_bifurcations(scene.plate, scene.bath, mesh, parameter="alpha", bounds=tuple(p["bounds"]),
                                tol=p["tol"], intervals=p["intervals"], classes=p["classes"],
                                mesh_check=p["mesh_check"])
        if p["follow"]:
            t0 = time.perf_counter()
            r.bifurcated = follow_bifurcated_branches(r, scene.plate, scene.bath, mesh, intervals=p["intervals"])
            r.wall_time_s += time.perf_counter() - t0
    except GelsheetsError as exc:
        return _result(point_dict, exc=exc)
    return _result(point_dict, r.to_dict())


def plate_bounds(alpha):
    """The alpha range of the plate model's search around a 3D critical ``alpha``."""
    return max(0.03, alpha - PLATE_MARGIN), min(0.99, alpha + PLATE_MARGIN)


def solve_plate_boundary(point_dict):
    """The plate model's critical ``alpha`` of one station (a :func:`run_sweep` solver):
    :meth:`comparison.plate.PlateBifurcation.to_dict`.

    ``params`` carries ``bounds``, ``tol``, ``intervals`` and ``refinements`` of
    :func:`comparison.plate.plate_bifurcation`.
    """
    from ..plate import plate_bifurcation

    scene, _, _ = _scene_and_mesh(point_dict)
    p = point_dict["params"]
    try:
        r = plate_bifurcation(scene, "alpha", tuple(p["bounds"]), tolerance=p["tol"], intervals=p["intervals"],
                              refinements=p["refinements"])
    except GelsheetsError as exc:
        return _result(point_dict, exc=exc)
    return _result(point_dict, r.to_dict())


def _task_dir(cache_dir, kind, config):
    """Cache directory of one kind of task: run_sweep keys by scene and options, the directory by the rest."""
    text = json.dumps({"kind": kind, "version": ATLAS_VERSION, **config}, sort_keys=True)
    return os.path.join(cache_dir, f"{kind}-{hashlib.sha256(text.encode()).hexdigest()[:16]}")
