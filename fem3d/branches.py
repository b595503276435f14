"""Branch switching: from an unstable symmetric state along its negative modes to the stable shapes.

Why along the mode: past the sphere-to-cylinder bifurcation the symmetric dome
is a saddle of the energy, and the states it gives way to lie along its
negative directions. A seed along the lowest eigenvector of the stability
analysis (:mod:`fem3d.stability`) reaches the branch that mode names, on either
side (both signs are solved), whatever continuation was needed for the
symmetric state, whereas a fixed-shape seed added to the start is lost once
continuation restarts from a homogeneous plate. A mode antisymmetric about a
mirror plane (classes SA, AS, AA) breaks the quarter model's symmetry, so its
branch is solved on the full plate.

With ``modes="all"`` every negative direction is followed (both signs where the mode is
symmetric), so states of different kinds are compared in energy: on a square past its
pitchfork the side roll (the SS mode ``x^2 - y^2``) and the diagonal roll (the AA twist).
"""

from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from platetheory.errors import ParameterError
from platetheory.models import Bath, check_real

from .fields import field_at
from .newton import ConvergenceError
from .options import SWITCH_MODES
from .solve import SteadyState, solve_steady_state

if TYPE_CHECKING:
    from platetheory.models import LayeredPlate

    from .assembly import SwellingProblem

__all__ = ["BranchCandidate", "BranchSwitch", "mode_at", "switch_branch", "SWITCH_MODES"]



@dataclass(frozen=True)
class BranchCandidate:
    """One solve along a negative mode.

    Attributes
    ----------
    mode_class : str
        Reflection class of the mode (``"full"`` on a full mesh).
    mode_eigenvalue : float
        Its eigenvalue on the state switched from (Pa/m^2).
    sign : int
        +1 or -1: the side of the mode the seed took.
    state : fem3d.state.SteadyState
    """

    mode_class: str
    mode_eigenvalue: float
    sign: int
    state: SteadyState = field(repr=False)


@dataclass
class BranchSwitch:
    """Outcome of :func:`switch_branch`.

    Attributes
    ----------
    selected : fem3d.state.SteadyState
        The stable candidate of lowest energy; if none is stable, the state of lowest
        energy among the candidates and the state switched from.
    symmetric : fem3d.state.SteadyState
        The state switched from.
    mode_class : str or None
        Reflection class of the mode followed (None: the state was stable, nothing switched).
    mode_eigenvalue : float or None
        Its eigenvalue (Pa/m^2).
    candidates : list of BranchCandidate
        Every solve along a mode (one sign only for a mode antisymmetric about a mirror
        plane: the other gives the mirror-image state).
    """

    selected: SteadyState
    symmetric: SteadyState
    mode_class: str | None = None
    mode_eigenvalue: float | None = None
    candidates: list[BranchCandidate] = field(default_factory=list)

    @property
    def switched(self) -> bool:
        """True when the selected state is not the symmetric one."""
        return self.selected is not self.symmetric

    def distinct_states(self, stable_only: bool = True) -> list[BranchCandidate]:
        """The distinct (stable) states found, lowest energy first (of mirror images, which have one
        energy to 1e-8, the first)."""
        out: list[BranchCandidate] = []
        for c in sorted((c for c in self.candidates if c.state.stable or not stable_only),
                        key=lambda c: c.state.energy):
            if not any(abs(c.state.energy - o.state.energy) <= 1e-8 * abs(o.state.energy) for o in out):
                out.append(c)
        return out


def mode_at(problem: "SwellingProblem", mode: NDArray[np.float64], name: str, points: ArrayLike) -> NDArray[np.float64]:
    """A mode of reflection class ``name`` at dry points (nondimensional), shape (n, 3).

    On a quarter model the mode is extended to the full plate by its parities:
    ``v(-x, y, z) = p_x M_x v(x, y, z)`` with ``M_x`` the mirror ``diag(-1, 1, 1)`` and
    ``p_x = +1`` (S) or ``-1`` (A) the class's first letter; likewise about ``y = 0``.
    """
    P = np.asarray(points, dtype=float)
    if not problem.plate_mesh.quarter:
        return field_at(problem, mode.reshape(-1, 3), P[:, 0], P[:, 1], P[:, 2])
    sx = np.where(P[:, 0] < 0, -1.0, 1.0)
    sy = np.where(P[:, 1] < 0, -1.0, 1.0)
    v = field_at(problem, mode.reshape(-1, 3), P[:, 0] * sx, P[:, 1] * sy, P[:, 2])
    px = np.where(sx < 0, 1.0 if name[0] == "S" else -1.0, 1.0)
    py = np.where(sy < 0, 1.0 if name[1] == "S" else -1.0, 1.0)
    v *= (px * py)[:, None]
    v[:, 0] *= sx
    v[:, 1] *= sy
    return v


def switch_branch(state: SteadyState, plate: "LayeredPlate", bath: Bath = Bath(), amplitude: float = 0.02, *,
                  depth: int = 2, modes: str = "lowest", **solve_kwargs: Any) -> BranchSwitch:
    """Follow the unstable modes of ``state`` (both signs) and keep the stable state of lowest energy.

    Parameters
    ----------
    state : fem3d.state.SteadyState
        A converged state with its stability analysed.
    plate, bath
        The plate and bath ``state`` was solved for.
    amplitude : float
        Seed size: the largest displacement of the mode added to the start, in units
        of the plate width ``L2``; in (0, 1].
    depth : int
        If the best candidate is itself unstable, switch again from it, at most
        this many times in all.
    modes : {"lowest", "all"}
        Follow the lowest negative direction only, or every one (each class's, compared in
        energy; a mode that breaks the quarter model's symmetry costs a full-plate solve). A
        deeper switch, from an unstable candidate, follows its lowest mode.
    **solve_kwargs
        Passed to :func:`fem3d.solve_steady_state` (``linear_solver``, ``maxiter``).

    Returns
    -------
    BranchSwitch
    """
    amplitude = check_real("amplitude", amplitude, 0.0, 1.0, lo_open=True)
    if modes not in SWITCH_MODES:
        raise ParameterError("modes", modes, " or ".join(map(repr, SWITCH_MODES)))
    if state.stability is None:
        raise ValueError("switch_branch needs a state solved with stability=True")
    if state.stable:
        return BranchSwitch(state, state)
    negative = state.stability.negative_modes() if modes == "all" else [state.stability.lowest_mode()]
    candidates = [c for name, eigenvalue, mode in negative
                  for c in _along(state, plate, bath, name, eigenvalue, mode, amplitude, solve_kwargs)]
    stable = [c.state for c in candidates if c.state.stable]
    # No stable candidate: keep the lowest energy, the state switched from included.
    best = min(stable or [c.state for c in candidates] + [state], key=lambda c: c.energy)
    chosen = next((c for c in candidates if c.state is best), None)
    name, eigenvalue = (chosen.mode_class, chosen.mode_eigenvalue) if chosen else negative[0][:2]
    result = BranchSwitch(best, state, name, eigenvalue, candidates)
    if not best.stable and depth > 1 and best is not state:
        # Switching again from an unstable candidate follows its lowest mode only: "all" at every depth
        # multiplies the full-plate solves of a sheet with many negative directions.
        deeper = switch_branch(best, plate, bath, amplitude, depth=depth - 1, **solve_kwargs)
        result.selected = deeper.selected
        result.candidates += deeper.candidates
    return result


def _along(state, plate, bath, name, eigenvalue, mode, amplitude, solve_kwargs):
    """The solves seeded along one mode of ``state`` (both signs for a mode symmetric about both planes)."""
    problem = state.problem
    pm = problem.plate_mesh
    ell = pm.length_scale
    full = pm.quarter and name != "SS"
    mesh = replace(state.mesh_options, symmetry="full" if full or not pm.quarter else "quarter")
    u = state.displacement / ell
    direction = mode / np.abs(mode.reshape(-1, 3)).max()
    # A mode antisymmetric about a mirror plane gives mirror-image states for either sign: one suffices.
    signs = (1.0, -1.0) if name in ("SS", "full") else (1.0,)
    out = []
    for sign in signs:
        eps = sign * _seed_amplitude(problem, u, direction, name, amplitude)

        def start(points, eps=eps):
            seed = mode_at(problem, direction, name, np.asarray(points) / ell) * eps
            return state.displacement_at(points) + seed * ell
        out.append(BranchCandidate(name, eigenvalue, int(sign), _seeded_solve(plate, bath, mesh, name, start,
                                                                              amplitude, solve_kwargs)))
    return out


def _seeded_solve(plate, bath, mesh, name, start, amplitude, solve_kwargs):
    """The state Newton reaches from the seeded ``start``.

    A thin sheet's roll lies far from its nearly flat symmetric saddle (h/L 0.01: kappa 6 against
    600 1/m), farther than Newton goes in its iterations; the contrast continuation it then fell
    back to took minutes and drifted with the roundoff (measured: 44 s in one run, 300 s in the
    next). Where the mode is the side roll's (SS), Newton starts instead from the seeded cylinder
    of :func:`fem3d.solve_steady_state` (``imperfection``), the end of that mode.
    """
    seeded = {k: v for k, v in solve_kwargs.items() if k != "continuation"}
    side_roll = name in ("SS", "full")
    try:
        return solve_steady_state(plate, bath, mesh, start=start, stability=True, escape_saddles=True,
                                  continuation=not side_roll, **seeded)
    except ConvergenceError:
        if not side_roll:
            raise
    return solve_steady_state(plate, bath, mesh, imperfection=amplitude, stability=True, escape_saddles=True,
                              **seeded)


def _seed_amplitude(problem, u, direction, name, amplitude):
    """The seed size along ``direction`` with the lowest full-plate energy, halving from ``amplitude``.

    The seeded start must lie below the saddle's energy, or the energy-decreasing
    Newton iteration may return to the saddle. For a class mode on a quarter model
    the full plate's energy is evaluated on the quarter: by the mirror symmetry of
    the state, each quadrant carries the energy of ``u + eps v`` or of ``u - eps v``.
    """
    def full_energy(eps):
        if name in ("SS", "full"):
            return problem.energy(u + eps * direction)
        return 0.5 * (problem.energy(u + eps * direction) + problem.energy(u - eps * direction))

    trials = amplitude * 0.5 ** np.arange(13)
    energies = np.array([full_energy(e) for e in trials])
    below = energies < full_energy(0.0)
    return float(trials[np.argmin(np.where(below, energies, np.inf))] if below.any() else trials[-1])
