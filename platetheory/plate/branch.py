"""One-parameter families of plate equilibria: following a branch, its critical point, switching.

The loading parameter enters through ``section_at(p)``, a :class:`PlateSection` for each value
(for Mansfield's disk, the natural curvature). The critical point of a branch is where the
lowest eigenvalue of a reflection class crosses zero, located by a secant iteration on that
eigenvalue with warm-started solves.
"""

import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .._validate import check_real
from ..errors import ParameterError, SolverError
from .section import PlateSection
from .solve import PlateState, plate_stability, solve_plate
from .model import PlateModel

__all__ = ["PlateCriticalPoint", "follow_branch", "critical_point", "switch_branch"]

SectionFamily = Callable[[float], PlateSection]
MAX_SECANT_STEPS = 30


@dataclass(frozen=True)
class PlateCriticalPoint:
    """Where a class's lowest eigenvalue crosses zero along a branch.

    Attributes
    ----------
    parameter : float
        The critical value of the loading parameter.
    reflection_class : str
        The class that loses stability.
    state : PlateState
        The branch's state at the last secant iterate (nearest the critical value).
    mode : array, shape (size,)
        The critical eigenvector at that state.
    stations : tuple of (float, float)
        ``(parameter, lowest eigenvalue)`` of every solve made, in order.
    solves : int
        Newton solves made.
    wall_time_s : float
    """

    parameter: float
    reflection_class: str
    state: PlateState
    mode: NDArray[np.float64]
    stations: tuple[tuple[float, float], ...]
    solves: int
    wall_time_s: float


def follow_branch(problem: PlateModel, section_at: SectionFamily, values: Iterable[float],
                  start: PlateState | None = None, reflection_class: str = "SS") -> list[PlateState]:
    """Solve at each parameter value in turn, each solve warm-started from the last state."""
    states = []
    x = None if start is None else start.dofs
    for p in values:
        state = solve_plate(problem.with_section(section_at(float(p))), reflection_class, x)
        states.append(state)
        x = state.dofs
    return states


def critical_point(problem: PlateModel, section_at: SectionFamily, lo: float, hi: float,
                   reflection_class: str = "SS", stations: int = 5, rtol: float = 1e-5,
                   branch_class: str = "SS") -> PlateCriticalPoint:
    """The first value in ``[lo, hi]`` where ``reflection_class`` loses stability on the branch.

    The branch (solved in ``branch_class``) is followed from ``lo`` over ``stations`` equal
    steps to the first sign change of the class's lowest eigenvalue, then a secant (regula
    falsi, Illinois) iteration brackets it to ``rtol`` of the parameter.

    Raises
    ------
    ParameterError
        ``lo >= hi``, or no sign change in ``[lo, hi]`` (the message gives the eigenvalues).
    """
    lo = check_real("lo", lo)
    hi = check_real("hi", hi)
    if not lo < hi:
        raise ParameterError("hi", hi, f"> lo = {lo}")
    if isinstance(stations, bool) or not isinstance(stations, int) or stations < 1:
        raise ParameterError("stations", stations, "an integer >= 1")
    t0 = time.perf_counter()
    record: list[tuple[float, float]] = []

    def lowest(p: float, start: PlateState | None) -> tuple[float, PlateState, NDArray[np.float64]]:
        at = problem.with_section(section_at(p))
        state = solve_plate(at, branch_class, None if start is None else start.dofs)
        stability = plate_stability(at, state, classes=(reflection_class,), count=2)[reflection_class]
        record.append((p, stability.lowest))
        return stability.lowest, state, stability.modes[:, 0]

    grid = np.linspace(lo, hi, stations + 1)
    a, (fa, sa, _) = grid[0], lowest(grid[0], None)
    if fa <= 0:
        raise ParameterError("lo", lo, f"a stable start: class {reflection_class} has eigenvalue {fa:.3g} there")
    for b in grid[1:]:
        fb, sb, mode = lowest(float(b), sa)
        if fb <= 0:
            break
        a, fa, sa = float(b), fb, sb
    else:
        raise ParameterError("hi", hi, f"beyond the critical point of class {reflection_class}: its lowest "
                             f"eigenvalue stays positive ({', '.join(f'{v:.3g}' for _, v in record)})")
    b = float(b)
    side = 0
    for _ in range(MAX_SECANT_STEPS):
        c = (a * fb - b * fa) / (fb - fa)
        fc, sc, mode = lowest(c, sa if abs(c - a) < abs(c - b) else sb)
        if fc > 0:
            a, fa, sa = c, fc, sc
            fb = fb / 2 if side == 1 else fb
            side = 1
        else:
            b, fb, sb = c, fc, sc
            fa = fa / 2 if side == -1 else fa
            side = -1
        if b - a <= rtol * max(abs(a), abs(b)):
            break
    else:
        raise SolverError(f"critical point of class {reflection_class} not bracketed to {rtol:g} in "
                          f"{MAX_SECANT_STEPS} secant steps (bracket [{a:.8g}, {b:.8g}])")
    return PlateCriticalPoint((a * fb - b * fa) / (fb - fa), reflection_class, sc, mode, tuple(record),
                              len(record), time.perf_counter() - t0)


def switch_branch(problem: PlateModel, state: PlateState, mode: NDArray[np.float64], amplitude: float,
                  reflection_class: str = "SS") -> PlateState:
    """An equilibrium reached from ``state`` pushed along ``mode``.

    The mode is scaled so that its largest deflection is ``amplitude`` (m); the result is
    checked to differ from ``state`` (Newton may fall back on the branch it left).

    Raises
    ------
    SolverError
        Newton returned to the branch of ``state``: a larger amplitude, or a parameter further
        past the critical point, is needed.
    """
    amplitude = check_real("amplitude", amplitude, 0, lo_open=True, unit="m")
    scale = np.abs(problem.deflection(mode)).max()
    if scale == 0:
        raise ParameterError("mode", "a mode without deflection", "a mode that moves the plate out of plane")
    found = solve_plate(problem, reflection_class, state.dofs + amplitude / scale * mode)
    split = np.abs(found.centre_curvature - state.centre_curvature).max()
    if split <= 1e-6 * np.abs(state.centre_curvature).max():
        raise SolverError(f"branch switch of amplitude {amplitude:g} m fell back on the branch it left "
                          f"(centre curvatures {found.centre_curvature}); use a larger amplitude or a parameter "
                          "further past the critical point")
    return found
