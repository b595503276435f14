"""One scene solved with the plate model, beside the 3D model: ``gelsheets solve --model plate``.

:func:`solve_scene_plate` solves the scene's plate with :func:`platetheory.plate.solve_gel_plate`
(the plate rung: a Koiter plate of the drained laminate, three-level error bars), refines the
quarter mesh until the curvatures' bars meet the tolerance, and with ``with_3d`` also solves the
scene in 3D (:func:`comparison.solve.solve_scene`) and compares the two curvature by curvature:
"differ" where the difference exceeds the sum of the two bars, "agree within bars" otherwise.
"""

from dataclasses import dataclass
from typing import Any

from fem3d.options import check_tolerance
from platetheory.errors import ParameterError
from platetheory.plate import KINEMATICS, GelPlateSolution, solve_gel_plate
from platetheory.plate.gelplate import DEFAULT_REFINEMENTS, PLATE_QUANTITIES

from .classify import classify_state
from .scene import Scene, scene_to_dict
from .solve import DEFAULT_TOLERANCE, SceneSolution, solve_scene

__all__ = ["MODELS", "PlateComparison", "PlateSceneSolution", "solve_scene_plate", "MAX_PLATE_REFINEMENTS"]

MODELS = ("3d", "plate")
"""The models ``gelsheets solve --model`` takes."""

MAX_PLATE_REFINEMENTS = 5
"""Finest quarter mesh the tolerance loop solves (about 30,000 DOFs for the Koiter plate)."""


@dataclass(frozen=True)
class PlateComparison:
    """One curvature of the plate model against the 3D model's."""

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
        return tuple(PlateComparison(q, values[q], self.solution.errors[q], getattr(fem.state, q), fem.estimate.errors[q])
                     for q in PLATE_QUANTITIES)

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


def _relative_bar(solution: GelPlateSolution) -> float:
    s = solution.state
    scale = max(abs(s.kappa_1), abs(s.kappa_2))
    return max(solution.errors["kappa_1"], solution.errors["kappa_2"]) / scale if scale else 0.0


def solve_scene_plate(scene: Scene, tolerance: float | None = None, with_3d: bool = False,
                      kinematics: str = "koiter") -> PlateSceneSolution:
    """Solve a scene with the plate model, refined to a tolerance, optionally beside 3D.

    Parameters
    ----------
    scene : Scene
        Its plate (isotropic layers) and bath; the 3D mesh settings are used by ``with_3d`` only.
    tolerance : float or None
        Relative error of the principal curvatures, in [1e-5, 0.5]; default the scene's, else
        :data:`comparison.solve.DEFAULT_TOLERANCE`. The quarter mesh starts at
        :data:`~platetheory.plate.gelplate.DEFAULT_REFINEMENTS` and is refined up to
        :data:`MAX_PLATE_REFINEMENTS`.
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
    refinements = DEFAULT_REFINEMENTS
    solution = solve_gel_plate(scene.plate, scene.bath, refinements, kinematics=kinematics)
    while _relative_bar(solution) > tol and refinements < MAX_PLATE_REFINEMENTS:
        refinements += 1
        solution = solve_gel_plate(scene.plate, scene.bath, refinements, kinematics=kinematics)
    s = solution.state
    shape = classify_state(s.kappa_1, s.kappa_2, s.gaussian_curvature, scene.plate.width)
    three_d = solve_scene(scene, tolerance=tol) if with_3d else None
    return PlateSceneSolution(scene, solution, tol, _relative_bar(solution) <= tol, shape, three_d)
