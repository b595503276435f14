"""The 3D correction of a reduced design and its verification: Gauss-Newton on adjoint derivatives, the
robustness rows, the margin from the 3D threshold."""

import math
import time
from dataclasses import replace

import numpy as np

from fem3d.parameters import axial_angle
from platetheory.errors import ParameterError, SolverError

from .problem import (CurvatureTarget, Design, DesignStep, InfeasibleDesign, RobustnessRow, ThresholdMargin,
                      check_design, fibred, oriented, with_values)
from .reduced import reduced_design

__all__ = ["design", "CENTRED", "MAX_ITERATIONS", "MAX_RELATIVE_STEP", "ROBUSTNESS_CHANGE", "POTENTIAL_CHANGE",
           "IMPERFECTION", "MARGIN_ELEMENTS_PER_SIDE"]

MAX_ITERATIONS = 8
"""Gauss-Newton steps in 3D before the design is given up (with the history)."""

CENTRED = 0.25
"""A met design is corrected on (while steps remain and the bounds allow) until its error, without the bar, is
within this fraction of the tolerance."""

MAX_RELATIVE_STEP = 0.3
"""Largest Gauss-Newton step of a variable, as a fraction of its range (a trust region)."""

ROBUSTNESS_CHANGE = 0.05
"""The relative change of each layer's modulus and Flory parameter the robustness rows report."""

MARGIN_ELEMENTS_PER_SIDE = 8
"""In-plane elements of the margin's bifurcation search (its mesh check adds the discretisation bound)."""

IMPERFECTION = 0.02
"""Seed of the 3D solves of a roll of a plate without fibres (:func:`comparison.solve.solve_scene`): the dome
the plate reaches first is unstable past the threshold, and the seed leaves it along its lowest mode."""

POTENTIAL_CHANGE = 0.01
"""The fall of the bath's chemical potential the robustness rows report, as a fraction of ``R T`` (a poorer
solvent; above ``mu_e = 0`` the swollen state is not unique)."""


def _frame(angle: float) -> np.ndarray:
    """Rows mapping ``(kappa_xx, kappa_yy, kappa_xy)`` to the tensor's components along the direction at
    ``angle`` (degrees), across it, and the twist between them."""
    c, s = math.cos(math.radians(angle)), math.sin(math.radians(angle))
    return np.array([[c * c, s * s, 2 * c * s], [s * s, c * c, -2 * c * s], [-c * s, c * s, c * c - s * s]])


def _major_angle(tensor) -> float:
    kxx, kyy, kxy = tensor
    values, vectors = np.linalg.eigh(np.array([[kxx, kxy], [kxy, kyy]]))
    v = vectors[:, int(np.argmax(np.abs(values)))]
    return axial_angle(round(math.degrees(math.atan2(v[1], v[0])), 9))     # -89.999999999 is the y axis, 90


class _Matched:
    """What the correction matches: the tensor's components in the target's frame on a plate with a
    preferred direction (along, across if asked, and the twist, whose target is 0), the principal
    curvatures elsewhere (larger magnitude first, as many as the target has)."""

    def __init__(self, target: CurvatureTarget, plate):
        self.target, self.oriented = target, oriented(plate)
        self.wanted = np.array(target.values() + ((0.0,) if self.oriented else ()))
        self.rows = _frame(target.angle)[[0, 1, 2] if target.kappa_2 is not None else [0, 2]]
        self.names = (("along", "across", "twist") if target.kappa_2 is not None else ("along", "twist")) \
            if self.oriented else ("kappa_1", "kappa_2")[:len(self.wanted)]

    def values(self, solution) -> tuple[np.ndarray, np.ndarray, float]:
        """Matched values, their bars (the larger principal bar for each frame component: the direction's own
        discretisation error is not estimated) and the angle of the larger principal curvature."""
        state, errors = solution.state.state, solution.state.estimate.errors
        tensor = np.array([state.kappa_xx, state.kappa_yy, state.kappa_xy])
        angle = _major_angle(tensor)
        if self.oriented:
            bar = max(errors["kappa_1"], errors["kappa_2"])
            return self.rows @ tensor, np.full(len(self.wanted), bar), angle
        major, minor = sorted(("kappa_1", "kappa_2"), key=lambda q: abs(getattr(state, q)), reverse=True)
        values = np.array([getattr(state, major), getattr(state, minor)])[:len(self.wanted)]
        return values, np.array([errors[major], errors[minor]])[:len(self.wanted)], angle

    def jacobian(self, sensitivity, names) -> np.ndarray:
        if self.oriented:
            return np.column_stack([self.rows @ sensitivity.of(n) for n in names])
        return np.array([[sensitivity.principal(n)[i] for n in names] for i in range(len(self.wanted))])

    def met(self, measured, bars) -> bool:
        return bool(np.all(np.abs(measured - self.wanted) + bars <= self.target.tolerance * abs(self.target.kappa_1)))

    def centred(self, measured) -> bool:
        """The error itself within :data:`CENTRED` of the tolerance: a design met by its bar's width only would
        leave another solver's discretisation nothing to spare."""
        return bool(np.all(np.abs(measured - self.wanted) <= CENTRED * self.target.tolerance
                           * abs(self.target.kappa_1)))


def _layer_inputs(plate) -> list:
    """``(parameter, symbol, value)`` of each layer's modulus and Flory parameter, bottom first."""
    return [row for i, layer in enumerate(plate.layers, 1)
            for row in ((f"shear_modulus_{i}", f"G_{i}", layer.shear_modulus), (f"chi_{i}", f"chi_{i}", layer.chi))]


def _robustness(sensitivity, scene) -> tuple:
    """``kappa_1`` (larger magnitude) for +-5 % in each layer's modulus and Flory parameter, and a poorer bath."""
    plate, bath = scene.plate, scene.bath
    rows = []
    for name, symbol, value in _layer_inputs(plate):
        d = sensitivity.principal(name)[0]
        rows += [RobustnessRow(f"{symbol} {s:+.0%}", s * value * d) for s in (ROBUSTNESS_CHANGE, -ROBUSTNESS_CHANGE)]
    if bath.chemical_potential - POTENTIAL_CHANGE * bath.molar_thermal_energy < 0:
        # downwards only: a bath above mu_e = 0 (pure solvent) has no unique swollen state
        change = -POTENTIAL_CHANGE * bath.molar_thermal_energy
        rows.append(RobustnessRow(f"mu_e {change:+.3g} J/mol ({-POTENTIAL_CHANGE:+.2g} R T)",
                                  change * sensitivity.principal("chemical_potential")[0]))
    return tuple(rows)


def _robust_names(plate) -> tuple:
    return tuple(name for name, _, _ in _layer_inputs(plate)) + ("chemical_potential",)


def _threshold_margin(scene, dome: bool, free: tuple, values: dict, jacobian: np.ndarray,
                      kappa_1: float) -> ThresholdMargin:
    """The 3D critical point along the free variable that moves ``kappa_1`` most over its range, searched
    from the design (a ``dome``, or a roll) towards the threshold: where ``|kappa_1|`` grows for a dome,
    falls for a roll."""
    from fem3d.options import MeshOptions

    from ..bifurcation import scene_bifurcations

    t0 = time.perf_counter()
    if fibred(scene.plate):
        return ThresholdMargin(None, None, (), None, None, None, "no threshold: the fibres choose the roll, so there "
                               "is no symmetric branch to lose stability (the stability of every class is checked "
                               "instead)", time.perf_counter() - t0)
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
                               "no 3D crossing between the design and the bound (the margin is at least the "
                               "distance to the bound)", time.perf_counter() - t0)
    # the dome's first loss of stability from the end where it is stable: the design's end for a dome,
    # the bound for a roll (past that crossing, towards the design, the dome is what the plate leaves)
    stable_end = value if dome else bound
    nearest = min(result.critical, key=lambda c: abs(c.value - stable_end))
    return ThresholdMargin(variable.name, value, searched, float(nearest.value), float(nearest.error),
                           abs(nearest.value - value) / abs(value),
                           f"the symmetric branch changes stability at {variable.name} {nearest.value:.6g} +- "
                           f"{nearest.error:.2g} (class {nearest.mode_class}, {MARGIN_ELEMENTS_PER_SIDE} per side "
                           "with its mesh check)", time.perf_counter() - t0)


def _warm(scene, previous) -> tuple:
    """``(scene, start)`` of a correction step: the first refined from the scene's own mesh, each later one
    from the mesh the previous step ended on and started from its state, dilated to the new plate's sides and
    thickness (:func:`fem3d.bifurcation.neighbour_start`): a step changes the plate by a few percent, so the
    ladder and the continuation from the flat plate need not be climbed again."""
    if previous is None:
        return replace(scene, explicit_mesh=False), None
    from fem3d.bifurcation import neighbour_start

    plate, state = previous
    return replace(scene, mesh=state.mesh_options, explicit_mesh=False), neighbour_start(state, plate, scene.plate)


def _step(jacobian, residual, free, values) -> dict:
    """The Gauss-Newton step, held in the bounds and to :data:`MAX_RELATIVE_STEP` of each range; a change
    below 1e-8 of a range is the solves' roundoff (a twist of 1e-12 1/m where symmetry makes it 0), not a step."""
    step = np.linalg.lstsq(jacobian, residual, rcond=None)[0]
    span = np.array([f.hi - f.lo for f in free])
    step *= min(1.0, MAX_RELATIVE_STEP / max(np.max(np.abs(step) / span), 1e-300))
    step[np.abs(step) < 1e-8 * span] = 0.0
    return {f.name: f.clip(float(values[f.name] + s)) for f, s in zip(free, step)}


def design(base_scene, target: CurvatureTarget, free, progress=None, margin: bool = True) -> Design:
    """A plate that takes ``target``: the base scene with the free variables set, verified in 3D.

    Parameters
    ----------
    base_scene : comparison.scene.Scene
        Everything not freed is this scene's: isotropic layers (any number), or fibres parallel in every
        reinforced layer and in the plate's plane.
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

    from ..solve import solve_scene

    t0 = time.perf_counter()
    free = check_design(base_scene, target, free)
    reduced = reduced_design(base_scene, target, free)
    matched = _Matched(target, base_scene.plate)
    values, steps, previous = dict(reduced.values), [], None
    seeded = not (target.dome or fibred(base_scene.plate))
    for _ in range(MAX_ITERATIONS):
        t_step = time.perf_counter()
        scene = with_values(base_scene, values)
        warm, start = _warm(scene, previous)
        solution = solve_scene(warm, tolerance=target.tolerance / 2, imperfection=IMPERFECTION if seeded else 0.0,
                               start=start)                          # half the tolerance: room for the bar
        previous = (scene.plate, solution.state.state)
        measured, bars, angle = matched.values(solution)
        met = matched.met(measured, bars)
        state = solution.state.state
        principal = np.array(sorted((state.kappa_1, state.kappa_2), key=abs, reverse=True))[:len(target.values())]
        if matched.oriented and not met and "fibre_angle" not in [f.name for f in free] and not target.dome and \
                abs(abs(angle - target.angle) - 90.0) < 1.0 and \
                np.all(np.abs(principal - target.values()) <= target.tolerance * abs(target.kappa_1)):
            raise InfeasibleDesign(f"the plate takes {principal[0]:.5g} 1/m, but along {angle:g} degrees, not "
                                   f"{target.angle:g} (with {', '.join(f'{k} {v:.6g}' for k, v in values.items())}): "
                                   "a rectangle rolls along its long side; ask for that direction, or free "
                                   "aspect_ratio (or add fibres and free fibre_angle)")
        steps.append(DesignStep(dict(values), tuple(float(v) for v in measured), tuple(float(v) for v in bars), met,
                                angle, state.dofs, time.perf_counter() - t_step))
        if progress is not None:
            progress(steps[-1])
        # a fibre angle cannot move on a quarter model (its change breaks the symmetry); there the curvatures
        # along and across the axes are even in it, so holding it loses nothing
        moving = tuple(f for f in free if not (f.name == "fibre_angle" and state.problem.plate_mesh.quarter))
        names = tuple(f.name for f in moving)
        sensitivity = curvature_sensitivities(state, scene.plate, scene.bath, state.mesh_options,
                                              tuple(dict.fromkeys(names + (_robust_names(scene.plate) if met
                                                                           else ()))))
        jacobian = matched.jacobian(sensitivity, names)
        new = {**values, **_step(jacobian, matched.wanted - measured, moving, values)}
        blocked = all(new[f.name] == values[f.name] for f in moving)
        if met and (matched.centred(measured) or blocked or len(steps) == MAX_ITERATIONS):
            dome = target.dome or (target.kappa_2 is None and reduced.branch == "sphere")
            found = _threshold_margin(scene, dome, moving, values, jacobian, target.kappa_1) if margin else None
            return Design(scene, target, free, reduced, tuple(steps), matched.names, solution, True,
                          bool(state.stable), bool(state.self_contact), _robustness(sensitivity, scene), found,
                          jacobian, IMPERFECTION if seeded else 0.0, time.perf_counter() - t0)
        if blocked:
            raise InfeasibleDesign(f"the 3D curvature {measured[0]:.4g} 1/m needs "
                                   + ", ".join(f"{f.name} past its bound" for f in moving)
                                   + f" to reach {target.kappa_1:g} 1/m: widen the bounds")
        values = new
    history = "; ".join(f"{s.values} -> {s.kappa}" for s in steps)
    raise SolverError(f"design: the 3D curvature did not meet the target {target.values()} within "
                      f"{target.tolerance:g} in {MAX_ITERATIONS} Gauss-Newton steps ({history}); widen the "
                      "tolerance or free another variable")
