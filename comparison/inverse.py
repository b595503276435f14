"""Inverse design: from a target curvature to a plate that takes it, verified in 3D.

:func:`design` takes a base scene, a :class:`CurvatureTarget` (the larger principal curvature
``kappa_1`` along ``x`` or ``y``, optionally the smaller one) and the free variables with their
bounds (:class:`FreeVariable`, any of :data:`DESIGN_PARAMETERS`), and returns a :class:`Design`:

1. **Reduced first.** The uniform-curvature (Ritz) plate of the swollen bilayer, with the natural
   curvature of the exact plate strip (:func:`comparison.tables.ritz_state`), is inverted by bounded
   least squares over the free variables: milliseconds a try. The design must sit on the stable side
   of the Ritz pitchfork with a margin of :data:`REDUCED_MARGIN`: below it for a dome, above it for a
   roll (where the dome the plate starts from has lost stability). A target the reduced model can
   reach only on the other side, or not within the bounds, is refused (:class:`InfeasibleDesign`,
   naming the bound or the limit), as is a saddle of a plate without fibres.
2. **Then 3D.** The design is solved in 3D (:func:`comparison.solve.solve_scene`, with error bars)
   and corrected by Gauss-Newton steps on the free variables, the Jacobian of the curvature tensor
   from the adjoint of the equilibrium (:func:`fem3d.sensitivity.curvature_sensitivities`: one solve
   with the factorised tangent per component of the tensor, whatever the number of variables), each
   step held inside the bounds and to :data:`MAX_RELATIVE_STEP` of each variable's range. It stops
   when the 3D curvature meets the target within the tolerance with its error bar included.
3. **Verified and judged.** The final state's stability in all four reflection classes and its
   self-contact; the change of ``kappa_1`` for +-5 % in each modulus and for a change of the bath's
   chemical potential, from the same adjoint derivatives (:class:`RobustnessRow`); the margin from
   the 3D threshold along the free variable that moves ``kappa_1`` most, the critical point of the
   symmetric branch located by :func:`comparison.bifurcation.scene_bifurcations` between the design
   and that variable's bound (:class:`ThresholdMargin`).

Not yet here: free variables ``chi`` and ``fibre_angle``, targets at an angle to the axes, bases of
more than two layers.
"""

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from fem3d.parameters import PARAMETERS, check_parameter, with_parameter
from platetheory.curvature import natural_curvature
from platetheory.errors import NoSolutionError, ParameterError, SolverError

from .scene import Scene
from .solve import SceneSolution
from .tables import RITZ_CURVATURE_MODEL, ritz_pitchfork, ritz_state

__all__ = ["CurvatureTarget", "FreeVariable", "ReducedDesign", "DesignStep", "RobustnessRow", "Design",
           "InfeasibleDesign", "design", "DESIGN_PARAMETERS", "REDUCED_MARGIN", "MAX_ITERATIONS",
           "MAX_RELATIVE_STEP", "ROBUSTNESS_CHANGE", "POTENTIAL_CHANGE", "IMPERFECTION", "ThresholdMargin",
           "MARGIN_ELEMENTS_PER_SIDE"]

DESIGN_PARAMETERS = tuple(PARAMETERS)
"""Scene parameters a design may free (:data:`fem3d.parameters.PARAMETERS`, SI)."""

REDUCED_MARGIN = 0.05
"""Relative distance of the reduced design's natural curvature from the Ritz pitchfork, on the stable side."""

MAX_ITERATIONS = 8
"""Gauss-Newton steps in 3D before the design is given up (with the history)."""

MAX_RELATIVE_STEP = 0.3
"""Largest Gauss-Newton step of a variable, as a fraction of its range (a trust region)."""

ROBUSTNESS_CHANGE = 0.05
"""The relative change of each modulus the robustness rows report."""

MARGIN_ELEMENTS_PER_SIDE = 8
"""In-plane elements of the margin's bifurcation search (its mesh check adds the discretisation bound)."""

IMPERFECTION = 0.02
"""Seed of the 3D solves of a target that is not a dome (:func:`comparison.solve.solve_scene`): the dome the
plate reaches first is unstable past the threshold, and the seed leaves it along its lowest mode."""

POTENTIAL_CHANGE = 0.01
"""The fall of the bath's chemical potential the robustness rows report, as a fraction of ``R T`` (a poorer
solvent; above ``mu_e = 0`` the swollen state is not unique)."""

DIRECTIONS = ("x", "y")


class InfeasibleDesign(NoSolutionError):
    """A target no design within the bounds can take: the message names the bound or the limit (exit code 2)."""

    def __init__(self, reason: str):
        super().__init__(f"infeasible target: {reason}")
        self.reason = reason


@dataclass(frozen=True)
class CurvatureTarget:
    """What the plate is to take (SI).

    Attributes
    ----------
    kappa_1 : float
        The principal curvature of larger magnitude (1/m), in the project's sign convention (the
        appendix-B dome has about -38 1/m).
    kappa_2 : float or None
        The smaller one (1/m); None: whatever the design gives. A dome is ``kappa_2 = kappa_1``, a
        roll ``kappa_2 = 0``.
    direction : {"x", "y"}
        The plate axis along which ``kappa_1`` lies (a roll along x curls about y). A square or a disk of
        isotropic layers has no preferred axis: it rolls about either, and the direction is not asked of it.
    tolerance : float
        Relative tolerance on the curvatures, error bar included, in [1e-3, 0.5].
    """

    kappa_1: float
    kappa_2: float | None = None
    direction: str = "x"
    tolerance: float = 0.02

    def __post_init__(self):
        if not (math.isfinite(self.kappa_1) and self.kappa_1 != 0):
            raise ParameterError("kappa_1", self.kappa_1, "a finite non-zero curvature (1/m)")
        if self.kappa_2 is not None and not (math.isfinite(self.kappa_2) and abs(self.kappa_2) <= abs(self.kappa_1)):
            raise ParameterError("kappa_2", self.kappa_2, f"a finite curvature of magnitude at most |kappa_1| = "
                                                          f"{abs(self.kappa_1):g} 1/m")
        if self.direction not in DIRECTIONS:
            raise ParameterError("direction", self.direction, " or ".join(DIRECTIONS))
        if not 1e-3 <= self.tolerance <= 0.5:
            raise ParameterError("tolerance", self.tolerance, "a relative tolerance in [1e-3, 0.5]")

    @property
    def dome(self) -> bool:
        """A target of two equal curvatures (within the tolerance): a dome, below the pitchfork."""
        return self.kappa_2 is not None and abs(self.kappa_2 - self.kappa_1) <= self.tolerance * abs(self.kappa_1)

    def values(self) -> tuple[float, ...]:
        return (self.kappa_1,) if self.kappa_2 is None else (self.kappa_1, self.kappa_2)


@dataclass(frozen=True)
class FreeVariable:
    """A scene parameter the design may change, with its bounds (SI, ``lo < hi``)."""

    name: str
    lo: float
    hi: float

    def __post_init__(self):
        if self.name not in DESIGN_PARAMETERS:
            raise ParameterError("free", self.name, f"one of {', '.join(DESIGN_PARAMETERS)}")
        if not (math.isfinite(self.lo) and math.isfinite(self.hi) and self.lo < self.hi):
            raise ParameterError(f"free.{self.name}", f"{self.lo}:{self.hi}", "finite bounds LO < HI")

    def clip(self, value: float) -> float:
        return min(max(value, self.lo), self.hi)


@dataclass(frozen=True)
class ReducedDesign:
    """The reduced model's design: values of the free variables and what the Ritz plate predicts there.

    ``natural_curvature`` and ``pitchfork`` (1/m, magnitudes) place it against the Ritz threshold;
    ``margin`` is ``1 - |kappa_o| / pitchfork`` (positive: the sphere side), ``branch`` the Ritz branch.
    """

    values: dict
    kappa_1: float
    kappa_2: float
    natural_curvature: float
    pitchfork: float
    margin: float
    branch: str
    wall_time_s: float


@dataclass(frozen=True)
class DesignStep:
    """One 3D solve of the correction: the variables, the principal curvatures (larger magnitude first) with
    their bars, whether they meet the target, the axis (``"x"``/``"y"``) of the larger one, the DOFs."""

    values: dict
    kappa: tuple[float, ...]
    errors: tuple[float, ...]
    met: bool
    axis: str
    dofs: int
    wall_time_s: float


@dataclass(frozen=True)
class RobustnessRow:
    """The change of the design's ``kappa_1`` (1/m) for a change of one input, from the adjoint derivatives."""

    change: str
    delta_kappa_1: float


@dataclass(frozen=True)
class ThresholdMargin:
    """How far the design is from the 3D threshold along its most sensitive free variable.

    Attributes
    ----------
    parameter : str
    value : float
        The design's value (SI).
    searched : (float, float)
        The range searched: from the design towards the threshold, to the variable's bound.
    critical : float or None
        Where the symmetric branch (the dome) changes stability in 3D (SI), with ``error`` its bar
        (bracket and mesh); None: no crossing in ``searched``, the design is farther than its bound.
    margin : float
        ``|critical - value| / |value|`` (or the distance to the bound, at least, when None).
    message : str
    wall_time_s : float
    """

    parameter: str
    value: float
    searched: tuple
    critical: float | None
    error: float | None
    margin: float
    message: str
    wall_time_s: float


@dataclass(frozen=True)
class Design:
    """A designed scene and the evidence that it takes the target.

    Attributes
    ----------
    scene : comparison.scene.Scene
        The base scene with the design's values (what ``--out`` writes).
    target : CurvatureTarget
    free : tuple of FreeVariable
    reduced : ReducedDesign
    steps : tuple of DesignStep
        Every 3D solve, the last the reported one.
    solution : comparison.solve.SceneSolution
        The last 3D solve.
    met : bool
        The target is met within the tolerance, error bar included.
    stable : bool
        No unstable direction in any reflection class.
    self_contact : bool
    robustness : tuple of RobustnessRow
    margin : ThresholdMargin or None
        None where not asked (``margin=False``).
    jacobian : ndarray, shape (targets, free)
        ``d kappa_i / d variable`` of the principal curvatures matched, at the reported state (1/m per SI unit).
    wall_time_s : float
    """

    scene: Scene
    target: CurvatureTarget
    free: tuple
    reduced: ReducedDesign
    steps: tuple
    solution: "SceneSolution"
    met: bool
    stable: bool
    self_contact: bool
    robustness: tuple
    margin: ThresholdMargin | None
    jacobian: np.ndarray
    wall_time_s: float

    @property
    def values(self) -> dict:
        return dict(self.steps[-1].values)


def _with_values(scene: Scene, values: dict) -> Scene:
    plate, bath = scene.plate, scene.bath
    for name, value in values.items():
        plate, bath = with_parameter(plate, bath, name, value)
    return replace(scene, plate=plate, bath=bath)


def _ritz(scene: Scene) -> tuple[float, float, float, float, str]:
    """The Ritz plate's signed ``(kappa_along, kappa_across)``, ``|kappa_o|``, pitchfork, branch.

    The 3D model curves opposite to the natural curvature's sign (the appendix-B dome: kappa_o
    +69.6, 3D -38.2 1/m); the Ritz model cannot tell the roll's axis, so its larger curvature is
    put along the target's direction.
    """
    kappa_o = natural_curvature(scene.plate, scene.bath, RITZ_CURVATURE_MODEL)
    state = ritz_state(scene.plate, scene.bath, kappa_o)
    sign = -math.copysign(1.0, kappa_o)
    return (sign * float(state.kappa_1), sign * float(state.kappa_2), abs(kappa_o),
            ritz_pitchfork(scene.plate, scene.bath), str(state.branch))


def _reduced(scene: Scene, target: CurvatureTarget, free: tuple) -> ReducedDesign:
    from scipy.optimize import least_squares

    t0 = time.perf_counter()
    lo, hi = np.array([f.lo for f in free]), np.array([f.hi for f in free])
    wanted = np.array(target.values())

    def predicted(z):
        values = dict(zip((f.name for f in free), lo + z * (hi - lo)))
        along, across, _, _, _ = _ritz(_with_values(scene, values))
        return np.array([along, across][:len(wanted)])

    def residual(z):
        try:
            return (predicted(z) - wanted) / abs(target.kappa_1)
        except (ParameterError, NoSolutionError):
            # a trial point the reduced model has no state for (the strip balance without a root):
            # a residual far above any reachable one steers the fit back; the design itself is checked below
            return np.full(len(wanted), 1e3)

    fits = []
    for start in (0.5, 0.25, 0.75):                                    # further starts only if the first misses
        fits.append(least_squares(residual, np.full(len(free), start), bounds=(0.0, 1.0), xtol=1e-10, ftol=1e-12))
        if np.sqrt(2 * fits[-1].cost) <= 0.1 * target.tolerance:
            break
    best = min(fits, key=lambda fit: fit.cost)
    values = {f.name: float(v) for f, v in zip(free, lo + best.x * (hi - lo))}
    along, across, kappa_o, pitchfork, branch = _ritz(_with_values(scene, values))
    reached = np.array([along, across][:len(wanted)])
    miss = np.abs(reached - wanted).max() / abs(target.kappa_1)
    if miss > target.tolerance and target.dome and (branch != "sphere" or 1 - kappa_o / pitchfork < REDUCED_MARGIN):
        raise InfeasibleDesign(f"a dome of {target.kappa_1:g} 1/m is beyond what the plate holds before it rolls: "
                               f"the deepest Ritz dome within the bounds is {reached[0]:.4g} 1/m, where its natural "
                               f"curvature meets the pitchfork ({pitchfork:.4g} 1/m) and past which the plate rolls; "
                               "ask for a shallower dome, or free the thickness")
    if miss > target.tolerance:
        at_bound = [f"{f.name} at its {'lower' if z < 0.5 else 'upper'} bound {f.lo if z < 0.5 else f.hi:g}"
                    for f, z in zip(free, best.x) if min(z, 1 - z) < 1e-6]
        raise InfeasibleDesign(f"the reduced (Ritz) model reaches at most {reached[0]:.4g} 1/m against the "
                               f"target {target.kappa_1:g} within the bounds"
                               + (f" ({', '.join(at_bound)})" if at_bound else "")
                               + ": widen the bounds or free another variable")
    margin = 1 - kappa_o / pitchfork
    sphere = target.dome or (target.kappa_2 is None and branch == "sphere")
    if sphere and margin < REDUCED_MARGIN:
        raise InfeasibleDesign(f"a dome of {target.kappa_1:g} 1/m needs a natural curvature of {kappa_o:.4g} 1/m, "
                               f"past or within {REDUCED_MARGIN:.0%} of the Ritz pitchfork {pitchfork:.4g} 1/m: the "
                               "plate would roll, or sit at the threshold; ask for less, or free the thickness")
    if not sphere and -margin < REDUCED_MARGIN:
        raise InfeasibleDesign(f"a roll of {target.kappa_1:g} 1/m needs a natural curvature of {kappa_o:.4g} 1/m, "
                               f"not {REDUCED_MARGIN:.0%} past the Ritz pitchfork {pitchfork:.4g} 1/m: at the "
                               "threshold the plate may stay a dome; ask for a tighter roll")
    return ReducedDesign(values, float(along), float(across), float(kappa_o), float(pitchfork), float(margin), branch,
                         time.perf_counter() - t0)


def _check(scene: Scene, target: CurvatureTarget, free) -> tuple:
    free = tuple(free)
    if not free:
        raise ParameterError("free", "none", "at least one free variable NAME=LO:HI")
    names = [f.name for f in free]
    if len(set(names)) != len(names):
        raise ParameterError("free", ", ".join(names), "each variable once")
    for f in free:
        check_parameter(scene.plate, f.name)
        for bound in (f.lo, f.hi):
            with_parameter(scene.plate, scene.bath, f.name, bound)   # a bound the scene cannot take fails here
    fibres = any(layer.fibre_direction is not None for layer in scene.plate.layers)
    if target.kappa_2 is not None and target.kappa_2 * target.kappa_1 < 0 and not fibres:
        raise InfeasibleDesign("a saddle (kappa_1 kappa_2 < 0) from a bilayer without fibres: its swelling "
                               "misfit is the same in every direction, so its shapes are domes and rolls; add "
                               "fibres to a layer")
    return free


def _preferred_axis(plate) -> bool:
    """Whether the plate tells x from y: a planform longer along one axis, or fibres. A square or a disk
    of isotropic layers rolls about either axis alike (the seed picks one), so a direction cannot be asked of it."""
    fibres = any(layer.fibre_direction is not None for layer in plate.layers)
    return fibres or not math.isclose(plate.length, plate.width, rel_tol=1e-9)


def _measured(solution, target: CurvatureTarget) -> tuple[np.ndarray, np.ndarray, str]:
    """The state's principal curvatures (larger magnitude first, as many as the target has), their bars,
    and the axis of the larger one (``"x"`` where the principal direction is within 45 degrees of x)."""
    state, errors = solution.state.state, solution.state.estimate.errors
    major, minor = sorted(("kappa_1", "kappa_2"), key=lambda q: abs(getattr(state, q)), reverse=True)
    values = np.array([getattr(state, major), getattr(state, minor)][:len(target.values())])
    bars = np.array([errors[major], errors[minor]][:len(values)])
    return values, bars, "x" if major == "kappa_1" else "y"


def _robustness(sensitivity, scene: Scene) -> tuple:
    plate, bath = scene.plate, scene.bath
    d = {name: sensitivity.principal(name)[0] for name in sensitivity.parameters}
    rows = []
    if "alpha" in d and "bottom_modulus" in d:
        g_b, alpha = plate.layers[0].shear_modulus, plate.alpha
        top = d["alpha"] / g_b                                            # d kappa / d G_t at fixed G_b
        bottom = d["bottom_modulus"] - alpha / g_b * d["alpha"]            # d kappa / d G_b at fixed G_t
        rows += [RobustnessRow(f"G_b {s:+.0%}", s * g_b * bottom) for s in (ROBUSTNESS_CHANGE, -ROBUSTNESS_CHANGE)]
        rows += [RobustnessRow(f"G_t {s:+.0%}", s * alpha * g_b * top) for s in (ROBUSTNESS_CHANGE, -ROBUSTNESS_CHANGE)]
    if "chemical_potential" in d and bath.chemical_potential - POTENTIAL_CHANGE * bath.molar_thermal_energy < 0:
        # downwards only: a bath above mu_e = 0 (pure solvent) has no unique swollen state
        change = -POTENTIAL_CHANGE * bath.molar_thermal_energy
        rows.append(RobustnessRow(f"mu_e {change:+.3g} J/mol ({-POTENTIAL_CHANGE:+.2g} R T)",
                                  change * d["chemical_potential"]))
    return tuple(rows)


def _threshold_margin(scene: Scene, dome: bool, free: tuple, values: dict, jacobian: np.ndarray,
                      kappa_1: float) -> ThresholdMargin:
    """The 3D critical point along the free variable that moves ``kappa_1`` most over its range, searched
    from the design (a ``dome``, or a roll) towards the threshold: where ``|kappa_1|`` grows for a dome,
    falls for a roll."""
    from fem3d.options import MeshOptions

    from .bifurcation import scene_bifurcations

    t0 = time.perf_counter()
    j = int(np.argmax([abs(jacobian[0, i]) * (f.hi - f.lo) for i, f in enumerate(free)]))
    variable, value = free[j], float(values[free[j].name])
    deepens = math.copysign(1.0, kappa_1) * jacobian[0, j] > 0             # |kappa_1| grows with the variable
    upwards = deepens if dome else not deepens
    searched = (value, variable.hi) if upwards else (variable.lo, value)
    coarse = replace(scene, mesh=MeshOptions(elements_per_side=MARGIN_ELEMENTS_PER_SIDE, elements_per_layer=1,
                                             element=scene.mesh.element, symmetry=scene.mesh.symmetry),
                     explicit_mesh=True)
    bound = variable.hi if upwards else variable.lo
    try:
        result = scene_bifurcations(coarse, variable.name, searched, tolerance=1e-3, intervals=2)
    except (ParameterError, SolverError) as exc:
        return ThresholdMargin(variable.name, value, searched, None, None, abs(bound - value) / abs(value),
                               f"no 3D crossing between the design and the bound ({exc})", time.perf_counter() - t0)
    if not result.critical:
        return ThresholdMargin(variable.name, value, searched, None, None, abs(bound - value) / abs(value),
                               "no 3D crossing between the design and the bound", time.perf_counter() - t0)
    # the dome's first loss of stability from the end where it is stable: the design's end for a dome,
    # the bound for a roll (past that crossing, towards the design, the dome is what the plate leaves)
    stable_end = value if dome else bound
    nearest = min(result.critical, key=lambda c: abs(c.value - stable_end))
    return ThresholdMargin(variable.name, value, searched, float(nearest.value), float(nearest.error),
                           abs(nearest.value - value) / abs(value),
                           f"the symmetric branch changes stability at {variable.name} {nearest.value:.6g} +- "
                           f"{nearest.error:.2g} (class {nearest.mode_class}, {MARGIN_ELEMENTS_PER_SIDE} per side "
                           "with its mesh check)", time.perf_counter() - t0)


def design(base_scene: Scene, target: CurvatureTarget, free, progress=None, margin: bool = True) -> Design:
    """A plate that takes ``target``: the base scene with the free variables set, verified in 3D.

    Parameters
    ----------
    base_scene : comparison.scene.Scene
        Everything not freed is this scene's; a bilayer (the reduced stage is the Ritz bilayer).
    target : CurvatureTarget
    free : sequence of FreeVariable
        The variables and their bounds.
    progress : callable, optional
        Called with each :class:`DesignStep` as the 3D correction goes on.
    margin : bool
        Locate the 3D threshold along the most sensitive variable (:class:`ThresholdMargin`; a
        bifurcation search, tens of seconds).

    Returns
    -------
    Design

    Raises
    ------
    InfeasibleDesign
        No design within the bounds (the reason names the bound or the physical limit).
    platetheory.errors.ParameterError
        Bad input (a variable that does not apply to the scene, a bound the scene cannot take).
    platetheory.errors.SolverError
        The 3D correction did not meet the target in :data:`MAX_ITERATIONS` steps (the history).
    """
    from fem3d.sensitivity import curvature_sensitivities

    from .solve import solve_scene

    t0 = time.perf_counter()
    if not isinstance(target, CurvatureTarget):
        raise ParameterError("target", target, "a CurvatureTarget")
    free = _check(base_scene, target, free)
    if len(base_scene.plate.layers) != 2:
        raise ParameterError("base_scene", f"a scene of {len(base_scene.plate.layers)} layers",
                             "a bilayer (the reduced design is the Ritz bilayer)")
    reduced = _reduced(base_scene, target, free)
    wanted = np.array(target.values())
    tolerance = target.tolerance / 2                                     # the bar leaves room for the error
    values, steps = dict(reduced.values), []
    robust_names = tuple(dict.fromkeys([f.name for f in free] + ["alpha", "bottom_modulus", "chemical_potential"]))
    axis_matters = _preferred_axis(base_scene.plate)
    for _ in range(MAX_ITERATIONS):
        t_step = time.perf_counter()
        scene = _with_values(base_scene, values)
        solution = solve_scene(replace(scene, explicit_mesh=False), tolerance=tolerance,
                               imperfection=0.0 if target.dome else IMPERFECTION)
        measured, bars, axis = _measured(solution, target)
        met = bool(np.all(np.abs(measured - wanted) + bars <= target.tolerance * abs(target.kappa_1))) and (
            target.dome or not axis_matters or axis == target.direction)
        state = solution.state.state
        if axis_matters and not target.dome and axis != target.direction and \
                np.all(np.abs(measured - wanted) + bars <= target.tolerance * abs(target.kappa_1)):
            raise InfeasibleDesign(f"the plate takes {measured[0]:.5g} 1/m, but along {axis}, not {target.direction} "
                                   f"(with {', '.join(f'{k} {v:.6g}' for k, v in values.items())}): a rectangle rolls "
                                   "along its long side; ask for that direction, or free "
                                   "aspect_ratio")
        steps.append(DesignStep(dict(values), tuple(float(v) for v in measured), tuple(float(v) for v in bars), met,
                                axis, state.dofs, time.perf_counter() - t_step))
        if progress is not None:
            progress(steps[-1])
        sensitivity = curvature_sensitivities(state, scene.plate, scene.bath, state.mesh_options,
                                              robust_names if met else tuple(f.name for f in free))
        jacobian = np.array([[sensitivity.principal(f.name)[i] for f in free] for i in range(len(wanted))])
        if met:
            dome = target.dome or (target.kappa_2 is None and reduced.branch == "sphere")
            found = _threshold_margin(scene, dome, free, values, jacobian, target.kappa_1) if margin else None
            return Design(scene, target, free, reduced, tuple(steps), solution, True, bool(state.stable),
                          bool(state.self_contact), _robustness(sensitivity, scene), found, jacobian,
                          time.perf_counter() - t0)
        step = np.linalg.lstsq(jacobian, wanted - measured, rcond=None)[0]
        span = np.array([f.hi - f.lo for f in free])
        step *= min(1.0, MAX_RELATIVE_STEP / max(np.max(np.abs(step) / span), 1e-300))
        new = {f.name: f.clip(float(values[f.name] + s)) for f, s in zip(free, step)}
        if all(new[f.name] == values[f.name] for f in free):
            raise InfeasibleDesign(f"the 3D curvature {measured[0]:.4g} 1/m needs "
                                   + ", ".join(f"{f.name} past its bound" for f in free)
                                   + f" to reach {target.kappa_1:g} 1/m: widen the bounds")
        values = new
    history = "; ".join(f"{s.values} -> {s.kappa}" for s in steps)
    raise SolverError(f"design: the 3D curvature did not meet the target {target.values()} within "
                      f"{target.tolerance:g} in {MAX_ITERATIONS} Gauss-Newton steps ({history}); widen the "
                      "tolerance or free another variable")
