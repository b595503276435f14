"""Critical points of the symmetric branch: where an eigenvalue of a reflection class changes sign.

Why this way: the symmetric state (quarter model, no imperfection) is followed
by continuation in one scene parameter, each solve warm-started from the
previous one so that it stays on the symmetric branch even where that branch is
a saddle. At every state the complete stability verdict (:mod:`fem3d.stability`)
gives the lowest eigenvalue ``lambda_c(p)`` of ``K v = lambda M v`` in each
reflection class ``c``; a bifurcation from the symmetric branch is a simple zero
of one of them. A crossing is detected by the change of the class's inertia count
between two stations (:mod:`fem3d.crossings`): a count changing from ``k`` to
``k + 1`` is a zero of the class's ``k``-th eigenvalue, and a count changing by
more than one is bisected until each crossing is bracketed alone. Each crossing
is then located by regula falsi (Illinois variant) on that eigenvalue,
safeguarded by bisection:

- ``lambda_c(p)`` is smooth and nearly linear near a simple crossing, so the
  secant step converges superlinearly, and the Illinois halving of the retained
  end's value keeps one end from sticking;
- each step keeps a sign-changing bracket, so the zero cannot be lost, and a
  bisection step whenever two steps did not halve the bracket bounds the cost
  by that of bisection;
- an extended system (state, critical mode and parameter solved together) would
  need second derivatives of the tangent that the assembly does not provide, and
  gives no bracket.

The half-width of the final bracket (``bracket_error``) bounds where the zero of
``lambda_c`` lies on the mesh solved. Its discretisation error is estimated as
in :mod:`fem3d.accuracy`: ``mesh_check`` locates the crossing again on the
neighbouring level of :data:`fem3d.accuracy.IN_PLANE_LEVELS` (``"finer"``, or
``"coarser"`` for a mesh of at least 12 per side; ``"auto"``, the default, takes
the cheaper coarser level where it exists), and the change ``d`` of the
secant estimate between the two meshes gives the error of the mesh solved as a
Richardson tail of order :data:`fem3d.meshcheck.CRITICAL_ORDER` = 2 with the safety factor
:data:`fem3d.accuracy.SAFETY`: ``1.25 d / (r^p - 1)`` at element ratio ``r`` when
the check is coarser (1.0 d at 1.5), ``1.25 d / (1 - r^-p)`` when it is finer (the
mesh solved is then the coarser, 2.25 d at 1.5). The thickness direction is checked
too (``thickness_check``): the crossing located again with one more element per
layer, on the coarser in-plane level (its change measured from that level's
crossing, the two errors being nearly additive) or, where the in-plane check is
finer, on the mesh solved; the tail of ``m`` per layer is
``1.25 d_z / (1 - (m/(m+1))^p)`` (1.67 d_z at ``m = 1``). ``error`` is the bracket
plus both parts: the error bar of the value. The order is assumed, not observed on
each crossing (three levels per crossing would triple the checks' cost): it is half
the 3.8-4.0 that ``python benchmarks/bench_bifurcation.py --levels`` measured on
the paper's square in both directions and for both moduli (``docs/bifurcation.md``),
so the bars stay safe for any order down to about 1.7, and are 3 times the
three-level error there instead of 6 with a first-order bound.

Warm starts across a change of geometry (``thickness``, ``aspect_ratio``) map
the previous state by the dilation ``D = diag(L1'/L1, L2'/L2, h'/h)``:
``u'(X) = D u(D^-1 X)``. The energy density depends on the deformation
gradient only, so a uniform dilation maps equilibria exactly onto equilibria;
a dilation in one direction is the nearest such map.

On a plate that ``x <-> y`` maps onto itself (a square, a disk), a warm start past
the pitchfork may slide onto the (stable) roll, which the quarter model allows,
and its eigenvalues would fake a crossing. Every state solved for the symmetric
branch is therefore checked to keep that symmetry (:func:`_on_symmetric_branch`);
one that does not is solved again from the symmetric bent start, and one that
still breaks it is marked ``left_branch``, kept out of the crossings, and
reported in the result.
"""

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
import math
import time
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from platetheory.curvature import is_flat
from platetheory.errors import ParameterError
from platetheory.models import Bath, LayeredPlate, check_real

from .branches import mode_at, switch_branch
from .crossings import (MAX_REFINEMENTS, count_crossings, count_of, eigenvalue, refine, secant_zero,
                        separate_crossings)
from .mesh import MeshOptions
from .meshcheck import check_direction, check_level, in_plane_error, mesh_check as relocate
from .meshcheck import thickness_error as thickness_part
from .newton import ConvergenceError
from .parameters import (LAYER_PARAMETERS, PARAMETERS, axial_angle, check_parameter,  # re-exported: public here
                         fibre_direction_angle, parameter_unit, parameter_value, with_parameter)
from .solve import SteadyState, solve_steady_state
from .stability import REFLECTION_CLASSES

__all__ = ["PARAMETERS", "LAYER_PARAMETERS", "parameter_unit", "axial_angle", "fibre_direction_angle",
           "BifurcationResult", "CriticalPoint",
           "BranchPoint", "Branch", "check_parameter", "with_parameter", "parameter_value", "dilated_start",
           "neighbour_start", "mode_shape", "locate_bifurcations", "follow_bifurcated_branches"]

#: Stations of the continuation across the range (intervals).
DEFAULT_INTERVALS = 6
#: Halvings of a continuation step whose warm-started solve fails.
MAX_STEP_HALVINGS = 4


@dataclass
class BranchPoint:
    """One state of the symmetric branch.

    Attributes
    ----------
    value : float
        The parameter (its own SI unit).
    state : fem3d.state.SteadyState
    left_branch : bool
        A state solved for the symmetric branch that breaks the plate's ``x <-> y`` symmetry
        even from the symmetric bent start (:func:`_on_symmetric_branch`): not used to detect
        crossings. Never set on a bifurcated branch.
    """

    value: float
    state: object = field(repr=False)
    left_branch: bool = False

    def to_dict(self):
        s = self.state
        return {"value": self.value, "stable": s.stable, "negative_directions": s.negative_directions,
                "negative_directions_by_class": s.negative_directions_by_class,
                "lowest_eigenvalues": s.lowest_eigenvalues, "kappa_1": s.kappa_1, "kappa_2": s.kappa_2,
                "kappa_xy": s.kappa_xy, "principal_angle_deg": s.principal_angle_deg,
                "gaussian_curvature": s.gaussian_curvature, "energy": s.energy, "symmetry": s.symmetry,
                "newton_iterations": s.newton_iterations, "left_branch": self.left_branch}


@dataclass
class Branch:
    """A bifurcated branch followed from a critical point (:func:`follow_bifurcated_branches`).

    Attributes
    ----------
    mode_class : str
        Class of the critical mode switched along.
    sign : int
        Sign of the mode seed that reached this branch.
    points : list of BranchPoint
        The switched state, then the continuation away from the critical point.
    """

    mode_class: str
    sign: int
    points: list

    def to_dict(self):
        return {"kind": "bifurcated", "mode_class": self.mode_class, "sign": self.sign,
                "points": [p.to_dict() for p in self.points]}


@dataclass
class CriticalPoint:
    """A zero of an eigenvalue of a reflection class on the symmetric branch.

    Attributes
    ----------
    value : float
        Midpoint of the final bracket (the parameter's SI unit).
    error : float
        The error bar of ``value``: ``bracket_error`` plus ``mesh_error`` plus ``thickness_error``
        (the bracket alone without a mesh check; a check that lost the crossing adds nothing and
        leaves its error None).
    mode_class : str
        ``"SS"``, ``"SA"``, ``"AS"``, ``"AA"`` (or ``"full"`` on a full mesh).
    bracket : tuple of float
        Parameter values at which ``lambda`` had opposite signs.
    eigenvalues : tuple of float
        The class's crossing eigenvalue (Pa/m^2) at the bracket ends.
    mode_name : str
        One word for the critical mode's mid-surface shape (:func:`mode_shape`).
    mode_shape : dict
        ``{"x2", "y2", "xy"}``: coefficients of the mode's normal displacement in
        ``(x/a)^2, (y/b)^2, (x/a)(y/b)`` (``a, b`` the half-sides), the largest
        sampled displacement scaled to 1.
    refinements : int
        Solves spent locating this crossing.
    state : fem3d.state.SteadyState
        The bracket end nearer to ``value``.
    secant_value : float
        Zero of the line through the bracket ends' eigenvalues (inside the bracket): a
        sharper estimate than ``value`` when ``lambda`` is nearly linear over the bracket.
    mesh_check : dict or None
        The crossing on the neighbouring mesh level: ``direction`` (``"finer"`` or
        ``"coarser"``), ``elements_per_side``, ``value``, ``error`` (its bracket),
        ``bracket``, ``eigenvalues`` (at the bracket ends) and ``change`` (of
        ``secant_value`` from this mesh's, which resolves a change smaller than the
        brackets); None when not asked, values None when the sign change was not found again.
    bracket_error : float
        Half-width of the final bracket.
    mesh_error : float or None
        The discretisation error bound from ``mesh_check`` (module docstring); None without one.
    eigenvalue_index : int
        Which eigenvalue of the class crosses: 0 the lowest, ``k`` the one past ``k`` negative
        ones (the class's count changes from ``k`` to ``k + 1`` across the bracket).
    thickness_check : dict or None
        As ``mesh_check``, with one more element per layer (``elements_per_layer``): on the
        in-plane check's level where it is coarser, else on the mesh solved; its ``change``
        is from this mesh's secant estimate.
    thickness_error : float or None
        The thickness part of the discretisation error bound (module docstring).
    """

    value: float
    error: float
    mode_class: str
    bracket: tuple
    eigenvalues: tuple
    mode_name: str
    mode_shape: dict
    refinements: int
    secant_value: float
    state: object = field(repr=False)
    mesh_check: object = None
    bracket_error: float = 0.0
    mesh_error: float | None = None
    eigenvalue_index: int = 0
    thickness_check: object = None
    thickness_error: float | None = None

    def to_dict(self):
        s = self.state
        return {"value": self.value, "error": self.error, "bracket_error": self.bracket_error,
                "mesh_error": self.mesh_error, "thickness_error": self.thickness_error,
                "mode_class": self.mode_class,
                "eigenvalue_index": self.eigenvalue_index,
                "bracket": list(self.bracket), "eigenvalues": list(self.eigenvalues), "mode_name": self.mode_name,
                "mode_shape": self.mode_shape, "refinements": self.refinements, "secant_value": self.secant_value,
                "mesh_check": self.mesh_check, "thickness_check": self.thickness_check,
                "state": {"kappa_1": s.kappa_1, "kappa_2": s.kappa_2, "kappa_xy": s.kappa_xy,
                          "gaussian_curvature": s.gaussian_curvature, "energy": s.energy,
                          "negative_directions_by_class": s.negative_directions_by_class}}


@dataclass
class BifurcationResult:
    """Outcome of :func:`locate_bifurcations` (in the style of ``scipy.optimize.OptimizeResult``).

    Attributes
    ----------
    parameter : str
    range : tuple of float
    critical : list of CriticalPoint
        Ordered by value; empty when no class changes sign in the range.
    branch : list of BranchPoint
        Every state solved on the symmetric branch, ordered by value.
    bifurcated : list of Branch
        Branches followed from the first critical point (``follow=True``); else empty.
    success : bool
        Every crossing was located to the tolerance, and every station kept the symmetric branch.
    status : int
        0 success, 1 a crossing not resolved within :data:`MAX_REFINEMENTS` steps, 2 a station
        that left the symmetric branch (``left_branch``).
    message : str
    tolerance : float
    solves, newton_iterations, failed_steps : int
        Steady-state solves, their Newton iterations, warm-started steps that failed and were halved.
    symmetry_resolves : int
        Warm-started states that broke the plate's ``x <-> y`` symmetry and were solved again
        from the symmetric bent start.
    left_branch : list of float
        Stations that broke it even so (their :attr:`BranchPoint.left_branch`); empty on success.
    elements_per_side, elements_per_layer : int
    stability_time_s, wall_time_s : float
    """

    parameter: str
    range: tuple
    critical: list
    branch: list
    success: bool
    status: int
    message: str
    tolerance: float
    solves: int
    newton_iterations: int
    failed_steps: int
    elements_per_side: int
    elements_per_layer: int
    stability_time_s: float
    wall_time_s: float
    bifurcated: list = field(default_factory=list)
    symmetry_resolves: int = 0
    left_branch: list = field(default_factory=list)

    def to_dict(self):
        """JSON-ready dictionary (SI units); ``branches``: the symmetric branch, then the bifurcated ones."""
        out = {k: v for k, v in self.__dict__.items() if k not in ("critical", "branch", "bifurcated")}
        out["range"] = list(self.range)
        out["critical"] = [c.to_dict() for c in self.critical]
        out["branches"] = ([{"kind": "symmetric", "points": [p.to_dict() for p in self.branch]}]
                           + [b.to_dict() for b in self.bifurcated])
        return out


def dilated_start(state: SteadyState, scale: ArrayLike) -> Callable[[ArrayLike], NDArray[np.float64]]:
    """Warm start for a plate dilated by ``scale = (sx, sy, sz)``: ``u'(X) = D u(D^-1 X)``.

    Exact for a uniform dilation (the energy depends on the deformation gradient
    only); ``scale = (1, 1, 1)`` gives :meth:`SteadyState.displacement_at` itself.
    """
    D = np.asarray(scale, dtype=float)
    if np.all(D == 1.0):
        return state.displacement_at
    return lambda points: state.displacement_at(np.asarray(points, dtype=float) / D) * D


def neighbour_start(state: SteadyState, plate: LayeredPlate,
                    neighbour: LayeredPlate) -> Callable[[ArrayLike], NDArray[np.float64]]:
    """Warm start for ``neighbour`` from ``state`` of ``plate``: :func:`dilated_start` by the ratios of their
    sides and thicknesses (a neighbouring station of a sweep, a step of a design)."""
    dims = [np.array([p.length, p.width, p.thickness]) for p in (plate, neighbour)]
    return dilated_start(state, dims[1] / dims[0])


def mode_shape(state: SteadyState, mode_class: str, index: int = 0) -> tuple[str, dict[str, float]]:
    """``(name, {"x2", "y2", "xy"})`` of the mode ``index`` (0 the lowest) of class ``mode_class`` of ``state``.

    The mode's normal displacement on the dry mid-plane of the full plate is fitted
    by ``c0 + c1 x + c2 y + c3 x^2 + c4 y^2 + c5 x y`` (``x, y`` divided by the
    half-sides). Names: ``"x2-y2"`` (SS, ``c3 c4 < 0``: a dome turning into a roll),
    ``"x2+y2"`` (SS otherwise), ``"twist"`` (AA: a roll along a diagonal),
    ``"odd-y"`` / ``"odd-x"`` (SA / AS: antisymmetric bending), or on a full mesh
    the name of the largest quadratic term.
    """
    verdict = state.stability
    assert verdict is not None, "a state solved with stability=True"
    cls = next(c for c in verdict.classes if c.name == mode_class)
    problem = state.problem
    pm = problem.plate_mesh
    a, b = pm.half_extent
    X, Y = pm.sample_grid(9)
    x, y = X / a, Y / b
    pts = np.column_stack([X, Y, np.full_like(x, pm.mid_height)])
    w = mode_at(problem, cls.modes[:, index], mode_class, pts)[:, 2]
    w = w / max(np.abs(w).max(), 1e-300)
    coef = np.linalg.lstsq(np.column_stack([np.ones_like(x), x, y, x**2, y**2, x * y]), w, rcond=None)[0]
    shape = {"x2": float(coef[3]), "y2": float(coef[4]), "xy": float(coef[5])}
    if mode_class == "SS":
        name = "x2-y2" if coef[3] * coef[4] < 0 else "x2+y2"
    elif mode_class in ("SA", "AS", "AA"):
        name = {"SA": "odd-y", "AS": "odd-x", "AA": "twist"}[mode_class]
    else:
        name = max(shape, key=lambda k: abs(shape[k]))
    return name, shape


class _Tracker:
    """The symmetric branch as solved so far, and the cost counters."""

    def __init__(self, plate, bath, mesh, parameter, bounds, solve_kwargs):
        self.plate, self.bath, self.mesh, self.parameter, self.bounds = plate, bath, mesh, parameter, bounds
        self.solve_kwargs = solve_kwargs
        self.points = []
        self.solves = self.newton = self.failed = self.resolves = 0
        self.left = []  # values of the warm-started states marked left_branch, recorded or not
        self.stability_time = 0.0

    def _solve(self, value, start=None, mesh=None):
        plate, bath = with_parameter(self.plate, self.bath, self.parameter, value)
        state = solve_steady_state(plate, bath, mesh or self.mesh, start=start, stability=True, **self.solve_kwargs)
        self.solves += 1
        self.newton += state.newton_iterations
        self.stability_time += state.stability_time_s
        return state

    def cold(self, value):
        """The recorded BranchPoint at ``value`` solved from the symmetric bent start."""
        state = self._solve(value)
        plate, _ = with_parameter(self.plate, self.bath, self.parameter, value)
        point = BranchPoint(value, state, not _on_symmetric_branch(state, plate))
        self.points.append(point)
        return point

    def warm(self, value, origin, depth=0, mesh=None, record=True, symmetric=True):
        """The BranchPoint at ``value`` warm-started from ``origin``, halving the step on failure.

        ``symmetric``: a state of the symmetric branch, solved again from the symmetric bent
        start if it broke the plate's ``x <-> y`` symmetry (marked ``left_branch`` if it still does).
        """
        old, _ = with_parameter(self.plate, self.bath, self.parameter, origin.value)
        new, _ = with_parameter(self.plate, self.bath, self.parameter, value)
        try:
            state = self._solve(value, neighbour_start(origin.state, old, new), mesh)
        except (ConvergenceError, ParameterError) as exc:
            if isinstance(exc, ParameterError) and exc.name != "start" or depth >= MAX_STEP_HALVINGS:
                raise
            self.failed += 1
            half = self.warm(0.5 * (origin.value + value), origin, depth + 1, mesh, record, symmetric)
            return self.warm(value, half, depth + 1, mesh, record, symmetric)
        left = symmetric and not _on_symmetric_branch(state, new)
        if left:
            # Past a pitchfork the warm start may slide onto the roll; the bent start is symmetric.
            self.resolves += 1
            state = self._solve(value, mesh=mesh)
            left = not _on_symmetric_branch(state, new)
            if left:
                self.left.append(value)
        point = BranchPoint(value, state, left)
        if record:
            self.points.append(point)
        return point


def _on_symmetric_branch(state, plate):
    """False for a state of an x <-> y symmetric plate that breaks that symmetry (a roll, not the dome).

    The asymmetry ``max(|kappa_1 - kappa_2|, 2 |kappa_xy|)`` may be roundoff (1e-3 of the curvature)
    or below the flat tolerance (:func:`platetheory.curvature.is_flat`). The fitted curvature of a
    symmetric state is symmetric to roundoff, as the quarter mesh and the fit are: measured 0 and
    below 2e-16 on every station of the appendix-B square and of the disk (alpha 0.3-1, 8 and 12 per
    side), whose fit error (``curvature_fit_spread``, 0.01-7 % off the flat end) is common to both directions and so
    cancels from the difference. 1e-3 leaves that roundoff 12 decades of room and is 30 times below
    the asymmetry of the roll the square reaches 0.1 % past its pitchfork (3 %, docs/bifurcation.md).
    """
    if not plate.xy_symmetric:
        return True
    asymmetry = max(abs(state.kappa_1 - state.kappa_2), 2 * abs(state.kappa_xy))
    return asymmetry <= 1e-3 * max(abs(state.kappa_1), abs(state.kappa_2)) or is_flat(asymmetry, plate.width)


def _follow(tracker, critical, far_end, intervals, amplitude):
    """Switch from the unstable side of ``critical`` along its mode and follow every distinct stable branch."""
    lo, hi = critical.bracket
    unstable = min((p for p in tracker.points if p.value in (lo, hi)),
                   key=lambda p: eigenvalue(p.state, critical.mode_class, critical.eigenvalue_index))
    plate, bath = with_parameter(tracker.plate, tracker.bath, tracker.parameter, unstable.value)
    switch = switch_branch(unstable.state, plate, bath, amplitude, depth=1, **tracker.solve_kwargs)
    tracker.solves += len(switch.candidates)
    branches, energies = [], []
    for sign, state in ((c.sign, c.state) for c in switch.candidates):
        # Mirror images (an x-roll and a y-roll of a square) have the same energy: follow one.
        if not state.stable or any(abs(state.energy - e) <= 1e-8 * abs(e) for e in energies):
            continue
        energies.append(state.energy)
        mesh = replace(tracker.mesh, elements_per_side=state.elements_per_side, symmetry=state.symmetry)
        points = [BranchPoint(unstable.value, state)]
        for value in [float(v) for v in np.linspace(unstable.value, far_end, intervals + 1)[1:]]:
            points.append(tracker.warm(value, points[-1], mesh=mesh, record=False, symmetric=False))
        branches.append(Branch(switch.mode_class, sign, points))
    return branches


def _locate_class(tracker, name, tol, direction):
    """The crossings of class ``name`` on the stations solved so far, and whether each was resolved to ``tol``."""
    def symmetric_points():
        return sorted((p for p in tracker.points if not p.left_branch), key=lambda p: p.value)

    def count_at(value):
        origin = min(symmetric_points(), key=lambda p: abs(p.value - value))
        point = tracker.warm(value, origin)
        return None if point.left_branch else count_of(point.state, name)

    points = symmetric_points()
    separate_crossings([p.value for p in points], [count_of(p.state, name) for p in points], count_at, tol)
    points = symmetric_points()
    counts = [count_of(p.state, name) for p in points]
    critical, resolved = [], True
    for i, k in count_crossings(counts):
        lo, hi = points[i], points[i + 1]
        if abs(counts[i + 1] - counts[i]) == 1:
            lo, hi, steps, ok = refine(tracker, name, k, lo, hi, tol)
        else:
            # Not separated by bisection: both crossings are reported on this bracket.
            steps, ok = 0, 0.5 * (hi.value - lo.value) <= tol * abs(0.5 * (lo.value + hi.value))
        resolved &= ok
        value = 0.5 * (lo.value + hi.value)
        near = lo if value - lo.value <= hi.value - value else hi
        mode_name, shape = mode_shape(near.state, name, k)
        check = thick = mesh_error = thickness_error = None
        if direction is not None:
            m = lo.state.elements_per_layer
            check = relocate(tracker, name, k, lo, hi, tol, direction)
            thick = relocate(tracker, name, k, lo, hi, tol, direction, layers=m + 1)
            mesh_error = in_plane_error(check, lo.state.elements_per_side)
            thickness_error = thickness_part(thick, check, m)
        bracket = 0.5 * (hi.value - lo.value)
        critical.append(CriticalPoint(value, bracket + (mesh_error or 0.0) + (thickness_error or 0.0), name,
                                      (lo.value, hi.value),
                                      (eigenvalue(lo.state, name, k), eigenvalue(hi.state, name, k)), mode_name,
                                      shape, steps, secant_zero(lo, hi, name, k), near.state, check, bracket,
                                      mesh_error, k, thick, thickness_error))
    return critical, resolved


def _earlier_classes(tracker, others, critical):
    """The classes of ``others`` whose count changes between stations no farther from the stable end
    than the first of ``critical`` (all of them that change at all when ``critical`` is empty)."""
    points = sorted((p for p in tracker.points if not p.left_branch), key=lambda p: p.value)
    if len(points) < 2:
        return []
    from_high = points[-1].state.negative_directions <= points[0].state.negative_directions
    if critical:
        first = max(critical, key=lambda c: c.value) if from_high else min(critical, key=lambda c: c.value)
        bound = first.bracket[0] if from_high else first.bracket[1]
    else:
        bound = points[0].value if from_high else points[-1].value
    reach = [p for p in points if (p.value >= bound if from_high else p.value <= bound)]
    return [name for name in others if len({count_of(p.state, name) for p in reach}) > 1]


def follow_bifurcated_branches(result: BifurcationResult, plate: LayeredPlate, bath: Bath = Bath(),
                               mesh: MeshOptions = MeshOptions(), *, intervals: int = DEFAULT_INTERVALS,
                               amplitude: float = 0.02, **solve_kwargs: Any) -> list[Branch]:
    """Switch onto the branches born at ``result``'s first critical point and follow them over the range.

    The first critical point is the one nearest the stable end of the symmetric branch; the
    switch (:func:`fem3d.branches.switch_branch`, both signs of the critical mode) starts from
    the bracket end where the mode's eigenvalue is negative, and each distinct stable state
    reached is followed by warm-started continuation to the far end of the range.

    Parameters
    ----------
    result : BifurcationResult
        From :func:`locate_bifurcations` for the same ``plate``, ``bath`` and ``mesh``.
    intervals : int
        Continuation steps from the critical point to the far end.
    amplitude : float
        Seed size of the switch (units of ``L2``), in (0, 1].

    Returns
    -------
    list of Branch
        Empty when ``result`` has no critical point.
    """
    if not result.critical:
        return []
    points = result.branch
    stable_end = min((points[0], points[-1]), key=lambda p: p.state.negative_directions)
    first = min(result.critical, key=lambda c: abs(c.value - stable_end.value))
    far_end = result.range[1] if stable_end is points[0] else result.range[0]
    tracker = _Tracker(plate, bath, mesh, result.parameter, result.range, solve_kwargs)
    tracker.points = list(points)
    return _follow(tracker, first, far_end, intervals, amplitude)


def locate_bifurcations(plate: LayeredPlate, bath: Bath = Bath(), mesh: MeshOptions = MeshOptions(), *,
                        parameter: str, bounds: tuple[float, float], tol: float = 1e-3,
                        intervals: int = DEFAULT_INTERVALS, mesh_check: str | None = "auto",
                        classes: Sequence[str] | None = None, **solve_kwargs: Any) -> BifurcationResult:
    """Critical values of ``parameter`` in ``range`` where the symmetric state loses (or gains) stability.

    Parameters
    ----------
    plate : platetheory.LayeredPlate
        The scene's plate; ``parameter`` replaces one of its properties (:func:`with_parameter`).
    bath : platetheory.Bath
    mesh : MeshOptions
        Mesh of every solve (a quarter model where exact).
    parameter : str
        One of :data:`PARAMETERS`.
    bounds : (float, float)
        ``(A, B)``, ``A < B``, in the parameter's SI unit.
    tol : float
        Relative tolerance on each critical value (bracket half-width over value), in [1e-6, 0.1].
    intervals : int
        Continuation stations across the range, minus one, in [1, 100]; a crossing is found
        when it changes a class's count of negative eigenvalues between two stations (a pair
        crossing in opposite directions between two stations is not).
    mesh_check : {"auto", "finer", "coarser", None}
        Locate each crossing again on the neighbouring level of
        :data:`fem3d.accuracy.IN_PLANE_LEVELS` and add the discretisation error bound
        to its ``error`` (module docstring); ``"coarser"`` needs at least 12 per side,
        ``"auto"`` takes it there and ``"finer"`` below; None: no check, ``error`` is the
        bracket alone.
    classes : sequence of str, optional
        Reflection classes whose crossings are located (default: every class); another class is
        located only when its count changes before the first crossing found, from the stable end
        (so the first loss of stability is always over every class), which saves the solves of
        the crossings past it.
    **solve_kwargs
        Passed to :func:`fem3d.solve_steady_state` (``linear_solver``, ``maxiter``).

    Returns
    -------
    BifurcationResult

    Raises
    ------
    ParameterError
        Bad parameter, range, tolerance, intervals or classes.
    ConvergenceError
        A solve failed even after halving the continuation step.
    """
    t0 = time.perf_counter()
    check_parameter(plate, parameter)
    try:
        a, b = (float(v) for v in bounds)
    except (TypeError, ValueError):
        raise ParameterError("bounds", bounds, "two finite reals A < B") from None
    if not (math.isfinite(a) and math.isfinite(b) and a < b):
        raise ParameterError("bounds", bounds, "two finite reals A < B")
    for v in (a, b):
        with_parameter(plate, bath, parameter, v)
    tol = check_real("tol", tol, 1e-6, 0.1)
    if isinstance(intervals, bool) or not isinstance(intervals, (int, np.integer)) or not 1 <= intervals <= 100:
        raise ParameterError("intervals", intervals, "an integer in [1, 100]")
    valid = REFLECTION_CLASSES + ("full",)
    if classes is not None and (isinstance(classes, str) or not set(classes) <= set(valid) or not classes):
        raise ParameterError("classes", classes, f"a non-empty sequence of {', '.join(valid)}")
    direction = None if mesh_check is None else check_direction(mesh.elements_per_side, mesh_check)
    if direction is not None:
        check_level(mesh.elements_per_side, direction)
    tracker = _Tracker(plate, bath, mesh, parameter, (a, b), solve_kwargs)
    stations = [float(v) for v in np.linspace(a, b, intervals + 1)]
    # March from the end with fewer negative directions: a warm start from a stable symmetric
    # state keeps the symmetric branch, whereas a cold start far past a bifurcation may not. On a
    # plate that x <-> y maps onto itself, a cold start past the bifurcation may even converge to a
    # (stable) roll, which the quarter model allows: that end is off the branch.
    first = tracker.cold(stations[0])
    if first.state.negative_directions or first.left_branch:
        last = tracker.cold(stations[-1])
        rank = [(p.left_branch, p.state.negative_directions) for p in (first, last)]
        if rank[1] < rank[0]:
            tracker.points.pop(0)
            stations.reverse()
        else:
            tracker.points.pop()
    origin = tracker.points[0]
    if origin.left_branch:
        tracker.left.append(origin.value)
    for value in stations[1:]:
        point = tracker.warm(value, origin)
        # Go on from the last symmetric state: one that left the branch would lead the march along the roll.
        origin = origin if point.left_branch else point
    all_names = [c.name for c in first.state.stability.classes]
    names = [n for n in all_names if classes is None or n in classes]
    critical, resolved = [], True
    for name in names:
        found, ok = _locate_class(tracker, name, tol, direction)
        critical += found
        resolved &= ok
    # A class left out is still located when its count changes before the first crossing found, from
    # the stable end: the first loss of stability is over every class, whatever was asked.
    for name in _earlier_classes(tracker, [n for n in all_names if n not in names], critical):
        found, ok = _locate_class(tracker, name, tol, direction)
        critical += found
        resolved &= ok
    critical.sort(key=lambda c: c.value)
    branch = sorted(tracker.points, key=lambda p: p.value)
    left = sorted(tracker.left)
    message = (f"{len(critical)} crossing(s) located to relative tolerance {tol:g}" if resolved
               else f"a crossing was not resolved to {tol:g} in {MAX_REFINEMENTS} steps")
    if left:
        message += (f"; {len(left)} state(s) left the symmetric branch even from the symmetric bent start "
                    f"({parameter} = {', '.join(f'{v:g}' for v in left)}): crossings near them may be missing")
    lost = sum(c.mesh_check is not None and (c.mesh_error is None or c.thickness_error is None) for c in critical)
    if lost:
        message += (f"; the {direction} mesh check lost {lost} crossing(s): their error is the bracket only, "
                    "without the discretisation error")
    status = 2 if left else 0 if resolved else 1
    return BifurcationResult(parameter, (a, b), critical, branch, status == 0, status, message, tol,
                             tracker.solves, tracker.newton, tracker.failed, first.state.elements_per_side,
                             first.state.elements_per_layer, tracker.stability_time, time.perf_counter() - t0,
                             symmetry_resolves=tracker.resolves, left_branch=left)
