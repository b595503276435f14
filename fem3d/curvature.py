"""Principal curvatures of the deformed middle surface, by local least-squares fits.

The middle surface is the material surface ``Z = h/2``; its deformed image
``r(X, Y)`` is sampled on a patch around a point, each component is fitted by
a polynomial in ``(X, Y)``, and the curvatures follow from the first and second
fundamental forms of the fitted parametrisation at the point. Parametric
fitting needs no height function and no choice of frame, so it is unaffected
by the plate's rigid rotation.

Sign convention (notes §1): with the upward normal ``r_X x r_Y``, a curvature
is positive where the surface is concave towards +z (centre lower than edges).
"""

from dataclasses import dataclass

import numpy as np

__all__ = ["SurfaceCurvature", "deformed_points", "mid_surface_points", "fit_curvature", "fe_curvature"]


@dataclass(frozen=True)
class SurfaceCurvature:
    """Curvatures at one point (nondimensional: multiply by ``1/L2``).

    ``kappa_1`` belongs to the principal direction closer to x, ``kappa_2``
    to the one closer to y.
    """

    kappa_1: float
    kappa_2: float
    gaussian: float
    mean: float


def deformed_points(problem, u, X, Y, Z):
    """Deformed positions of the material points ``(X, Y, Z)`` (nondimensional).

    For a quarter model, points with ``X < 0`` or ``Y < 0`` are obtained by
    the reflections that make the quarter exact.

    Parameters
    ----------
    problem : fem3d.assembly.SwellingProblem
    u : ndarray, shape (ndofs,)
    X, Y, Z : ndarray, shape (n,)

    Returns
    -------
    ndarray, shape (n, 3)
    """
    pm = problem.plate_mesh
    sx = np.where(X < 0, -1.0, 1.0) if pm.quarter else np.ones_like(X)
    sy = np.where(Y < 0, -1.0, 1.0) if pm.quarter else np.ones_like(Y)
    pts = np.vstack([X * sx, Y * sy, Z])
    disp = problem.basis.probes(pts) @ u.reshape(-1, 3)
    disp[:, 0] *= sx
    disp[:, 1] *= sy
    return np.column_stack([X, Y, Z]) + disp


def mid_surface_points(problem, u, X, Y):
    """Deformed positions of the middle-surface material points ``(X, Y, h/2)``, shape (n, 3)."""
    return deformed_points(problem, u, X, Y, np.full_like(X, problem.plate_mesh.mid_height))


def _exponents(degree):
    return [(i, j) for d in range(degree + 1) for i in range(d + 1) for j in [d - i]]


def fit_curvature(problem, u, X0=0.0, Y0=0.0, radius=None, degree=6, samples=13):
    """Principal curvatures of the deformed middle surface at material point ``(X0, Y0)``.

    Parameters
    ----------
    problem : fem3d.assembly.SwellingProblem
    u : ndarray, shape (ndofs,)
    X0, Y0 : float
        Nondimensional material coordinates of the point.
    radius : float, optional
        Half-width of the square sampling patch (nondimensional), clipped to
        the plate. Default: half the smaller half-side.
    degree : int
        Total degree of the fitted polynomials (>= 2).

    The defaults were chosen on the appendix B case: the curvature of a
    sphere-like bilayer varies by a factor 1.5 across the plate, so a
    quadratic fit is biased by its patch; degree 6 over half the
    half-side agrees with an independent high-order value (K = 1456.35 1/m^2)
    to 0.05 % on a fine mesh.
    samples : int
        Sample points per patch side.

    Returns
    -------
    SurfaceCurvature
        In 1/L2 units.
    """
    a, b = problem.plate_mesh.half_extent
    rho = 0.5 * min(a, b) if radius is None else radius
    xs = np.linspace(max(X0 - rho, -a), min(X0 + rho, a), samples)
    ys = np.linspace(max(Y0 - rho, -b), min(Y0 + rho, b), samples)
    X, Y = (v.ravel() for v in np.meshgrid(xs, ys, indexing="ij"))
    r = mid_surface_points(problem, u, X, Y)
    dx, dy = X - X0, Y - Y0
    exps = _exponents(degree)
    V = np.column_stack([dx**i * dy**j for i, j in exps])
    coef, *_ = np.linalg.lstsq(V, r, rcond=None)
    c = {e: coef[k] for k, e in enumerate(exps)}
    return _from_fundamental_forms(c[(1, 0)], c[(0, 1)], 2.0 * c[(2, 0)], c[(1, 1)], 2.0 * c[(0, 2)])


def fe_curvature(problem, u, X0=0.0, Y0=0.0):
    """Principal curvatures from the finite-element field's own derivatives at ``(X0, Y0)``.

    ``r_X`` and ``r_Y`` are the exact FE gradients; their derivatives come from
    three-point one-sided differences inside the element at the +x, +y side of
    the point, exact for the element's polynomial (quadratic in each
    direction). Second derivatives of a quadratic FE field converge only
    linearly with the mesh size: this is a cross-check of :func:`fit_curvature`,
    not a replacement.
    """
    mesh = problem.basis.mesh
    p = mesh.p
    hx = np.min(np.diff(np.unique(p[0])))
    hy = np.min(np.diff(np.unique(p[1])))
    z = problem.plate_mesh.mid_height
    inside = np.array([X0 + 0.5 * hx, Y0 + 0.5 * hy, z])
    d = 0.25 * min(hx, hy)

    def tangents(dx, dy):
        F = problem.deformation_gradient_at(u, np.array([X0 + dx, Y0 + dy, z]), inside)
        return F[:, 0], F[:, 1]

    (rX, rY), (rX1, _), (rX2, _) = tangents(0, 0), tangents(d, 0), tangents(2 * d, 0)
    (rXy1, rY1), (rXy2, rY2) = tangents(0, d), tangents(0, 2 * d)
    one_sided = lambda f0, f1, f2: (-3.0 * f0 + 4.0 * f1 - f2) / (2.0 * d)  # noqa: E731
    return _from_fundamental_forms(rX, rY, one_sided(rX, rX1, rX2), one_sided(rX, rXy1, rXy2),
                                   one_sided(rY, rY1, rY2))


def _from_fundamental_forms(rX, rY, rXX, rXY, rYY):
    """Curvatures from the derivatives of a parametrisation ``r(X, Y)`` at a point."""
    n = np.cross(rX, rY)
    n /= np.linalg.norm(n)
    first = np.array([[rX @ rX, rX @ rY], [rX @ rY, rY @ rY]])
    second = np.array([[rXX @ n, rXY @ n], [rXY @ n, rYY @ n]])
    shape_op = np.linalg.solve(first, second)
    k, vec = np.linalg.eig(shape_op)
    k, vec = k.real, vec.real
    # Principal directions as tangent vectors: which is closer to the deformed x axis?
    tx = np.abs([(vec[0, i] * rX + vec[1, i] * rY) @ rX / np.linalg.norm(vec[0, i] * rX + vec[1, i] * rY)
                 / np.linalg.norm(rX) for i in range(2)])
    i1 = int(np.argmax(tx))
    k1, k2 = float(k[i1]), float(k[1 - i1])
    return SurfaceCurvature(k1, k2, k1 * k2, 0.5 * (k1 + k2))
