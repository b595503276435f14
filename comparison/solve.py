"""One scene solved in 3D with error bars, beside every reduced model: the library call behind ``gelsheets solve``.

:func:`solve_scene` takes a :class:`~comparison.scene.Scene` (from
:func:`comparison.scene.load_scene`) and returns a :class:`SceneSolution`: the
:mod:`fem3d` steady state with its error estimate (:class:`fem3d.accuracy.AccurateState`),
the reduced predictions for the same plate with their differences from the FEM
(:class:`ReducedPredictions`), the shape class, and for an unstable state the
imperfection that would follow its lowest mode (:class:`RerunHint`).

A scene with element counts is solved on that mesh and its error estimated
from two coarser probes (:func:`fem3d.accuracy.estimate_error`); otherwise the
mesh is refined until the estimated relative error of the principal curvatures
is below the tolerance (:func:`fem3d.accuracy.solve_to_tolerance`). Stability
is counted over every reflection class of the full plate; with an imperfection
an unstable state is left along its lowest mode or every negative mode, both signs
(:func:`fem3d.branches.switch_branch`), on the first mesh (the explicit one, or the
tolerance loop's first), and the branch reached is the one refined and given error bars; every
distinct state found is reported with its stability and energy on that mesh (``branch.states``).

The reduced predictions are compared with the FEM values and their error bars: a verdict the bars
do not decide is "unresolved" (:mod:`comparison.tables`). A reported mesh coarser than the
asymptotic range (the first level of :func:`fem3d.accuracy.in_plane_levels`), or a curvature whose relative
error bar exceeds :data:`comparison.tables.RESOLVING_BAR`, is warned about.

Every input is checked before anything is solved, and :mod:`fem3d`'s solver is
imported only then, so a bad argument fails in milliseconds. Errors name the
parameter of :func:`solve_scene` (``tolerance``, ``symmetry``, ``imperfection``).
"""

from dataclasses import asdict, dataclass
import warnings
from typing import Any, Callable

from fem3d.options import SWITCH_MODES, SYMMETRIES, check_imperfection, check_tolerance
from platetheory.errors import ParameterError

from .classify import classify_state
from .scene import Scene, scene_to_dict

__all__ = ["solve_scene", "SceneSolution", "SYMMETRIES", "ReducedRow", "ReducedPredictions", "RerunHint", "reduced_predictions",
           "shape_description", "DEFAULT_TOLERANCE", "SIGN_CONVENTION", "REMEDY_IMPERFECTION", "MODELS"]

DEFAULT_TOLERANCE = 1e-2
"""Relative error of the principal curvatures a scene without element counts is refined to by default."""

SIGN_CONVENTION = ("magnitudes are compared: a FEM curvature is positive where the middle surface is concave "
                   "towards +z, so the dome of a top that swells more is negative")
"""How the reduced predictions are compared with the FEM."""

MODELS = ("3d", "plate")
"""The models a scene is solved with: the 3D model here, the plate model in :mod:`comparison.plate`."""

REMEDY_IMPERFECTION = 1e-3
"""The imperfection (units of the plate width L2) suggested for an unstable state that was not seeded."""


@dataclass(frozen=True)
class ReducedRow:
    """One reduced prediction next to the FEM (from a :class:`comparison.tables.DisagreementRow`).

    Attributes
    ----------
    model : str
        ``"natural/<model>"``, ``"ritz-rectangle/<lengths>"``, ``"threshold/<reading>"``, ``"mismatch/..."``.
    quantity : str
        What is compared (``"|kappa_1|"``, ``"kappa_2"``, ``"K"``, ``"regime"``, ...).
    reduced, fem : float or str
        The two values (SI: 1/m, 1/m^2), or categories (a regime verdict and the FEM state).
    relative_difference : float or None
        ``(reduced - fem) / |fem|`` for numbers (None for categories or a vanishing FEM value).
    agrees : bool or None
        For categories: the prediction matches the FEM state; None for numbers, and for a category the
        FEM error bars do not decide.
    note : str
        The comparison's details (the models' inputs, which FEM value); a row whose verdict the FEM
        error bars do not decide starts with :data:`comparison.tables.UNRESOLVED`, then the FEM values
        with their bars (``"unresolved: kappa_2 -1.38 +- 1; ..."``).
    """

    model: str
    quantity: str
    reduced: object
    fem: object
    relative_difference: object
    agrees: object
    note: str


@dataclass(frozen=True)
class ReducedPredictions:
    """The reduced models' predictions for the solved plate, compared with the FEM.

    A sequence of its :attr:`rows` (``len``, iteration, indexing).

    Attributes
    ----------
    rows : tuple of ReducedRow
        Every comparison that applies to this plate.
    not_applicable : tuple of str
        Why models do not apply (``"<models>: <reason>"``), e.g. fibres or more than two layers.
    sign_convention : str
        :data:`SIGN_CONVENTION`.
    """

    rows: tuple
    not_applicable: tuple
    sign_convention: str = SIGN_CONVENTION

    def __len__(self) -> int:
        return len(self.rows)

    def __iter__(self):
        return iter(self.rows)

    def __getitem__(self, index):
        return self.rows[index]

    def to_dict(self) -> dict:
        """JSON-ready: ``{"rows": [...], "not_applicable": [...], "sign_convention": str}``."""
        return {"rows": [asdict(row) for row in self.rows], "not_applicable": list(self.not_applicable),
                "sign_convention": self.sign_convention}

    @classmethod
    def from_dict(cls, data: dict) -> "ReducedPredictions":
        """From :meth:`to_dict`'s dict."""
        return cls(tuple(ReducedRow(**row) for row in data["rows"]), tuple(data["not_applicable"]),
                   data.get("sign_convention", SIGN_CONVENTION))


@dataclass(frozen=True)
class RerunHint:
    """What to do about an unstable state: seed its lowest mode with :attr:`imperfection` and solve again.

    Attributes
    ----------
    imperfection : float
        The amplitude to seed with (units of the plate width L2): :data:`REMEDY_IMPERFECTION`,
        or ten times the amplitude already tried (at least 0.01, at most 1).
    tried : float
        The amplitude this solve was seeded with (0: none).
    """

    imperfection: float
    tried: float = 0.0


def reduced_predictions(scene: Scene, fem) -> ReducedPredictions:
    """The reduced predictions for ``scene``'s plate against the FEM state ``fem``.

    Parameters
    ----------
    scene : comparison.scene.Scene
    fem : comparison.results.FemSummary

    Returns
    -------
    ReducedPredictions
    """
    from .results import PointResult
    from .tables import NOT_APPLICABLE, disagreement_rows, is_comparison, is_unresolved

    rows, missing = [], []
    for row in disagreement_rows([PointResult(None, {}, scene, {}, fem)]):
        if not is_comparison(row):
            missing.append(f"{row.model}: {row.note[len(NOT_APPLICABLE):]}")
            continue
        numeric = row.rel_diff is not None or not isinstance(row.reduced, str)
        rows.append(ReducedRow(row.model, row.quantity, row.reduced, row.fem, row.rel_diff,
                               None if numeric or is_unresolved(row) else not row.flag, row.note))
    return ReducedPredictions(tuple(rows), tuple(dict.fromkeys(missing)))


def _larger_direction(state):
    """Words for the direction of the larger principal curvature."""
    first = abs(state.kappa_1) >= abs(state.kappa_2)
    if state.curvature_alignment == "oblique":
        angle = state.principal_angle_deg + (0.0 if first else 90.0)
        return f"curved at {angle:+.1f} deg from x (a diagonal roll)"
    return "curved along x (its axis along y)" if first else "curved along y (its axis along x)"


def shape_description(state, shape: str) -> str:
    """The shape class of :func:`comparison.classify.classify_state` in a researcher's words.

    Parameters
    ----------
    state : fem3d.state.SteadyState or fem3d.accuracy.AccurateState
        Read: ``kappa_1``, ``kappa_2``, ``curvature_alignment``, ``principal_angle_deg``, ``self_contact``.
    shape : str
        The class (``"flat"``, ``"sphere-like"``, ``"dome"``, ``"developable"``, ``"anticlastic"``).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> roll = SimpleNamespace(kappa_1=-40.0, kappa_2=-1.0, curvature_alignment="axes", principal_angle_deg=0.0,
    ...                        self_contact=False)
    >>> shape_description(roll, "developable")
    'developable roll, curved along x (its axis along y), top face convex'
    """
    from .classify import FLAT_TOLERANCE, SPHERE_TOLERANCE

    big = state.kappa_1 if abs(state.kappa_1) >= abs(state.kappa_2) else state.kappa_2
    face = "top face convex" if big < 0 else "bottom face convex"
    words = {
        "flat": f"flat (|kappa| L2 <= {FLAT_TOLERANCE:g})",
        "sphere-like": f"sphere-like dome (principal curvatures within {SPHERE_TOLERANCE:.0%}, K > 0), {face}",
        "dome": f"dome with unequal curvatures (K > 0), {face}",
        "developable": f"developable roll, {_larger_direction(state)}, {face}",
        "anticlastic": "anticlastic saddle (K < 0)",
    }[shape]
    if state.self_contact:
        words += "; self-contact: the sheet passes through itself"
    return words


@dataclass(frozen=True)
class SceneSolution:
    """A scene's 3D steady state with its error bars, its shape and the reduced predictions beside it.

    Attributes
    ----------
    scene : comparison.scene.Scene
        What was solved (its mesh as given; the mesh solved is the state's).
    state : fem3d.accuracy.AccurateState
        The reported steady state with its error estimate: ``state.kappa_1`` (1/m) and every
        other :class:`fem3d.state.SteadyState` quantity read through,
        ``state.estimate.errors["kappa_1"]`` its absolute error bar (same units).
    reduced : ReducedPredictions
        Every reduced prediction for the plate, with its difference from the FEM.
    shape_class : str
        ``"flat"``, ``"sphere-like"``, ``"dome"``, ``"developable"`` or ``"anticlastic"``.
    shape : str
        The class in words (:func:`shape_description`).
    tolerance : float or None
        The relative tolerance refined to (None: the scene's mesh was solved as it is).
    symmetry : str
        The symmetry option the solve was asked for (``"auto"``, ``"quarter"``, ``"full"``).
    imperfection : float
        The seed amplitude used to leave an unstable state (0: none).
    branch : fem3d.branches.BranchSwitch or None
        How an unstable state was left (None: not switched).
    warnings : tuple of str
        Every warning the solve raised (e.g. a tolerance not met, a mesh below the asymptotic range).
    rerun : RerunHint or None
        For a state that is still unstable, the imperfection to try; None otherwise.
    """

    scene: Scene
    state: Any
    reduced: ReducedPredictions
    shape_class: str
    shape: str
    tolerance: float | None
    symmetry: str
    imperfection: float
    branch: Any
    warnings: tuple
    rerun: RerunHint | None

    def write_vtu(self, path, reference: str = "deformed") -> None:
        """Write the whole plate to ``path`` (VTU, for ParaView), atomically: displacement (m), ``J``, layer.

        ``reference``: ``"deformed"`` positions, or the ``"dry"`` mesh (then Warp By Vector on
        ``displacement``). See :meth:`fem3d.state.SteadyState.write_vtu`.
        """
        self.state.state.write_vtu(path, reference=reference)

    def write_modes(self, path, reference: str = "deformed") -> list:
        """Write the unstable modes (or each class's lowest) to ``path`` (VTU); returns the field names.

        See :meth:`fem3d.state.SteadyState.write_modes`.
        """
        return self.state.state.write_modes(path, reference=reference)

    def to_dict(self) -> dict:
        """JSON-ready: :meth:`fem3d.accuracy.AccurateState.to_dict` plus ``inputs``, ``branch``,
        ``warnings``, ``shape_class``, ``shape`` and ``reduced`` (the keys of ``gelsheets solve --json``
        that do not depend on the command line)."""
        width = self.scene.plate.width
        branch = None if self.branch is None else {
            "mode_class": self.branch.mode_class, "mode_eigenvalue": self.branch.mode_eigenvalue,
            "candidates": len(self.branch.candidates),
            # the mesh the switch was made on (the first mesh of a refined solve), its states' mesh
            "elements_per_side": self.branch.symmetric.elements_per_side,
            "elements_per_layer": self.branch.symmetric.elements_per_layer,
            "states": [{"mode_class": c.mode_class, "sign": c.sign, "stable": c.state.stable, "energy": c.state.energy,
                               "kappa_1": c.state.kappa_1, "kappa_2": c.state.kappa_2,
                               "principal_angle_deg": c.state.principal_angle_deg,
                               "shape_class": classify_state(c.state.kappa_1, c.state.kappa_2,
                                                             c.state.gaussian_curvature, width),
                               "symmetry": c.state.symmetry}
                       for c in self.branch.distinct_states(stable_only=False)]}
        return {"inputs": {"scene": scene_to_dict(self.scene), "tolerance": self.tolerance, "symmetry": self.symmetry,
                           "imperfection": self.imperfection},
                "branch": branch, "warnings": list(self.warnings), **self.state.to_dict(),
                "shape_class": self.shape_class, "shape": self.shape, "reduced": self.reduced.to_dict()}


def _options(scene, tolerance, symmetry, imperfection):
    """The checked options: ``(tolerance or None for an explicit mesh, mesh, imperfection)``."""
    import dataclasses

    if not isinstance(scene, Scene):
        raise ParameterError("scene", scene, "a comparison.scene.Scene (comparison.load_scene reads one)")
    if tolerance is None:
        tolerance = scene.tolerance if scene.tolerance is not None else DEFAULT_TOLERANCE
    tolerance = check_tolerance("tolerance", tolerance)
    if symmetry is not None and symmetry not in SYMMETRIES:
        raise ParameterError("symmetry", symmetry, f"one of {', '.join(SYMMETRIES)}")
    mesh = scene.mesh if symmetry is None else dataclasses.replace(scene.mesh, symmetry=symmetry)
    return None if scene.explicit_mesh else tolerance, mesh, check_imperfection("imperfection", imperfection)


def _warn_weak_evidence(accurate, width):
    """Warn when the error bars of ``accurate`` decide little: a mesh below the asymptotic range, or a
    curvature's relative bar (:meth:`fem3d.accuracy.ErrorEstimate.relative`) above RESOLVING_BAR."""
    from fem3d.accuracy import in_plane_levels

    from .tables import RESOLVING_BAR

    n, coarsest = accurate.state.elements_per_side, in_plane_levels(accurate.state.formulation)[0]
    if n < coarsest:
        warnings.warn(f"the reported mesh has {n} elements per side, below the {coarsest} of the asymptotic "
                      "range (fem3d.accuracy): its error bars, and the reduced verdicts they decide, may "
                      "understate the error; give at least that many, or a tolerance instead of element counts",
                      stacklevel=3)
    names = {"kappa_1": "kappa_1", "kappa_2": "kappa_2", "gaussian_curvature": "K"}
    values = {q: getattr(accurate.state, q) for q in names}
    for q, rel in accurate.estimate.relative({**values, "floor": 1e-3 / width}).items():
        if rel > RESOLVING_BAR:
            warnings.warn(f"{names[q]} {values[q]:.3g} +- {accurate.estimate.errors[q]:.2g}: a relative error bar "
                          f"of {rel:.0%} (more than {RESOLVING_BAR:.0%}), too large to decide a comparison "
                          "with a reduced model; refine the mesh", stacklevel=3)


def _accurate(scene, tol, mesh, progress, start):
    """The state with its error bars: on ``mesh`` (``tol`` None) or refined from it to ``tol``."""
    from fem3d.accuracy import estimate_error, solve_to_tolerance

    if tol is None:
        return estimate_error(scene.plate, scene.bath, mesh, progress=progress, **start)
    return solve_to_tolerance(scene.plate, scene.bath, tol, mesh=mesh, progress=progress, **start)


def _switch(scene, state, eps, switch_modes, progress, depth=2):
    from fem3d.branches import switch_branch

    return switch_branch(state, scene.plate, scene.bath, eps, depth=depth, modes=switch_modes, progress=progress)


def _seeded_branch(scene, tol, mesh, eps, switch_modes, progress):
    """``(mesh, start, switch)`` of the branch to refine: the state on the first mesh, left along its
    unstable modes when it has any, so that the error bars and the refinement are spent on the state
    reported, not on the saddle it came from (a thin sheet's symmetric saddle took 48 per side)."""
    import dataclasses

    from fem3d import solve_steady_state
    from fem3d.accuracy import in_plane_levels
    from fem3d.mixed import formulation_for

    three_level = in_plane_levels(formulation_for(scene.plate, scene.bath, mesh.formulation))[2]
    first = mesh if tol is None else dataclasses.replace(
        mesh, elements_per_side=max(mesh.elements_per_side, three_level))
    seed = solve_steady_state(scene.plate, scene.bath, first, stability=True, progress=progress)
    if seed.stable:
        return first, {"start": seed.displacement_at}, None
    # One switch: a candidate still unstable on the coarse first mesh may be stable on the refined
    # one (a thin sheet's roll: unstable at 16 per side, stable at 48); the refined state is checked.
    switch = _switch(scene, seed, eps, switch_modes, progress, depth=1)
    if not switch.switched:
        return first, {"start": seed.displacement_at}, None
    chosen = switch.selected
    return chosen.mesh_options, {"start": chosen.displacement_at}, switch


def solve_scene(scene: Scene, *, tolerance: float | None = None, symmetry: str | None = None,
                imperfection: float = 0.0, switch_modes: str = "lowest",
                progress: Callable[[Any], None] | None = None,
                start: Callable[[Any], Any] | None = None) -> SceneSolution:
    """Solve ``scene`` in 3D with error bars and compare it with every reduced model.

    Parameters
    ----------
    scene : comparison.scene.Scene
        From :func:`comparison.scene.load_scene` (a file or a built-in name) or built directly.
    tolerance : float, optional
        Relative error of the principal curvatures to refine to, in [1e-5, 0.5]; default the
        scene's ``[mesh] tolerance``, else :data:`DEFAULT_TOLERANCE`. Ignored (and reported as
        None) for a scene with element counts, which is solved on its own mesh.
    symmetry : {"auto", "quarter", "full"}, optional
        Overrides the scene's ``[mesh] symmetry`` (``"auto"``: the quarter model where it is exact).
    imperfection : float
        If the solved state is unstable, seed its lowest mode (``switch_modes="all"``: each of its
        negative modes) with this amplitude (units of the plate width L2, in [0, 1]), solve both
        signs and keep the stable state of lowest energy (every distinct one is listed); 0 reports
        the state as solved.
    switch_modes : {"lowest", "all"}
        Which negative directions the switch follows. ``"all"`` compares the states of every mode
        in energy (a square's side roll and diagonal roll), at the cost of a full-plate solve for
        each mode that breaks the quarter model's symmetry (minutes on a thin sheet).
    progress : callable, optional
        Called with :class:`fem3d.newton.NewtonProgress` and :class:`fem3d.accuracy.StageProgress`
        records as the solves go on.
    start : callable, optional
        A warm start: the displacement (m), shape (n, 3), at dry material points (m), shape (n, 3), of a
        neighbouring state (:meth:`fem3d.SteadyState.displacement_at`, or
        :func:`fem3d.bifurcation.dilated_start` of it for a plate of other dimensions). Every mesh starts
        from it, and the seed is applied only if the state reached is unstable.

    Returns
    -------
    SceneSolution

    Raises
    ------
    platetheory.errors.ParameterError
        Bad input, before anything is solved.
    platetheory.errors.SolverError
        A solve that does not converge (:class:`fem3d.ConvergenceError`), with its diagnostics.

    Examples
    --------
    >>> from comparison.scene import load_scene
    >>> solve_scene(load_scene("appendix_b"), tolerance=2.0)
    Traceback (most recent call last):
    ...
    platetheory.errors.ParameterError: tolerance = 2.0 is invalid; valid: finite real in [1e-05, 0.5]
    """
    tol, mesh, eps = _options(scene, tolerance, symmetry, imperfection)
    if switch_modes not in SWITCH_MODES:
        raise ParameterError("switch_modes", switch_modes, " or ".join(SWITCH_MODES))

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        on, first, branch = mesh, {} if start is None else {"start": start}, None
        if eps > 0 and start is None:
            on, first, branch = _seeded_branch(scene, tol, mesh, eps, switch_modes, progress)
        accurate = _accurate(scene, tol, on, progress, first)
        if eps > 0 and not accurate.state.stable:
            # Stable on the first mesh (or switched there) but unstable on the refined one: switch there.
            switch = _switch(scene, accurate.state, eps, switch_modes, progress)
            if switch.switched:
                accurate = _accurate(scene, None, switch.selected.mesh_options, progress,
                                     {"start": switch.selected.displacement_at})
                branch = switch
        _warn_weak_evidence(accurate, scene.plate.width)
    from .results import FemSummary

    state = accurate.state
    shape = classify_state(state.kappa_1, state.kappa_2, state.gaussian_curvature, scene.plate.width)
    rerun = None
    if state.stable is False:
        rerun = RerunHint(min(1.0, max(10.0 * eps, 1e-2)) if eps else REMEDY_IMPERFECTION, eps)
    return SceneSolution(scene, accurate, reduced_predictions(scene, FemSummary.from_state(accurate)), shape,
                         shape_description(state, shape), tol, mesh.symmetry, eps, branch,
                         tuple(str(w.message) for w in caught), rerun)
