"""The reduced design: the target inverted on a reduced plate in milliseconds a try, with its threshold.

Two reduced plates, chosen by the scene:

- **isotropic layers**: the uniform-curvature (Ritz) plate of the swollen laminate. For a bilayer its
  natural curvature is the exact plate strip's (:func:`comparison.tables.ritz_state`); for any other
  number of layers the linear laminate's (:func:`platetheory.plate.gel.gel_section`), with the swollen
  thickness and the laminate's planform. The design must sit on the stable side of the Ritz pitchfork
  with a margin of :data:`REDUCED_MARGIN`: below it for a dome, above it for a roll.
- **fibres** (every reinforced layer's fibres parallel and in the plane): the directional strip. Each
  layer swells freely by its stretches along and across the fibres (2.9), the strip of the stacked layers
  bends along each of the two directions with the linear multilayer curvature
  (:func:`platetheory.curvature.strip_curvature`; drained moduli, the fibres' stiffness added along
  them), and the plate rolls along the one whose roll releases more bending energy. Fibres choose the
  roll, so there is no pitchfork to keep off.
"""

import math
import time

import numpy as np

from fem3d.parameters import axial_angle, fibre_direction_angle
from platetheory.curvature import drained_moduli, natural_curvature, strip_curvature
from platetheory.errors import NoSolutionError, ParameterError
from platetheory.ritz import pitchfork_curvature, ritz_curvatures, stretching_coefficient
from platetheory.swelling import fibre_free_swelling

from ..tables import RITZ_CURVATURE_MODEL, ritz_pitchfork, ritz_state
from .problem import CurvatureTarget, InfeasibleDesign, ReducedDesign, fibred, with_values

__all__ = ["reduced_design", "reduced_curvatures", "REDUCED_MARGIN", "FIBRE_MODEL", "RITZ_MODEL"]

REDUCED_MARGIN = 0.05
"""Relative distance of the reduced design's natural curvature from the Ritz pitchfork, on the stable side."""

RITZ_MODEL = "Ritz plate of the swollen laminate"
FIBRE_MODEL = "directional strip (fibres)"

_POISSON = 0.5


def _ritz(scene) -> tuple[float, float, float, float, str]:
    """Signed ``(kappa_along, kappa_across)`` of the Ritz plate, ``|kappa_o|``, the pitchfork, the branch.

    The 3D model curves opposite to the natural curvature's sign (the appendix-B dome: kappa_o
    +69.6, 3D -38.2 1/m); the Ritz model cannot tell the roll's axis, so its larger curvature is
    put along the target's direction.
    """
    plate, bath = scene.plate, scene.bath
    if len(plate.layers) == 2:
        kappa_o = natural_curvature(plate, bath, RITZ_CURVATURE_MODEL)
        state, pitchfork = ritz_state(plate, bath, kappa_o), ritz_pitchfork(plate, bath)
    else:
        from platetheory.plate.gel import LAMINATE, gel_section

        section = gel_section(plate, bath, LAMINATE)
        kappa_o = section.natural_curvature
        h = plate.thickness * sum(m.stretch * x.thickness_fraction for m, x in zip(section.moduli, plate.layers))
        q = float(stretching_coefficient(plate.planform, section.length, section.width))
        state, pitchfork = ritz_curvatures(abs(kappa_o), h, q, _POISSON), pitchfork_curvature(h, q, _POISSON)
    sign = -math.copysign(1.0, kappa_o)
    return (sign * float(state.kappa_1), sign * float(state.kappa_2), abs(kappa_o), float(pitchfork),
            str(state.branch))


def fibre_angle(plate) -> float:
    """The angle (degrees from x, in (-90, 90]) of the fibres of every reinforced layer.

    Raises
    ------
    ParameterError
        Named ``fibre_direction``: fibres out of the plane, or not parallel in every layer.
    """
    angles = {round(fibre_direction_angle(x.fibre_direction), 9) for x in plate.layers if x.has_fibres}
    if len(angles) != 1 or any(x.fibre_direction[2] != 0 for x in plate.layers if x.has_fibres):
        raise ParameterError("fibre_direction", [x.fibre_direction for x in plate.layers if x.has_fibres],
                             "in-plane fibres parallel in every reinforced layer (the reduced model of fibres "
                             "is a strip along and across them)")
    return float(angles.pop())


def _fibre_strip(scene) -> tuple[float, float, float, bool]:
    """Signed curvatures (1/m, the 3D sign) of the directional strip along and across the fibres, the fibres'
    angle, and whether the roll is along them: the direction whose roll releases more bending energy
    (measured in 3D on a soft square with top fibres: along them for gamma 1 to 10, where the strip across
    is the larger curvature from gamma 10 on, against a top stiffened along the fibres).

    A reinforced layer swells by ``l_par`` along its fibres and ``l_perp`` across them and through its
    thickness (2.9); along the fibres its drained modulus gains the fibres' own incremental stiffness per
    swollen volume, ``l_par^2 W_f'' / J = G gamma (6 l_par^2 - 2) l_par^2 / J`` (``W_f = G gamma/2
    (l^2 - 1)^2``, ``J = l_par l_perp^2``).
    """
    plate, bath = scene.plate, scene.bath
    angle = fibre_angle(plate)
    stretch, moduli, thickness = [], [], []
    for layer in plate.layers:
        m = drained_moduli(layer.shear_modulus, layer.chi, bath)
        if layer.has_fibres:
            along, across = (float(v) for v in fibre_free_swelling(layer.shear_modulus, layer.fibre_stiffness,
                                                                   layer.chi, bath))
            fibres = layer.shear_modulus * layer.fibre_stiffness * (6 * along ** 2 - 2) * along / across ** 2
        else:
            along = across = m.stretch
            fibres = 0.0
        stretch.append((along, across))
        moduli.append((m.young_modulus + fibres, m.young_modulus))
        thickness.append(across * layer.thickness_fraction * plate.thickness)
    strip = [strip_curvature([s[d] / stretch[0][d] - 1 for s in stretch], thickness, [e[d] for e in moduli])
             for d in (0, 1)]
    energy = [_strip_bending_stiffness(thickness, [e[d] for e in moduli]) * strip[d] ** 2 for d in (0, 1)]
    return -float(strip[0]), -float(strip[1]), angle, bool(energy[0] >= energy[1])


def _strip_bending_stiffness(thickness, moduli) -> float:
    """``D - B^2 / A`` of a multilayer strip (per unit width and per unit of the moduli): what a roll at the
    strip's natural curvature releases is ``D k^2 / 2`` per unit area."""
    z1 = np.cumsum(thickness)
    z0 = z1 - np.asarray(thickness)
    e = np.asarray(moduli)
    a, b, d = (float(np.sum(e * (z1 ** k - z0 ** k) / k)) for k in (1, 2, 3))
    return d - b * b / a


def reduced_curvatures(scene, angle: float) -> tuple[float, float, float, float | None, str, str]:
    """The reduced plate's curvatures along and across ``angle`` (degrees; 1/m, the 3D sign), ``|kappa_o|``,
    the pitchfork (None for fibres), the branch and the model.

    Fibres roll the plate along one of their two directions (:func:`_fibre_strip`); the curvature
    along a direction between those two is left to the 3D model (this returns the roll's curvature when
    ``angle`` is the roll's direction, and raises otherwise).
    """
    if not fibred(scene.plate):
        along, across, kappa_o, pitchfork, branch = _ritz(scene)
        return along, across, kappa_o, pitchfork, branch, RITZ_MODEL
    par, perp, fibres, along = _fibre_strip(scene)
    roll, big = (fibres, par) if along else (axial_angle(fibres + 90.0), perp)
    if abs(axial_angle(roll - angle)) > 1e-6:
        raise InfeasibleDesign(f"the fibres at {fibres:g} degrees roll the plate along {roll:g} degrees (the "
                               f"directional strip: {par:.4g} 1/m along them, {perp:.4g} across), not along "
                               f"{angle:g}: free fibre_angle, or ask for {roll:g} degrees")
    return big, 0.0, abs(big), None, "roll", FIBRE_MODEL


def _fibre_direction(scene, target: CurvatureTarget, free: tuple) -> dict:
    """The fibre angle that puts the reduced roll along the target (with ``fibre_angle`` free), else ``{}``."""
    if not (fibred(scene.plate) and "fibre_angle" in [f.name for f in free]):
        return {}
    *_, along = _fibre_strip(scene)
    wanted = target.angle if along else axial_angle(target.angle + 90.0)
    bounds = next(f for f in free if f.name == "fibre_angle")
    for candidate in (wanted, wanted - 180.0, wanted + 180.0):
        if bounds.lo <= candidate <= bounds.hi:
            return {"fibre_angle": candidate}
    raise InfeasibleDesign(f"the roll follows the fibres {'along' if along else 'across'} them: "
                           f"a roll along {target.angle:g} degrees needs fibre_angle {wanted:g} (or +-180), outside "
                           f"its bounds {bounds.lo:g}:{bounds.hi:g}")


def reduced_design(scene, target: CurvatureTarget, free: tuple) -> ReducedDesign:
    """The free variables that make the reduced plate take ``target``, on the stable side of its threshold.

    Raises
    ------
    InfeasibleDesign
        Out of reach within the bounds (naming the bounds that bind), past the reduced threshold, or a
        direction the fibres cannot give.
    """
    from scipy.optimize import least_squares

    t0 = time.perf_counter()
    fixed = _fibre_direction(scene, target, free)
    fitted = tuple(f for f in free if f.name not in fixed)
    lo, hi = np.array([f.lo for f in fitted]), np.array([f.hi for f in fitted])
    wanted = np.array(target.values())
    if fibred(scene.plate) and target.kappa_2 is not None and abs(target.kappa_2) > target.tolerance * abs(
            target.kappa_1):
        raise ParameterError("kappa_2", target.kappa_2, "0 or none for a plate with fibres (its reduced model is "
                                                        "the roll they choose)")

    def values_at(z):
        return {**fixed, **dict(zip((f.name for f in fitted), lo + z * (hi - lo)))}

    def predicted(z):
        along, across, *_ = reduced_curvatures(with_values(scene, values_at(z)), target.angle)
        return np.array([along, across][:len(wanted)])

    def residual(z):
        try:
            return (predicted(z) - wanted) / abs(target.kappa_1)
        except (ParameterError, NoSolutionError):
            # a trial point the reduced model has no state for (the strip balance without a root):
            # a residual far above any reachable one steers the fit back; the design itself is checked below
            return np.full(len(wanted), 1e3)

    best = None
    if fitted:
        fits = []
        for start in (0.5, 0.25, 0.75):                                # further starts only if the first misses
            fits.append(least_squares(residual, np.full(len(fitted), start), bounds=(0.0, 1.0), xtol=1e-10,
                                      ftol=1e-12))
            if np.sqrt(2 * fits[-1].cost) <= 0.1 * target.tolerance:
                break
        best = min(fits, key=lambda fit: fit.cost).x
    values = values_at(best if best is not None else np.zeros(0))
    values = {f.name: float(values[f.name]) for f in free}
    along, across, kappa_o, pitchfork, branch, model = reduced_curvatures(with_values(scene, values), target.angle)
    reached = np.array([along, across][:len(wanted)])
    miss = np.abs(reached - wanted).max() / abs(target.kappa_1)
    near_pitchfork = pitchfork is not None and (branch != "sphere" or 1 - kappa_o / pitchfork < REDUCED_MARGIN)
    if miss > target.tolerance and target.dome and near_pitchfork:
        closest = ", ".join(f"{k} {v:.4g}" for k, v in values.items())
        raise InfeasibleDesign(f"a dome of {target.kappa_1:g} 1/m is beyond what the plate holds before it rolls: "
                               f"the closest Ritz plate within the bounds ({closest}) "
                               f"has its natural curvature {kappa_o:.4g} 1/m at or past the pitchfork {pitchfork:.4g} "
                               f"1/m and takes {reached[0]:.4g} / {reached[-1]:.4g} 1/m ({branch} branch); ask for a "
                               "shallower dome, or free the thickness")
    if miss > target.tolerance:
        at_bound = [f"{f.name} at its {'lower' if z < 0.5 else 'upper'} bound {f.lo if z < 0.5 else f.hi:g}"
                    for f, z in zip(fitted, best if best is not None else ()) if min(z, 1 - z) < 1e-6]
        raise InfeasibleDesign(f"the reduced model ({model}) reaches at most {reached[0]:.4g} 1/m against the "
                               f"target {target.kappa_1:g} within the bounds"
                               + (f" ({', '.join(at_bound)})" if at_bound else "")
                               + ": widen the bounds or free another variable")
    margin = None if pitchfork is None else 1 - kappa_o / pitchfork
    sphere = target.dome or (target.kappa_2 is None and branch == "sphere")
    if margin is not None and sphere and margin < REDUCED_MARGIN:
        raise InfeasibleDesign(f"a dome of {target.kappa_1:g} 1/m needs a natural curvature of {kappa_o:.4g} 1/m, "
                               f"past or within {REDUCED_MARGIN:.0%} of the Ritz pitchfork {pitchfork:.4g} 1/m: the "
                               "plate would roll, or sit at the threshold; ask for less, or free the thickness")
    if margin is not None and not sphere and -margin < REDUCED_MARGIN:
        raise InfeasibleDesign(f"a roll of {target.kappa_1:g} 1/m needs a natural curvature of {kappa_o:.4g} 1/m, "
                               f"not {REDUCED_MARGIN:.0%} past the Ritz pitchfork {pitchfork:.4g} 1/m: at the "
                               "threshold the plate may stay a dome; ask for a tighter roll")
    return ReducedDesign(values, float(along), float(across), float(kappa_o), pitchfork, margin, branch, model,
                         time.perf_counter() - t0)
