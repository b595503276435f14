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
from .solve import MAX_ITERATIONS, PlateState, plate_stability, solve_plate
from .model import PlateModel

__all__ = ["PlateCriticalPoint", "follow_branch", "critical_point", "critical_points", "switch_branch"]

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
                   branch_class: str = "SS", from_end: str = "lo",
                   initial: PlateState | None = None) -> PlateCriticalPoint:
    """The first value from one end of ``[lo, hi]`` where ``reflection_class`` loses stability.

    :func:`critical_points` for one class.
    """
    return critical_points(problem, section_at, lo, hi, (reflection_class,), stations, rtol, branch_class,
                           from_end, initial)[reflection_class]


def critical_points(problem: PlateModel, section_at: SectionFamily, lo: float, hi: float,
                    classes: tuple[str, ...] = ("SS",), stations: int = 5, rtol: float = 1e-5,
                    branch_class: str = "SS", from_end: str = "lo",
                    initial: PlateState | None = None) -> dict[str, PlateCriticalPoint]:
    """For each class, the first value from one end of ``[lo, hi]`` where it loses stability.

    The branch (solved in ``branch_class``) is followed once from the stable end ``from_end``
    (``"lo"`` or ``"hi"``) over ``stations`` equal steps, the lowest eigenvalue of every class
    counted at each, to the first sign change of each class; a secant (regula falsi, Illinois)
    iteration then brackets each to ``rtol`` of the parameter. ``initial``: the state to start the
    first solve from (default the flat plate).

    Raises
    ------
    ParameterError
        ``lo >= hi``, an unstable start, or a class without a sign change in ``[lo, hi]`` (the
        message gives its eigenvalues).
    """
    lo = check_real("lo", lo)
    hi = check_real("hi", hi)
    if not lo < hi:
        raise ParameterError("hi", hi, f"> lo = {lo}")
    if isinstance(stations, bool) or not isinstance(stations, int) or stations < 1:
        raise ParameterError("stations", stations, "an integer >= 1")
    if from_end not in ("lo", "hi"):
        raise ParameterError("from_end", from_end, "lo or hi")
    other_end = "hi" if from_end == "lo" else "lo"
    t0 = time.perf_counter()
    records: dict[str, list[tuple[float, float]]] = {c: [] for c in classes}

    def lowest(p: float, start: PlateState | None, which: tuple[str, ...], start_at: float | None = None):
        at = problem.with_section(section_at(p))
        state = _reach(problem, section_at, p, start, start_at, branch_class)
        stability = plate_stability(at, state, classes=which, count=2)
        for c in which:
            records[c].append((p, stability[c].lowest))
        return {c: stability[c].lowest for c in which}, state, {c: stability[c].modes[:, 0] for c in which}

    grid = np.linspace(lo, hi, stations + 1)
    if from_end == "hi":
        grid = grid[::-1]
    values, state, _ = lowest(float(grid[0]), initial, classes)
    unstable = [c for c in classes if values[c] <= 0]
    if unstable:
        raise ParameterError(from_end, float(grid[0]), f"a stable start: class {unstable[0]} has eigenvalue "
                             f"{values[unstable[0]]:.3g} there")
    brackets: dict[str, tuple] = {}
    previous = (float(grid[0]), values, state)
    for b in grid[1:]:
        pending = tuple(c for c in classes if c not in brackets)
        if not pending:
            break
        values_b, state_b, modes_b = lowest(float(b), previous[2], pending, previous[0])
        for c in pending:
            if values_b[c] <= 0:
                brackets[c] = (previous[0], previous[1][c], previous[2], float(b), values_b[c], state_b, modes_b[c])
        previous = (float(b), {**previous[1], **values_b}, state_b)
    missing = [c for c in classes if c not in brackets]
    if missing:
        history = ", ".join(f"{v:.3g}" for _, v in records[missing[0]])
        raise ParameterError(other_end, float(grid[-1]), f"beyond the critical point of class {missing[0]}: its "
                             f"lowest eigenvalue stays positive ({history})")
    out = {}
    for c in classes:
        a, fa, sa, b, fb, sb, mode = brackets[c]
        side = 0
        sc = sb
        for _ in range(MAX_SECANT_STEPS):
            x = (a * fb - b * fa) / (fb - fa)
            near_a = abs(x - a) < abs(x - b)
            vals, sc, modes = lowest(x, sa if near_a else sb, (c,), a if near_a else b)
            fc, mode = vals[c], modes[c]
            if fc > 0:
                a, fa, sa = x, fc, sc
                fb = fb / 2 if side == 1 else fb
                side = 1
            else:
                b, fb, sb = x, fc, sc
                fa = fa / 2 if side == -1 else fa
                side = -1
            if abs(b - a) <= rtol * max(abs(a), abs(b)):
                break
        else:
            raise SolverError(f"critical point of class {c} not bracketed to {rtol:g} in {MAX_SECANT_STEPS} "
                              f"secant steps (bracket [{a:.8g}, {b:.8g}])")
        out[c] = PlateCriticalPoint((a * fb - b * fa) / (fb - fa), c, sc, mode, tuple(records[c]),
                                    len(records[c]), time.perf_counter() - t0)
    return out


# substeps tried, in turn, where Newton cannot go from one station to the next in one step
_SUBSTEPS = (2, 4, 8)


def _reach(problem: PlateModel, section_at: SectionFamily, value: float, start: PlateState | None,
           start_at: float | None, branch_class: str) -> PlateState:
    """The branch's state at ``value`` from ``start`` (at ``start_at``), in substeps if Newton needs them."""
    try:
        return solve_plate(problem.with_section(section_at(value)), branch_class,
                           None if start is None else start.dofs)
    except SolverError:
        if start is None or start_at is None:
            raise
        failure = None
        for n in _SUBSTEPS:
            try:
                return follow_branch(problem, section_at, np.linspace(start_at, value, n + 1)[1:], start,
                                     branch_class)[-1]
            except SolverError as exc:
                failure = exc
        raise SolverError(f"the branch could not be followed from {start_at:.6g} to {value:.6g} even in "
                          f"{_SUBSTEPS[-1]} substeps ({failure})") from failure


def switch_branch(problem: PlateModel, state: PlateState, mode: NDArray[np.float64], amplitude: float,
                  reflection_class: str = "SS", max_iterations: int = MAX_ITERATIONS) -> PlateState:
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
    found = solve_plate(problem, reflection_class, state.dofs + amplitude / scale * mode, max_iterations)
    split = np.abs(found.centre_curvature - state.centre_curvature).max()
    if split <= 1e-6 * np.abs(state.centre_curvature).max():
        raise SolverError(f"branch switch of amplitude {amplitude:g} m fell back on the branch it left "
                          f"(centre curvatures {found.centre_curvature}); use a larger amplitude or a parameter "
                          "further past the critical point")
    return found
