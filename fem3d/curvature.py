"""Curvature tensor of the deformed middle surface, by local least-squares fits.

The middle surface is the material surface ``Z = h/2``; its deformed image
``r(X, Y)`` is sampled on a patch around a point, each component is fitted by
a polynomial in ``(X, Y)``, and the curvatures follow from the first and second
fundamental forms of the fitted parametrisation at the point. Parametric
fitting needs no height function, so it is unaffected by the plate's rigid
rotation.

The geometry is separate from the finite elements: :func:`surface_curvature`
and :func:`midline_curvature` take any callable ``points(X, Y) -> (n, 3)``
(tested on analytic surfaces); :func:`fit_curvature` and
:func:`fit_midline_curvature` apply them to a finite-element solution.

Frame and sign convention (docs/theory.md §1): ``n`` is the upward normal
``r_X x r_Y / |r_X x r_Y|``; the tangent map ``[r_X r_Y]`` from the dry plane
to the tangent plane factors as ``R U`` (polar decomposition: ``U`` a
symmetric stretch, ``R`` a rotation), and ``e_x = R E_X``, ``e_y = R E_Y = n x e_x``
are the material axes carried over by the rotation alone. Without in-plane
shear (``r_X . r_Y = 0``: every point of the mid-lines of a plate with
mirror symmetry) ``e_x = r_X / |r_X|``; under shear ``r_X`` is not a
symmetric reference: a square with fibres at 45 degrees swells into a rhombus
whose deformed x and y directions are 135 degrees apart, and only the rotated
frame shows its symmetry about the diagonal (``kappa_xx = kappa_yy``,
principal directions at 45 degrees). A curvature is positive where the
surface is concave towards +z (centre lower than edges). Everything here is
nondimensional (lengths in units of the plate width ``L2``); :meth:`SurfaceCurvature.scaled`
converts to SI.

Examples
--------
A cylinder of curvature 2 rolled about the diagonal of the material square:

>>> import numpy as np
>>> def roll(X, Y, k=2.0, c=np.cos(np.pi / 4), s=np.sin(np.pi / 4)):
...     xi, eta = c * X + s * Y, -s * X + c * Y
...     return np.column_stack([np.sin(k * xi) / k * c - eta * s, np.sin(k * xi) / k * s + eta * c,
...                             (1 - np.cos(k * xi)) / k])
>>> c = surface_curvature(roll, (0.5, 0.5))
>>> [round(v, 4) + 0.0 for v in (c.kappa_1, c.kappa_2, c.kappa_xx, c.kappa_yy, c.kappa_xy)]
[2.0, 0.0, 1.0, 1.0, 1.0]
>>> c.principal_angle_deg, c.alignment, c.aligned
(45.0, 'oblique', False)
"""

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.polynomial import legendre
from numpy.typing import ArrayLike, NDArray

from platetheory.errors import ParameterError

from .fields import MID_SURFACES, deformed_points_map, mid_surface_points

if TYPE_CHECKING:
    from .assembly import SwellingProblem

__all__ = ["SurfaceCurvature", "CurvatureProfile", "MidlineCurvature", "ALIGNMENT_TOLERANCE_DEG",
           "UMBILIC_TOLERANCE", "DIAGONAL_TIE_DEG", "PATCH_BENDING",
           "surface_curvature", "midline_curvature", "fit_curvature", "fit_midline_curvature", "fe_curvature",
           "held_patch_curvature", "curvature_tensor_derivative"]

#: Principal directions within this angle (degrees) of e_x and e_y count as "along x / along y".
ALIGNMENT_TOLERANCE_DEG = 1.0
#: ``|kappa_1 - kappa_2| <= UMBILIC_TOLERANCE max|kappa|``: every direction is principal (a sphere point).
UMBILIC_TOLERANCE = 1e-4
#: Principal directions within this angle (degrees) of the diagonals are treated as exactly diagonal.
DIAGONAL_TIE_DEG = 1e-2
#: Largest bending angle ``max|kappa| * radius`` (rad) a fit patch may span (see :func:`surface_curvature`).
PATCH_BENDING = 1.0
#: A surface given by its points: ``points(X, Y) -> (n, 3)`` deformed positions of the material points.
SurfacePoints = Callable[[NDArray[np.float64], NDArray[np.float64]], ArrayLike]


@dataclass(frozen=True)
class SurfaceCurvature:
    """Curvature tensor at one point (nondimensional: multiply by ``1/L2``, or use :meth:`scaled`).

    Attributes
    ----------
    kappa_1, kappa_2 : float
        Principal curvatures. ``kappa_1`` belongs to the principal direction
        closer to ``e_x``: its angle from ``e_x`` lies in (-45, 45] degrees.
        At a tie (directions within :data:`DIAGONAL_TIE_DEG` of the diagonals)
        ``kappa_1`` is the curvature along ``e_x + e_y`` (angle +45).
    gaussian, mean : float
        ``kappa_1 kappa_2`` and ``(kappa_1 + kappa_2) / 2``.
    kappa_xx, kappa_yy, kappa_xy : float
        Components of the curvature tensor (second fundamental form) in the
        orthonormal frame ``(e_x, e_y)`` of the deformed tangent plane (module docstring).
    principal_angle_deg : float
        Angle of the ``kappa_1`` direction from ``e_x`` towards ``e_y``, in (-45, 45];
        0 at an umbilic.
    alignment : {"axes", "oblique", "umbilic"}
        ``"axes"``: the principal directions are within :data:`ALIGNMENT_TOLERANCE_DEG`
        of ``e_x, e_y``; ``"umbilic"``: the principal curvatures agree to
        :data:`UMBILIC_TOLERANCE` (every direction is principal); else ``"oblique"``.
    patch_radius : (float, float) or None
        Half-widths along X and Y of the fit patch used (None for :func:`fe_curvature`).
    patch_bending : float or None
        Estimated largest bending angle across the patch, ``max|kappa| * max(patch_radius)``
        (rad); above :data:`PATCH_BENDING` only where the patch reached its smallest size.
    """

    kappa_1: float
    kappa_2: float
    gaussian: float
    mean: float
    kappa_xx: float
    kappa_yy: float
    kappa_xy: float
    principal_angle_deg: float
    alignment: str
    patch_radius: tuple[float, ...] | None = None
    patch_bending: float | None = None

    @property
    def aligned(self) -> bool:
        """True when "kappa_1 along x, kappa_2 along y" is a correct description."""
        return self.alignment != "oblique"

    def scaled(self, length: float) -> "SurfaceCurvature":
        """The same curvatures in SI units for a length scale ``length`` (m): 1/m, 1/m^2, m."""
        inv = 1.0 / length
        return replace(self, kappa_1=self.kappa_1 * inv, kappa_2=self.kappa_2 * inv, gaussian=self.gaussian * inv**2,
                       mean=self.mean * inv, kappa_xx=self.kappa_xx * inv, kappa_yy=self.kappa_yy * inv,
                       kappa_xy=self.kappa_xy * inv,
                       patch_radius=None if self.patch_radius is None else tuple(r * length for r in self.patch_radius))


@dataclass(frozen=True)
class CurvatureProfile:
    """Curvature along one mid-line of the plate, from the centre (``s = 0``) to the edge.

    Attributes
    ----------
    axis : {"x", "y"}
        The mid-line ``Y = 0`` ("x") or ``X = 0`` ("y").
    s : ndarray
        Dry (material) coordinate of the stations along the line; the last is the plate edge.
    curvatures : tuple of SurfaceCurvature
        The curvature tensor at each station.
    """

    axis: str
    s: np.ndarray
    curvatures: tuple

    def _values(self, name):
        return np.array([getattr(c, name) for c in self.curvatures])

    kappa_xx = property(lambda self: self._values("kappa_xx"), doc="``kappa_xx`` at the stations.")
    kappa_yy = property(lambda self: self._values("kappa_yy"), doc="``kappa_yy`` at the stations.")
    kappa_xy = property(lambda self: self._values("kappa_xy"), doc="``kappa_xy`` at the stations.")
    kappa_1 = property(lambda self: self._values("kappa_1"), doc="``kappa_1`` at the stations.")
    kappa_2 = property(lambda self: self._values("kappa_2"), doc="``kappa_2`` at the stations.")
    centre = property(lambda self: self.curvatures[0], doc="The :class:`SurfaceCurvature` at the centre.")
    edge = property(lambda self: self.curvatures[-1], doc="The :class:`SurfaceCurvature` at the plate edge.")

    def scaled(self, length: float) -> "CurvatureProfile":
        """The profile in SI units (stations in m, curvatures in 1/m) for a length scale ``length`` (m)."""
        return CurvatureProfile(self.axis, self.s * length, tuple(c.scaled(length) for c in self.curvatures))

    def to_dict(self) -> dict[str, list[float]]:
        """JSON-ready lists: ``s``, the tensor components, principal values and angles at the stations."""
        names = ("kappa_xx", "kappa_yy", "kappa_xy", "kappa_1", "kappa_2", "principal_angle_deg")
        return {"s": self.s.tolist(), **{name: self._values(name).tolist() for name in names}}


@dataclass(frozen=True)
class MidlineCurvature:
    """Curvature profiles along both mid-lines: ``x`` (``Y = 0``) and ``y`` (``X = 0``)."""

    x: CurvatureProfile
    y: CurvatureProfile

    def scaled(self, length: float) -> "MidlineCurvature":
        """Both profiles in SI units (see :meth:`CurvatureProfile.scaled`)."""
        return MidlineCurvature(self.x.scaled(length), self.y.scaled(length))


def _exponents(degree):
    return [(i, j) for d in range(degree + 1) for i in range(d + 1) for j in [d - i]]


def _patch_grid(centre, rho, half_extent, samples, planform="rectangle"):
    """Sample grid of the patch of half-widths ``rho`` around ``centre``, clipped to the plate.

    On a disk or an ellipse (semi-axes ``half_extent``) each line of samples across
    the direction in which the centre is nearer the outline is clipped to the
    ellipse: the patch of a station on the outline narrows towards it, its last
    line of samples shrinking to the station itself. Returns ``(gx, gy, straight)``,
    ``straight`` the grid axis along which the sample lines are straight in the
    plate (None: both).
    """
    (X0, Y0), (rx, ry), (a, b) = centre, rho, half_extent
    xs = np.linspace(max(X0 - rx, -a), min(X0 + rx, a), samples)
    ys = np.linspace(max(Y0 - ry, -b), min(Y0 + ry, b), samples)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    if planform == "rectangle":
        return gx, gy, None
    if abs(X0) / a >= abs(Y0) / b:
        lim = b * np.sqrt(np.clip(1.0 - (xs / a) ** 2, 0.0, None))[:, None]
        lo, hi = np.clip(ys[0], -lim, lim), np.clip(ys[-1], -lim, lim)
        return gx, lo + (hi - lo) * np.linspace(0.0, 1.0, samples)[None, :], 1
    lim = a * np.sqrt(np.clip(1.0 - (ys / b) ** 2, 0.0, None))[None, :]
    lo, hi = np.clip(xs[0], -lim, lim), np.clip(xs[-1], -lim, lim)
    return lo + (hi - lo) * np.linspace(0.0, 1.0, samples)[:, None], gy, 0


def _three_point_bending(r, straight=None):
    """Largest curvature of circles through three samples along the rows, columns and diagonals of ``r``.

    With ``straight`` (0 or 1) only along that grid axis: the other lines of a patch
    clipped to a curved outline bend in the plate itself.

    Three points fix a circle whose inverse radius ``2 |(q - p) x (s - q)| / (|q - p| |s - q| |s - p|)``
    is exact on any circle whatever the spacing, so this sees bending that a polynomial fit
    cannot represent. A curve on a surface curves at least as much as the surface does in its
    direction. The samples are taken half and a quarter of the patch apart: neighbouring
    samples would also see the slope jumps of a C0 finite-element field at element faces.
    """
    n = r.shape[0]
    out = 0.0
    for k in {max(1, (n - 1) // 4), max(1, (n - 1) // 2)}:
        lines = [(r[:-2 * k], r[k:n - k], r[2 * k:]), (r[:, :-2 * k], r[:, k:n - k], r[:, 2 * k:]),
                 (r[:-2 * k, :-2 * k], r[k:n - k, k:n - k], r[2 * k:, 2 * k:]),
                 (r[:-2 * k, 2 * k:], r[k:n - k, k:n - k], r[2 * k:, :-2 * k])]
        for p, q, s in lines if straight is None else lines[straight:straight + 1]:
            d1, d2, d3 = q - p, s - q, s - p
            num = 2.0 * np.linalg.norm(np.cross(d1, d2), axis=-1)
            den = np.linalg.norm(d1, axis=-1) * np.linalg.norm(d2, axis=-1) * np.linalg.norm(d3, axis=-1)
            with np.errstate(divide="ignore", invalid="ignore"):
                k3 = num / den
            out = max(out, float(np.max(k3, initial=0.0, where=np.isfinite(k3))))
    return out


def _legendre_derivatives(sigma, degree):
    """``P_i^(m)(sigma)`` for ``m = 0, 1, 2`` and ``i <= degree``, shape (3, degree + 1)."""
    eye = np.eye(degree + 1)  # column i: the coefficients of P_i
    return np.array([legendre.legval(sigma, legendre.legder(eye, m)) for m in range(3)])


def _fit_patches(points, centres, radii, half_extent, degree, samples, planform):
    """Fit every patch (one ``points`` call for all); returns curvatures and bending estimates.

    The basis is the products ``P_i(sigma_x) P_j(sigma_y)``, ``i + j <= degree``, of Legendre
    polynomials of the coordinates mapped onto [-1, 1] over the sampled (possibly clipped)
    patch: nearly orthogonal on the sample grid, so the normal equations are well conditioned
    and cost a small fraction of an SVD-based least-squares solve.
    """
    grids = [_patch_grid(c, rho, half_extent, samples, planform) for c, rho in zip(centres, radii)]
    X = np.concatenate([g[0].ravel() for g in grids])
    Y = np.concatenate([g[1].ravel() for g in grids])
    r_all = np.asarray(points(X, Y), dtype=float).reshape(len(grids), samples, samples, 3)
    out = []
    for (gx, gy, straight), r, centre in zip(grids, r_all, centres):
        derivatives = _patch_weights(gx, gy, centre, degree).T @ r.reshape(-1, 3)   # (5, 3)
        out.append((_from_fundamental_forms(*derivatives), _three_point_bending(r, straight)))
    return out


# the derivatives of r a fit gives at the point, in the argument order of _from_fundamental_forms
_DERIVATIVES = ((1, 0), (0, 1), (2, 0), (1, 1), (0, 2))


def _patch_weights(gx, gy, centre, degree):
    """The weights ``W`` (samples, 5) with ``W.T @ r`` the fit's ``r_X, r_Y, r_XX, r_XY, r_YY`` at ``centre``.

    The fit is linear in the samples ``r``: coefficients ``(V^T V)^-1 V^T r``, derivatives of the basis
    at the point times those.
    """
    exps = np.array(_exponents(degree))
    i, j = exps[:, 0], exps[:, 1]
    (x0, x1), (y0, y1), (X0, Y0) = (gx.min(), gx.max()), (gy.min(), gy.max()), centre
    sx, sy = 2.0 / (x1 - x0), 2.0 / (y1 - y0)  # d sigma / dX, d sigma / dY
    V = legendre.legvander(sx * (gx.ravel() - x0) - 1.0, degree)[:, i] * legendre.legvander(
        sy * (gy.ravel() - y0) - 1.0, degree)[:, j]
    dx, dy = _legendre_derivatives(sx * (X0 - x0) - 1.0, degree), _legendre_derivatives(sy * (Y0 - y0) - 1.0, degree)
    rows = np.array([dx[mx, i] * dy[my, j] * sx**mx * sy**my for mx, my in _DERIVATIVES])   # (5, terms)
    return V @ np.linalg.solve(V.T @ V, rows.T)


def _adaptive_fits(points, centres, half_extent, radius, degree, samples, adaptive, min_radius, bending,
                   planform="rectangle"):
    a, b = half_extent
    if radius is None:
        rho0 = np.array([0.5 * a, 0.5 * b])
    elif np.ndim(radius) == 0 and float(radius) > 0:
        rho0 = np.full(2, float(radius))
    else:
        raise ParameterError("radius", radius, "a positive patch half-width")
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 3:
        raise ParameterError("samples", samples, "an integer >= 3")
    if isinstance(degree, bool) or not isinstance(degree, (int, np.integer)) or not 2 <= degree < samples:
        raise ParameterError("degree", degree, f"an integer in [2, samples - 1 = {samples - 1}]")
    if not bending > 0:
        raise ParameterError("bending", bending, "a positive angle (rad)")
    floor = np.minimum(np.broadcast_to(np.asarray(min_radius, dtype=float), (2,)), rho0)
    radii = [rho0.copy() for _ in centres]
    results = [None] * len(centres)
    todo = list(range(len(centres)))
    for _ in range(40):
        fits = _fit_patches(points, [centres[i] for i in todo], [radii[i] for i in todo], half_extent, degree,
                            samples, planform)
        again = []
        for i, (curv, k3) in zip(todo, fits):
            rho = radii[i]
            # A fit over too wide a patch can return any curvature, so it only confirms the
            # three-point estimate; the shrink factor comes from the latter.
            spans = max(k3, abs(curv.kappa_1), abs(curv.kappa_2)) * rho.max()
            results[i] = replace(curv, patch_radius=tuple(float(v) for v in rho), patch_bending=float(spans))
            if adaptive and spans > bending * (1 + 1e-9) and (rho > floor).any():
                # Shrink to the bound, and by at least 30 %, so that the loop ends.
                radii[i] = np.maximum(floor, min(0.7, bending / max(k3 * rho.max(), 1e-300)) * rho)
                again.append(i)
        todo = again
        if not todo:
            break
    return results


def surface_curvature(points: SurfacePoints, half_extent: tuple[float, float], X0: float = 0.0, Y0: float = 0.0,
                      radius: float | None = None, degree: int = 6, samples: int = 13, *, adaptive: bool = True,
                      min_radius: float | tuple[float, float] = 0.0,
                      bending: float = PATCH_BENDING, planform: str = "rectangle") -> SurfaceCurvature:
    """Curvature tensor at material point ``(X0, Y0)`` of the surface ``points(X, Y)``.

    Each component of ``r(X, Y)`` is fitted by a polynomial of total degree
    ``degree`` on a ``samples x samples`` grid over the rectangular patch
    around the point, clipped to the plate (one-sided at an edge); the tensor
    follows from the fit's first and second derivatives at the point.

    The patch adapts to the bending: a degree-6 polynomial cannot follow a
    patch that turns through several radians (over the fixed default patch a
    cylinder with ``kappa L2 = 10`` rolled about the diagonal is 3.3 % off, one
    with ``kappa L2 = 20`` off by a factor 3). After each fit the largest
    curvature over the patch is estimated (the larger of the fit's principal
    curvatures and of the circles through samples a quarter and half a patch
    apart along every grid line and diagonal) and, while it times the larger
    half-width exceeds ``bending``, the patch shrinks to meet the bound (by at
    least 30 %) and is refitted.

    Parameters
    ----------
    points : callable
        ``points(X, Y) -> ndarray (n, 3)``: deformed positions of the material
        points ``(X[i], Y[i])``, nondimensional.
    half_extent : tuple of float
        Half-sides ``(a, b)`` of the material rectangle ``[-a, a] x [-b, b]``, or the
        semi-axes of the material ellipse.
    X0, Y0 : float
        Material coordinates of the point.
    radius : float, optional
        Largest patch half-width, the same along X and Y. Default: half of each
        half-side (``(a/2, b/2)``), so a narrow strip is sampled along its length.
    degree : int
        Total degree of the fitted polynomials, in [2, samples - 1].
    samples : int
        Sample points per patch side.
    adaptive : bool
        Shrink the patch to the bending bound (False: use ``radius`` as given).
    min_radius : float or (float, float)
        Smallest patch half-widths (along X, Y) the adaptation may use.
    bending : float
        Largest ``max|kappa| * max(radius)`` (rad), :data:`PATCH_BENDING` by default:
        at 1.0 the degree-6 fit of circular rolls up to ``kappa L2 = 50``, along any
        direction, is exact to 4e-5 relative, and of rolls with ``kappa = k0 (1 + X^2)``
        to 3e-5 (docs/curvature.md).

    planform : {"rectangle", "disk", "ellipse"}
        The plate's outline: on a disk or an ellipse the patch stays inside the
        ellipse of semi-axes ``half_extent`` (:func:`_patch_grid`).

    Returns
    -------
    SurfaceCurvature

    Raises
    ------
    ParameterError
        Non-positive ``radius`` or ``bending``, ``samples`` below 3, or ``degree`` outside [2, samples - 1].
    """
    return _adaptive_fits(points, [(float(X0), float(Y0))], half_extent, radius, degree, samples, adaptive,
                          min_radius, bending, planform)[0]


def midline_curvature(points: SurfacePoints, half_extent: tuple[float, float], stations: int = 9,
                      radius: float | None = None, degree: int = 6, samples: int = 13, *,
                      min_radius: float | tuple[float, float] = 0.0,
                      bending: float = PATCH_BENDING, planform: str = "rectangle") -> MidlineCurvature:
    """Curvature tensor along both mid-lines, centre to edge, with adaptive patches.

    Stations are evenly spaced on ``[0, a]`` along ``Y = 0`` and on ``[0, b]``
    along ``X = 0``; the last station is on the plate edge, where the patch is
    one-sided. Only the positive halves are sampled: a layered plate is
    mapped onto itself by the half-turn about the z axis, whatever its fibre
    directions, so a state with that symmetry has the same profile on both halves.
    Other arguments as :func:`surface_curvature`.

    Returns
    -------
    MidlineCurvature

    Examples
    --------
    The paraboloid ``z = X^2 / 2 + Y^2``, where ``kappa_xx = (1 + X^2)^(-3/2)`` on ``Y = 0``
    and ``kappa_yy = 2 (1 + 4 Y^2)^(-3/2)``, ``kappa_xx = (1 + 4 Y^2)^(-1/2)`` on ``X = 0``:

    >>> m = midline_curvature(lambda X, Y: np.column_stack([X, Y, 0.5 * X**2 + Y**2]), (0.5, 0.5), stations=3)
    >>> m.x.s.tolist(), np.round(m.x.kappa_xx, 4).tolist(), np.round(m.y.kappa_yy, 4).tolist()
    ([0.0, 0.25, 0.5], [1.0, 0.9131, 0.7155], [2.0, 1.4311, 0.7071])
    >>> m.x.edge.alignment, m.y.edge.alignment, m.x.centre is m.y.centre
    ('axes', 'umbilic', True)
    """
    if isinstance(stations, bool) or not isinstance(stations, (int, np.integer)) or stations < 2:
        raise ParameterError("stations", stations, "an integer >= 2")
    a, b = half_extent
    sx, sy = np.linspace(0.0, a, stations), np.linspace(0.0, b, stations)
    centres = [(s, 0.0) for s in sx] + [(0.0, s) for s in sy[1:]]
    fits = _adaptive_fits(points, centres, half_extent, radius, degree, samples, True, min_radius, bending, planform)
    along_x = tuple(fits[:stations])
    return MidlineCurvature(CurvatureProfile("x", sx, along_x),
                            CurvatureProfile("y", sy, (fits[0],) + tuple(fits[stations:])))


def _element_size(problem):
    """Largest in-plane element sizes ``(hx, hy)``."""
    return tuple(float(v) for v in problem.plate_mesh.element_extents().max(axis=0))


def fit_curvature(problem: "SwellingProblem", u: NDArray[np.float64], X0: float = 0.0, Y0: float = 0.0,
                  radius: float | None = None, degree: int = 6, samples: int = 13,
                  adaptive: bool = True, surface: str = "material") -> SurfaceCurvature:
    """Curvature tensor of the deformed middle surface at material point ``(X0, Y0)``.

    :func:`surface_curvature` applied to the finite-element solution, with the
    patch never smaller than one in-plane element (a smaller patch would see
    only one element's quadratic field).

    Parameters
    ----------
    problem : fem3d.assembly.SwellingProblem
    u : ndarray, shape (ndofs,)
    X0, Y0 : float
        Nondimensional material coordinates of the point.
    radius : float, optional
        Largest half-width of the square sampling patch (nondimensional), clipped to
        the plate. Default: half of each half-side.
    degree : int
        Total degree of the fitted polynomials (>= 2).

    The defaults were chosen on the appendix B case: the curvature of a
    sphere-like bilayer varies by a factor 1.5 across the plate, so a
    quadratic fit is biased by its patch; degree 6 over half the
    half-side agrees with an independent high-order value (``comparison.paper.K_REFERENCE``)
    to 0.05 % on a fine mesh. That plate bends through 0.1 rad over the patch,
    far below :data:`PATCH_BENDING`, so the adaptation leaves it alone.
    samples : int
        Sample points per patch side.
    adaptive : bool
        Shrink the patch on strongly bent states (:func:`surface_curvature`).
    surface : {"material", "geometric"}
        The material surface at mid dry thickness (the default, :func:`mid_surface_points`) or
        the geometric middle surface of the swollen plate (:func:`geometric_mid_surface_points`).

    Returns
    -------
    SurfaceCurvature
        In 1/L2 units.
    """
    pm = problem.plate_mesh
    if surface not in MID_SURFACES:
        raise ParameterError("surface", surface, " or ".join(MID_SURFACES))
    points = MID_SURFACES[surface]
    return surface_curvature(lambda X, Y: points(problem, u, X, Y), pm.half_extent, X0, Y0, radius,
                             degree, samples, adaptive=adaptive, min_radius=_element_size(problem),
                             planform=pm.planform)


def held_patch_curvature(problem: "SwellingProblem", u: NDArray[np.float64], radius: tuple[float, float],
                         X0: float = 0.0, Y0: float = 0.0, degree: int = 6, samples: int = 13) -> SurfaceCurvature:
    """:func:`fit_curvature` (material surface) on the patch of half-widths ``radius`` (nondimensional),
    without adapting it: the measure :func:`curvature_tensor_derivative` differentiates."""
    pm = problem.plate_mesh
    curv, _ = _fit_patches(lambda X, Y: mid_surface_points(problem, u, X, Y), [(float(X0), float(Y0))],
                           [np.asarray(radius, dtype=float)], pm.half_extent, degree, samples, pm.planform)[0]
    return replace(curv, patch_radius=tuple(float(r) for r in radius))


def curvature_tensor_derivative(problem: "SwellingProblem", u: NDArray[np.float64], radius: tuple[float, float],
                                X0: float = 0.0, Y0: float = 0.0, degree: int = 6,
                                samples: int = 13) -> NDArray[np.float64]:
    """Derivative of ``(kappa_xx, kappa_yy, kappa_xy)`` of :func:`held_patch_curvature` with respect to the
    full DOF vector ``u``, shape (3, ndofs), nondimensional.

    On the patch of half-widths ``radius`` (nondimensional: the one a fit chose, its ``patch_radius``)
    the fit is linear in the samples (:func:`_patch_weights`), the samples affine in ``u``
    (:func:`~fem3d.fields.deformed_points_map`), and only the tensor's algebra in the fitted
    derivatives is nonlinear: its 15 partial derivatives by central differences.
    """
    pm = problem.plate_mesh
    gx, gy, _ = _patch_grid((X0, Y0), radius, pm.half_extent, samples, pm.planform)
    X, Y = gx.ravel(), gy.ravel()
    base, M = deformed_points_map(problem, X, Y, np.full_like(X, pm.mid_height))
    W = _patch_weights(gx, gy, (X0, Y0), degree)                                   # (n, 5)
    d = W.T @ (base + (M @ u).reshape(-1, 3))                                    # (5, 3)
    partial = np.empty((3, 5, 3))
    for m in range(5):
        for c in range(3):
            h = 1e-6 * max(1.0, float(np.abs(d[m]).max()))
            up, down = d.copy(), d.copy()
            up[m, c] += h
            down[m, c] -= h
            tensors = [_from_fundamental_forms(*e) for e in (up, down)]
            partial[:, m, c] = [(getattr(tensors[0], k) - getattr(tensors[1], k)) / (2 * h)
                                for k in ("kappa_xx", "kappa_yy", "kappa_xy")]
    weights = np.einsum("kmc,nm->knc", partial, W).reshape(3, -1)                # on the samples' coordinates
    return np.asarray((M.T @ weights.T).T)


def fit_midline_curvature(problem: "SwellingProblem", u: NDArray[np.float64], stations: int = 9) -> MidlineCurvature:
    """Curvature along both mid-lines of the deformed middle surface (:func:`midline_curvature`).

    Returns
    -------
    MidlineCurvature
        Nondimensional (``.scaled(L2)`` for SI).
    """
    pm = problem.plate_mesh
    return midline_curvature(lambda X, Y: mid_surface_points(problem, u, X, Y), pm.half_extent, stations,
                             min_radius=_element_size(problem), planform=pm.planform)


def fe_curvature(problem: "SwellingProblem", u: NDArray[np.float64], X0: float = 0.0,
                 Y0: float = 0.0) -> SurfaceCurvature:
    """Principal curvatures from the finite-element field's own derivatives at ``(X0, Y0)``.

    ``r_X`` and ``r_Y`` are the exact FE gradients; their derivatives come from
    three-point one-sided differences inside the element at the +x, +y side of
    the point, exact for the element's polynomial (quadratic in each
    direction). Second derivatives of a quadratic FE field converge only
    linearly with the mesh size: this is a cross-check of :func:`fit_curvature`,
    not a replacement.
    """
    hx, hy = problem.plate_mesh.element_extents().min(axis=0)
    z = problem.plate_mesh.mid_height
    inside = np.array([X0 + 0.5 * hx, Y0 + 0.5 * hy, z])
    d = 0.25 * min(hx, hy)

    stencil = np.array([[0, 0], [d, 0], [2 * d, 0], [0, d], [0, 2 * d]])
    F = problem.deformation_gradient_at(u, np.column_stack([X0 + stencil[:, 0], Y0 + stencil[:, 1],
                                                            np.full(len(stencil), z)]), inside)
    (rX, rY), (rX1, _), (rX2, _), (rXy1, rY1), (rXy2, rY2) = ((f[:, 0], f[:, 1]) for f in F)
    one_sided = lambda f0, f1, f2: (-3.0 * f0 + 4.0 * f1 - f2) / (2.0 * d)  # noqa: E731
    return _from_fundamental_forms(rX, rY, one_sided(rX, rX1, rX2), one_sided(rX, rXy1, rXy2),
                                   one_sided(rY, rY1, rY2))


def _from_fundamental_forms(rX, rY, rXX, rXY, rYY):
    """Curvature tensor from the derivatives of a parametrisation ``r(X, Y)`` at a point."""
    n = np.cross(rX, rY)
    n /= np.linalg.norm(n)
    t1 = rX / np.linalg.norm(rX)
    t2 = np.cross(n, t1)
    # The tangent map in the orthonormal frame (t1, t2): r_X = J[:, 0], r_Y = J[:, 1].
    J = np.array([[t1 @ rX, t1 @ rY], [t2 @ rX, t2 @ rY]])
    second = np.array([[rXX @ n, rXY @ n], [rXY @ n, rYY @ n]])
    Jinv = np.linalg.inv(J)
    # (e_x, e_y) = R (E_X, E_Y), R the rotation of the polar decomposition J = R U.
    w = np.arctan2(J[1, 0] - J[0, 1], J[0, 0] + J[1, 1])
    Q = np.array([[np.cos(w), -np.sin(w)], [np.sin(w), np.cos(w)]])
    C = Q.T @ Jinv.T @ second @ Jinv @ Q
    kxx, kyy, kxy = float(C[0, 0]), float(C[1, 1]), 0.5 * float(C[0, 1] + C[1, 0])
    mean = 0.5 * (kxx + kyy)
    half_diff = np.hypot(0.5 * (kxx - kyy), kxy)
    scale = max(abs(mean) + half_diff, 1e-300)
    if half_diff <= 0.5 * UMBILIC_TOLERANCE * scale:
        k1 = k2 = mean
        angle, alignment = 0.0, "umbilic"
    else:
        theta = 0.5 * np.degrees(np.arctan2(2.0 * kxy, kxx - kyy))  # direction of the larger curvature
        if abs(abs(theta) - 45.0) <= DIAGONAL_TIE_DEG:
            angle = 45.0
        else:
            angle = theta if abs(theta) < 45.0 else theta - np.copysign(90.0, theta)
        t = np.radians(angle)
        k1 = kxx * np.cos(t) ** 2 + 2.0 * kxy * np.sin(t) * np.cos(t) + kyy * np.sin(t) ** 2
        k2 = 2.0 * mean - k1
        alignment = "axes" if abs(angle) <= ALIGNMENT_TOLERANCE_DEG else "oblique"
    return SurfaceCurvature(float(k1), float(k2), float(k1 * k2), float(mean), kxx, kyy, kxy, float(angle),
                            alignment)
