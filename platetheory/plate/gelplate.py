"""A layered gel plate solved with the plate model, with error bars from a mesh ladder.

:func:`solve_gel_plate` turns the plate and bath into a section (:func:`gel_section`), solves
the symmetric state on three nested quarter meshes (refinements ``r - 2``, ``r - 1``, ``r``; or,
given a tolerance, from the coarsest meshes up, one finer mesh at a time until the bars meet it),
estimates the error of the finest from the last three (:mod:`platetheory.convergence`), counts
the unstable directions of every reflection class, and where the symmetric class is unstable
follows its lowest mode to the state it leads to (the side roll).
"""

import time
from dataclasses import dataclass

import numpy as np

from ..convergence import Convergence, three_level_error
from .._validate import check_real
from ..errors import ParameterError, SolverError
from ..models import Bath, LayeredPlate
from .branch import follow_branch, switch_branch
from .gel import DEFAULT_PLATE_CURVATURE, GelSection, gel_section
from .mesh import MAX_REFINEMENTS, quarter_mesh
from .model import PlateModel, plate_model
from .solve import ClassStability, PlateState, plate_stability, solve_plate

__all__ = ["GelPlateSolution", "PlateLevel", "solve_gel_plate", "symmetric_state", "DEFAULT_REFINEMENTS",
           "PLATE_QUANTITIES"]

DEFAULT_REFINEMENTS = 3
"""Refinements of the reported mesh: appendix B's centre curvature within 2e-5 of the next level."""

PLATE_QUANTITIES = ("kappa_1", "kappa_2", "gaussian_curvature")

# continuation steps in the natural curvature from the flat plate: every level follows the same
# path, so the ladder stays on one branch (Newton from the flat plate straight to the natural
# curvature reached other unstable symmetric states at h/L 0.03); more steps where Newton fails. Two
# steps reach the states four did (the thin-limit values unchanged) with fewer Hessians (Newton and
# stability) on the coarsest mesh: 15, 30, 38, 66 against 25, 41, 50, 81 at h/L 0.07, 0.05, 0.03, 0.02
_CONTINUATION = (2, 16)
# amplitude of a branch switch, in units of the plate's half-width
_SWITCH_AMPLITUDE = 0.05
# Newton iterations along the mode before the roll's cylinder is tried instead (a push that has not
# converged by then wanders: h/L 0.01 took 40 and failed; converging pushes took at most 16)
_SWITCH_ITERATIONS = 20
# switches in a row along the symmetric class's lowest mode (a state a switch reaches may itself be
# unstable in that class, as the disk's first one at h/L 0.05)
MAX_SWITCHES = 2
# rotations (rad) past which the answer is flagged: von Kármán's neglected terms are of order
# rotation^2 (10 % at 0.3); past a right angle the edge of a Koiter plate curls over
VON_KARMAN_ROTATION = 0.3
CURLED_ROTATION = np.pi / 2


@dataclass(frozen=True)
class PlateLevel:
    """One mesh of the ladder: refinements, DOFs, Newton iterations and the estimated quantities."""

    refinements: int
    dofs: int
    iterations: int
    values: dict[str, float]


@dataclass(frozen=True)
class GelPlateSolution:
    """The plate model's answer for a layered gel plate.

    Attributes
    ----------
    gel : GelSection
        Section, swollen planform, natural curvature.
    planform, kinematics : str
    state : PlateState
        The reported state (finest level; after a branch switch, the state reached).
    stability : dict of str to ClassStability
        At the reported state, by reflection class.
    errors : dict of str to float
        Absolute error bars of :data:`PLATE_QUANTITIES` (1/m, 1/m^2), from the ladder.
    convergence : dict of str to Convergence
        The observed orders and regimes behind ``errors``.
    levels : tuple of PlateLevel
        The ladder, coarsest first; the bars are from the last three.
    switched_from : PlateState or None
        The unstable symmetric state a branch switch started from (on the finest mesh the switch
        was made on: a finer one carries the switched state).
    warnings : tuple of str
        Where the answer is outside the model's range (rotations) or its bars are not asymptotic.
    wall_time_s : float
    """

    gel: GelSection
    planform: str
    kinematics: str
    state: PlateState
    stability: dict[str, ClassStability]
    errors: dict[str, float]
    convergence: dict[str, Convergence]
    levels: tuple[PlateLevel, ...]
    switched_from: PlateState | None
    warnings: tuple[str, ...]
    wall_time_s: float

    @property
    def stable(self) -> bool:
        return all(s.negative == 0 for s in self.stability.values())

    @property
    def relative_error(self) -> float:
        """The larger bar of the two principal curvatures over the larger curvature's magnitude."""
        return _relative_error(_values(self.state), self.convergence)

    @property
    def negative_directions_by_class(self) -> dict[str, int]:
        return {c: s.negative for c, s in self.stability.items()}


def _values(state: PlateState) -> dict[str, float]:
    return {"kappa_1": state.kappa_1, "kappa_2": state.kappa_2, "gaussian_curvature": state.gaussian_curvature}


def symmetric_state(problem: PlateModel) -> PlateState:
    """The symmetric state at the section's natural curvature, by continuation from the flat plate."""
    target = problem.section.natural_curvature

    def family(fraction):
        return problem.section.with_natural_curvature(fraction * target)
    failure = None
    for steps in _CONTINUATION:
        try:
            return follow_branch(problem, family, np.linspace(1 / steps, 1, steps))[-1]
        except SolverError as exc:
            failure = exc
    raise SolverError(f"plate model: no symmetric state by continuation in {_CONTINUATION[-1]} steps of the "
                      f"natural curvature ({failure})") from failure


def _carried(problem: PlateModel, coarse: PlateModel, state: PlateState) -> PlateState:
    """A coarser mesh's state solved again on a finer one, from its projection."""
    return solve_plate(problem, start=problem.transfer_from(coarse, state.dofs))


def _refined_state(problem: PlateModel, coarse: PlateModel, state: PlateState) -> PlateState:
    """The symmetric state on a finer mesh, from the coarser one's (by continuation if Newton fails)."""
    try:
        return _carried(problem, coarse, state)
    except SolverError:
        return symmetric_state(problem)


def _roll_curvature(section) -> float:
    """The curvature of the free roll of a section, ``(1 + nu) k0`` (the moment across the roll's axis
    relaxes the Poisson part of the misfit; Mansfield's ``k1 + k2 = (1 + nu) k0`` with ``k2 = 0``)."""
    poisson = section.bending[0, 1] / section.bending[0, 0]
    return float(section.natural_curvature[0] * (1 + poisson))


def _switched(problem: PlateModel, state: PlateState, mode, amplitude: float) -> PlateState:
    """The state the symmetric class's lowest mode leads to; where Newton cannot follow the mode (a
    thin sheet's roll is far from its nearly flat saddle), the state reached from the roll's cylinder."""
    try:
        return switch_branch(problem, state, mode, amplitude, max_iterations=_SWITCH_ITERATIONS)
    except SolverError as first:
        try:
            return solve_plate(problem, start=problem.cylinder(_roll_curvature(problem.section)))
        except SolverError as second:
            raise SolverError(f"plate model: the branch switch failed ({first}) and so did the start from the "
                              f"roll's cylinder ({second})") from second


class _Ladder:
    """The mesh levels of one gel plate, solved one after the other, each from the coarser state."""

    def __init__(self, plate: LayeredPlate, gel: GelSection, kinematics: str, switch: bool):
        self.plate, self.gel, self.kinematics, self.switch = plate, gel, kinematics, switch
        self.levels: list[PlateLevel] = []
        # the symmetric state on the finest mesh it was needed on, and the reported state of the last level
        self.symmetric_on: tuple[PlateModel, PlateState] | None = None
        self.previous: tuple[PlateModel, PlateState] | None = None
        self.switched_from: PlateState | None = None

    def add(self, level: int) -> None:
        """Solve one finer level. The coarsest follows the natural curvature up from the flat plate; each
        finer one starts from the coarser state it refines, so the ladder stays on one branch; a switched
        branch is carried alone, the symmetric state solved again only where the carry fails."""
        gel = self.gel
        problem = plate_model(self.kinematics, quarter_mesh(self.plate.planform, gel.length, gel.width, level),
                              gel.section)
        carried = None
        if self.previous is not None and self.symmetric_on is not None and self.previous[1] is not self.symmetric_on[1]:
            try:
                carried = _carried(problem, *self.previous)
            except SolverError:
                pass  # Newton lost the carried branch: this level switches again below
        if carried is not None:
            state, iterations = carried, carried.iterations
        else:
            symmetric = symmetric_state(problem) if self.symmetric_on is None else _refined_state(problem,
                                                                                                   *self.symmetric_on)
            self.symmetric_on = (problem, symmetric)
            state, iterations = symmetric, symmetric.iterations
            if self.switch:
                # a level that solves the symmetric state switches: the ladder measures the branch reported
                half = min(gel.length, gel.width) / 2
                for _ in range(MAX_SWITCHES):
                    ss = plate_stability(problem, state, classes=("SS",))["SS"]
                    if not ss.negative:
                        break
                    state = _switched(problem, state, ss.modes[:, 0], _SWITCH_AMPLITUDE * half)
                    iterations += state.iterations
            self.switched_from = None if state is symmetric else symmetric
        self.levels.append(PlateLevel(level, problem.size, iterations, _values(state)))
        self.previous = (problem, state)

    def convergence(self) -> dict[str, Convergence]:
        """The three-level estimate of the finest level from the last three."""
        coarse, middle, fine = self.levels[-3:]
        counts = (2.0 ** coarse.refinements, 2.0 ** middle.refinements, 2.0 ** fine.refinements)
        return {q: three_level_error((coarse.values[q], middle.values[q], fine.values[q]), counts)
                for q in PLATE_QUANTITIES}


def _relative_error(values: dict[str, float], convergence: dict[str, Convergence]) -> float:
    scale = max(abs(values["kappa_1"]), abs(values["kappa_2"]))
    return max(convergence["kappa_1"].error, convergence["kappa_2"].error) / scale if scale else 0.0


def solve_gel_plate(plate: LayeredPlate, bath: Bath = Bath(), refinements: int = DEFAULT_REFINEMENTS,
                    curvature_model: str = DEFAULT_PLATE_CURVATURE, switch: bool = True,
                    kinematics: str = "koiter", tolerance: float | None = None) -> GelPlateSolution:
    """Solve a layered gel plate with the plate model, with error bars.

    Parameters
    ----------
    plate : LayeredPlate
        Isotropic layers, bottom first; its planform (rectangle, disk or ellipse).
    bath : Bath
    refinements : int
        Of the reported quarter mesh, 3 to 7; the two coarser levels are the error probes. With a
        ``tolerance``, the finest level the ladder may add.
    curvature_model : str
        The natural curvature (:func:`~platetheory.plate.gel.gel_section`).
    switch : bool
        Follow the symmetric class's lowest mode where it is unstable.
    kinematics : str
        ``"koiter"`` (large rotations) or ``"von-karman"`` (:data:`~platetheory.plate.model.KINEMATICS`).
    tolerance : float or None
        None: the levels ``refinements - 2`` to ``refinements``. A relative error of the principal
        curvatures, in (0, 1): the ladder starts on the coarsest meshes (refinements 0, 1, 2; 1, 2, 3
        where Newton fails on the coarsest) and adds one finer level at a time until the bar of the
        last three meets it or the level is ``refinements``; the levels solved are kept.

    Raises
    ------
    ParameterError
        Bad ``refinements`` or ``tolerance``, fibre-reinforced layers, or an unknown model.
    SolverError
        Newton or the branch switch failed (the message says what to try).
    """
    if isinstance(refinements, bool) or not isinstance(refinements, int) or not 3 <= refinements <= MAX_REFINEMENTS:
        raise ParameterError("refinements", refinements, f"an integer in [3, {MAX_REFINEMENTS}]")
    if tolerance is not None:
        tolerance = check_real("tolerance", tolerance, 0, 1, lo_open=True, hi_open=True)
    t0 = time.perf_counter()
    gel = gel_section(plate, bath, curvature_model)
    first = refinements - 2 if tolerance is None else 0
    while True:
        ladder = _Ladder(plate, gel, kinematics, switch)
        try:
            for level in range(first, first + 3):
                ladder.add(level)
            break
        except SolverError:
            if tolerance is None or first + 3 > refinements:
                raise
            first += 1  # the coarsest meshes cannot hold the shape (a thin sheet's tight roll)
    convergence = ladder.convergence()
    while tolerance is not None and _relative_error(ladder.levels[-1].values, convergence) > tolerance \
            and ladder.levels[-1].refinements < refinements:
        ladder.add(ladder.levels[-1].refinements + 1)
        convergence = ladder.convergence()
    assert ladder.previous is not None
    problem, state = ladder.previous
    stability = plate_stability(problem, state)
    errors = {q: c.error for q, c in convergence.items()}
    return GelPlateSolution(gel, plate.planform, kinematics, state, stability, errors, convergence,
                            tuple(ladder.levels), ladder.switched_from, _warnings(kinematics, state, convergence),
                            time.perf_counter() - t0)


def _warnings(kinematics: str, state: PlateState, convergence: dict[str, Convergence]) -> tuple[str, ...]:
    out = []
    if kinematics == "von-karman" and state.max_rotation > VON_KARMAN_ROTATION:
        out.append(f"largest rotation {state.max_rotation:.2f} rad: beyond the moderate rotations of von Kármán "
                   "kinematics (error of order its square); use kinematics 'koiter'")
    if state.max_rotation > CURLED_ROTATION:
        out.append(f"largest rotation {state.max_rotation:.2f} rad: an edge curls past the vertical (the plate "
                   "model has no self-contact)")
    for q, c in convergence.items():
        if c.regime not in ("monotone", "roundoff"):
            out.append(f"{q}: mesh ladder {c.regime}, its error bar is the cautious bound")
    return tuple(out)
