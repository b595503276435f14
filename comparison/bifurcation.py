"""Critical values of a scene parameter on the symmetric branch: the library call behind ``gelsheets bifurcation``.

:func:`scene_bifurcations` follows the symmetric state of a scene across a
range of one parameter, locates every sign change of a reflection class's
lowest eigenvalue (:func:`fem3d.bifurcation.locate_bifurcations`), optionally
follows the branches born at the first one
(:func:`fem3d.bifurcation.follow_bifurcated_branches`) and draws the branch
diagram with the reduced predictions. Values are in the parameter's SI unit
(``thickness`` in m, ``chemical_potential`` in J/mol, ``bottom_modulus`` in Pa).
Every input is checked before the first solve; errors name the parameter of
:func:`scene_bifurcations`.
"""

import math
import os
import time

from fem3d.parameters import PARAMETERS, check_parameter, parameter_unit, with_parameter
from platetheory.errors import ParameterError
from platetheory.files import writable_directory

from .scene import Scene

__all__ = ["scene_bifurcations", "PARAMETERS", "DEFAULT_TOLERANCE", "DEFAULT_INTERVALS", "MESH_CHECKS"]

DEFAULT_TOLERANCE = 1e-3
"""Relative tolerance on a critical value."""

DEFAULT_INTERVALS = 6
"""Continuation intervals across the range."""

MESH_CHECKS = ("auto", "finer", "coarser", "none")
"""How each crossing is checked on a neighbouring mesh (:func:`fem3d.bifurcation.locate_bifurcations`)."""


def _check(scene, parameter, bounds, tolerance, intervals, mesh_check, figure):
    if not isinstance(scene, Scene):
        raise ParameterError("scene", scene, "a comparison.scene.Scene (comparison.load_scene reads one)")
    parameter_unit(parameter)
    try:
        lo, hi = (float(v) for v in bounds)
    except (TypeError, ValueError):
        raise ParameterError("bounds", bounds, "two finite reals A < B") from None
    if not (lo < hi and math.isfinite(lo) and math.isfinite(hi)):
        raise ParameterError("bounds", bounds, "two finite reals A < B")
    if isinstance(tolerance, bool) or not isinstance(tolerance, (int, float)) or not 1e-6 <= tolerance <= 0.1:
        raise ParameterError("tolerance", tolerance, "a real in [1e-06, 0.1]")
    if isinstance(intervals, bool) or not isinstance(intervals, int) or not 1 <= intervals <= 100:
        raise ParameterError("intervals", intervals, "an integer in [1, 100]")
    if mesh_check not in MESH_CHECKS:
        raise ParameterError("mesh_check", mesh_check, "auto, finer, coarser or none")
    if figure is not None:
        figure = os.fspath(figure)
        if not figure.lower().endswith(".png"):
            raise ParameterError("figure", figure, "a file name ending in .png")
        writable_directory(os.path.dirname(os.path.abspath(figure)), "figure", create=False, value=figure)
    try:
        check_parameter(scene.plate, parameter)
    except ParameterError as exc:
        raise ParameterError("parameter", parameter, exc.valid) from None
    for value in (lo, hi):
        try:
            with_parameter(scene.plate, scene.bath, parameter, value)
        except ParameterError as exc:
            raise ParameterError("bounds", bounds, exc.valid) from None
    return (lo, hi), figure


def scene_bifurcations(scene: Scene, parameter: str, bounds: tuple[float, float], *,
                       tolerance: float = DEFAULT_TOLERANCE, intervals: int = DEFAULT_INTERVALS,
                       mesh_check: str = "auto", follow: bool = False, figure=None, title: str | None = None):
    """The bifurcations of ``scene``'s symmetric branch in ``parameter`` over ``bounds``.

    Parameters
    ----------
    scene : comparison.scene.Scene
        Its mesh is the mesh of every solve (a quarter model where exact).
    parameter : str
        One of :data:`fem3d.parameters.PARAMETERS`.
    bounds : (float, float)
        ``(A, B)``, ``A < B``, in the parameter's SI unit.
    tolerance : float
        Relative tolerance on each critical value, in [1e-6, 0.1].
    intervals : int
        Continuation intervals across the range, in [1, 100].
    mesh_check : {"auto", "finer", "coarser", "none"}
        Locate each crossing again on the neighbouring in-plane mesh level and add the
        discretisation error bound to its error bar; ``"none"``: the bar is the bracket only.
    follow : bool
        Also follow the branches born at the first critical point across the rest of the range.
    figure : str or os.PathLike, optional
        A ``.png`` to draw the branch diagram in (curvatures against the parameter, solid where
        stable, with the reduced predictions, or the reason none applies); written atomically.
    title : str, optional
        The figure's title (default: the parameter).

    Returns
    -------
    fem3d.bifurcation.BifurcationResult

    Raises
    ------
    platetheory.errors.ParameterError
        Bad input, before any solve.
    platetheory.errors.SolverError
        A solve failed even after halving the continuation step.

    Examples
    --------
    >>> from comparison.scene import load_scene
    >>> scene_bifurcations(load_scene("appendix_b"), "alpha", (0.9, 0.5))
    Traceback (most recent call last):
    ...
    platetheory.errors.ParameterError: bounds = (0.9, 0.5) is invalid; valid: two finite reals A < B
    """
    bounds, figure = _check(scene, parameter, bounds, tolerance, intervals, mesh_check, figure)

    from fem3d.bifurcation import follow_bifurcated_branches, locate_bifurcations

    result = locate_bifurcations(scene.plate, scene.bath, scene.mesh, parameter=parameter, bounds=bounds,
                                 tol=tolerance, intervals=intervals,
                                 mesh_check=None if mesh_check == "none" else mesh_check)
    if follow:
        t0 = time.perf_counter()
        result.bifurcated = follow_bifurcated_branches(result, scene.plate, scene.bath, scene.mesh,
                                                       intervals=intervals)
        result.wall_time_s += time.perf_counter() - t0
    if figure is not None:
        from .atlas.reduced import diagram_overlays
        from .atlas.plot import branch_diagram

        branch_diagram(figure, result.to_dict(), diagram_overlays(scene.plate, scene.bath, parameter, bounds),
                       title=title or f"branches in {parameter} (solid: stable, dashed: unstable)")
    return result
