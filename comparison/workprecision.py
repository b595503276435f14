"""Error against run time: the data of the work-precision diagram.

For the FEM, a *mesh ladder* is a list of sweep results of one physical scene
that differ only in the mesh. Results are grouped into discretisation
families, one curve each: same element (``hex2``, ``hexs2``) and same number
of elements through each layer; within a family the levels differ in
``elements_per_side``. Each level gets an estimated relative discretisation
error of the centre Gaussian curvature ``K`` (:func:`fem_error_estimates`):

* ``"richardson"``: from the three finest levels ``n1 < n2 < n3`` the observed
  order ``p`` solves ``(K1 - K2)/(K2 - K3) = (n1^-p - n2^-p)/(n2^-p - n3^-p)``
  (``K_n = K* + C n^-p``, ``n`` = elements per side), and
  ``K* = K3 + (K3 - K2)/((n3/n2)^p - 1)``; each level's error is
  ``|K_n - K*|/|K*|``. Used when the two differences ``K1 - K2`` and
  ``K2 - K3`` have one sign (monotone convergence) and a root ``p`` in
  :data:`ORDER_RANGE` exists.
* ``"finest-level"``: otherwise each coarser level is compared with the
  finest, ``|K_n - K_finest|/|K_finest|``. The finest level's own error is
  bounded from its difference with the next coarser level ``n'``: if
  ``K_n = K* + C n^-p``, the finer level's error is ``r^p/(1 - r^p)`` times
  the difference, ``r = n'/n < 1``, which for any order ``p >=``
  :data:`ASSUMED_ORDER` (= 1) is at most ``r/(1 - r)`` times it (3 for
  ``6 -> 8``; the same bound as :mod:`fem3d.accuracy`). An upper estimate,
  computed for that level; with a single level there is none.

Each reduced model is one point (:func:`reduced_model_points`): its run time
(minimum over repeats of :func:`time.perf_counter`, the least noisy estimate
of its cost) against its relative disagreement with the converged FEM ``K``.
A natural-curvature model predicts a sphere, ``K_model = kappa_o^2``, compared
with ``|K_fem|``: the FEM sign convention makes the dome's ``K`` positive
anyway, and the magnitude keeps the comparison meaningful for a developable
or anticlastic FEM state. The Ritz plate model predicts ``kappa_1 kappa_2``
itself.

Examples
--------
>>> from dataclasses import replace
>>> from comparison.results import FemSummary, PointResult
>>> from comparison.scene import load_scene
>>> from fem3d.options import MeshOptions
>>> scene = load_scene("appendix_b")
>>> ladder = [PointResult("ladder", {"n": n}, replace(scene, mesh=MeshOptions(elements_per_side=n)), {},
...                       FemSummary(0.0, 0.0, 100.0 + 50.0 * n**-2.0, dofs=10 * n * n, wall_time_s=0.01 * n * n))
...           for n in (4, 8, 16)]
>>> rows = fem_error_estimates(ladder)
>>> rows[-1].method, round(rows[-1].observed_order, 6), round(rows[-1].K_extrapolated, 6)
('richardson', 2.0, 100.0)
"""

from dataclasses import dataclass
import math
import time

from scipy.optimize import brentq

from platetheory import CURVATURE_MODELS, natural_curvature
from platetheory.errors import GelsheetsError, ParameterError

from . import rows as row_io
from .results import as_point_result
from .scene import Scene, scene_from_dict
from .tables import RITZ_CURVATURE_MODEL, RITZ_LENGTHS, relative_difference, ritz_state

__all__ = ["ORDER_RANGE", "ASSUMED_ORDER", "mesh_of", "family_of", "richardson", "LevelEstimate",
           "fem_error_estimates", "ReducedModelPoint", "reduced_model_points", "WorkPrecisionRow",
           "work_precision_table", "WORK_PRECISION_COLUMNS", "plate_model_rows", "PLATE_FAMILY",
           "PLATE_REFINEMENTS"]

ORDER_RANGE = (0.25, 12.0)
"""Observed orders accepted by the Richardson estimate."""

ASSUMED_ORDER = 1.0
"""Smallest convergence order the finest level's bound holds for when Richardson does not apply."""

PLATE_FAMILY = "plate model (Koiter)"
"""The plate rung's curve in the work-precision diagram."""

PLATE_REFINEMENTS = (3, 4)
"""Quarter meshes of the plate rung's curve (its default solve, and the next mesh: 2,082 and 7,602 DOFs on
the square)."""



@dataclass(frozen=True)
class LevelEstimate:
    """One level of a mesh family with its estimated discretisation error (:func:`fem_error_estimates`).

    Attributes
    ----------
    element : str
    elements_per_side, elements_per_layer : int
    dofs : int or None
    wall_time_s : float or None
        The solve's own wall time.
    K : float
        The level's centre Gaussian curvature (1/m^2).
    K_extrapolated : float or None
        The reference the errors are taken against (the Richardson limit or the finest level).
    rel_error : float or None
        ``|K - K_extrapolated| / |K_extrapolated|``, or the finest level's bound (module docstring);
        None for a single level.
    method : str
        ``"richardson"``, ``"finest-level"`` or ``"single level"``.
    observed_order : float or None
        The Richardson order (None otherwise).
    estimate : str
        How this level's ``rel_error`` was obtained.
    """

    element: str
    elements_per_side: int
    elements_per_layer: int
    dofs: int | None
    wall_time_s: float | None
    K: float
    K_extrapolated: float | None
    rel_error: float | None
    method: str
    observed_order: float | None
    estimate: str


@dataclass(frozen=True)
class ReducedModelPoint:
    """One reduced model's run time and disagreement with the converged FEM ``K`` (:func:`reduced_model_points`).

    Attributes
    ----------
    model : str
        ``"natural/<model>"`` or ``"ritz-rectangle/<lengths>"``.
    K : float or None
        The model's ``K`` (1/m^2); None when it does not apply.
    wall_time_s : float or None
        Minimum over the timed runs (> 0).
    rel_error : float or None
        ``|K - |K_fem|| / |K_fem|``.
    note : str
        The timing, or the failure of a model that does not apply.
    """

    model: str
    K: float | None
    wall_time_s: float | None
    rel_error: float | None
    note: str


@dataclass(frozen=True)
class WorkPrecisionRow:
    """One point of the work-precision diagram: a FEM level or a reduced model (:func:`work_precision_table`).

    Attributes
    ----------
    kind : str
        ``"fem"``, ``"plate"`` (the plate rung, :func:`plate_model_rows`) or ``"reduced"``.
    family : str
        The FEM curve (``"hex2, 1 el/layer"``), :data:`PLATE_FAMILY` or the reduced model.
    element : str or None
    elements_per_side, elements_per_layer, dofs : int or None
        The FEM level's mesh (None for a reduced model).
    wall_time_s : float or None
    K, K_reference : float or None
        The point's ``K`` and the common reference (1/m^2).
    rel_error : float or None
        Against the common reference (None for the level that is the reference itself).
    rel_error_estimate : float or None
        The FEM family's own estimate (:class:`LevelEstimate`), the plate's own mesh bar; None for reduced
        models.
    method : str
        The family's estimate method (with its observed order), or ``"reduced model"``.
    note : str
    """

    kind: str
    family: str
    element: str | None
    elements_per_side: int | None
    elements_per_layer: int | None
    dofs: int | None
    wall_time_s: float | None
    K: float | None
    K_reference: float | None
    rel_error: float | None
    rel_error_estimate: float | None
    method: str
    note: str


WORK_PRECISION_COLUMNS = row_io.column_names(WorkPrecisionRow)
"""Column order of :func:`work_precision_table`: the fields of :class:`WorkPrecisionRow`."""


def mesh_of(result):
    """``(element, elements_per_side, elements_per_layer)`` of a sweep result (dict or PointResult).

    Read from its scene's mesh (:class:`fem3d.options.MeshOptions`, whose defaults fill in
    counts a scene file leaves out); the FEM summary's ``element`` wins over the scene's.
    """
    result = as_point_result(result)
    mesh = result.scene.mesh
    element = result.fem.element if result.fem is not None and result.fem.element else mesh.element
    return element, mesh.elements_per_side, mesh.elements_per_layer


def family_of(result):
    """Discretisation family label, e.g. ``"hex2, 1 el/layer"``."""
    element, _, per_layer = mesh_of(result)
    return f"{element}, {per_layer} el/layer"


def richardson(levels, values):
    """Observed order and extrapolated value from three levels ``n1 < n2 < n3``.

    Parameters
    ----------
    levels : sequence of 3 positive numbers
        Mesh counts (elements per side), increasing.
    values : sequence of 3 floats
        The quantity at each level.

    Returns
    -------
    (float, float) or None
        ``(p, K*)``, or None when the sequence is not monotone or no order in
        :data:`ORDER_RANGE` fits.

    Examples
    --------
    >>> p, k = richardson([2, 3, 4], [1 + 2**-1.5, 1 + 3**-1.5, 1 + 4**-1.5])
    >>> round(p, 9), round(k, 9)
    (1.5, 1.0)
    """
    n1, n2, n3 = (float(n) for n in levels)
    k1, k2, k3 = (float(v) for v in values)
    d12, d23 = k1 - k2, k2 - k3
    if not 0 < n1 < n2 < n3 or d12 * d23 <= 0:
        return None
    target = d12 / d23

    def mismatch(p):
        return (n1**-p - n2**-p) / (n2**-p - n3**-p) - target

    lo, hi = ORDER_RANGE
    f_lo, f_hi = mismatch(lo), mismatch(hi)
    if f_lo * f_hi > 0:
        return None
    p = brentq(mismatch, lo, hi, xtol=1e-13, rtol=1e-13)
    return p, k3 + (k3 - k2) / ((n3 / n2) ** p - 1.0)


def fem_error_estimates(ladder_results):
    """Estimated discretisation error of the centre ``K`` for each level of one mesh family.

    Parameters
    ----------
    ladder_results : sequence of dict or PointResult
        Sweep results of one scene and one family, with distinct ``elements_per_side``;
        failed points (``fem`` None) are skipped.

    Returns
    -------
    list of LevelEstimate
        Sorted by ``elements_per_side``.

    Raises
    ------
    platetheory.errors.ParameterError
        Results of several families, or two results at the same level.
    """
    solved = [r for r in map(as_point_result, ladder_results) if r.fem is not None]
    families = {family_of(r) for r in solved}
    if len(families) > 1:
        raise ParameterError("ladder_results", sorted(families), "results of one discretisation family")
    solved.sort(key=lambda r: mesh_of(r)[1])
    levels = [mesh_of(r)[1] for r in solved]
    if len(set(levels)) != len(levels):
        raise ParameterError("ladder_results", levels, "one result per elements_per_side")
    values = [float(r.fem.gaussian_curvature) for r in solved]
    fit = richardson(levels[-3:], values[-3:]) if len(solved) >= 3 else None
    if fit is not None:
        method, order, reference = "richardson", fit[0], fit[1]
    elif len(solved) >= 2:
        method, order, reference = "finest-level", None, values[-1]
    else:
        method, order, reference = "single level", None, values[-1] if values else None
    rows = []
    for i, (result, value) in enumerate(zip(solved, values)):
        if method == "finest-level" and i == len(solved) - 1:
            ratio = levels[-2] / levels[-1]
            bound = ratio**ASSUMED_ORDER / (1.0 - ratio**ASSUMED_ORDER)
            difference = relative_difference(values[-2], value)
            error = None if difference is None else bound * difference
            how = (f"bound {bound:.3g} x the change from {levels[-2]} per side, valid for convergence "
                   f"order >= {ASSUMED_ORDER:g}")
        elif method == "single level":
            error, how = None, "one level: no estimate"
        else:
            error = relative_difference(value, reference)
            how = "against the Richardson limit" if method == "richardson" else "against the finest level"
        element, per_side, per_layer = mesh_of(result)
        rows.append(LevelEstimate(element, per_side, per_layer, result.fem.dofs, result.fem.wall_time_s, value,
                                  reference, None if error is None else abs(error), method, order, how))
    return rows


def _timed(function, repeats):
    best, value = math.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        value = function()
        best = min(best, time.perf_counter() - start)
    return value, best


def _ritz_gaussian(plate, bath, lengths):
    state = ritz_state(plate, bath, natural_curvature(plate, bath, RITZ_CURVATURE_MODEL), lengths)
    return state.kappa_1 * state.kappa_2


def reduced_model_points(scene, converged_fem_K, repeats=3):
    """Run time and disagreement with the converged FEM ``K`` of each reduced model.

    Parameters
    ----------
    scene : comparison.scene.Scene or dict
        The plate (a :func:`~comparison.scene.scene_to_dict` dict is accepted).
    converged_fem_K : float
        Converged FEM centre Gaussian curvature (1/m^2), either sign.
    repeats : int
        Timed runs of each model; the minimum is reported.

    Returns
    -------
    list of ReducedModelPoint
        One per model: ``K`` is ``kappa_o^2`` for natural-curvature models and
        ``kappa_1 kappa_2`` of the Ritz rectangle in each reading of
        :data:`comparison.tables.RITZ_LENGTHS`; a model that does not apply has
        ``K``, ``wall_time_s`` and ``rel_error`` None and the failure in ``note``.
    """
    if isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 1:
        raise ParameterError("repeats", repeats, "an integer >= 1")
    if not isinstance(scene, Scene):
        scene = scene_from_dict(scene)
    plate, bath = scene.plate, scene.bath
    reference = abs(float(converged_fem_K))
    models = {f"natural/{m}": (lambda m=m: natural_curvature(plate, bath, m) ** 2) for m in CURVATURE_MODELS}
    for lengths in RITZ_LENGTHS:
        models[f"ritz-rectangle/{lengths}"] = lambda lengths=lengths: _ritz_gaussian(plate, bath, lengths)
    points = []
    for name, function in models.items():
        try:
            value, seconds = _timed(function, repeats)
        except GelsheetsError as exc:
            points.append(ReducedModelPoint(name, None, None, None, str(exc)))
            continue
        error = relative_difference(value, reference)
        points.append(ReducedModelPoint(name, value, seconds, None if error is None else abs(error),
                                        f"minimum of {repeats} timed runs; FEM |K| = {reference:.6g} 1/m^2"))
    return points


def plate_model_rows(scene, reference_K, refinements=PLATE_REFINEMENTS):
    """The plate rung of the work-precision diagram: one row per quarter mesh of the plate model.

    Each is :func:`platetheory.plate.solve_gel_plate` with that mesh the finest of its three-level ladder
    (error bars and four-class stability included), timed whole; ``K`` is its Gaussian curvature at the
    centre, ``rel_error`` against ``reference_K`` (the 3D reference: the plate model's own error, what it
    leaves out of the 3D gel), ``rel_error_estimate`` its mesh bar over ``|K|``. A scene the plate model
    does not take (fibres) gives one row with the reason in ``note``.
    """
    from platetheory.plate import solve_gel_plate

    if not isinstance(scene, Scene):
        scene = scene_from_dict(scene)
    reference = abs(float(reference_K))
    rows = []
    for finest in refinements:
        try:
            start = time.perf_counter()
            solution = solve_gel_plate(scene.plate, scene.bath, finest)
            seconds = time.perf_counter() - start
        except GelsheetsError as exc:
            return [WorkPrecisionRow("plate", PLATE_FAMILY, None, None, None, None, None, None, reference, None, None,
                                     "plate model", str(exc))]
        k = solution.state.gaussian_curvature
        error = relative_difference(abs(k), reference)
        bar = solution.errors["gaussian_curvature"] / abs(k) if k else None
        rows.append(WorkPrecisionRow("plate", PLATE_FAMILY, "argyris", None, None, solution.levels[-1].dofs, seconds,
                                     k, reference, None if error is None else abs(error), bar,
                                     f"plate model, three-level bar (refinements {finest - 2}-{finest})",
                                     f"{solution.kinematics}, {solution.levels[-1].iterations} Newton iterations on "
                                     "the reported mesh; its error is against the 3D reference"))
    return rows


def work_precision_table(results, reference_K=None, reduced=True, repeats=3, plate=True):
    """Rows of the work-precision diagram of one scene: FEM families and reduced-model points.

    Parameters
    ----------
    results : sequence of dict
        Sweep results of one physical scene on several meshes (any families).
    reference_K : float, optional
        Converged FEM ``K``; by default the Richardson extrapolate of the
        family whose finest level has the most DOFs among those where
        Richardson applies, else the finest-level ``K`` of the family with the
        most DOFs.
    reduced : bool
        Append one row per reduced model (:func:`reduced_model_points`).
    repeats : int
        Timed runs per reduced model.
    plate : bool
        Append the plate rung (:func:`plate_model_rows`, a few seconds).

    Returns
    -------
    list of WorkPrecisionRow
        Fields :data:`WORK_PRECISION_COLUMNS`. ``rel_error`` is against the
        common reference (the diagram's ordinate; None for the level that is
        the reference itself), ``rel_error_estimate`` the family's own
        estimate of :func:`fem_error_estimates`; FEM rows have
        ``kind = "fem"`` and ``family`` the curve, the plate rung ``kind =
        "plate"``, reduced rows ``kind = "reduced"`` and ``family`` the model.

    Raises
    ------
    platetheory.errors.ParameterError
        No solved result, or results of different physical scenes.
    """
    solved = [r for r in map(as_point_result, results) if r.fem is not None]
    if not solved:
        raise ParameterError("results", len(results), "at least one solved result")
    if len({r.physics_key for r in solved}) > 1:
        raise ParameterError("results", "several scenes", "results of one scene differing only in the mesh")
    families = {}
    for r in solved:
        families.setdefault(family_of(r), []).append(r)
    estimates = {name: fem_error_estimates(ladder) for name, ladder in sorted(families.items())}
    if reference_K is None:
        best = max(estimates.values(), key=lambda rows: (rows[-1].method == "richardson", rows[-1].dofs or 0))
        finest = best[-1]
        reference_K = finest.K_extrapolated
        source = f"{finest.method} of family {finest.element}, {finest.elements_per_layer} el/layer"
        # a finest level that is itself the reference has no error of its own against it
        own = finest if finest.method != "richardson" else None
    else:
        source, own = "given", None
    table = []
    for name, rows in estimates.items():
        for row in rows:
            error = None if row is own else relative_difference(row.K, reference_K)
            order = f", observed order {row.observed_order:.3g}" if row.observed_order is not None else ""
            table.append(WorkPrecisionRow("fem", name, row.element, row.elements_per_side, row.elements_per_layer,
                                          row.dofs, row.wall_time_s, row.K, reference_K,
                                          None if error is None else abs(error), row.rel_error, row.method + order,
                                          f"reference K: {source}; estimate: {row.estimate}"))
    if plate:
        table += plate_model_rows(solved[0].scene, reference_K)
    if reduced:
        for point in reduced_model_points(solved[0].scene, reference_K, repeats):
            table.append(WorkPrecisionRow("reduced", point.model, None, None, None, None, point.wall_time_s, point.K,
                                          reference_K, point.rel_error, None, "reduced model", point.note))
    return table
