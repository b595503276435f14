"""Error bars for the 3D answer, and meshes chosen to meet a tolerance.

Why an estimate from nested probes: the quantities reported (centre curvatures
of the middle surface) are second derivatives of the displacement, extracted by
a fit; no residual-based a-posteriori estimator bounds them. What does bound them
is their change under refinement, measured separately in the two directions that
converge differently: in-plane (the plate bends over the elements) and through
the thickness (the layers' through-thickness stretch and, with fibres, a strongly
anisotropic layer). For a value ``Q`` solved on ``(n, m)`` (elements per side,
elements per layer) the estimate is

    E(Q) = e_h + e_z + e_fit

- ``e_h``, in-plane: three levels ``n0 < n1 < n`` of the ladder
  :data:`IN_PLANE_LEVELS` (all at least :data:`ASYMPTOTIC_LEVEL`), at ``m`` per
  layer. Where their changes ``d1 = Q(n1) - Q(n0)``, ``d2 = Q(n) - Q(n1)``
  converge monotonically, the observed order ``p`` of ``Q(N) = Q* + A N^-p``
  (:func:`observed_order`) gives the Richardson estimate
  ``|d2| / ((n/n1)^p - 1)``, with ``p`` capped at :data:`MAX_ORDER` (a higher
  observed order only says the coarse level was pre-asymptotic; the cap makes the
  estimate larger) and the safety factor :data:`SAFETY` = 1.25 of the grid
  convergence index. Alternating changes that shrink bracket the limit between the
  last two levels (``SAFETY |d2|``). An order below :data:`MIN_ORDER`, growing
  changes or changes that shrink slower than any power law are outside the asymptotic
  range: :data:`NOT_ASYMPTOTIC_SAFETY` = 3 times the largest change. A mesh with only
  one ladder level of the asymptotic range below it (12 to 15 per side) gets the
  two-level bound ``|d| / (n/n1 - 1)``
  (first order, the slowest in the asymptotic range); a mesh coarser than 12 is
  probed on the next finer level, ``COARSE_SAFETY |d|``;
- ``e_z``, through the thickness: the observed order ``p`` from ``m, m + 1, m + 2``
  per layer at the coarsest level of the ladder ``n0 = 8``, the change ``d_z`` from ``m``
  to ``m + 1`` at the next, ``n1 = 12``, and its growth ``g = d_z(n1) - d_z(n0)``
  (whatever the reported ``n``: the thickness error hardly depends on it, the growth
  term bounds what does, and a refinement in-plane then costs one solve). The reported mesh is
  the coarsest in the thickness, so its error is the whole tail
  ``(SAFETY |d_z| + |g| / (n1/n0 - 1)) / (1 - (m/(m+1))^p)`` (``1/(1 - r^p)``: 1.07 at
  ``m = 1``, ``p`` 4; 3 at ``m = 2``, ``p`` 1), with the same cap and fallbacks. The
  growth term is there because the thickness change depends on the in-plane mesh
  (architecture T, 1 -> 2 per layer: 1.32, 1.41, 1.48, 1.56 1/m at 8, 12, 16, 24
  per side; the 2:1 rectangle: 0.022, 0.017, 0.017): where the change grows with the
  in-plane mesh it bounds the rest of that drift, first order in the in-plane mesh;
  where it shrinks, the change at ``n1`` already bounds the finer meshes' and ``g`` is
  not added;
- the mixed element (:mod:`fem3d.mixed`) has its own ladder, :data:`MIXED_LEVELS` (from 12 per side:
  at 8 it is not yet in the asymptotic range), and its thickness change falls with the in-plane mesh,
  so its thickness probes are on the two finest levels: the order at ``n1``, the change at ``n``;
- ``e_fit``: the extraction error of the centre fit, the change between the
  fits of degree 6 and 8 on the reported state (a mesh does not reduce it).

Every probe is warm-started from the nearest solved mesh (:meth:`SteadyState.displacement_at`,
dilated by one of :data:`START_LIFTS` where the interpolated state has ``J <= 1`` somewhere),
so all levels stay on the branch that solve found. The validation against fine
solves (effectivity index: bar over true error) is in ``docs/accuracy.md`` and
``benchmarks/bench_error_bars.py``.
"""

import dataclasses
from dataclasses import dataclass, field
import time
from typing import Any
import warnings

from platetheory.convergence import (MAX_ORDER, MIN_ORDER, NOT_ASYMPTOTIC_SAFETY, SAFETY, Convergence,
                                     at_roundoff, error_without_order, observed_order, three_level_error,
                                     two_level_error)
from platetheory.errors import ParameterError
from platetheory.models import Bath, LayeredPlate

from .curvature import fit_curvature
from .mesh import MeshOptions
from .mixed import formulation_for
from .options import check_tolerance
from .solve import FIT_SAMPLES, NEWTON_XTOL, SteadyState, solve_steady_state
from .start import InadmissibleStartError

__all__ = ["IN_PLANE_LEVELS", "MIXED_LEVELS", "in_plane_levels", "ASYMPTOTIC_LEVEL", "START_LIFTS", "SAFETY",
           "ErrorEstimate", "AccurateState", "AccuracyWarning", "StageProgress", "Convergence", "observed_order",
           "three_level_error", "two_level_error", "estimate_error", "solve_to_tolerance", "ESTIMATED_QUANTITIES"]

#: Elements per side of the in-plane ladder (ratios 1.5 and 4/3, even so that quarter models nest;
#: every other level nests: 8, 16, 32, 64 and 12, 24, 48, 96).
IN_PLANE_LEVELS = (8, 12, 16, 24, 32, 48, 64, 96)
#: Coarsest level in the asymptotic range: below it the centre fit aliases with the element size
#: (appendix B: 6, 8, 10 per side are 1.8 %, 0.35 % and 0.09 % off, oscillating; 12 and finer within 0.01 %).
ASYMPTOTIC_LEVEL = IN_PLANE_LEVELS[0]
#: Smallest mesh with an in-plane estimate from coarser levels (one level in the asymptotic range below it).
MIN_ESTIMATED_LEVEL = IN_PLANE_LEVELS[1]
#: In-plane ladder of the mixed element (:mod:`fem3d.mixed`): its asymptotic range starts at 12 per side,
#: so its first three-level mesh is 24. Measured on G_b 1e9, alpha 0.7 (kappa_1, 1/m): 8, 12, 16, 24, 32 per
#: side -0.884910, -0.884695, -0.884499, -0.884472, -0.8844714, changes that shrink slower than first order
#: from 8 to 16 and by a factor 7 then 40 above; its thickness change at 8 per side (3.1e-4) is thirty times
#: that at 16, where the displacement element's barely depends on the in-plane mesh.
MIXED_LEVELS = IN_PLANE_LEVELS[1:]
#: In-plane order cap of the displacement element where a layer is nearly incompressible (effective
#: Poisson ratio above :data:`fem3d.mixed.MIXED_POISSON_RATIO`): locking lowers the order as the mesh
#: is refined. Measured on G_b 1e9, alpha 0.05 at 2 per layer: orders 4.0, 2.7, 2.0, 1.6 from the
#: triples 8-12-16, 12-16-24, 16-24-32, 24-32-48 per side; with the cap of 4 the 16 x 2 bar (0.124 1/m)
#: missed the value both elements extrapolate to (about 0.16 from it, benchmarks/bench_locking.py).
LOCKING_MAX_ORDER = 2.0
#: In-plane safety factor of a mesh coarser than :data:`MIN_ESTIMATED_LEVEL`, probed by a finer level:
#: the coarser of two levels has error ``d / (1 - r^p) <= 3 d`` for ``p >= 1`` at ratio 1.5.
COARSE_SAFETY = 3.0
#: Scalars of :class:`~fem3d.state.SteadyState` that get an error bar.
ESTIMATED_QUANTITIES = ("kappa_1", "kappa_2", "gaussian_curvature", "volume_ratio_top", "volume_ratio_bottom",
                        "deformed_aspect_ratio", "energy")
_CURVATURES = ("kappa_1", "kappa_2", "gaussian_curvature")
#: Newton's step tolerance of a probe (nondimensional): its remaining error is of order PROBE_XTOL^2 = 1e-12,
#: far below the changes between levels that the estimate reads, and the warm-started probe stops an
#: iteration earlier than at the reported mesh's :data:`fem3d.solve.NEWTON_XTOL`.
PROBE_XTOL = 1e-6
#: Largest free-DOF count the tolerance loop solves (a finer level is not attempted).
DEFAULT_MAX_DOFS = 60000


@dataclass(frozen=True)
class StageProgress:
    """What a ``progress`` callback receives when a stage other than Newton starts.

    Attributes
    ----------
    stage : str
        E.g. ``"checking stability"``.
    context : str
        The mesh and its role, e.g. ``"12x1 reported"``.
    """

    stage: str
    context: str


class AccuracyWarning(UserWarning):
    """The tolerance loop stopped before its estimate met the tolerance."""


@dataclass
class ErrorEstimate:
    """Estimated absolute discretisation errors of a solve (same units as the values).

    Attributes
    ----------
    errors : dict
        ``{quantity: E}`` for every name in :data:`ESTIMATED_QUANTITIES`.
    in_plane, through_thickness, fit : dict
        The parts ``e_h``, ``e_z`` and ``e_fit`` of each estimate.
    meshes : list of dict
        Every mesh solved: ``{"elements_per_side", "elements_per_layer", "dofs", "role",
        "newton_iterations", "wall_time_s"}`` with role ``"reported"``, ``"in-plane probe"``
        or ``"thickness probe"``.
    convergence : dict
        ``{"in_plane": {quantity: Convergence}, "through_thickness": {...}}``: the observed
        order and regime behind each part.
    """

    errors: dict
    in_plane: dict
    through_thickness: dict
    fit: dict
    meshes: list
    convergence: dict = field(default_factory=dict)

    def relative(self, values: dict[str, float]) -> dict[str, float]:
        """``{quantity: E / scale}`` for the curvatures, ``scale`` as in :func:`solve_to_tolerance`."""
        return {q: self.errors[q] / _scale(q, values) for q in _CURVATURES}


@dataclass
class AccurateState:
    """A steady state with error bars, and how it was obtained.

    Every attribute of :attr:`state` reads through: ``accurate.kappa_1`` is
    ``accurate.state.kappa_1``, and ``accurate.estimate.errors["kappa_1"]`` its error bar.

    Attributes
    ----------
    state : fem3d.state.SteadyState
        The reported solve (the finest mesh in both directions).
    estimate : ErrorEstimate
    tolerance : float or None
        Requested relative tolerance (None: the mesh was given).
    met : bool
        Every curvature's relative estimate is within ``tolerance`` (True when none was asked).
    stopped_because : str
        ``""``, or why the loop stopped short (budget, fit error dominating).
    wall_time_s : float
        All solves included.
    history : list of dict
        Each step of the tolerance loop: the mesh, the worst relative error and the
        parts of the estimate against the allowed error.
    """

    state: SteadyState
    estimate: ErrorEstimate
    tolerance: float | None
    met: bool
    stopped_because: str = ""
    wall_time_s: float = 0.0
    history: list = field(default_factory=list)

    def __getattr__(self, name: str) -> Any:
        # The reported state's quantities read through (``accurate.kappa_1``); dunders and the
        # fields themselves are never delegated, so copying and unpickling stay plain.
        if name.startswith("__") or name in ("state", "estimate"):
            raise AttributeError(name)
        return getattr(self.state, name)

    def to_dict(self) -> dict[str, Any]:
        """``state.to_dict()`` plus ``<quantity>_error`` keys (absolute, same units) and the meshes."""
        out = self.state.to_dict()
        out.update({f"{q}_error": e for q, e in self.estimate.errors.items()})
        out["error_estimate"] = {"in_plane": self.estimate.in_plane, "through_thickness":
                                 self.estimate.through_thickness, "fit": self.estimate.fit,
                                 "observed_order": {d: {q: c.order for q, c in part.items()}
                                                    for d, part in self.estimate.convergence.items()},
                                 "regime": {d: {q: c.regime for q, c in part.items()}
                                            for d, part in self.estimate.convergence.items()},
                                 "safety_factors": {"asymptotic": SAFETY, "not_asymptotic": NOT_ASYMPTOTIC_SAFETY},
                                 "meshes": self.estimate.meshes,
                                 "tolerance": self.tolerance, "met": self.met,
                                 "stopped_because": self.stopped_because, "history": self.history}
        out["wall_time_s"] = self.wall_time_s
        return out


def _scale(quantity, values):
    """Scale of a relative error: a principal curvature is measured against the larger one
    (a nearly flat direction of a roll has no relative error of its own), floored at 1e-3/L2."""
    kmax = max(abs(values["kappa_1"]), abs(values["kappa_2"]), values["floor"])
    if quantity == "gaussian_curvature":
        return max(abs(values["gaussian_curvature"]), kmax**2 * 1e-2)
    return max(abs(values[quantity]), 0.05 * kmax)


def _values(state):
    return {q: getattr(state, q) for q in ESTIMATED_QUANTITIES}


def _fit_error(state):
    """``|Q(degree 6) - Q(degree 8)|`` of the centre fit on ``state`` (its own fit is the degree-6 one)."""
    pm = state.problem.plate_mesh
    c6 = state.curvature
    c8 = fit_curvature(state.problem, state.displacement / pm.length_scale, degree=8,
                       samples=FIT_SAMPLES).scaled(pm.length_scale)
    return {"kappa_1": abs(c6.kappa_1 - c8.kappa_1), "kappa_2": abs(c6.kappa_2 - c8.kappa_2),
            "gaussian_curvature": abs(c6.gaussian - c8.gaussian)}


def in_plane_levels(formulation: str) -> tuple[int, ...]:
    """The in-plane ladder of an element formulation (``"displacement"`` or ``"mixed"``, as solved):
    :data:`IN_PLANE_LEVELS`, or :data:`MIXED_LEVELS` for the mixed element. Its first level is the
    coarsest in the asymptotic range, its third the first mesh with a three-level estimate.

    >>> in_plane_levels("displacement")[:3], in_plane_levels("mixed")[:3]
    ((8, 12, 16), (12, 16, 24))
    """
    if formulation not in ("displacement", "mixed"):
        raise ParameterError("formulation", formulation, "'displacement' or 'mixed' (as solved)")
    return MIXED_LEVELS if formulation == "mixed" else IN_PLANE_LEVELS


def _level_above(n, levels):
    above = [k for k in levels if k > n]
    return above[0] if above else None


#: Uniform dilations ``x -> (1 + lift) x`` tried, in turn, on a probe's warm start that has ``J <= 1``
#: somewhere (for the mixed element: the projected ``J``; :func:`fem3d.solve_steady_state`'s
#: ``start_lifts``): interpolated to another mesh, a nearly dry stiff layer's state dips below 1 between
#: the nodes (the mixed state of G_b 1e9, alpha 0.05 on 16 x 1, on 16 x 2: projected ``J`` 0.973). ``J``
#: grows by ``(1 + lift)^3`` everywhere, a change of shape Newton removes in 4-8 iterations where a cold
#: start took 21-26 (measured, mixed element, 12-24 per side).
START_LIFTS = (1e-3, 1e-2, 3e-2, 1e-1)


class _Ladder:
    """Solves on demand, every one warm-started from the nearest solved mesh (same branch).

    The nearest is the same in-plane mesh with fewer elements per layer, else the last reported
    mesh, the finest so far: a thin sheet's state moves far between levels (a roll's curvature
    grew by a fifth from 16 to 48 per side), and Newton from the first level's took 31 iterations
    on 48 per side, 14 from 32 per side.
    """

    def __init__(self, plate, bath, mesh, solve_kwargs):
        self.plate, self.bath, self.mesh, self.kwargs = plate, bath, mesh, solve_kwargs
        self.formulation = formulation_for(plate, bath, mesh.formulation)
        self.levels = in_plane_levels(self.formulation)
        # the displacement element on a nearly incompressible layer (fem3d.mixed)
        self.locking = self.formulation == "displacement" and formulation_for(plate, bath) == "mixed"
        self.states, self.latest, self.log = {}, None, []

    def _nearest(self, n, m):
        """The solved state to warm-start ``(n, m)`` from: the same in-plane mesh with the most
        elements per layer below ``m`` (a thickness probe), else the last reported one."""
        same = [k for k in self.states if k[0] == n and k[1] < m]
        return self.states[max(same)] if same else self.latest

    def get(self, n, m, role, stability=False):
        key = (n, m)
        if key in self.states:
            state = self.states[key]
            if not stability or state.stable is not None:
                return state
            if self.kwargs.get("progress") is not None:
                self.kwargs["progress"](StageProgress("checking stability", f"{n}x{m} {role}"))
            return state.check_stability()
        mesh = dataclasses.replace(self.mesh, elements_per_side=n, elements_per_layer=m)
        kwargs = dict(self.kwargs)
        if kwargs.get("progress") is not None:
            report, context = kwargs["progress"], f"{n}x{m} {role}"
            kwargs["progress"] = lambda info: report(dataclasses.replace(info, context=context))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # a coarse probe may trip the mesh aspect-ratio warning
            state = None
            near = self._nearest(n, m)
            if near is not None:
                warm = {k: v for k, v in kwargs.items() if k not in ("imperfection", "start")}
                xtol = NEWTON_XTOL if role == "reported" else PROBE_XTOL
                try:
                    state = solve_steady_state(self.plate, self.bath, mesh, stability=stability,
                                               start=near.displacement_at, start_lifts=START_LIFTS, xtol=xtol,
                                               **warm)
                except InadmissibleStartError:
                    # A stiff layer's J - 1 is so small that the interpolated state dips to J <= 1
                    # between this mesh's quadrature points, beyond every lift: start cold.
                    pass
            if state is None:
                state = solve_steady_state(self.plate, self.bath, mesh, stability=stability, **kwargs)
        if self.latest is None or role == "reported":
            self.latest = state
        self.states[key] = state
        self.log.append({"elements_per_side": n, "elements_per_layer": m, "dofs": state.dofs, "role": role,
                         "newton_iterations": state.newton_iterations, "wall_time_s": state.wall_time_s})
        return state


def _in_plane(ladder, n, m, fine):
    """``({q: Convergence}, (n0, n1))`` of the solve ``(n, m)``: the in-plane part, and the in-plane
    levels of the thickness probes (the order's and the change's)."""
    levels = ladder.levels
    below = [k for k in levels if k < n]
    v = _values(fine)
    if n >= levels[2]:
        n0, n1 = below[-2:]
        v0, v1 = (_values(ladder.get(k, m, "in-plane probe")) for k in (n0, n1))
        # The displacement element's thickness probes stay on the two coarsest levels whatever n: its
        # thickness error hardly depends on n, the drift term bounds what does, and a refinement in-plane
        # then costs one solve. The mixed element's thickness change falls with n (G_b 1e9, alpha 0.05,
        # 1 -> 2 per layer: 0.052, 0.027, 0.012 1/m at 12, 16, 24 per side): its probes are the finest two.
        cap = LOCKING_MAX_ORDER if ladder.locking else MAX_ORDER
        return ({q: three_level_error((v0[q], v1[q], v[q]), (n0, n1, n), max_order=cap) for q in ESTIMATED_QUANTITIES},
                (n1, n) if ladder.formulation == "mixed" else levels[:2])
    if n >= levels[1]:
        n1 = below[-1]
        v1 = _values(ladder.get(n1, m, "in-plane probe"))
        return {q: Convergence(two_level_error(v[q] - v1[q], n / n1), None, "two-level")
                for q in ESTIMATED_QUANTITIES}, (n1, n)
    # Below the asymptotic range the probe is the next finer level, and the reported (coarser)
    # value's error is d / (1 - rho): COARSE_SAFETY covers rho <= 2/3, first order at ratio 1.5.
    vf = _values(ladder.get(_level_above(n, levels), m, "in-plane probe"))
    return {q: Convergence(COARSE_SAFETY * abs(v[q] - vf[q]), None, "coarse") for q in ESTIMATED_QUANTITIES}, (n, n)


def _through_thickness(ladder, n0, n1, m, fine):
    """``{q: Convergence}`` of ``m`` per layer: the order from ``m, m + 1, m + 2`` at ``n0`` per side, the
    change to ``m + 1`` at ``n1`` and its growth from ``n0`` (module docstring)."""
    def values(n, k, role):
        return _values(fine if (n, k) == (fine.elements_per_side, m) else ladder.get(n, k, role))

    coarse = [values(n0, m + k, "in-plane probe" if k == 0 else "thickness probe") for k in range(3)]
    middle = coarse if n1 == n0 else [values(n1, m + k, "in-plane probe" if k == 0 else "thickness probe")
                                      for k in range(2)]
    out = {}
    for q in ESTIMATED_QUANTITIES:
        z0 = tuple(v[q] for v in coarse)
        change, growth = middle[1][q] - middle[0][q], (middle[1][q] - middle[0][q]) - (z0[1] - z0[0])
        p = observed_order(z0, (m, m + 1, m + 2))
        # The drift bounds the finer meshes' change only where it grows the change: where the change
        # shrinks with the in-plane mesh, the one at n1 already bounds theirs.
        grows = n1 > n0 and abs(change) > abs(z0[1] - z0[0])
        spread = abs(growth) / (n1 / n0 - 1.0) if grows else 0.0
        if at_roundoff(z0 + (middle[1][q],)):
            out[q] = Convergence(max(abs(change), abs(z0[1] - z0[0]), abs(z0[2] - z0[1])), None, "roundoff")
            continue
        if p is None:
            # The change at n1 stands beside the coarse level's first one.
            d1 = z0[1] - z0[0]
            c = error_without_order(d1, z0[2] - z0[1], 0, first=max(abs(change), abs(d1)))
            out[q] = dataclasses.replace(c, error=c.error + spread)
            continue
        tail = 1.0 / (1.0 - (m / (m + 1)) ** min(p, MAX_ORDER))
        safety, regime = (SAFETY, "monotone") if p >= MIN_ORDER else (NOT_ASYMPTOTIC_SAFETY, "slow")
        out[q] = Convergence(tail * (safety * abs(change) + spread), p, regime)
    return out


def _estimate(ladder, n, m):
    """Error estimate of the solve ``(n, m)`` from its probes (solving the missing ones)."""
    fine = ladder.get(n, m, "reported")
    h, (n0, n1) = _in_plane(ladder, n, m, fine)
    z = _through_thickness(ladder, n0, n1, m, fine)
    e_fit = _fit_error(fine)
    errors = {q: h[q].error + z[q].error + e_fit.get(q, 0.0) for q in ESTIMATED_QUANTITIES}
    est = ErrorEstimate(errors, {q: c.error for q, c in h.items()}, {q: c.error for q, c in z.items()}, e_fit,
                        list(ladder.log), {"in_plane": h, "through_thickness": z})
    return est, _values(fine)


def estimate_error(plate: LayeredPlate, bath: Bath = Bath(), mesh: MeshOptions = MeshOptions(),
                   **solve_kwargs: Any) -> AccurateState:
    """Solve on ``mesh`` and estimate the discretisation error of every reported scalar.

    Costs five extra solves, warm-started from the first: the two next coarser in-plane
    levels, one and two more elements per layer on the coarsest of them, and one more
    on the other (the mixed element: on the finer of them, and on ``mesh``; module docstring).
    A mesh with one coarser level of the asymptotic range below it (12 to 15 per side, mixed: 16 to 23)
    gets a two-level bound; a coarser mesh is probed on the next finer level instead, with the
    safety factor :data:`COARSE_SAFETY`.

    Parameters
    ----------
    plate, bath, mesh
        As for :func:`fem3d.solve_steady_state`; ``mesh.elements_per_side`` must
        have a finer level in :data:`IN_PLANE_LEVELS` or one in the asymptotic range below it.
    **solve_kwargs
        Passed to :func:`fem3d.solve_steady_state` (``imperfection``, ``linear_solver``, ...);
        a ``progress`` callback gets each :class:`fem3d.newton.NewtonProgress` with its
        ``context`` naming the mesh and its role, e.g. ``"8x1 in-plane probe"``, and a
        :class:`StageProgress` before a separate stability check.

    Returns
    -------
    AccurateState
    """
    t0 = time.perf_counter()
    stability = solve_kwargs.pop("stability", True)
    ladder = _Ladder(plate, bath, mesh, solve_kwargs)
    n, m = mesh.elements_per_side, mesh.elements_per_layer
    ladder.get(n, m, "reported", stability=stability)
    est, _ = _estimate(ladder, n, m)
    reported = ladder.states[(n, m)].measure()  # the probes skip what only the report reads
    return AccurateState(reported, est, None, True, wall_time_s=time.perf_counter() - t0)


def solve_to_tolerance(plate: LayeredPlate, bath: Bath = Bath(), tolerance: float = 1e-2, *,
                       mesh: MeshOptions = MeshOptions(), max_dofs: int = DEFAULT_MAX_DOFS,
                       **solve_kwargs: Any) -> AccurateState:
    """Refine until the estimated relative error of the principal curvatures is below ``tolerance``.

    Starts on ``mesh``, or on the third level of :func:`in_plane_levels` if it is coarser (the
    first mesh with a three-level in-plane estimate: 16 per side, the mixed element 24; 1 per layer
    by default); after each
    estimate refines in-plane (next level of :data:`IN_PLANE_LEVELS`) or through the
    thickness (one more element per layer), whichever part of the estimate
    dominates, and only what the estimate asks for; when both are asked for and do not fit
    in ``max_dofs`` together, the one whose part takes more of the allowed error alone. Relative errors of ``kappa_1``
    and ``kappa_2`` are taken against the larger of the two principal curvatures
    when one is much smaller (a roll's flat direction).

    Parameters
    ----------
    plate, bath
        As for :func:`fem3d.solve_steady_state`.
    tolerance : float
        Relative tolerance, in [1e-5, 0.5].
    mesh : MeshOptions
        Starting mesh (its element family and symmetry are kept).
    max_dofs : int
        Budget: no mesh beyond this many free DOFs is solved; the loop stops short
        with an :class:`AccuracyWarning` stating the estimate reached.
    **solve_kwargs
        Passed to :func:`fem3d.solve_steady_state`; ``progress`` as for :func:`estimate_error`.

    Returns
    -------
    AccurateState
    """
    t0 = time.perf_counter()
    tolerance = check_tolerance("tolerance", tolerance)
    stability = solve_kwargs.pop("stability", True)
    ladder = _Ladder(plate, bath, mesh, solve_kwargs)
    n, m = mesh.elements_per_side, mesh.elements_per_layer
    assert n is not None and m is not None  # MeshOptions fills in its defaults
    n = max(n, ladder.levels[2])
    history, reason = [], ""
    previous = None
    while True:
        try:
            est, values = _estimate(ladder, n, m)
        except ParameterError as err:
            if previous is None or err.name != "elements_per_side":
                raise
            # The memory check refused the refined mesh: report the last one with its estimate.
            reason = f"the next mesh ({n} per side, {m} per layer) does not fit in memory ({err.valid})"
            (n, m), est, values, worst = previous
            break
        previous = ((n, m), est, values, None)
        values["floor"] = 1e-3 / plate.width
        rel = est.relative(values)
        worst = max(rel["kappa_1"], rel["kappa_2"])
        previous = ((n, m), est, values, worst)
        parts = {q: (est.in_plane[q], est.through_thickness[q], est.fit[q], tolerance * _scale(q, values))
                 for q in ("kappa_1", "kappa_2")}
        history.append({"elements_per_side": n, "elements_per_layer": m, "relative_error": worst,
                        "parts": {q: dict(zip(("in_plane", "through_thickness", "fit", "allowed"), v))
                                  for q, v in parts.items()}})
        if worst <= tolerance:
            break
        # Refine every direction whose part alone takes more than half of the allowed error.
        refine_h = any(e_h > 0.5 * allowed for e_h, _, _, allowed in parts.values())
        refine_z = any(e_z > 0.5 * allowed for _, e_z, _, allowed in parts.values())
        if not (refine_h or refine_z):
            q = max(parts, key=lambda k: rel[k])
            e_h, e_z, e_fit, _ = parts[q]
            if e_fit >= max(e_h, e_z):
                reason = (f"the centre fit's own error ({e_fit:.3g} 1/m on {q}) dominates; a finer mesh "
                          "does not reduce it")
                break
            refine_h, refine_z = e_h >= e_z, e_z > e_h
        n_next = _level_above(n, ladder.levels) if refine_h else n
        m_next = m + 1 if refine_z else m
        fits = lambda nn, mm: nn is not None and _estimated_dofs(ladder.states[(n, m)], n, m, nn, mm) <= max_dofs  # noqa: E731
        if not fits(n_next, m_next) and refine_h and refine_z:
            # Both directions do not fit together: refine the one whose part takes more of the allowed error.
            h_share = max(e_h / allowed for e_h, _, _, allowed in parts.values())
            z_share = max(e_z / allowed for _, e_z, _, allowed in parts.values())
            single = [(n_next, m), (n, m + 1)] if h_share >= z_share else [(n, m + 1), (n_next, m)]
            n_next, m_next = next((c for c in single if fits(*c)), (n_next, m_next))
        if not fits(n_next, m_next):
            reason = f"the next mesh ({n_next} per side, {m_next} per layer) exceeds the budget of {max_dofs} DOFs"
            break
        n, m = n_next, m_next
    if reason:
        warnings.warn(f"tolerance {tolerance:g} not met: estimated relative error {worst:.3g} on "
                      f"{n} elements per side, {m} per layer; {reason}", AccuracyWarning, stacklevel=2)
    final = ladder.get(n, m, "reported", stability=stability).measure()
    est.meshes = list(ladder.log)
    return AccurateState(final, est, tolerance, not reason, reason, time.perf_counter() - t0, history)


def _estimated_dofs(state, n, m, n_next, m_next):
    """Free DOFs of the next mesh from the current one (quadratic elements: nodes scale with (2n+1)^2 (2m L + 1))."""
    layers = len(state.problem.plate_mesh.interfaces) - 1
    return state.dofs * ((2 * n_next + 1) / (2 * n + 1)) ** 2 * (2 * m_next * layers + 1) / (2 * m * layers + 1)
