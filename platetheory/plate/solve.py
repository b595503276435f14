"""Equilibria of the von Kármán plate: Newton, the state, stability by reflection class.

:func:`solve_plate` finds an equilibrium of one reflection class on the quarter mesh (Newton
with the exact Hessian); :func:`plate_stability` counts the negative eigenvalues of the
Hessian at that state in every class, which is the stability of the whole plate.
"""

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy import sparse
from scipy.sparse import linalg as splinalg

from ..errors import ParameterError, SolverError
from .assemble import restricted
from .mesh import REFLECTION_CLASSES
from .model import PlateModel

__all__ = ["PlateState", "ClassStability", "solve_plate", "plate_stability", "MAX_ITERATIONS", "newton_converged"]

MAX_ITERATIONS = 40
# Newton stops when the step is this small against the state (or the plate's size)
STEP_TOLERANCE = 1e-10
# eigenvalues above -NEUTRAL_TOLERANCE trace H / trace M count as neutral, not unstable (as in 3D)
NEUTRAL_TOLERANCE = 1e-9
# ... or this small (a millionth of the state) once the residual has stopped falling: roundoff
ROUNDOFF_STEP = 1e-6
# steps below this (of the state) are taken to converge quadratically: the next step is predicted
QUADRATIC_REGIME = 1e-4
# SuperLU on the scaled tangent: minimum degree on H + H^T, diagonal pivots unless one is 1000x smaller
SUPERLU_OPTIONS = dict(permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=1e-3, options=dict(SymmetricMode=True))


@dataclass(frozen=True)
class PlateState:
    """An equilibrium of the plate model on one quarter mesh.

    Attributes
    ----------
    dofs : array, shape (size,)
        ``[u; w]`` of the quarter plate (m, and m per m or 1/m for Argyris derivative DOFs).
    reflection_class : str
        The class the state was solved in (its cut-line conditions).
    energy : float
        Elastic energy of the whole plate (J): four quarters.
    centre_curvature : array, shape (3,)
        ``(w_xx, w_yy, w_xy)`` at the centre (1/m).
    mean_curvature : array, shape (3,)
        ``(w_xx, w_yy, w_xy)`` averaged over the plate (1/m).
    iterations, residual_norm, wall_time_s :
        Newton iterations, final residual (2-norm over the free DOFs) and wall time (s).
    max_rotation : float
        Largest rotation of the normal from the reference's (rad): the range check of the
        von Kármán kinematics (small against 1), a measure of curling for Koiter's.
    """

    dofs: NDArray[np.float64]
    reflection_class: str
    energy: float
    centre_curvature: NDArray[np.float64]
    mean_curvature: NDArray[np.float64]
    iterations: int
    residual_norm: float
    wall_time_s: float
    max_rotation: float = field(default=0.0)

    @property
    def principal_curvatures(self) -> tuple[float, float]:
        """Principal curvatures at the centre (1/m), the larger magnitude first."""
        kxx, kyy, kxy = self.centre_curvature
        mean, radius = (kxx + kyy) / 2, float(np.hypot((kxx - kyy) / 2, kxy))
        pair = sorted((mean + radius, mean - radius), key=abs, reverse=True)
        return float(pair[0]), float(pair[1])

    @property
    def kappa_1(self) -> float:
        """Centre principal curvature of larger magnitude (1/m)."""
        return self.principal_curvatures[0]

    @property
    def kappa_2(self) -> float:
        """Centre principal curvature of smaller magnitude (1/m)."""
        return self.principal_curvatures[1]

    @property
    def gaussian_curvature(self) -> float:
        """Centre Gaussian curvature (1/m^2)."""
        kxx, kyy, kxy = self.centre_curvature
        return float(kxx * kyy - kxy ** 2)


@dataclass(frozen=True)
class ClassStability:
    """The lowest eigenvalues of the Hessian in one reflection class at a state.

    ``eigenvalues`` (shape (count,), ascending, J/m^2 per unit mass-normalised mode) are those
    of ``H v = lambda M v`` nearest a small negative shift, with ``M`` the L2 mass; ``modes``
    their vectors (shape (size, count), zero on the class's fixed DOFs).
    """

    reflection_class: str
    eigenvalues: NDArray[np.float64]
    modes: NDArray[np.float64]
    tolerance: float = 0.0

    @property
    def negative(self) -> int:
        """Eigenvalues below ``-tolerance`` among those computed: unstable directions of the class.

        A neutral mode (the roll of a disk turning its axis, a symmetry of the planform) sits at
        roundoff around zero and is not counted.
        """
        return int(np.sum(self.eigenvalues < -self.tolerance))

    @property
    def lowest(self) -> float:
        return float(self.eigenvalues[0])


def _check_class(reflection_class: str) -> None:
    if reflection_class not in REFLECTION_CLASSES:
        raise ParameterError("reflection_class", reflection_class, ", ".join(REFLECTION_CLASSES))


def _free(problem: PlateModel, reflection_class: str) -> NDArray[np.int64]:
    fixed = problem.constraints(reflection_class)
    return np.setdiff1d(np.arange(problem.size), fixed)


def solve_plate(problem: PlateModel, reflection_class: str = "SS", start: NDArray[np.float64] | None = None,
                max_iterations: int = MAX_ITERATIONS) -> PlateState:
    """An equilibrium of the plate in one reflection class by Newton's method.

    Parameters
    ----------
    problem : PlateModel
        Mesh, bases and section (:data:`~platetheory.plate.model.KINEMATICS`).
    reflection_class : str
        One of :data:`~platetheory.plate.mesh.REFLECTION_CLASSES`; ``"SS"`` for the
        symmetric shapes.
    start : array or None
        Starting ``[u; w]`` (shape (size,)); None: the flat plate. Its entries on the class's
        fixed DOFs are set to zero.
    max_iterations : int
        Newton iterations before :class:`~platetheory.errors.SolverError`.

    Raises
    ------
    SolverError
        No convergence: the iterations, the residual history and what to try.
    """
    _check_class(reflection_class)
    t0 = time.perf_counter()
    free = _free(problem, reflection_class)
    x = np.zeros(problem.size) if start is None else np.array(start, dtype=float)
    if x.shape != (problem.size,) or not np.all(np.isfinite(x)):
        raise ParameterError("start", f"array of shape {x.shape}", f"finite array of shape ({problem.size},)")
    mask = np.zeros(problem.size, dtype=bool)
    mask[free] = True
    x[~mask] = 0.0
    size = float(np.ptp(problem.mesh.p, axis=1).max())
    history: list[float] = []
    steps: list[float] = []
    for iteration in range(1, max_iterations + 1):
        r = problem.residual(x)[free]
        history.append(float(np.linalg.norm(r)))
        if not np.isfinite(history[-1]):
            break
        try:
            step = _ScaledFactor(restricted(problem.hessian(x), free)).solve(-r)
        except RuntimeError as exc:  # SuperLU: exactly singular
            raise SolverError(f"plate Newton: singular tangent at iteration {iteration} ({exc}); "
                              "the state is at a critical point: move the parameter off it") from exc
        if not np.all(np.isfinite(step)):
            raise SolverError(f"plate Newton: singular tangent at iteration {iteration}; "
                              "the state is at a critical point: move the parameter off it")
        x[free] += step
        steps.append(float(np.abs(step).max()))
        if newton_converged(history, steps, max(np.abs(x).max(), size)):
            return _state(problem, x, reflection_class, iteration, float(np.linalg.norm(problem.residual(x)[free])),
                          t0)
    raise SolverError(f"plate Newton did not converge in {len(history)} iterations (residual norms "
                      f"{', '.join(f'{v:.3g}' for v in history[-4:])}); try a smaller continuation step "
                      "in the loading parameter, or a start closer to the state")


def newton_converged(history: list[float], steps: list[float], reference: float) -> bool:
    """Newton's stopping test of the plate solvers, from the residual norms ``history`` and the largest
    entries ``steps`` of the steps taken, against ``reference`` (the state's or the plate's size).

    Converged: the last step is below :data:`STEP_TOLERANCE` of the reference; or the next one, predicted
    from quadratic convergence (``s_k^3 / s_(k-1)^2``, once the last two steps and the residual have
    fallen and the step is below :data:`QUADRATIC_REGIME`), would be, so that the step that would only
    confirm it is not taken; or the
    last step is below :data:`ROUNDOFF_STEP` once the residual has stopped falling (at roundoff the
    residual stops falling; near a critical point the tangent is nearly singular and the steps roundoff
    drives need not shrink below the step tolerance).
    """
    step = steps[-1]
    if step <= STEP_TOLERANCE * reference:
        return True
    falling = len(steps) >= 3 and step < steps[-2] < steps[-3] and history[-1] < history[-2]
    if falling and step <= QUADRATIC_REGIME * reference and step ** 3 <= STEP_TOLERANCE * reference * steps[-2] ** 2:
        return True
    return len(history) >= 3 and history[-1] > 0.5 * history[-3] and step <= ROUNDOFF_STEP * reference


def _state(problem: PlateModel, x, reflection_class: str, iterations: int, residual: float, t0: float) -> PlateState:
    centre, mean, rotation = problem.measure(x)
    return PlateState(x, reflection_class, 4 * problem.energy(x), centre, mean, iterations, residual,
                      time.perf_counter() - t0, rotation)


def plate_stability(problem: PlateModel, state: PlateState,
                    classes: Sequence[str] = REFLECTION_CLASSES, count: int = 4) -> dict[str, ClassStability]:
    """The lowest ``count`` eigenvalues of the Hessian at ``state`` in each reflection class.

    The Hessian of the quarter with a class's cut-line conditions is the whole plate's
    restricted to the modes of that class, so together the classes count every unstable mode
    of the whole plate. Eigenvalues of ``H v = lambda M v`` (``M`` the L2 mass) nearest the shift
    ``-0.01 D/L^4`` (``D`` the centre's bending stiffness, ``L`` the half-extent): the bending
    modes, far below the membrane ones.
    """
    for c in classes:
        _check_class(c)
    h_full = problem.hessian(state.dofs)
    m_full = problem.mass()
    half = float(np.ptp(problem.mesh.p, axis=1).max())
    shift = -0.01 * float(problem.section.bending[0, 0]) / half ** 4
    out = {}
    for c in classes:
        free = _free(problem, c)
        k = min(count, len(free) - 2)
        h, m = restricted(h_full, free), restricted(m_full, free)
        lu = _ScaledFactor(h - shift * m)
        inverse = splinalg.LinearOperator(h.shape, matvec=lu.solve, dtype=float)
        values, vectors = splinalg.eigsh(h, k=k, M=m, sigma=shift, which="LM", OPinv=inverse)
        order = np.argsort(values)
        modes = np.zeros((problem.size, k))
        modes[free] = vectors[:, order]
        # the 3D model's threshold: a fraction of the mean eigenvalue trace H / trace M
        tolerance = NEUTRAL_TOLERANCE * float(h.diagonal().sum() / m.diagonal().sum())
        out[c] = ClassStability(c, values[order], modes, tolerance)
    return out


class _ScaledFactor:
    """SuperLU of ``S H S`` with ``S = |diag H|^-1/2``, solving ``H x = b`` as ``S (S H S)^-1 S b``.

    The Argyris DOFs are values, slopes and second derivatives: the diagonal spans 1e-15 to 1e3.
    Scaled, the symmetric minimum-degree ordering keeps its pivots on the diagonal and fills less
    than COLAMD on the unscaled matrix (measured at 1,908 DOFs: 0.55M entries and 39 ms against
    0.79M and 63 ms; unscaled, the symmetric ordering filled 2.6M in 450 ms).
    """

    def __init__(self, matrix: sparse.spmatrix):
        scaled = sparse.csc_matrix(matrix, copy=True)
        diagonal = np.abs(scaled.diagonal())
        self.scale = 1 / np.sqrt(np.where(diagonal > 0, diagonal, 1.0))
        columns = np.repeat(np.arange(scaled.shape[1]), np.diff(scaled.indptr))
        scaled.data *= self.scale[scaled.indices] * self.scale[columns]
        self._lu = splinalg.splu(scaled, **SUPERLU_OPTIONS)

    def solve(self, b: NDArray[np.float64]) -> NDArray[np.float64]:
        return self.scale * self._lu.solve(self.scale * b)
