"""A solved steady state and its parts: :class:`SteadyState`, :class:`NewtonRecord`, :class:`MeshRecord`.

A :class:`SteadyState` holds what was measured as the objects that measured it: the centre
curvature (:class:`fem3d.curvature.SurfaceCurvature`), the mid-line profiles, the self-contact
check (:class:`fem3d.contact.SelfContact`), the stability verdict
(:class:`fem3d.stability.StabilityResult`), the Newton record and the mesh solved. Each
quantity of the flat JSON form (:data:`JSON_KEYS`, :meth:`SteadyState.to_dict`) reads
through to the part that holds it: ``state.kappa_1`` is ``state.curvature.kappa_1``.
"""

from dataclasses import dataclass, field
from functools import cached_property
import os
import time
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from platetheory.errors import ParameterError

from .assembly import SwellingProblem
from .contact import SelfContact, self_contact
from .curvature import (CurvatureProfile, MidlineCurvature, SurfaceCurvature, fe_curvature, fit_curvature,
                        fit_midline_curvature)
from .stability import StabilityResult, analyse_stability
from .options import MeshOptions

__all__ = ["SteadyState", "NewtonRecord", "MeshRecord", "JSON_KEYS", "FIT_SAMPLES"]

#: Sample points per side of the centre fit's patch. The fitted field is piecewise
#: polynomial with kinks at element faces; a dense sampling approximates the continuous
#: least-squares fit, whereas 13 points aliased with the element size and made the
#: appendix-B curvature oscillate by 0.05 % between meshes (12, 16, 24 per side).
FIT_SAMPLES = 49

JSON_KEYS = ("kappa_1", "kappa_2", "gaussian_curvature", "kappa_xx", "kappa_yy", "kappa_xy",
             "principal_angle_deg", "curvature_alignment", "self_contact", "self_contact_penetration", "energy",
             "stable", "negative_directions", "negative_directions_by_class", "lowest_eigenvalues",
             "newton_iterations", "residual_history", "continuation_steps", "layer_start_iterations", "dofs",
             "symmetry", "elements_per_side", "elements_per_layer", "element", "formulation", "volume_ratio_top",
             "volume_ratio_bottom", "volume_ratio_layers", "deformed_aspect_ratio", "profile_x", "profile_y",
             "curvature_fit_spread", "kappa_fe", "kappa_1_geometric", "kappa_2_geometric",
             "gaussian_curvature_geometric", "assembly_time_s", "linear_solve_time_s", "stability_time_s",
             "wall_time_s", "peak_memory_mb")
"""The keys of :meth:`SteadyState.to_dict`, in order (the ``gelsheets solve --json`` state)."""


@dataclass(frozen=True)
class NewtonRecord:
    """How Newton reached a state.

    Attributes
    ----------
    iterations : int
        Newton iterations in all, the failed direct attempt and every continuation step included.
    residual_history : list of float
        Residual norms of the reported solve.
    continuation_steps : int
        0 for a direct solve.
    layer_start_iterations : int
        Iterations, included in ``iterations``, of the solve with one element per layer that
        started a mesh with more (0 otherwise).
    assembly_time_s, linear_solve_time_s : float
    """

    iterations: int
    residual_history: list
    continuation_steps: int
    layer_start_iterations: int
    assembly_time_s: float
    linear_solve_time_s: float


@dataclass(frozen=True)
class MeshRecord:
    """The mesh a state was solved on.

    Attributes
    ----------
    dofs : int
        Free displacement DOFs.
    symmetry : {"quarter", "full"}
    elements_per_side, elements_per_layer : int
        Counted on the full plate (a quarter model has half as many per side; a disk's or an
        ellipse's O-grid has ``2 ceil(n/2)`` across its diameter).
    element : str
    formulation : {"displacement", "mixed"}
        As solved (:attr:`fem3d.options.MeshOptions.formulation` with ``"auto"`` resolved).
    """

    dofs: int
    symmetry: str
    elements_per_side: int
    elements_per_layer: int
    element: str
    formulation: str = "displacement"


@dataclass
class SteadyState:
    """A converged steady swollen state and what was measured on it (SI units).

    Curvatures are of the deformed middle surface at the plate centre (sign convention of
    docs/theory.md §1: positive where concave towards +z). Every key of :data:`JSON_KEYS`
    is also an attribute, read through to the part below that holds it. ``contact``, the
    profiles, ``curvature_fit_spread``, ``kappa_fe`` and ``geometric_curvature`` are measured on first use
    (:meth:`measure` makes them all at once), so ``wall_time_s`` does not include them.

    Attributes
    ----------
    curvature : fem3d.curvature.SurfaceCurvature
        The centre curvature tensor (1/m): ``kappa_1``, ``kappa_2``, ``gaussian_curvature``,
        ``kappa_xx``, ``kappa_yy``, ``kappa_xy``, ``principal_angle_deg``, ``curvature_alignment``.
        ``kappa_1`` is the principal curvature whose direction is closer to the deformed x axis;
        the two are "along x" and "along y" only when ``curvature_alignment`` is not "oblique".
    contact : fem3d.contact.SelfContact
        ``self_contact``, ``self_contact_penetration`` (m). The model has no contact: a state
        that passes through itself is not physical.
    energy : float
        Energy of the whole plate (J), relative to the dry state in the bath
        (a quarter model's energy times four), for comparing branches.
    stability : fem3d.stability.StabilityResult or None
        ``stable``, ``negative_directions``, ``negative_directions_by_class``, ``lowest_eigenvalues``
        (None: not checked).
    newton : NewtonRecord
        ``newton_iterations``, ``residual_history``, ``continuation_steps``,
        ``layer_start_iterations``, ``assembly_time_s``, ``linear_solve_time_s``.
    mesh : MeshRecord
        ``dofs``, ``symmetry``, ``elements_per_side``, ``elements_per_layer``, ``element``.
    volume_ratio_layers : list of float
        ``J`` at the centre of every layer, bottom first (``volume_ratio_bottom``, ``volume_ratio_top``).
    deformed_aspect_ratio : float
        Chord of the deformed x mid-line over chord of the y mid-line.
    profile_x, profile_y : fem3d.curvature.CurvatureProfile
        Curvature along the mid-lines ``Y = 0`` and ``X = 0`` from the centre to the edge (1/m);
        the last station is the plate edge.
    curvature_fit_spread : float
        Relative change of ``gaussian_curvature`` between the default fit and a
        quartic fit on half the patch: an estimate of the extraction error.
    kappa_fe : list of float
        ``[kappa_1, kappa_2]`` (1/m) from the FE field's own second derivatives
        at the centre (first-order accurate; a cross-check of the fit).
    geometric_curvature : fem3d.curvature.SurfaceCurvature
        The same fit on the swollen plate's geometric middle surface, halfway between its faces
        (:func:`fem3d.fields.geometric_mid_surface_points`), the surface the reduced models
        describe: ``kappa_1_geometric``, ``kappa_2_geometric``, ``gaussian_curvature_geometric``
        (1/m, 1/m^2). ``curvature`` is the material surface at mid dry thickness, which the layers'
        unequal swelling moves off it (docs/curvature.md).
    stability_time_s, wall_time_s : float
    peak_memory_mb : float or None
        Peak resident memory of the process so far (MB).
    problem : fem3d.assembly.SwellingProblem
    displacement : ndarray
        Full displacement vector (m).
    """

    curvature: SurfaceCurvature
    energy: float
    stability: StabilityResult | None
    newton: NewtonRecord
    mesh: MeshRecord
    volume_ratio_layers: list
    deformed_aspect_ratio: float
    stability_time_s: float
    wall_time_s: float
    peak_memory_mb: float | None
    problem: SwellingProblem = field(repr=False)
    displacement: np.ndarray = field(repr=False)

    # The measurements below no error bar needs are made on first use, so that the probe
    # solves of an error estimate, which never read them, do not pay for them.
    @cached_property
    def contact(self) -> SelfContact:
        """The self-contact check (lengths in m)."""
        return self_contact(self.problem, self._u).scaled(self._ell)

    @cached_property
    def _midlines(self) -> MidlineCurvature:
        return fit_midline_curvature(self.problem, self._u).scaled(self._ell)

    @property
    def profile_x(self) -> CurvatureProfile:
        """Curvature along the mid-line ``Y = 0`` from the centre to the edge (1/m)."""
        return self._midlines.x

    @property
    def profile_y(self) -> CurvatureProfile:
        """Curvature along the mid-line ``X = 0`` from the centre to the edge (1/m)."""
        return self._midlines.y

    @cached_property
    def curvature_fit_spread(self) -> float:
        """Relative change of ``gaussian_curvature`` from the default fit to a quartic fit on half the patch."""
        a, b = self.problem.plate_mesh.half_extent
        check = fit_curvature(self.problem, self._u, radius=0.25 * min(a, b), degree=4, samples=FIT_SAMPLES)
        gauss = self.curvature.gaussian
        return abs(check.gaussian / self._ell**2 - gauss) / max(abs(gauss), 1e-300)

    @cached_property
    def kappa_fe(self) -> list:
        """``[kappa_1, kappa_2]`` (1/m) from the FE field's own second derivatives at the centre."""
        c = fe_curvature(self.problem, self._u)
        return [c.kappa_1 / self._ell, c.kappa_2 / self._ell]

    @cached_property
    def geometric_curvature(self) -> SurfaceCurvature:
        """The centre curvature of the geometric middle surface (1/m; class docstring)."""
        return fit_curvature(self.problem, self._u, samples=FIT_SAMPLES, surface="geometric").scaled(self._ell)

    @property
    def kappa_1_geometric(self) -> float:
        """``kappa_1`` of :attr:`geometric_curvature` (1/m)."""
        return self.geometric_curvature.kappa_1

    @property
    def kappa_2_geometric(self) -> float:
        """``kappa_2`` of :attr:`geometric_curvature` (1/m)."""
        return self.geometric_curvature.kappa_2

    @property
    def gaussian_curvature_geometric(self) -> float:
        """Gaussian curvature of :attr:`geometric_curvature` (1/m^2)."""
        return self.geometric_curvature.gaussian

    def measure(self) -> "SteadyState":
        """Make every measurement now (they are otherwise made on first use); returns ``self``."""
        for name in ("contact", "_midlines", "curvature_fit_spread", "kappa_fe", "geometric_curvature"):
            getattr(self, name)
        return self

    @property
    def _ell(self) -> float:
        return self.problem.plate_mesh.length_scale

    @property
    def _u(self) -> NDArray[np.float64]:
        return self.displacement / self._ell

    @property
    def kappa_1(self) -> float:
        """Principal curvature whose direction is closer to the deformed x axis (1/m)."""
        return self.curvature.kappa_1

    @property
    def kappa_2(self) -> float:
        """The other principal curvature (1/m)."""
        return self.curvature.kappa_2

    @property
    def gaussian_curvature(self) -> float:
        """``kappa_1 kappa_2`` (1/m^2)."""
        return self.curvature.gaussian

    @property
    def kappa_xx(self) -> float:
        """Curvature tensor along the deformed x axis (1/m)."""
        return self.curvature.kappa_xx

    @property
    def kappa_yy(self) -> float:
        """Curvature tensor along its normal in the tangent plane (1/m)."""
        return self.curvature.kappa_yy

    @property
    def kappa_xy(self) -> float:
        """Off-diagonal curvature (1/m)."""
        return self.curvature.kappa_xy

    @property
    def principal_angle_deg(self) -> float:
        """Angle of the ``kappa_1`` direction from x, in (-45, 45] degrees."""
        return self.curvature.principal_angle_deg

    @property
    def curvature_alignment(self) -> str:
        """Axes, oblique or umbilic: whether the principal directions lie along x and y."""
        return self.curvature.alignment

    @property
    def self_contact(self) -> bool:
        """The sheet (or a quarter model's mirror image) passes through itself: not a physical state."""
        return self.contact.detected

    @property
    def self_contact_penetration(self) -> float:
        """Largest overlap of the sheet with itself (m); 0 without contact."""
        return self.contact.penetration

    @property
    def newton_iterations(self) -> int:
        """Newton iterations in all, continuation and the layer start included."""
        return self.newton.iterations

    @property
    def residual_history(self) -> list:
        """Residual norms of the reported Newton solve."""
        return self.newton.residual_history

    @property
    def continuation_steps(self) -> int:
        """0 for a direct solve."""
        return self.newton.continuation_steps

    @property
    def layer_start_iterations(self) -> int:
        """Iterations of the one-element-per-layer solve that started this one (0: none)."""
        return self.newton.layer_start_iterations

    @property
    def assembly_time_s(self) -> float:
        """Seconds assembling residuals and tangents."""
        return self.newton.assembly_time_s

    @property
    def linear_solve_time_s(self) -> float:
        """Seconds in the linear solver."""
        return self.newton.linear_solve_time_s

    @property
    def dofs(self) -> int:
        """Free displacement DOFs."""
        return self.mesh.dofs

    @property
    def symmetry(self) -> str:
        """Quarter or full model."""
        return self.mesh.symmetry

    @property
    def elements_per_side(self) -> int:
        """Elements per side of the full plate."""
        return self.mesh.elements_per_side

    @property
    def elements_per_layer(self) -> int:
        """Elements through each layer."""
        return self.mesh.elements_per_layer

    @property
    def element(self) -> str:
        """The element family."""
        return self.mesh.element

    @property
    def formulation(self) -> str:
        """``"displacement"`` or ``"mixed"`` (:mod:`fem3d.mixed`)."""
        return self.mesh.formulation

    @property
    def mesh_options(self) -> MeshOptions:
        """The :class:`fem3d.options.MeshOptions` that solve this mesh again (formulation resolved)."""
        return MeshOptions(elements_per_side=self.elements_per_side, elements_per_layer=self.elements_per_layer,
                           element=self.element, symmetry=self.symmetry, formulation=self.formulation)

    @property
    def stable(self) -> bool | None:
        """No negative direction of the full plate (None: not checked)."""
        return None if self.stability is None else self.stability.stable

    @property
    def negative_directions(self) -> int | None:
        """Negative directions of the full plate, counted by inertia over every reflection class."""
        return None if self.stability is None else self.stability.negative_directions

    @property
    def negative_directions_by_class(self) -> dict[str, int] | None:
        """``{"SS", "SA", "AS", "AA"}`` -> count (first letter: parity about ``x = 0``); None on a full mesh."""
        return None if self.stability is None else self.stability.by_class

    @property
    def lowest_eigenvalues(self) -> dict:
        """Lowest eigenvalue of ``K v = lambda M v`` per class (Pa/m^2), rigid motions excluded; {} unchecked."""
        return {} if self.stability is None else self.stability.lowest_eigenvalues()

    @property
    def volume_ratio_top(self) -> float:
        """``J`` at the centre of the top layer."""
        return self.volume_ratio_layers[-1]

    @property
    def volume_ratio_bottom(self) -> float:
        """``J`` at the centre of the bottom layer."""
        return self.volume_ratio_layers[0]

    def to_dict(self, surface: bool = False) -> dict[str, Any]:
        """JSON-ready dictionary of every measured quantity (SI units), flat: the keys of :data:`JSON_KEYS`.

        With ``surface=True`` it also holds ``"surface"``: :meth:`surface`'s arrays as lists.
        """
        out = {key: _plain(getattr(self, key)) for key in JSON_KEYS}
        out["profile_x"], out["profile_y"] = self.profile_x.to_dict(), self.profile_y.to_dict()
        if surface:
            out["surface"] = _plain(self.surface())
        return out

    def surface(self, resolution: int = 17) -> dict[str, Any]:
        """The deformed top face of the whole plate, for renderings coloured by ``J``.

        Parameters
        ----------
        resolution : int
            Grid points per side of the material grid on the top face.

        Returns
        -------
        dict
            ``"points"``: deformed positions (m), shape (resolution**2, 3), row-major in
            ``(X, Y)`` (:meth:`fem3d.mesh.PlateMesh.sample_grid`, mapped onto a disk or an
            ellipse); ``"volume_ratio"``: ``J`` at those points, shape (resolution**2,);
            ``"shape"``: ``(resolution, resolution)``.
        """
        from .fields import deformed_points

        pm = self.problem.plate_mesh
        top = pm.interfaces[-1]
        X, Y = pm.sample_grid(resolution)
        u = self.displacement / pm.length_scale
        # F by differences of the deformed positions: central in-plane (one-sided at the
        # edges), one-sided downwards through the thickness.
        d = 1e-4 * min(pm.half_extent)

        def pos(dx, dy, dz):
            Xs, Ys = pm.step_inside(X, Y, dx, dy)
            return deformed_points(self.problem, u, Xs, Ys, np.full_like(X, top + dz))

        span_x = pm.step_inside(X, Y, d, 0)[0] - pm.step_inside(X, Y, -d, 0)[0]
        span_y = pm.step_inside(X, Y, 0, d)[1] - pm.step_inside(X, Y, 0, -d)[1]
        F = np.stack([(pos(d, 0, 0) - pos(-d, 0, 0)) / span_x[:, None],
                      (pos(0, d, 0) - pos(0, -d, 0)) / span_y[:, None],
                      (pos(0, 0, 0) - pos(0, 0, -d)) / d], axis=-1)
        return {"points": pos(0, 0, 0) * pm.length_scale, "volume_ratio": np.linalg.det(F),
                "shape": (resolution, resolution)}

    def check_stability(self) -> "SteadyState":
        """Analyse the stability of a state solved with ``stability=False``; returns ``self``."""
        pm = self.problem.plate_mesh
        t0 = time.perf_counter()
        self.stability = analyse_stability(self.problem, self.displacement / pm.length_scale,
                                           eigenvalue_scale=self.problem.stress_scale / pm.length_scale**2)
        self.stability_time_s = time.perf_counter() - t0
        self.wall_time_s += self.stability_time_s
        return self

    def write_modes(self, path: str | os.PathLike[str], **options: Any) -> list[str]:
        """Write the unstable mode shapes to ``path`` (VTU) beside the displacement.

        Each mode is a point field ``mode_<class>_<i>`` (dimensionless, M-normalised;
        on a quarter model reflected into the whole plate by the parities of its class).
        A stable state gets the lowest mode of every class instead. ``options``
        (``reference``, ``full_plate``) as for :func:`fem3d.export.write_vtu`.

        Returns
        -------
        list of str
            The field names written, lowest eigenvalue first.
        """
        from .export import write_vtu

        verdict = self.stability
        if verdict is None:
            raise ParameterError("modes", path, "a state solved with stability=True")
        modes = [(name, lam, v) for name, lam, v in verdict.unstable_modes()]
        if not modes:
            modes = sorted(((c.name, float(c.eigenvalues[0]) * verdict.eigenvalue_scale, c.modes[:, 0])
                            for c in verdict.classes if len(c.eigenvalues)), key=lambda m: m[1])
        fields: dict[str, np.ndarray] = {}
        classes: dict[str, str] = {}
        count: dict[str, int] = {}
        for name, _, v in modes:
            count[name] = count.get(name, -1) + 1
            fields[f"mode_{name}_{count[name]}"] = v
            classes[f"mode_{name}_{count[name]}"] = name
        quarter = self.problem.plate_mesh.quarter
        write_vtu(path, self.problem, self.displacement, fields, field_classes=classes if quarter else None,
                  **options)
        return list(fields)

    def displacement_at(self, points: ArrayLike) -> NDArray[np.float64]:
        """Displacement (m), shape (n, 3), at dry material points (m), shape (n, 3).

        Points outside a quarter model's quadrant are obtained by the mirror
        symmetry that makes the quarter exact; this is the ``start`` of a
        warm-started solve on another mesh of the same plate.
        """
        return _displacement_at(self.problem, self.displacement / self.problem.plate_mesh.length_scale, points)

    def write_vtu(self, path: str | os.PathLike[str], **options: Any) -> None:
        """Write displacement (m), ``J`` and layer id to ``path`` (VTU), for every planform.

        A rectangle is written on a linear sub-mesh (2x2x2 trilinear cells per element), a disk
        or an ellipse as 27-node triquadratic hexahedra, one per element, so the outline stays
        the mesh's curve (:mod:`fem3d.export`). By default the whole plate (a quarter model
        reflected) at its deformed positions; ``options`` (``reference``, ``full_plate``) as for
        :func:`fem3d.export.write_vtu`.
        The file is written to a temporary name beside ``path`` and renamed, so
        an interrupted export never leaves a partial file.
        """
        from .export import write_vtu

        write_vtu(path, self.problem, self.displacement, **options)


def _plain(v):
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple, np.ndarray)):
        return [_plain(x) for x in v]
    if isinstance(v, (np.floating, np.integer, np.bool_)):
        return v.item()
    return v

def _displacement_at(problem, u, points):
    """Displacement (m), shape (n, 3), of the state ``u`` (full DOF vector, nondimensional) at dry points (m)."""
    from .fields import deformed_points

    ell = problem.plate_mesh.length_scale
    P = np.asarray(points, dtype=float) / ell
    return (deformed_points(problem, u, P[:, 0], P[:, 1], P[:, 2]) - P) * ell
