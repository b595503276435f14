"""The type of a pitchfork: super- or subcritical, and the width of its hysteresis.

At the first SS crossing of a plate that ``x <-> y`` maps onto itself (a square, a disk), the
dome loses stability to a pair of rolls. :func:`classify_pitchfork` follows one roll from just past
the crossing:

- **into the unstable side** (where the dome has a negative direction), at ``steps`` stations
  ``|p - p_c| = span k / steps``: its splitting ``s = ((kappa_1 - kappa_2) / kappa_mean)^2`` and
  its energy below the dome's at the same parameter. A supercritical pitchfork has
  ``s = A |p - p_c|`` (the roll's asymmetry grows as the square root of the distance) and an
  energy difference of order ``|p - p_c|^2``; the fit of ``s`` by ``A d + B d^2`` gives ``A`` and
  how linear the splitting is (``linear_share``: the part of ``s`` at the farthest station that
  the ``A d`` term carries);
- **back into the stable side**, warm-started from the roll: a subcritical pitchfork keeps a
  stable roll there, beside the stable dome (bistability), until it folds; a supercritical one
  collapses onto the dome at once. ``hysteresis_width`` is the distance past ``p_c`` over which a
  stable, distinct roll was still found (0 when the first station past ``p_c`` collapses).

A roll counts as distinct from the dome while its asymmetry is above :data:`COLLAPSED`.
"""

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from platetheory.errors import ParameterError
from platetheory.models import Bath, LayeredPlate, check_real

from .branches import switch_branch
from .mesh import MeshOptions
from .newton import ConvergenceError
from .parameters import with_parameter
from .solve import solve_steady_state

__all__ = ["Pitchfork", "PitchforkStation", "classify_pitchfork", "COLLAPSED"]

#: Relative asymmetry ``|kappa_1 - kappa_2| / |kappa_mean|`` below which a roll has collapsed onto the dome.
COLLAPSED = 1e-3


@dataclass(frozen=True)
class PitchforkStation:
    """One solve of the roll (and of the dome beside it).

    Attributes
    ----------
    value : float
        The parameter (its SI unit).
    splitting : float
        ``((kappa_1 - kappa_2) / kappa_mean)^2`` of the roll.
    energy_difference : float or None
        Roll energy minus dome energy at ``value`` (J); None on the stable side.
    stable : bool
        The roll's stability verdict.
    kappa_1, kappa_2 : float
        The roll's principal curvatures (1/m).
    """

    value: float
    splitting: float
    energy_difference: float | None
    stable: bool
    kappa_1: float
    kappa_2: float


@dataclass
class Pitchfork:
    """Outcome of :func:`classify_pitchfork`.

    Attributes
    ----------
    kind : {"supercritical", "subcritical", "undetermined"}
    critical_value : float
        ``p_c``, the secant estimate of the SS crossing.
    hysteresis_width : float
        How far past ``p_c``, into the stable side, a stable roll distinct from the dome was found
        (0: none at the first station, ``span / steps`` from ``p_c``); a lower bound when the last
        station still had one.
    splitting_slope : float
        ``A`` of ``s = A d + B d^2`` on the unstable side (per unit of the parameter).
    linear_share : float
        ``A d / s`` at the farthest station: 1 for a purely linear splitting.
    unstable_side, stable_side : list of PitchforkStation
        The roll's stations, nearest ``p_c`` first.
    station_spacing : float
        ``span |p_c| / steps``: the resolution of ``hysteresis_width`` (a width of 0 means below it).
    solves : int
    """

    kind: str
    critical_value: float
    hysteresis_width: float
    splitting_slope: float
    linear_share: float
    unstable_side: list = field(default_factory=list)
    stable_side: list = field(default_factory=list)
    station_spacing: float = 0.0
    solves: int = 0


def _asymmetry(state):
    mean = 0.5 * (state.kappa_1 + state.kappa_2)
    return abs(state.kappa_1 - state.kappa_2) / max(abs(mean), 1e-300)


def classify_pitchfork(result: Any, plate: LayeredPlate, bath: Bath = Bath(), mesh: MeshOptions = MeshOptions(),
                       *, span: float = 0.02, steps: int = 4, amplitude: float = 0.02,
                       **solve_kwargs: Any) -> Pitchfork:
    """Super- or subcritical, and the hysteresis width, of the first SS pitchfork of ``result``.

    Parameters
    ----------
    result : fem3d.bifurcation.BifurcationResult
        From :func:`fem3d.bifurcation.locate_bifurcations` on ``plate``, ``bath``, ``mesh``; its
        first crossing from the stable end must be of class SS.
    span : float
        Relative distance ``|p - p_c| / |p_c|`` of the farthest station on each side, in (0, 0.5].
    steps : int
        Stations on each side, in [2, 20].
    amplitude : float
        Seed of the switch onto the roll (:func:`fem3d.branches.switch_branch`).
    **solve_kwargs
        Passed to :func:`fem3d.solve_steady_state`.

    Returns
    -------
    Pitchfork

    Raises
    ------
    ValueError
        No SS crossing first from the stable end (no pitchfork to classify).
    """
    span = check_real("span", span, 0.0, 0.5, lo_open=True)
    if isinstance(steps, bool) or not isinstance(steps, int) or not 2 <= steps <= 20:
        raise ParameterError("steps", steps, "an integer in [2, 20]")
    points = result.branch
    stable_end = min((points[0], points[-1]), key=lambda p: p.state.negative_directions)
    first = min(result.critical, key=lambda c: abs(c.value - stable_end.value), default=None)
    if first is None or first.mode_class != "SS":
        raise ValueError("classify_pitchfork needs a result whose first crossing from the stable end is of class SS")
    p_c = first.secant_value
    into_unstable = -1.0 if stable_end.value > p_c else 1.0
    delta = span * abs(p_c) / steps
    solves = 0

    def solve(value, start, on_mesh):
        nonlocal solves
        solves += 1
        p, b = with_parameter(plate, bath, result.parameter, value)
        return solve_steady_state(p, b, on_mesh, start=start, stability=True, **solve_kwargs)

    dome_value = p_c + into_unstable * delta
    dome = solve(dome_value, first.state.displacement_at, mesh)
    switch = switch_branch(dome, *with_parameter(plate, bath, result.parameter, dome_value), amplitude, depth=1,
                           **solve_kwargs)
    solves += len(switch.candidates)
    roll = switch.selected
    roll_mesh = roll.mesh_options
    unstable_side = [PitchforkStation(dome_value, _asymmetry(roll) ** 2, roll.energy - dome.energy, bool(roll.stable),
                                      roll.kappa_1, roll.kappa_2)]
    state, dome_state = roll, dome
    for k in range(2, steps + 1):
        value = p_c + into_unstable * k * delta
        state = solve(value, state.displacement_at, roll_mesh)
        dome_state = solve(value, dome_state.displacement_at, mesh)
        unstable_side.append(PitchforkStation(value, _asymmetry(state) ** 2, state.energy - dome_state.energy,
                                              bool(state.stable), state.kappa_1, state.kappa_2))
    stable_side, state = [], roll
    for k in range(1, steps + 1):
        value = p_c - into_unstable * k * delta
        try:
            state = solve(value, state.displacement_at, roll_mesh)
        except ConvergenceError:
            break
        stable_side.append(PitchforkStation(value, _asymmetry(state) ** 2, None, bool(state.stable), state.kappa_1,
                                            state.kappa_2))
        if _asymmetry(state) < COLLAPSED or not state.stable:
            break
    d = np.array([abs(s.value - p_c) for s in unstable_side])
    s = np.array([s.splitting for s in unstable_side])
    (slope, curve), *_ = np.linalg.lstsq(np.column_stack([d, d**2]), s, rcond=None)
    share = float(slope * d[-1] / s[-1]) if s[-1] > 0 else 0.0
    distinct = [st for st in stable_side if st.stable and np.sqrt(st.splitting) >= COLLAPSED]
    width = max((abs(st.value - p_c) for st in distinct), default=0.0)
    if width > 0:
        kind = "subcritical"
    elif slope > 0 and share > 0.8 and all(st.stable for st in unstable_side):
        kind = "supercritical"
    else:
        kind = "undetermined"
    return Pitchfork(kind, p_c, width, float(slope), share, unstable_side, stable_side, delta, solves)
