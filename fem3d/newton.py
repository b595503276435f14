"""Newton's method for the minimum of the discrete energy, with a safeguarded line search.

Why these safeguards: from the homogeneous free-swelling start the tangent of a
bilayer can be indefinite (the flat state is a saddle once the mismatch bends
the plate), so a plain Newton step need not point downhill, and a full step can
push ``J`` below 1 where the energy is undefined. Each step is therefore

1. the Newton direction ``K d = -r``; if it is not a descent direction, the
   tangent is shifted, ``K + tau D`` with ``D = diag(K)``, increasing ``tau``
   tenfold until it is (a Levenberg–Marquardt-type modification);
2. a backtracking line search on the energy itself, which is ``+inf`` where
   ``J <= 1`` anywhere, so every accepted iterate keeps ``J > 1`` at every
   quadrature point (Armijo condition, halving).
"""

from dataclasses import dataclass, field
import time

import numpy as np
import scipy.sparse as sp

from platetheory.errors import GelsheetsError

__all__ = ["ConvergenceError", "NewtonResult", "minimize_energy"]


class ConvergenceError(GelsheetsError):
    """Newton's method did not converge; carries the diagnostics.

    Attributes
    ----------
    iterations : int
    residual_history : list of float
        Euclidean norm of the energy gradient at each iterate.
    """

    def __init__(self, message, iterations, residual_history):
        self.iterations = iterations
        self.residual_history = list(residual_history)
        hist = ", ".join(f"{r:.2e}" for r in self.residual_history[-6:])
        super().__init__(f"{message} after {iterations} Newton iterations (last residuals: {hist}); "
                         "try a finer mesh, continuation (continuation=True), or a smaller modulus contrast")


@dataclass
class NewtonResult:
    """Outcome of :func:`minimize_energy`.

    Attributes
    ----------
    x : ndarray
        Minimiser (free DOFs).
    iterations : int
    residual_history : list of float
        Norm of the energy gradient at the start and after every iteration
        (``iterations + 1`` values).
    energy : float
    assembly_time, solve_time : float
        Seconds spent assembling ``(r, K)`` and in the linear solver.
    line_search_cuts : int
        Step halvings summed over all iterations.
    shifted_steps : int
        Iterations whose tangent had to be shifted to give a descent direction.
    tangent : scipy.sparse.csr_matrix
        Tangent at the last iterate (for the stability analysis).
    """

    x: np.ndarray
    iterations: int
    residual_history: list
    energy: float
    assembly_time: float = 0.0
    solve_time: float = 0.0
    line_search_cuts: int = 0
    shifted_steps: int = 0
    tangent: object = field(default=None, repr=False)


def minimize_energy(problem, x0, linear_solver, maxiter=60, xtol=1e-10):
    """Minimise ``problem.energy`` over the free DOFs from ``x0``.

    Parameters
    ----------
    problem : object
        Has ``energy(u)``, ``residual_and_tangent(u)`` and ``full_vector(x)``
        (see :class:`fem3d.assembly.SwellingProblem`).
    x0 : ndarray
        Start (free DOFs); must have finite energy.
    linear_solver : callable
        ``factorize(K) -> solve(b)`` (see :mod:`fem3d.linsolve`).
    maxiter : int
    xtol : float
        Converged when a full Newton step changes no DOF by more than ``xtol``
        (nondimensional, i.e. ``xtol * L2`` metres).

    Raises
    ------
    ConvergenceError
        No convergence within ``maxiter``, or a line search that cannot
        decrease the energy.
    """
    x = np.array(x0, dtype=float)
    E = problem.energy(problem.full_vector(x))
    if not np.isfinite(E):
        raise ConvergenceError("start has J <= 1 somewhere", 0, [])
    res = NewtonResult(x, 0, [], E)
    for it in range(1, maxiter + 1):
        t0 = time.perf_counter()
        r, K = problem.residual_and_tangent(problem.full_vector(x))
        t1 = time.perf_counter()
        res.assembly_time += t1 - t0
        res.residual_history.append(float(np.linalg.norm(r)))
        d, shifted = _descent_direction(K, r, linear_solver)
        res.solve_time += time.perf_counter() - t1
        res.shifted_steps += shifted
        slope = float(r @ d)
        step, cuts = _line_search(problem, x, d, E, slope)
        res.line_search_cuts += cuts
        if step is None:
            raise ConvergenceError("line search cannot decrease the energy", it, res.residual_history)
        x = x + step * d
        E = problem.energy(problem.full_vector(x))
        if step == 1.0 and not shifted and np.max(np.abs(d)) <= xtol:
            res.x, res.iterations, res.energy, res.tangent = x, it, E, K
            res.residual_history.append(float(np.linalg.norm(problem.residual(problem.full_vector(x)))))
            return res
    raise ConvergenceError("no convergence", maxiter, res.residual_history)


def _descent_direction(K, r, linear_solver):
    d = -linear_solver(K)(r)
    if r @ d < 0:
        return d, False
    diag = sp.diags(np.abs(K.diagonal()) + 1e-300)
    for tau in 10.0 ** np.arange(-6, 4):
        d = -linear_solver((K + tau * diag).tocsr())(r)
        if r @ d < 0:
            return d, True
    return -r / np.abs(K.diagonal()), True


def _line_search(problem, x, d, E0, slope, c=1e-4, max_cuts=40):
    """Backtracking Armijo search; ``(step, cuts)`` or ``(None, cuts)``.

    Once the predicted decrease is below the roundoff of ``E`` the full step is
    taken: energy differences there are noise, and Newton is converging
    quadratically anyway.
    """
    if -slope <= 1e3 * np.finfo(float).eps * abs(E0):
        if np.isfinite(problem.energy(problem.full_vector(x + d))):
            return 1.0, 0
    step = 1.0
    for cuts in range(max_cuts):
        E = problem.energy(problem.full_vector(x + step * d))
        if np.isfinite(E) and E <= E0 + c * step * slope:
            return step, cuts
        step *= 0.5
    return None, max_cuts
