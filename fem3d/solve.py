"""The steady swollen state of a layered gel plate: ``solve_steady_state``.

Pipeline: mesh (quarter where exact) -> start from per-layer free swelling,
bent by a linear multilayer estimate of the curvature (:mod:`fem3d.start`) ->
Newton on the energy (continuation in the layer contrast if the direct solve
fails) -> stability from the smallest eigenvalues of the constrained tangent ->
curvatures, volume ratios, timings in a :class:`~fem3d.state.SteadyState`.
"""

from collections.abc import Callable
from dataclasses import dataclass, replace
import time

import numpy as np
from numpy.typing import ArrayLike, NDArray

from platetheory.errors import ParameterError
from platetheory.models import Bath, LayeredPlate, check_real

from .assembly import SwellingProblem
from .curvature import fit_curvature
from .fields import mid_surface_points
from .linsolve import LINEAR_SOLVERS, LinearSolver, default_linear_solver, release as release_factors
from .continuation import contrast_continuation
from .mesh import MeshOptions, plate_mesh, quarter_is_exact
from .mixed import formulation_for
from .resources import check_resources, estimate_resources, peak_memory_mb
from .newton import ConvergenceError, NewtonProgress, NewtonResult, minimize_energy
from .stability import analyse_stability
from .start import InadmissibleStartError, _admissible_start, _bent_start, _layer_free_swelling, _warm_start
from .state import FIT_SAMPLES, MeshRecord, NewtonRecord, SteadyState, _displacement_at

__all__ = ["SteadyState", "solve_steady_state", "FIT_SAMPLES", "LAYER_START_MIN_SWELLING", "NEWTON_XTOL"]

#: Smallest free-swelling ``J - 1`` of every layer for which a mesh with several elements per layer
#: starts from the solve with one (:meth:`_Newton.through_the_thickness`).
LAYER_START_MIN_SWELLING = 0.01
#: Newton's default step tolerance (nondimensional): a state converged to roundoff.
NEWTON_XTOL = 1e-10


@dataclass
class _Equilibrium:
    """What :class:`_Newton` found: the free DOFs and the cost of every Newton iteration that led there."""

    x: NDArray[np.float64]
    energy: float
    iterations: int
    history: list
    continuation_steps: int
    assembly_time: float
    solve_time: float
    layer_start_iterations: int = 0

    @classmethod
    def of(cls, res: NewtonResult, iterations: int, history: list, continuation_steps: int) -> "_Equilibrium":
        """From the last :class:`fem3d.newton.NewtonResult` and the counts of every solve that led to it."""
        return cls(res.x, res.energy, iterations, history, continuation_steps, res.assembly_time, res.solve_time)


@dataclass
class _Newton:
    """The Newton solves of one :func:`solve_steady_state` call, with its options."""

    plate: LayeredPlate
    bath: Bath
    imperfection: float
    bent_start: bool
    continuation: bool
    linear_solver: LinearSolver
    maxiter: int
    escape: bool
    progress: Callable[[NewtonProgress], object] | None
    xtol: float = NEWTON_XTOL

    def _minimise(self, problem, x0):
        return minimize_energy(problem, x0, self.linear_solver, maxiter=self.maxiter, xtol=self.xtol,
                               escape_saddles=self.escape, progress=self.progress)

    def solve(self, problem: SwellingProblem, x0: NDArray[np.float64] | None = None) -> _Equilibrium:
        """Newton from ``x0``, by default the bent start; contrast continuation if that fails."""
        plate, bath, imperfection = self.plate, self.bath, self.imperfection
        if x0 is None:
            x0 = _bent_start(problem, plate, bath, float(self.bent_start), imperfection)
            bend = 1.0
            while self.bent_start and not (np.all(np.isfinite(x0))
                                           and np.isfinite(problem.energy(problem.full_vector(x0)))):
                # The linear estimate over-bends strongly mismatched stacks until J < 1 inside: the
                # bending is halved, down to 1/16, then the start is flat. (Going flat at once cost the
                # G_b 1e9 / alpha 0.05 plate 134 Newton iterations and a contrast continuation; halving the
                # earlier start, 56.) A halved start has its nearly dry layers' J raised until admissible
                # (34 iterations there): halving the J-exact start alone reaches 1/16, then continuation (139).
                bend = bend / 2 if bend > 1 / 16 else 0.0
                x0 = _admissible_start(problem, plate, bath, bend, imperfection)
        try:
            res = self._minimise(problem, x0)
            its, history, steps = res.iterations, res.residual_history, 0
        except ConvergenceError as direct_failure:
            if not self.continuation:
                raise
            res, its, history, steps = contrast_continuation(
                problem, lambda: _bent_start(problem, plate, bath, False, imperfection),
                lambda x: self._minimise(problem, x), direct_failure)
        return _Equilibrium.of(res, its, history, steps)

    def through_the_thickness(self, problem: SwellingProblem, mesh: MeshOptions) -> _Equilibrium:
        """The equilibrium on ``mesh`` from the displacement element's with one element per layer.

        Used for several elements per layer, and for the mixed formulation (:mod:`fem3d.mixed`),
        which starts from the displacement element's state on the same mesh: from the bent
        start, Newton on the mixed element of the G_b 1e9, alpha 0.05 plate stalled at the dry
        barrier of the projected ``J`` (128 iterations at 16 per side, no convergence at 2 per
        layer, even under contrast continuation), from the displacement state it takes 6-11.

        Why: the in-plane mesh resolves the shape, and refining through the thickness changes the
        state only by a small correction, so the coarse equilibrium starts the fine Newton in its
        quadratic basin (3-8 iterations on 16 plates of 2-3 elements per layer, measured) at a
        fraction of the cost per iteration (architecture T, 12 per side, 3 per layer: 2,404 against
        6,252 DOFs; 10 + 5 iterations, 1.77 -> 1.18 s without the stability analysis). A plate that
        the bent start solves in 3-5 iterations pays up to 0.15 s more. Halving the in-plane mesh too
        was cheaper still on architecture T, but sent a thin seeded plate to another shape first
        (208 iterations). When the coarse state is no admissible start (``J <= 1`` somewhere between
        its quadrature points) or the fine Newton fails, the fine plate is solved from the bent
        start, and the coarse iterations are counted too. A layer that swells by less than
        :data:`LAYER_START_MIN_SWELLING` is where that happens (a bent layer with ``J - 1`` of
        1.5e-4 at ``G = 1e9`` Pa: 23 wasted iterations at 12 per side and 19 at 4, measured), so
        plates with one are solved from the bent start directly, unless the element is mixed.
        """
        mixed = problem.formulation == "mixed"
        if not mixed and np.linalg.det(_layer_free_swelling(self.plate, self.bath)).min() - 1.0 \
                < LAYER_START_MIN_SWELLING:
            return self.solve(problem)
        if mixed:
            # The displacement element on the same mesh: its state is admissible here as it is
            # (J > 1 at every point), whereas a mixed state interpolated to more elements per
            # layer is not (its pointwise J strays from the projected one).
            coarse_problem = SwellingProblem(problem.plate_mesh, self.plate, self.bath, mesh.element)
        else:
            coarse_problem = SwellingProblem(plate_mesh(self.plate, replace(mesh, elements_per_layer=1)), self.plate,
                                             self.bath, mesh.element)
        fine, x0 = None, None
        its, history, steps, asm, sol = 0, [], 0, 0.0, 0.0
        try:
            several = (mesh.elements_per_layer or 1) > 1
            coarse = self.through_the_thickness(coarse_problem, mesh) if mixed and several \
                else self.solve(coarse_problem)
            its, history, steps = coarse.iterations, list(coarse.history), coarse.continuation_steps
            asm, sol = coarse.assembly_time, coarse.solve_time
            u = coarse_problem.full_vector(coarse.x)
            x0 = coarse.x if mixed else _warm_start(problem, lambda points: _displacement_at(coarse_problem, u, points))
        except ConvergenceError as err:
            its, history = err.iterations, list(err.residual_history)
        except InadmissibleStartError:  # the coarse state, interpolated, has J <= 1 somewhere
            pass
        layer_its = its
        if x0 is not None:
            try:
                r = self._minimise(problem, x0)
                fine = _Equilibrium.of(r, r.iterations, r.residual_history, 0)
            except ConvergenceError as err:
                its, history = its + err.iterations, history + list(err.residual_history)
        if fine is None:
            fine = self.solve(problem)
        fine.iterations += its
        fine.continuation_steps += steps
        fine.history = history + fine.history
        fine.assembly_time += asm
        fine.solve_time += sol
        fine.layer_start_iterations = layer_its
        return fine


def _layer_centre_volume_ratios(problem, u):
    """``J`` at the centre of each layer, from the FE gradient at that point."""
    interfaces = problem.plate_mesh.interfaces
    zc = 0.5 * (interfaces[:-1] + interfaces[1:])
    points = np.column_stack([np.zeros_like(zc), np.zeros_like(zc), zc])
    return [float(J) for J in np.linalg.det(problem.deformation_gradient_at(u, points))]


def _deformed_aspect_ratio(problem, u):
    a, b = problem.plate_mesh.half_extent
    r = mid_surface_points(problem, u, np.array([-a, a, 0.0, 0.0]), np.array([0.0, 0.0, -b, b]))
    return float(np.linalg.norm(r[1] - r[0]) / np.linalg.norm(r[3] - r[2]))


def solve_steady_state(plate: LayeredPlate, bath: Bath = Bath(), mesh: MeshOptions = MeshOptions(), *,
                       imperfection: float = 0.0, linear_solver: str | LinearSolver | None = None,
                       bent_start: bool = True, continuation: bool = True, stability: bool = True, maxiter: int = 60,
                       start: Callable[[NDArray[np.float64]], ArrayLike] | None = None,
                       escape_saddles: bool | None = None,
                       progress: Callable[[NewtonProgress], object] | None = None,
                       xtol: float = NEWTON_XTOL, start_lifts: tuple[float, ...] = ()) -> SteadyState:
    """Steady swollen state of ``plate`` in ``bath`` by 3D finite elements.

    Parameters
    ----------
    plate : platetheory.LayeredPlate
    bath : platetheory.Bath
    mesh : MeshOptions
    imperfection : float
        Amplitude (in units of ``L2``) of a cylindrical perturbation
        ``u_z += eps L2 (x / (L1/2))^2`` added to the start, to reach the
        branch past the sphere-to-cylinder bifurcation. In [0, 1].
    linear_solver : str or callable, optional
        ``"auto"`` (default: PARDISO on large systems when ``pypardiso`` is
        installed, else SuperLU), ``"pardiso"``, ``"superlu"``, or a
        ``factorize(K) -> solve`` callable (contract in :mod:`fem3d.linsolve`).
    bent_start : bool
        Start from free swelling bent by the linear strip estimate (fewer
        Newton iterations); False: the same start unbent (each layer at its
        free-swelling ``J``, one in-plane stretch from the laminate force balance).
        With more than one element per layer, the bent start is solved first on the same
        in-plane mesh with one element per layer, and that state starts the fine solve.
    continuation : bool
        On failure of the direct solve, ramp the layer contrast from a
        homogeneous plate (exact free swelling) to the requested one.
    stability : bool
        Compute the smallest eigenvalues of the constrained tangent.
    maxiter : int
        Newton iterations per solve.
    start : callable, optional
        Warm start: ``start(points)`` gives the displacement (m), shape (n, 3),
        at dry points (m), shape (n, 3), e.g. :meth:`SteadyState.displacement_at`
        of a coarser solve, which keeps the refined solve on the same branch and
        saves Newton iterations. Replaces the bent start and the imperfection.
    escape_saddles : bool, optional
        Let Newton leave a saddle along negative curvature (:func:`fem3d.newton.minimize_energy`).
        Default: only for seeded solves (``imperfection > 0``); a warm start keeps the
        branch it starts on, so a refined probe of an unstable state stays on it.
    progress : callable, optional
        Passed to :func:`fem3d.newton.minimize_energy`: called with a
        :class:`fem3d.newton.NewtonProgress` at every Newton iteration (continuation included).
    xtol : float
        Newton's step tolerance (nondimensional, units of ``L2``), in [1e-14, 1e-3]; the default
        :data:`NEWTON_XTOL`. Newton converges quadratically, so the state's remaining error is of
        order ``xtol^2``: an error-bar probe takes :data:`fem3d.accuracy.PROBE_XTOL`.
    start_lifts : tuple of float
        Uniform dilations ``x -> (1 + lift) x`` tried in turn on a ``start`` with ``J <= 1``
        somewhere before it is refused (for a start the solver interpolated itself:
        :data:`fem3d.accuracy.START_LIFTS`); default none, a given start is taken as it is.

    Returns
    -------
    SteadyState

    Raises
    ------
    ParameterError
        Bad options.
    ConvergenceError
        Newton (and continuation) failed; carries the residual history.
    """
    t_start = time.perf_counter()
    if not isinstance(bath, Bath):
        raise ParameterError("bath", bath, "a platetheory.models.Bath")
    imperfection = check_real("imperfection", imperfection, 0.0, 1.0)
    xtol = check_real("xtol", xtol, 1e-14, 1e-3)
    assert mesh.elements_per_side is not None and mesh.elements_per_layer is not None  # MeshOptions fills them in
    solver_name = linear_solver if isinstance(linear_solver, str) else "auto"
    if isinstance(linear_solver, str):
        if linear_solver not in LINEAR_SOLVERS:
            raise ParameterError("linear_solver", linear_solver, " or ".join(LINEAR_SOLVERS))
        linear_solver = LINEAR_SOLVERS[linear_solver]
    linear_solver = linear_solver or default_linear_solver()
    # Refuse, before allocating, a mesh whose predicted peak memory exceeds what is available.
    quarter = quarter_is_exact(plate) and mesh.symmetry != "full"
    check_resources(estimate_resources(len(plate.layers), mesh, quarter, solver_name, stability))
    pm = plate_mesh(plate, mesh)
    formulation = formulation_for(plate, bath, mesh.formulation)
    problem = SwellingProblem(pm, plate, bath, mesh.element, formulation)
    escape = imperfection > 0 if escape_saddles is None else bool(escape_saddles)
    newton = _Newton(plate, bath, imperfection, bool(bent_start), continuation, linear_solver, maxiter, escape,
                     progress, xtol)
    if start is not None:
        res = newton.solve(problem, _warm_start(problem, start, start_lifts))
    elif (mesh.elements_per_layer > 1 or formulation == "mixed") and bent_start:
        res = newton.through_the_thickness(problem, mesh)
    else:
        res = newton.solve(problem)
    u = problem.full_vector(res.x)
    release_factors()
    t_solved = time.perf_counter()
    ell = pm.length_scale
    energy_scale = bath.stress_scale * ell**3 * (4.0 if pm.quarter else 1.0)
    verdict = analyse_stability(problem, u, eigenvalue_scale=bath.stress_scale / ell**2) if stability else None
    t_stab = time.perf_counter()
    c = fit_curvature(problem, u, samples=FIT_SAMPLES).scaled(ell)
    J_layers = _layer_centre_volume_ratios(problem, u)
    return SteadyState(
        curvature=c, energy=res.energy * energy_scale, stability=verdict,
        newton=NewtonRecord(res.iterations, res.history, res.continuation_steps, res.layer_start_iterations,
                            res.assembly_time, res.solve_time),
        mesh=MeshRecord(len(problem.free), "quarter" if pm.quarter else "full",
                        2 * -(-mesh.elements_per_side // 2) if pm.quarter or pm.curved else mesh.elements_per_side,
                        mesh.elements_per_layer, mesh.element, formulation),
        volume_ratio_layers=J_layers, deformed_aspect_ratio=_deformed_aspect_ratio(problem, u),
        stability_time_s=t_stab - t_solved, wall_time_s=time.perf_counter() - t_start, peak_memory_mb=peak_memory_mb(),
        problem=problem, displacement=u * ell)

