"""How a solve reaches its state: the start's curvatures and continuation in the layer contrast.

Why the start matters: the Newton iterations a solve needs are mostly spent
*travelling*, bending a plate whose energy valley is long and flat (a thin
plate rolling from a dome to a cylinder changes its energy by 1e-6 relative
over 50 iterations). A start already on the right branch removes that travel.

* :func:`start_curvatures` corrects the linear strip estimate (the natural
  curvature ``kappa_o``) with the uniform-curvature plate model of
  :mod:`platetheory.ritz`: the stretching forced by the Gaussian curvature
  flattens a dome (``kappa_o = kappa + q kappa^3``), and past the
  sphere-to-cylinder pitchfork a seeded solve starts on the asymmetric
  (cylinder-like) branch.
* :func:`contrast_continuation` ramps the layer contrast when the direct solve
  fails.
"""

from collections.abc import Callable
import math
from typing import TYPE_CHECKING

from platetheory.ritz import ritz_equilibria, stretching_coefficient_rectangle

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

    from .assembly import SwellingProblem
    from .newton import ConvergenceError, NewtonResult

__all__ = ["start_curvatures", "contrast_continuation"]


def start_curvatures(kappa: float, thickness: float, length: float, width: float,
                     seeded: bool) -> tuple[float, float]:
    """Curvatures of the start along x and y for a plate with isotropic natural curvature ``kappa``.

    ``kappa`` is the linear strip estimate (sign convention of docs/theory.md §1).
    Below the Ritz pitchfork (docs/theory.md §7, Poisson ratio 1/2) the start takes the
    Ritz sphere branch, a dome flatter than ``kappa`` because of the
    stretching its Gaussian curvature forces (appendix B: 4 Newton iterations
    instead of 7). Past the pitchfork an unseeded start keeps ``kappa`` in
    both directions (the symmetric branch, which symmetric iterates reach); a
    seeded one starts as a cylinder of curvature ``kappa``, rolled about x when
    the seed (``u_z += eps (x/a)^2``, a positive x curvature) opposes
    ``kappa``, about y otherwise: the thin seeded plate then needs 32
    iterations instead of 150 (8 elements per side). Units are any
    consistent set (here nondimensional, lengths over ``L2``).

    Parameters
    ----------
    kappa : float
        Strip estimate of the natural curvature.
    thickness, length, width : float
        Swollen ``h``, ``L1``, ``L2``.
    seeded : bool
        The start carries a cylindrical imperfection.

    Returns
    -------
    tuple of float
        ``(kappa_1, kappa_2)`` along x and y.

    Examples
    --------
    A thick plate starts on the (flatter) sphere branch; a thin one past the
    pitchfork keeps the dome unless seeded:

    >>> [round(k, 3) for k in start_curvatures(-1.0, 0.1, 1.0, 1.0, seeded=True)]
    [-0.854, -0.854]
    >>> start_curvatures(-1.0, 0.01, 1.0, 1.0, seeded=False), start_curvatures(-1.0, 0.01, 1.0, 1.0, seeded=True)
    ((-1.0, -1.0), (0.0, -1.0))
    """
    if kappa == 0.0:
        return 0.0, 0.0
    states = ritz_equilibria(abs(kappa), thickness, float(stretching_coefficient_rectangle(length, width)))
    sign = math.copysign(1.0, kappa)
    if len(states) == 1:
        return sign * float(states[0].kappa_1), sign * float(states[0].kappa_2)
    if not seeded:
        return kappa, kappa
    return (0.0, kappa) if sign < 0 else (kappa, 0.0)


def contrast_continuation(problem: "SwellingProblem", start: "Callable[[], NDArray[np.float64]]",
                          solve: "Callable[[NDArray[np.float64]], NewtonResult]", direct_failure: "ConvergenceError",
                          first_step: float = 0.25,
                          min_step: float = 1.0 / 256) -> "tuple[NewtonResult, int, list[float], int]":
    """Ramp the contrast ``s`` from 0 (homogeneous plate) to 1, adapting the step.

    Parameters
    ----------
    problem : fem3d.assembly.SwellingProblem
        Its materials are moved along the ramp and left at ``s = 1``.
    start : callable
        ``start() -> x``: the start at ``s = 0`` (free DOFs).
    solve : callable
        ``solve(x) -> NewtonResult``, raising ``ConvergenceError``.
    direct_failure : ConvergenceError
        The failed direct solve (its iterations are counted).

    Returns
    -------
    tuple
        ``(result, iterations, residual_history, steps)``.
    """
    from .newton import ConvergenceError

    target = problem.material_arrays()
    problem.set_contrast(0.0, target)
    x = start()
    s, ds = 0.0, first_step
    its, history, steps = direct_failure.iterations, list(direct_failure.residual_history), 0
    while s < 1.0:
        trial = min(1.0, s + ds)
        problem.set_contrast(trial, target)
        try:
            res = solve(x)
        except ConvergenceError as err:
            its += err.iterations
            history += err.residual_history
            ds *= 0.5
            if ds < min_step:
                problem.set_contrast(1.0, target)
                raise ConvergenceError(f"continuation stalled at contrast {s:.4f}", its, history) from err
            continue
        its += res.iterations
        history += res.residual_history
        steps += 1
        s, x, ds = trial, res.x, 2.0 * ds
    return res, its, history, steps

