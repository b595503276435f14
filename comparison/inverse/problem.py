"""The design problem: target, free variables, what a design reports, and the checks of the input."""

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from fem3d.parameters import PARAMETERS, axial_angle, check_parameter, parameter_unit, with_parameter
from platetheory.errors import NoSolutionError, ParameterError

from ..scene import Scene

if TYPE_CHECKING:
    from ..solve import SceneSolution

__all__ = ["CurvatureTarget", "FreeVariable", "ReducedDesign", "DesignStep", "RobustnessRow", "ThresholdMargin",
           "Design", "InfeasibleDesign", "DESIGN_PARAMETERS", "AXES"]

DESIGN_PARAMETERS = tuple(PARAMETERS)
"""Scene parameters a design may free (:data:`fem3d.parameters.PARAMETERS`, SI; ``chi_<i>`` is one layer's,
``i`` counted from the bottom)."""

AXES = {"x": 0.0, "y": 90.0}
"""The named directions of a target and their angles from x (degrees)."""


class InfeasibleDesign(NoSolutionError):
    """A target no design within the bounds can take: the message names the bound or the limit (exit code 2)."""

    def __init__(self, reason: str):
        super().__init__(f"infeasible target: {reason}")
        self.reason = reason


@dataclass(frozen=True)
class CurvatureTarget:
    """What the plate is to take (SI).

    Attributes
    ----------
    kappa_1 : float
        The principal curvature of larger magnitude (1/m), in the project's sign convention (the
        appendix-B dome has about -38 1/m).
    kappa_2 : float or None
        The smaller one (1/m); None: whatever the design gives. A dome is ``kappa_2 = kappa_1``, a
        roll ``kappa_2 = 0``.
    direction : {"x", "y"} or float
        The direction of ``kappa_1`` in the plate: an axis, or its angle from x towards y (degrees, in
        [-180, 180]; a roll along x curls about y). A square or a disk of isotropic layers has no
        preferred direction: it rolls along either axis alike, and the direction is not asked of it.
    tolerance : float
        Relative tolerance on the curvatures, error bar included, in [1e-3, 0.5].
    """

    kappa_1: float
    kappa_2: float | None = None
    direction: str | float = "x"
    tolerance: float = 0.02

    def __post_init__(self):
        if not (math.isfinite(self.kappa_1) and self.kappa_1 != 0):
            raise ParameterError("kappa_1", self.kappa_1, "a finite non-zero curvature (1/m)")
        if self.kappa_2 is not None and not (math.isfinite(self.kappa_2) and abs(self.kappa_2) <= abs(self.kappa_1)):
            raise ParameterError("kappa_2", self.kappa_2, f"a finite curvature of magnitude at most |kappa_1| = "
                                                          f"{abs(self.kappa_1):g} 1/m")
        named = isinstance(self.direction, str)
        if (named and self.direction not in AXES) or (not named and not (
                isinstance(self.direction, (int, float)) and not isinstance(self.direction, bool)
                and -180.0 <= self.direction <= 180.0)):
            raise ParameterError("direction", self.direction, "x, y or an angle from x in [-180, 180] degrees")
        if not 1e-3 <= self.tolerance <= 0.5:
            raise ParameterError("tolerance", self.tolerance, "a relative tolerance in [1e-3, 0.5]")

    @property
    def angle(self) -> float:
        """The direction of ``kappa_1`` from x (degrees, in (-90, 90])."""
        return AXES[self.direction] if isinstance(self.direction, str) else axial_angle(float(self.direction))

    @property
    def on_axis(self) -> bool:
        """The direction is x or y (a quarter-symmetric plate can take it)."""
        return self.angle in AXES.values()

    @property
    def dome(self) -> bool:
        """A target of two equal curvatures (within the tolerance): a dome, below the pitchfork."""
        return self.kappa_2 is not None and abs(self.kappa_2 - self.kappa_1) <= self.tolerance * abs(self.kappa_1)

    def values(self) -> tuple[float, ...]:
        return (self.kappa_1,) if self.kappa_2 is None else (self.kappa_1, self.kappa_2)


@dataclass(frozen=True)
class FreeVariable:
    """A scene parameter the design may change, with its bounds (SI, ``lo < hi``)."""

    name: str
    lo: float
    hi: float

    def __post_init__(self):
        try:
            parameter_unit(self.name)
        except ParameterError:
            raise ParameterError("free", self.name, f"one of {', '.join(DESIGN_PARAMETERS)}") from None
        if not (math.isfinite(self.lo) and math.isfinite(self.hi) and self.lo < self.hi):
            raise ParameterError(f"free.{self.name}", f"{self.lo}:{self.hi}", "finite bounds LO < HI")

    def clip(self, value: float) -> float:
        return min(max(value, self.lo), self.hi)


@dataclass(frozen=True)
class ReducedDesign:
    """The reduced model's design: values of the free variables and what the reduced plate predicts there.

    Attributes
    ----------
    values : dict
        ``{name: value}`` of the free variables (SI).
    kappa_1 : float
        The reduced curvature along the target's direction (1/m, the 3D sign).
    kappa_2 : float
        Across it.
    natural_curvature : float
        ``|kappa_o|`` of the reduced model (1/m): the plate strip's natural curvature, or the directional
        strip's along the roll for fibres.
    pitchfork : float or None
        The Ritz threshold (1/m); None for fibres, which choose the roll (no symmetric branch to leave).
    margin : float or None
        ``1 - |kappa_o| / pitchfork`` (positive: the sphere side); None with ``pitchfork``.
    branch : str
        ``"sphere"`` or ``"asymmetric"`` (Ritz), ``"roll"`` (fibres).
    model : str
        Which reduced model.
    wall_time_s : float
    """

    values: dict
    kappa_1: float
    kappa_2: float
    natural_curvature: float
    pitchfork: float | None
    margin: float | None
    branch: str
    model: str
    wall_time_s: float


@dataclass(frozen=True)
class DesignStep:
    """One 3D solve of the correction: the variables, the curvatures matched (along and across the target's
    direction, or the principal ones where the plate has no preferred direction) with their bars, whether they
    meet the target, the angle of the larger principal curvature from x (degrees), the DOFs."""

    values: dict
    kappa: tuple[float, ...]
    errors: tuple[float, ...]
    met: bool
    angle: float
    dofs: int
    wall_time_s: float


@dataclass(frozen=True)
class RobustnessRow:
    """The change of the design's ``kappa_1`` (1/m) for a change of one input, from the adjoint derivatives."""

    change: str
    delta_kappa_1: float


@dataclass(frozen=True)
class ThresholdMargin:
    """How far the design is from the 3D threshold along its most sensitive free variable.

    Attributes
    ----------
    parameter : str or None
        None where the plate has no threshold (fibres choose the roll).
    value : float or None
        The design's value (SI).
    searched : tuple
        The range searched: from the design towards the threshold, to the variable's bound (empty: none).
    critical : float or None
        Where the symmetric branch (the dome) changes stability in 3D (SI), with ``error`` its bar
        (bracket and mesh); None: no crossing in ``searched``.
    margin : float or None
        ``|critical - value| / |value|`` (or the distance to the bound, at least, when no crossing).
    message : str
    wall_time_s : float
    """

    parameter: str | None
    value: float | None
    searched: tuple
    critical: float | None
    error: float | None
    margin: float | None
    message: str
    wall_time_s: float


@dataclass(frozen=True)
class Design:
    """A designed scene and the evidence that it takes the target.

    Attributes
    ----------
    scene : comparison.scene.Scene
        The base scene with the design's values (what ``--out`` writes).
    target : CurvatureTarget
    free : tuple of FreeVariable
    reduced : ReducedDesign
    steps : tuple of DesignStep
        Every 3D solve, the last the reported one.
    matched : tuple of str
        What :attr:`DesignStep.kappa` holds: ``("along", "across", "twist")`` (the tensor in the target's
        frame; ``across`` only when asked) on a plate with a preferred direction, else ``("kappa_1",
        "kappa_2")`` (principal, larger magnitude first; as many as the target has).
    solution : comparison.solve.SceneSolution
        The last 3D solve.
    met : bool
        The target is met within the tolerance, error bar included.
    stable : bool
        No unstable direction in any reflection class.
    self_contact : bool
    robustness : tuple of RobustnessRow
    margin : ThresholdMargin or None
        None where not asked (``margin=False``).
    jacobian : ndarray, shape (matched, free)
        Derivatives of the matched curvatures (:attr:`DesignStep.kappa`) with respect to the free variables
        at the reported state (1/m per SI unit).
    imperfection : float
        The seed the first 3D solve left the dome with (units of ``L2``; 0: none): a roll of a plate without
        fibres is reached from the dome only so, and ``gelsheets solve`` of the scene needs the same
        ``--imperfection`` to find it.
    wall_time_s : float
    """

    scene: Scene
    target: CurvatureTarget
    free: tuple
    reduced: ReducedDesign
    steps: tuple
    matched: tuple
    solution: "SceneSolution"
    met: bool
    stable: bool
    self_contact: bool
    robustness: tuple
    margin: ThresholdMargin | None
    jacobian: np.ndarray
    imperfection: float
    wall_time_s: float

    @property
    def values(self) -> dict:
        return dict(self.steps[-1].values)


def matched_text(names, values, errors) -> str:
    """The matched curvatures of a 3D step with their bars, as printed and tabled (1/m): ``"kappa_1 -29.997 +-
    0.0041, kappa_2 ..."``."""
    return ", ".join(f"{q} {k:.5g} +- {e:.2g}" for q, k, e in zip(names, values, errors))


def with_values(scene: Scene, values: dict) -> Scene:
    """``scene`` with each free variable set (:func:`fem3d.parameters.with_parameter`)."""
    plate, bath = scene.plate, scene.bath
    for name, value in values.items():
        plate, bath = with_parameter(plate, bath, name, value)
    return replace(scene, plate=plate, bath=bath)


def fibred(plate) -> bool:
    return any(layer.has_fibres for layer in plate.layers)


def oriented(plate) -> bool:
    """Whether the plate tells one in-plane direction from another: a planform longer along one axis, or
    fibres. A square or a disk of isotropic layers rolls along either axis alike (the seed picks one)."""
    return fibred(plate) or not math.isclose(plate.length, plate.width, rel_tol=1e-9)


def check_design(scene: Scene, target: CurvatureTarget, free) -> tuple:
    """The free variables as a tuple, after the checks that need no model: each applies to the scene at both
    bounds, once; a saddle needs fibres; a direction off the axes needs a plate that has one."""
    if not isinstance(scene, Scene):
        raise ParameterError("base_scene", scene, "a comparison.scene.Scene (comparison.load_scene reads one)")
    if not isinstance(target, CurvatureTarget):
        raise ParameterError("target", target, "a CurvatureTarget")
    free = tuple(free)
    if not free:
        raise ParameterError("free", "none", "at least one free variable NAME=LO:HI")
    names = [f.name for f in free]
    if len(set(names)) != len(names):
        raise ParameterError("free", ", ".join(names), "each variable once")
    for f in free:
        check_parameter(scene.plate, f.name)
        for bound in (f.lo, f.hi):
            with_parameter(scene.plate, scene.bath, f.name, bound)   # a bound the scene cannot take fails here
    if target.kappa_2 is not None and target.kappa_2 * target.kappa_1 < 0 and not fibred(scene.plate):
        raise InfeasibleDesign("a saddle (kappa_1 kappa_2 < 0) from layers without fibres: their swelling "
                               "misfit is the same in every direction, so their shapes are domes and rolls; add "
                               "fibres to a layer")
    if not target.dome and not target.on_axis and not fibred(scene.plate):
        raise InfeasibleDesign(f"a roll at {target.angle:g} degrees from layers without fibres: such a plate "
                               "rolls along its sides (or, on a square, the seed's choice of axis or diagonal); "
                               "add fibres to a layer and free fibre_angle")
    return free
