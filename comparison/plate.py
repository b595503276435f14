"""One scene solved with the plate model, beside the 3D model: ``gelsheets solve --model plate``.

:func:`solve_scene_plate` solves the scene's plate with :func:`platetheory.plate.solve_gel_plate`
(the plate rung: a Koiter plate of the drained laminate, three-level error bars), refines the
quarter mesh until the curvatures' bars meet the tolerance, and with ``with_3d`` also solves the
scene in 3D (:func:`comparison.solve.solve_scene`) and compares the two curvature by curvature:
"differ" where the difference exceeds the sum of the two bars, "agree within bars" otherwise.
"""

import time
from dataclasses import dataclass
from typing import Any

from fem3d.options import check_tolerance
from fem3d.parameters import with_parameter
from platetheory.convergence import three_level_error
from platetheory.errors import GelsheetsError, ParameterError, SolverError
from platetheory.plate import (KINEMATICS, AxisymmetricCriticalPoint, GelPlateSolution, PlateSection, critical_points,
                               gel_disk_critical_point, gel_section, plate_model, plate_stability, quarter_mesh,
                               solve_gel_plate)
from platetheory.plate.gelplate import DEFAULT_REFINEMENTS, PLATE_QUANTITIES, symmetric_state

from .classify import classify_state
from .evidence import ATLAS_SOURCE, AtlasCriticalPoint, measured_point
from .scene import Scene, scene_to_dict
from .solve import DEFAULT_TOLERANCE, SceneSolution, solve_scene

__all__ = ["PlateComparison", "PlateSceneSolution", "solve_scene_plate", "MAX_PLATE_REFINEMENTS",
           "PLATE_PARAMETERS", "PLATE_CLASSES", "PlateCrossing", "PlateBifurcation", "plate_bifurcation"]

MAX_PLATE_REFINEMENTS = 5
"""Finest quarter mesh the tolerance loop solves (about 30,000 DOFs for the Koiter plate)."""


@dataclass(frozen=True)
class PlateComparison:
    """One value of the plate model (a curvature, a critical value) against the 3D model's."""

    quantity: str
    plate: float
    plate_error: float
    three_d: float
    three_d_error: float

    @property
    def difference(self) -> float:
        """``plate / 3d - 1``."""
        return self.plate / self.three_d - 1 if self.three_d else float("nan")

    @property
    def verdict(self) -> str:
        """``"differ"`` where the bars do not cover the difference, else ``"agree within bars"``."""
        gap = abs(self.plate - self.three_d)
        return "differ" if gap > self.plate_error + self.three_d_error else "agree within bars"


@dataclass(frozen=True)
class PlateSceneSolution:
    """A scene solved with the plate model.

    Attributes
    ----------
    scene : Scene
    solution : GelPlateSolution
        The plate model's answer on the reported mesh, with its ladder and bars.
    tolerance : float
        The relative error of the principal curvatures refined to.
    met : bool
        Whether the reported bars meet it.
    shape_class : str
    three_d : SceneSolution or None
        The 3D solve, when asked for.
    """

    scene: Scene
    solution: GelPlateSolution
    tolerance: float
    met: bool
    shape_class: str
    three_d: SceneSolution | None

    @property
    def comparisons(self) -> tuple[PlateComparison, ...]:
        """Plate against 3D for each curvature (empty without a 3D solve)."""
        if self.three_d is None:
            return ()
        fem = self.three_d.state
        values = {"kappa_1": self.solution.state.kappa_1, "kappa_2": self.solution.state.kappa_2,
                  "gaussian_curvature": self.solution.state.gaussian_curvature}
        # the plate's kappa_1 is the larger in magnitude; the 3D model's are not ordered so
        major, minor = sorted(("kappa_1", "kappa_2"), key=lambda q: abs(getattr(fem.state, q)), reverse=True)
        partner = {"kappa_1": major, "kappa_2": minor, "gaussian_curvature": "gaussian_curvature"}
        return tuple(PlateComparison(q, values[q], self.solution.errors[q], getattr(fem.state, partner[q]),
                                     fem.estimate.errors[partner[q]]) for q in PLATE_QUANTITIES)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the keys of ``gelsheets solve --json`` the two models share, and ``plate``."""
        s, sol = self.solution.state, self.solution
        kxx, kyy, kxy = (float(v) for v in s.centre_curvature)
        finest = sol.levels[-1]
        out: dict[str, Any] = {
            "model": "plate",
            "inputs": {"scene": scene_to_dict(self.scene), "tolerance": self.tolerance},
            "kappa_1": s.kappa_1, "kappa_1_error": sol.errors["kappa_1"],
            "kappa_2": s.kappa_2, "kappa_2_error": sol.errors["kappa_2"],
            "gaussian_curvature": s.gaussian_curvature, "gaussian_curvature_error": sol.errors["gaussian_curvature"],
            "kappa_xx": kxx, "kappa_yy": kyy, "kappa_xy": kxy, "energy": s.energy,
            "stable": sol.stable, "negative_directions": sum(sol.negative_directions_by_class.values()),
            "negative_directions_by_class": sol.negative_directions_by_class,
            "shape_class": self.shape_class, "dofs": finest.dofs,
            "newton_iterations": finest.iterations, "wall_time_s": sol.wall_time_s,
            "error_estimate": {"tolerance": self.tolerance, "met": self.met,
                               "orders": {q: c.order for q, c in sol.convergence.items()},
                               "regimes": {q: c.regime for q, c in sol.convergence.items()}},
            "warnings": list(sol.warnings),
            "plate": {"kinematics": sol.kinematics, "planform": sol.planform,
                      "levels": [{"refinements": lv.refinements, "dofs": lv.dofs, "newton_iterations": lv.iterations,
                                  **lv.values} for lv in sol.levels],
                      "natural_curvature": sol.gel.natural_curvature, "curvature_model": sol.gel.curvature_model,
                      "laminate_curvature": sol.gel.laminate_curvature, "reference_stretch": sol.gel.reference_stretch,
                      "swollen_length": sol.gel.length, "swollen_width": sol.gel.width,
                      "max_rotation": s.max_rotation, "switched": sol.switched_from is not None},
            "three_d": None,
        }
        if self.three_d is not None:
            fem = self.three_d.state
            out["three_d"] = {
                "elements_per_side": fem.state.elements_per_side, "elements_per_layer": fem.state.elements_per_layer,
                "dofs": fem.state.dofs, "wall_time_s": fem.wall_time_s,
                "comparisons": [{"quantity": c.quantity, "plate": c.plate, "plate_error": c.plate_error,
                                 "three_d": c.three_d, "three_d_error": c.three_d_error,
                                 "difference": c.difference, "verdict": c.verdict} for c in self.comparisons]}
        return out


def solve_scene_plate(scene: Scene, tolerance: float | None = None, with_3d: bool = False,
                      kinematics: str = "koiter") -> PlateSceneSolution:
    """Solve a scene with the plate model, refined to a tolerance, optionally beside 3D.

    Parameters
    ----------
    scene : Scene
        Its plate (isotropic layers) and bath; the 3D mesh settings are used by ``with_3d`` only.
    tolerance : float or None
        Relative error of the principal curvatures, in [1e-5, 0.5]; default the scene's, else
        :data:`comparison.solve.DEFAULT_TOLERANCE`. The mesh ladder starts on the coarsest quarter
        meshes and adds finer ones up to :data:`MAX_PLATE_REFINEMENTS` until the bars meet it
        (:func:`~platetheory.plate.solve_gel_plate` with ``tolerance``).
    with_3d : bool
        Also solve the scene in 3D (to the same tolerance) and compare.
    kinematics : str
        ``"koiter"`` or ``"von-karman"``.

    Raises
    ------
    ParameterError
        Bad tolerance or kinematics, fibre-reinforced layers.
    SolverError
        The plate (or 3D) solve did not converge.
    """
    if not isinstance(scene, Scene):
        raise ParameterError("scene", scene, "a Scene")
    tol = check_tolerance("tolerance", tolerance if tolerance is not None else scene.tolerance or DEFAULT_TOLERANCE)
    if kinematics not in KINEMATICS:
        raise ParameterError("kinematics", kinematics, ", ".join(KINEMATICS))
    solution = solve_gel_plate(scene.plate, scene.bath, MAX_PLATE_REFINEMENTS, kinematics=kinematics, tolerance=tol)
    s = solution.state
    shape = classify_state(s.kappa_1, s.kappa_2, s.gaussian_curvature, scene.plate.width)
    three_d = solve_scene(scene, tolerance=tol) if with_3d else None
    return PlateSceneSolution(scene, solution, tol, solution.relative_error <= tol, shape, three_d)


PLATE_PARAMETERS = ("alpha", "beta", "thickness", "bottom_modulus", "chemical_potential")
"""The parameters of ``gelsheets bifurcation --model plate``: those that leave the dry planform as it is."""

PLATE_CLASSES = ("SS", "AA")
"""The classes whose crossings the plate bifurcation locates: the side roll and the twist."""


@dataclass(frozen=True)
class PlateCrossing:
    """A critical value of the plate model, with its error bar from three nested meshes.

    ``levels``: ``(refinements, critical value)`` coarsest first; ``error`` the three-level bar of
    the finest value (:func:`platetheory.convergence.three_level_error`) plus the secant bracket.
    """

    mode_class: str
    value: float
    error: float
    order: float | None
    regime: str
    levels: tuple[tuple[int, float], ...]
    solves: int

    def to_dict(self) -> dict[str, Any]:
        return {"mode_class": self.mode_class, "value": self.value, "error": self.error, "order": self.order,
                "regime": self.regime, "levels": [{"refinements": r, "value": v} for r, v in self.levels],
                "solves": self.solves}


@dataclass(frozen=True)
class PlateBifurcation:
    """Where the plate model's symmetric state loses stability in one parameter.

    ``three_d``: the 3D critical point the atlas measured for this very plate
    (:func:`comparison.evidence.measured_point`), when the parameter is ``alpha``; else None.
    ``three_d_solve``: the 3D bifurcation of the scene over the same range
    (:class:`fem3d.bifurcation.BifurcationResult`), when asked for (``with_3d``).
    ``axisymmetric``: on a disk, the same theory reduced to the meridian
    (:func:`platetheory.plate.gel_disk_critical_point`: the cap's loss of stability to the wavenumber-2
    mode, the SS and AA crossings of the 2D plate in one); the failure's message where it failed; None
    off the disk.
    """

    scene: Scene
    parameter: str
    bounds: tuple[float, float]
    stable_end: str
    critical: tuple[PlateCrossing, ...]
    kinematics: str
    wall_time_s: float
    three_d: AtlasCriticalPoint | None = None
    three_d_solve: Any = None
    axisymmetric: AxisymmetricCriticalPoint | str | None = None

    @property
    def first(self) -> PlateCrossing:
        """The crossing met first coming from the stable end."""
        key = (lambda c: -c.value) if self.stable_end == "hi" else (lambda c: c.value)
        return min(self.critical, key=key)

    def to_dict(self) -> dict[str, Any]:
        three_d = None
        if self.three_d is not None:
            p, first = self.three_d, self.first
            mine = next((c for c in self.critical if c.mode_class == p.mode_class), first)
            row = PlateComparison(p.mode_class, mine.value, mine.error, p.alpha, p.error)
            three_d = {"mode_class": p.mode_class, "value": p.alpha, "error": p.error, "source": ATLAS_SOURCE,
                       "difference": row.difference, "verdict": row.verdict}
        return {"model": "plate", "parameter": self.parameter, "range": list(self.bounds),
                "stable_end": self.stable_end, "kinematics": self.kinematics,
                "critical": [c.to_dict() for c in self.critical], "first": self.first.mode_class,
                "three_d": three_d, "three_d_solve": self._solved_3d(), "axisymmetric": self._axisymmetric(),
                "solves": sum(c.solves for c in self.critical), "wall_time_s": self.wall_time_s}

    def _axisymmetric(self) -> dict[str, Any] | None:
        a = self.axisymmetric
        if a is None or isinstance(a, str):
            return None if a is None else {"failed": a}
        return {"value": a.parameter, "error": a.error, "order": a.convergence.order,
                "levels": [{"elements": n, "value": v} for n, v in a.levels], "wall_time_s": a.wall_time_s}

    def _solved_3d(self) -> dict[str, Any] | None:
        """Each class's plate crossing against the 3D solve's, with the bars of both."""
        if self.three_d_solve is None:
            return None
        rows = []
        for c in self.critical:
            fem = next((p for p in self.three_d_solve.critical if p.mode_class == c.mode_class), None)
            if fem is None:
                rows.append({"mode_class": c.mode_class, "plate": c.value, "three_d": None})
                continue
            row = PlateComparison(c.mode_class, c.value, c.error, fem.value, fem.error)
            rows.append({"mode_class": c.mode_class, "plate": c.value, "plate_error": c.error, "three_d": fem.value,
                         "three_d_error": fem.error, "difference": row.difference, "verdict": row.verdict})
        return {"wall_time_s": self.three_d_solve.wall_time_s, "comparisons": rows}


def _scaled_family(scene: Scene, parameter: str):
    """``p -> PlateSection`` on the dry planform: a plate of swollen size ``s L`` is the plate of size
    ``L`` with bending stiffness ``D / s^2`` and natural curvature ``s k0`` (energy scaled by ``s^2``)."""

    known: dict[float, PlateSection] = {}  # every mesh level asks for the same values

    def family(value: float) -> PlateSection:
        if value not in known:
            known[value] = gel_section(*with_parameter(scene.plate, scene.bath, parameter, value)).on_dry_planform()
        return known[value]
    return family


def _stable_end(base, family, lo: float, hi: float, bounds) -> str:
    """The end of the range where the symmetric state is stable in SS (the other must not be)."""
    ends: dict[str, float | None] = {}
    for name, value in (("hi", hi), ("lo", lo)):
        problem = base.with_section(family(value))
        try:
            ends[name] = plate_stability(problem, symmetric_state(problem), classes=("SS",))["SS"].lowest
        except SolverError:
            ends[name] = None  # far past the threshold Newton may not reach the symmetric state at all
    stable = [name for name, v in ends.items() if v is not None and v > 0]
    if len(stable) != 1:
        shown = {k: "not reached" if v is None else f"{v:.3g}" for k, v in ends.items()}
        raise ParameterError("bounds", bounds, "a range whose one end is stable and the other not (lowest SS "
                             f"eigenvalues {shown['lo']} at {lo:g}, {shown['hi']} at {hi:g})")
    return stable[0]


def plate_bifurcation(scene: Scene, parameter: str, bounds: tuple[float, float], *, tolerance: float = 1e-4,
                      intervals: int = 6, kinematics: str = "koiter",
                      refinements: int = DEFAULT_REFINEMENTS, with_3d: bool = False) -> PlateBifurcation:
    """The critical values of ``parameter`` in ``bounds`` where the plate model's symmetric state
    loses stability in the side-roll (SS) and twist (AA) classes, each with a three-level error bar.

    The branch is followed from the end of the range where it is stable (found by solving both
    ends) on the quarter meshes of refinements ``r - 2``, ``r - 1`` and ``r`` (``refinements`` 2 to
    :data:`MAX_PLATE_REFINEMENTS`). ``with_3d``: also the 3D bifurcation of the scene over the same
    range (:func:`comparison.bifurcation.scene_bifurcations`).

    Raises
    ------
    ParameterError
        A parameter that changes the planform, bad bounds or refinements, or no crossing in the range
        (both ends stable or both unstable: the message gives the eigenvalues).
    """
    if not isinstance(scene, Scene):
        raise ParameterError("scene", scene, "a Scene")
    if parameter not in PLATE_PARAMETERS:
        raise ParameterError("parameter", parameter, f"one of {', '.join(PLATE_PARAMETERS)} with the plate model")
    lo, hi = (float(b) for b in bounds)
    if not lo < hi:
        raise ParameterError("bounds", bounds, "two reals A < B")
    if kinematics not in KINEMATICS:
        raise ParameterError("kinematics", kinematics, ", ".join(KINEMATICS))
    if isinstance(refinements, bool) or not isinstance(refinements, int) or \
            not 2 <= refinements <= MAX_PLATE_REFINEMENTS:
        raise ParameterError("refinements", refinements, f"an integer in [2, {MAX_PLATE_REFINEMENTS}]")
    t0 = time.perf_counter()
    family = _scaled_family(scene, parameter)
    plate = scene.plate
    levels = range(refinements - 2, refinements + 1)
    found: dict[str, list[tuple[int, float, float, int]]] = {c: [] for c in PLATE_CLASSES}
    stable_end = None
    for level in levels:
        mesh = quarter_mesh(plate.planform, plate.length, plate.width, level)
        base = plate_model(kinematics, mesh, family(lo))
        if stable_end is None:
            stable_end = _stable_end(base, family, lo, hi, bounds)
        start_value = lo if stable_end == "lo" else hi
        start_problem = base.with_section(family(start_value))
        initial = symmetric_state(start_problem)
        points = critical_points(base, family, lo, hi, PLATE_CLASSES, stations=intervals, rtol=tolerance,
                                 from_end=stable_end, initial=initial)
        for c, point in points.items():
            bracket = max(abs(b - point.parameter) for b, _ in point.stations[-2:])
            found[c].append((level, point.parameter, bracket, point.solves))
    crossings = []
    for c, rows in found.items():
        counts = tuple(2.0 ** r for r, *_ in rows)
        values = tuple(v for _, v, _, _ in rows)
        conv = three_level_error((values[0], values[1], values[2]), (counts[0], counts[1], counts[2]))
        crossings.append(PlateCrossing(c, values[-1], conv.error + rows[-1][2], conv.order, conv.regime,
                                       tuple((r, v) for r, v, _, _ in rows), sum(n for *_, n in rows)))
    assert stable_end is not None
    measured = measured_point(scene.plate) if parameter == "alpha" else None
    wall = time.perf_counter() - t0
    axisymmetric: AxisymmetricCriticalPoint | str | None = None
    if plate.planform == "disk":
        try:
            axisymmetric = gel_disk_critical_point(lambda p: with_parameter(plate, scene.bath, parameter, p), lo, hi,
                                                   from_end=stable_end, rtol=tolerance)
        except GelsheetsError as exc:
            axisymmetric = str(exc)
    solved = None
    if with_3d:
        from .bifurcation import scene_bifurcations
        solved = scene_bifurcations(scene, parameter, (lo, hi), tolerance=max(tolerance, 1e-6),
                                    intervals=intervals)
    return PlateBifurcation(scene, parameter, (lo, hi), stable_end, tuple(crossings), kinematics, wall, measured,
                            solved, axisymmetric)
