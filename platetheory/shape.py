"""Shape factor ``S = ((2/9) <r^4>)^(1/4)`` of a plane domain (paper section 3.3).

``<r^4> = (1/A) ∫ r^4 dA`` is taken about the centroid. ``S`` is the length
that enters the bifurcation threshold (3.14) through ``eps = h/S``; the factor
2/9 makes ``S`` the radius-like length of the threshold of Pezzulla et al.
(2016). Closed forms (docs/theory.md §5):

* rectangle ``L1 x L2``: ``<r^4> = (L1^4 + L2^4)/80 + L1^2 L2^2/72``;
  square ``S = 0.30490 L``;
* ellipse of semi-axes ``a, b``: ``<r^4> = (a^4 + b^4)/8 + a^2 b^2/12``;
* disk of radius ``R``: ``<r^4> = R^4/3``, ``S = (2/27)^(1/4) R = 0.52169 R``.

Any simple polygon is handled exactly by Green's theorem.

>>> round(shape_factor_rectangle(1.0, 1.0), 5)
0.3049
>>> round(shape_factor_disk(1.0), 5)
0.52169
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ._validate import check_array
from .errors import ParameterError

__all__ = ["shape_factor", "mean_r4_rectangle", "shape_factor_rectangle", "mean_r4_ellipse", "shape_factor_disk",
           "shape_factor_ellipse", "MEAN_R4_COEFFICIENTS", "polygon_moments", "PolygonMoments", "shape_factor_polygon"]


def shape_factor(mean_r4: ArrayLike) -> float | np.ndarray:
    """``S = ((2/9) <r^4>)^(1/4)`` (m) from the polar fourth moment ``<r^4>`` (m^4), section 3.3.

    >>> round(shape_factor(4.5), 6)
    1.0
    """
    mean_r4 = check_array("mean_r4", mean_r4, 0, np.inf, lo_open=True, unit="m^4")
    return (2.0 / 9.0 * mean_r4) ** 0.25


_ELLIPSE_R4 = (1.0 / 128.0, 1.0 / 192.0)
MEAN_R4_COEFFICIENTS = {"rectangle": (1.0 / 80.0, 1.0 / 72.0), "disk": _ELLIPSE_R4, "ellipse": _ELLIPSE_R4}
"""``(c4, c22)`` with ``<r^4> = c4 (L1^4 + L2^4) + c22 L1^2 L2^2`` for the extents ``L1``, ``L2`` of
each planform (the full axes of an ellipse; a disk is the ellipse ``L1 = L2``)."""


def mean_r4_rectangle(length: ArrayLike, width: ArrayLike) -> float | np.ndarray:
    """``<r^4> = (L1^4 + L2^4)/80 + L1^2 L2^2/72`` (m^4) of an ``L1 x L2`` rectangle (docs/theory.md §5).

    >>> round(mean_r4_rectangle(2.0, 2.0), 6)
    0.622222
    """
    l1 = check_array("length", length, 0, np.inf, lo_open=True, unit="m")
    l2 = check_array("width", width, 0, np.inf, lo_open=True, unit="m")
    c4, c22 = MEAN_R4_COEFFICIENTS["rectangle"]
    return c4 * (l1**4 + l2**4) + c22 * l1**2 * l2**2


def shape_factor_rectangle(length: ArrayLike, width: ArrayLike) -> float | np.ndarray:
    """Shape factor (m) of an ``L1 x L2`` rectangle, vectorised (docs/theory.md §5).

    >>> round(shape_factor_rectangle(0.01, 0.01) / 0.01, 5)
    0.3049
    """
    return shape_factor(mean_r4_rectangle(length, width))


def mean_r4_ellipse(semi_axis_a: ArrayLike, semi_axis_b: ArrayLike) -> float | np.ndarray:
    """``<r^4> = (a^4 + b^4)/8 + a^2 b^2/12`` (m^4) of an ellipse with semi-axes ``a``, ``b`` (docs/theory.md §5).

    >>> float(mean_r4_ellipse(1.0, 1.0)) == 1 / 3
    True
    """
    a = check_array("semi_axis_a", semi_axis_a, 0, np.inf, lo_open=True, unit="m")
    b = check_array("semi_axis_b", semi_axis_b, 0, np.inf, lo_open=True, unit="m")
    c4, c22 = MEAN_R4_COEFFICIENTS["ellipse"]
    return 16.0 * (c4 * (a**4 + b**4) + c22 * a**2 * b**2)


def shape_factor_ellipse(semi_axis_a: ArrayLike, semi_axis_b: ArrayLike) -> float | np.ndarray:
    """Shape factor (m) of an ellipse with semi-axes ``a``, ``b`` (:func:`mean_r4_ellipse`).

    >>> bool(np.isclose(shape_factor_ellipse(1.0, 1.0), shape_factor_disk(1.0)))
    True
    """
    return shape_factor(mean_r4_ellipse(semi_axis_a, semi_axis_b))


def shape_factor_disk(radius: ArrayLike) -> float | np.ndarray:
    """Shape factor (m) of a disk: ``S = (2/27)^(1/4) R = 0.52169 R`` (docs/theory.md §5).

    >>> round(shape_factor_disk(2.0), 4)
    1.0434
    """
    r = check_array("radius", radius, 0, np.inf, lo_open=True, unit="m")
    return shape_factor(mean_r4_ellipse(r, r))


@dataclass(frozen=True)
class PolygonMoments:
    """Area (m^2), centroid (m) and centroidal polar fourth moment ``<r^4>`` (m^4) of a polygon."""

    area: float
    centroid: tuple
    mean_r4: float


# Three-point Gauss–Legendre rule on [0, 1]: exact for the degree-5 edge integrands below.
_GL_T = 0.5 + 0.5 * np.array([-np.sqrt(0.6), 0.0, np.sqrt(0.6)])
_GL_W = np.array([5.0, 8.0, 5.0]) / 18.0


def _check_vertices(vertices):
    try:
        v = np.array(vertices, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError("vertices", vertices, "an (n, 2) array of finite reals, n >= 3") from None
    if v.ndim != 2 or v.shape[1] != 2 or v.shape[0] < 3 or not np.all(np.isfinite(v)):
        raise ParameterError("vertices", vertices, "an (n, 2) array of finite reals, n >= 3")
    if np.allclose(v[0], v[-1]) and v.shape[0] > 3:
        v = v[:-1]  # an explicitly closed ring: drop the repeated first vertex
    return v


def _check_simple(v):
    """Raise ParameterError unless the closed polygon ``v`` is simple and non-degenerate."""
    n = len(v)
    p, q = v, np.roll(v, -1, axis=0)
    d = q - p
    scale = np.max(np.abs(v - v.mean(axis=0)))
    lengths = np.hypot(d[:, 0], d[:, 1])
    if scale == 0 or np.any(lengths <= 1e-12 * scale):
        raise ParameterError("vertices", v.tolist(), "a simple polygon without repeated vertices")
    cross = lambda a, b: a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]  # noqa: E731
    tol = 1e-12 * scale**2
    # adjacent edges i, i+1: reject a fold-back (collinear and opposite)
    dn = np.roll(d, -1, axis=0)
    if np.any((np.abs(cross(d, dn)) <= tol) & (np.einsum("ij,ij->i", d, dn) < 0)):
        raise ParameterError("vertices", v.tolist(), "a simple polygon (an edge folds back)")
    # non-adjacent edges must not touch
    i, j = np.triu_indices(n, k=2)
    keep = ~((i == 0) & (j == n - 1))
    i, j = i[keep], j[keep]
    if len(i):
        pi, di, pj, dj = p[i], d[i], p[j], d[j]
        o1 = cross(di, pj - pi)
        o2 = cross(di, pj + dj - pi)
        o3 = cross(dj, pi - pj)
        o4 = cross(dj, pi + di - pj)
        proper = (o1 * o2 < -tol**2) & (o3 * o4 < -tol**2)

        def on_segment(a, da, c, o):
            t = np.einsum("ij,ij->i", c - a, da) / np.einsum("ij,ij->i", da, da)
            return (np.abs(o) <= tol) & (t >= -1e-12) & (t <= 1 + 1e-12)

        touching = (on_segment(pi, di, pj, o1) | on_segment(pi, di, pj + dj, o2)
                    | on_segment(pj, dj, pi, o3) | on_segment(pj, dj, pi + di, o4))
        if np.any(proper | touching):
            raise ParameterError("vertices", v.tolist(), "a simple (non-self-intersecting) polygon")


def polygon_moments(vertices: ArrayLike) -> PolygonMoments:
    """Area, centroid and ``<r^4>`` of a simple polygon, exact by Green's theorem.

    Area integrals become edge integrals, ``∫ x^4 dA = ∮ x^5/5 dy``,
    ``∫ y^4 dA = -∮ y^5/5 dx``, ``∫ x^2 y^2 dA = ∮ x^3 y^2/3 dy``, evaluated
    about the centroid with a 3-point Gauss rule per edge (exact for these
    degree-5 polynomials). Either orientation is accepted.

    Parameters
    ----------
    vertices : array_like, shape (n, 2)
        Vertices in order (m); the ring may be closed or open.

    Raises
    ------
    ParameterError
        Fewer than 3 vertices, repeated vertices, zero area or self-intersection.

    >>> m = polygon_moments([(0, 0), (2, 0), (2, 1), (0, 1)])
    >>> m.area, m.centroid
    (2.0, (1.0, 0.5))
    """
    v = _check_vertices(vertices)
    _check_simple(v)
    p, q = v, np.roll(v, -1, axis=0)
    dx, dy = (q - p).T
    x = p[:, 0, None] + _GL_T * dx[:, None]
    y = p[:, 1, None] + _GL_T * dy[:, None]
    area = float(np.sum(_GL_W * x * dy[:, None]))
    cx = float(np.sum(_GL_W * x**2 / 2 * dy[:, None])) / area
    cy = float(np.sum(-_GL_W * y**2 / 2 * dx[:, None])) / area
    x, y = x - cx, y - cy
    i4 = np.sum(_GL_W * (x**5 / 5 * dy[:, None] - y**5 / 5 * dx[:, None] + 2 * x**3 * y**2 / 3 * dy[:, None]))
    return PolygonMoments(abs(area), (cx, cy), float(i4 / area))


def shape_factor_polygon(vertices: ArrayLike) -> float:
    """Shape factor (m) of a simple polygon about its centroid (exact; see :func:`polygon_moments`).

    >>> square = [(0, 0), (1, 0), (1, 1), (0, 1)]
    >>> bool(np.isclose(shape_factor_polygon(square), shape_factor_rectangle(1, 1)))
    True
    """
    return float(shape_factor(polygon_moments(vertices).mean_r4))
