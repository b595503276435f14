"""Structured hexahedral meshes of a layered plate, with element faces on every interface.

Coordinates are nondimensional: lengths are divided by the plate width ``L2``.
The plate's centre is the origin in-plane, its bottom face is ``z = 0``.

A rectangle is a tensor grid of boxes. A disk or an ellipse is an O-grid
(docs/fem.md): a central square block and four curved blocks between its
sides and the outline (a quarter model: the square's quarter and two blocks),
the ellipse being the disk's O-grid stretched along x. Its elements are
27-node quadratic hexahedra whose every node, mid-edge and mid-face ones
included, is placed by the block maps, so element faces on the outline
follow the curve to third order in the element size.
"""

from dataclasses import dataclass
import math
from typing import TYPE_CHECKING
import warnings

import numpy as np
from numpy.typing import ArrayLike, NDArray
from skfem import ElementHex2, MeshHex, MeshHex2

from platetheory.errors import ParameterError

from .options import MeshOptions

if TYPE_CHECKING:
    from platetheory.models import LayeredPlate

__all__ = ["MeshOptions", "PlateMesh", "plate_mesh", "quarter_is_exact", "MeshResolutionWarning",
           "ASPECT_RATIO_WARN", "ASPECT_RATIO_MAX", "check_aspect_ratio", "MIN_OGRID_ELEMENTS", "MeshQuality",
           "mesh_quality", "square_to_disk", "OUTLINE_INSET"]

#: In-plane element size over plate thickness above which :func:`plate_mesh` warns.
ASPECT_RATIO_WARN = 20.0
#: In-plane element size over plate thickness above which :func:`plate_mesh` refuses the mesh.
ASPECT_RATIO_MAX = 200.0
#: Relative distance inside the outline of a disk or an ellipse at which its sample grids stop.
OUTLINE_INSET = 1e-3
#: Fewest ``elements_per_side`` of a disk or an ellipse: the O-grid needs two elements along a radius.
MIN_OGRID_ELEMENTS = 3


class MeshResolutionWarning(UserWarning):
    """The mesh is too coarse in-plane for the plate's thickness; curvatures may be off by several %."""


@dataclass(frozen=True)
class PlateMesh:
    """A hexahedral mesh of the plate (or of its quarter ``x, y >= 0``).

    Attributes
    ----------
    mesh : skfem.MeshHex
        Nondimensional coordinates (divided by ``length_scale``).
    layer_of_element : ndarray of int, shape (nelems,)
        Index into ``plate.layers`` (bottom first).
    quarter : bool
        True when symmetry planes ``x = 0`` and ``y = 0`` bound the mesh.
    length_scale : float
        ``L2`` (m).
    mid_height : float
        Nondimensional height of the middle surface ``Z = h/2``.
    half_extent : tuple of float
        Nondimensional half-extents ``(L1/2, L2/2) / L2``: the half-sides of a
        rectangle, the semi-axes of an ellipse or a disk.
    interfaces : ndarray
        Nondimensional heights of the layer boundaries, bottom face first.
    planform : {"rectangle", "disk", "ellipse"}
        The plate's outline (:attr:`platetheory.models.LayeredPlate.planform`).
    """

    mesh: MeshHex
    layer_of_element: np.ndarray
    quarter: bool
    length_scale: float
    mid_height: float
    half_extent: tuple
    interfaces: np.ndarray
    planform: str = "rectangle"

    @property
    def curved(self):
        """True for a disk or an ellipse."""
        return self.planform != "rectangle"

    def element_extents(self):
        """In-plane extents ``(dx, dy)`` of every element's bounding box, shape (nelems, 2)."""
        p = self.mesh.p[:2, self.mesh.t]  # the vertices, (2, 8, ne)
        return (p.max(axis=1) - p.min(axis=1)).T

    def contains(self, X, Y):
        """True where the in-plane material points ``(X, Y)`` lie on the plate (its outline included).

        >>> from platetheory import bilayer
        >>> m = plate_mesh(bilayer(1e7, 0.7, 0.6, 7e-4, planform="disk"), MeshOptions(elements_per_side=4))
        >>> m.contains(np.array([0.49, 0.36]), np.array([0.0, 0.36])).tolist()
        [True, False]
        """
        a, b = self.half_extent
        X, Y = np.asarray(X, dtype=float), np.asarray(Y, dtype=float)
        if self.curved:
            return (X / a) ** 2 + (Y / b) ** 2 <= 1.0 + 1e-12
        return (np.abs(X) <= a * (1 + 1e-12)) & (np.abs(Y) <= b * (1 + 1e-12))

    def step_inside(self, X, Y, dX, dY):
        """``(X + dX, Y + dY)`` where that point lies on the plate, else ``(X, Y)``: a difference stencil
        that turns one-sided at the outline."""
        Xs, Ys = X + dX, Y + dY
        if not self.curved:
            a, b = self.half_extent
            return np.clip(Xs, -a, a), np.clip(Ys, -b, b)
        on = self.contains(Xs, Ys)
        return np.where(on, Xs, X), np.where(on, Ys, Y)

    def sample_grid(self, resolution):
        """A structured ``resolution x resolution`` grid of material points covering the whole plate.

        A rectangle's tensor grid; on a disk or an ellipse the image of the square's
        grid under :func:`square_to_disk` (rows along x, as on a rectangle), shrunk by
        :data:`OUTLINE_INSET`: the map is singular at the square's corners, and a
        difference stencil along the outline would leave the plate.

        Returns
        -------
        X, Y : ndarray, shape (resolution**2,)
            Row-major in the grid's two indices.
        """
        a, b = self.half_extent
        U, V = (v.ravel() for v in np.meshgrid(np.linspace(-1, 1, resolution), np.linspace(-1, 1, resolution),
                                               indexing="ij"))
        if self.curved:
            U, V = square_to_disk((1.0 - OUTLINE_INSET) * U, (1.0 - OUTLINE_INSET) * V)
        return a * U, b * V


def quarter_is_exact(plate: "LayeredPlate") -> bool:
    """True when the plate is symmetric about ``x = 0`` and ``y = 0``.

    Reflections in those planes map the problem onto itself iff every fibre
    direction lies along x, y or z (or there are no fibres).
    """
    for layer in plate.layers:
        if layer.has_fibres and sum(abs(c) > 1e-12 for c in layer.fibre_direction) > 1:
            return False
    return True


def plate_mesh(plate: "LayeredPlate", options: MeshOptions = MeshOptions()) -> PlateMesh:
    """Build the structured mesh of ``plate`` for ``options``.

    Examples
    --------
    >>> from platetheory import bilayer
    >>> m = plate_mesh(bilayer(1e7, 0.7, 0.6, 7e-4), MeshOptions(elements_per_side=4))
    >>> m.quarter, m.mesh.t.shape[1], sorted(m.layer_of_element.tolist())
    (True, 8, [0, 0, 0, 0, 1, 1, 1, 1])
    """
    exact = quarter_is_exact(plate)
    if options.symmetry == "quarter" and not exact:
        raise ParameterError("symmetry", "quarter", "full or auto: a fibre is oblique to x and y")
    quarter = exact and options.symmetry != "full"
    ell = plate.width
    a, b = 0.5 * plate.length / ell, 0.5 * plate.width / ell
    n = options.elements_per_side
    assert n is not None  # MeshOptions fills in its defaults
    interfaces = np.asarray(plate.interfaces) / ell
    if plate.planform != "rectangle":
        return _ogrid_plate_mesh(plate, options, quarter, (a, b), interfaces)
    if quarter:
        k = -(-n // 2)
        x, y = np.linspace(0.0, a, k + 1), np.linspace(0.0, b, k + 1)
    else:
        x, y = np.linspace(-a, a, n + 1), np.linspace(-b, b, n + 1)
    check_aspect_ratio(max(np.diff(x).max(), np.diff(y).max()), plate.thickness / ell,
                       max(2.0 * a, 2.0 * b), n)
    mesh = MeshHex.init_tensor(x, y, _z_levels(interfaces, options.elements_per_layer))
    zc = mesh.p[2, mesh.t].mean(axis=0)
    layer = np.searchsorted(interfaces[1:-1], zc)
    return PlateMesh(mesh, layer, quarter, ell, 0.5 * plate.thickness / ell, (a, b), interfaces)


def check_aspect_ratio(element_size: float, thickness: float, side: float, elements_per_side: int) -> float:
    """Warn or refuse when elements are too wide for the plate's thickness (``MeshOptions`` docstring).

    Parameters
    ----------
    element_size : float
        Largest in-plane element size (nondimensional, like the mesh).
    thickness : float
        Plate thickness (same units).
    side : float
        Longest plate side (same units).
    elements_per_side : int
        The requested ``MeshOptions.elements_per_side``, quoted in the messages.

    Returns
    -------
    float
        The aspect ratio ``element_size / thickness``.

    Raises
    ------
    ParameterError
        Aspect ratio above :data:`ASPECT_RATIO_MAX`.

    Examples
    --------
    >>> check_aspect_ratio(1.0 / 12, 0.07, 1.0, 12) < ASPECT_RATIO_WARN
    True
    """
    ratio = element_size / thickness
    needed = math.ceil(side / (ASPECT_RATIO_WARN * thickness))
    advice = (f"in-plane element size / plate thickness = {ratio:.3g} exceeds {{}}; "
              f"elements_per_side >= {needed} satisfies the limit {ASPECT_RATIO_WARN:g}")
    if ratio > ASPECT_RATIO_MAX:
        raise ParameterError("elements_per_side", elements_per_side,
                             advice.format(f"the hard limit {ASPECT_RATIO_MAX:g}") + " (the mesh would lock)")
    if ratio > ASPECT_RATIO_WARN:
        warnings.warn(f"elements_per_side = {elements_per_side}: "
                      + advice.format(f"the limit {ASPECT_RATIO_WARN:g}")
                      + "; the curvature may be off by several %", MeshResolutionWarning, stacklevel=3)
    return ratio


def _z_levels(interfaces, per_layer):
    """Element boundaries through the thickness: ``per_layer`` equal elements in every layer."""
    return np.concatenate([np.linspace(z0, z1, per_layer + 1)[:-1] for z0, z1 in zip(interfaces[:-1], interfaces[1:])]
                          + [interfaces[-1:]])


def square_to_disk(U: ArrayLike, V: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The elliptical grid map of the square ``[-1, 1]^2`` onto the unit disk, for sampling a round plate.

    ``x = u sqrt(1 - v^2/2)``, ``y = v sqrt(1 - u^2/2)``: smooth, the square's sides
    onto the circle, its mid-lines onto the disk's diameters (only the four corners
    are singular, so it samples but does not mesh).

    >>> [round(float(c), 6) for c in square_to_disk(np.array(1.0), np.array(1.0))]
    [0.707107, 0.707107]
    """
    U, V = np.asarray(U, dtype=float), np.asarray(V, dtype=float)
    return U * np.sqrt(1.0 - 0.5 * V**2), V * np.sqrt(1.0 - 0.5 * U**2)


def _ogrid_blocks(k, quarter):
    """The blocks of the unit disk's O-grid with ``k`` elements along a radius.

    Each block is ``(map, n_xi, n_eta)``, ``map(xi, eta) -> (x, y)`` on ``[0, 1]^2``
    with ``xi`` outwards (the central block: along x) and ``eta`` anticlockwise, so
    every map keeps the orientation. The central square's half-side ``c = kc/k``
    with ``kc = k // 2`` elements per half-side makes the elements along the axes
    equal in size; the curved blocks blend a side of the square linearly into
    the arc of the same angular span (transfinite interpolation), and the
    side's nodes and the arc's are equally spaced, so neighbours share nodes.
    """
    kc = k // 2
    m, c = k - kc, kc / k
    lo = 0.0 if quarter else -c
    central = (lambda xi, eta: (lo + (c - lo) * xi, lo + (c - lo) * eta), kc * (1 if quarter else 2),
               kc * (1 if quarter else 2))

    def curved(q, s0, s1):
        def block(xi, eta):
            s = s0 + (s1 - s0) * eta  # position along the square's side, -1 to 1
            theta = 0.5 * np.pi * q + 0.25 * np.pi * s
            ix, iy = c, c * s  # the side x = c, rotated by q quarter turns below
            cq, sq = np.cos(0.5 * np.pi * q), np.sin(0.5 * np.pi * q)
            inner = (cq * ix - sq * iy, sq * ix + cq * iy)
            return ((1 - xi) * inner[0] + xi * np.cos(theta), (1 - xi) * inner[1] + xi * np.sin(theta))
        return block, m, round(kc * (s1 - s0))

    if quarter:
        return [central, curved(0, 0.0, 1.0), curved(1, -1.0, 0.0)]
    return [central] + [curved(q, -1.0, 1.0) for q in range(4)]


def _ogrid_2d(k, quarter, semi_axes):
    """Nodes (2, N) and 9-node quads (ne, 3, 3) of the O-grid of the ellipse of ``semi_axes``.

    ``quads[e, i, j]`` is the node at the element's reference point ``(i/2, j/2)``.
    """
    points, quads = [], []
    offset = 0
    for block, n_xi, n_eta in _ogrid_blocks(k, quarter):
        xi, eta = np.meshgrid(np.linspace(0, 1, 2 * n_xi + 1), np.linspace(0, 1, 2 * n_eta + 1), indexing="ij")
        x, y = block(xi, eta)
        points.append(np.vstack([x.ravel(), y.ravel()]))
        ids = offset + np.arange(x.size).reshape(x.shape)
        offset += x.size
        quads += [ids[2 * i:2 * i + 3, 2 * j:2 * j + 3] for i in range(n_xi) for j in range(n_eta)]
    from scipy.spatial import cKDTree

    p = np.hstack(points)
    p[np.abs(p) < 1e-12] = 0.0  # the symmetry planes and the rigid-motion supports select nodes by x = 0, y = 0
    # Blocks share the nodes on their common sides (up to three copies, at the square's
    # corners): every copy takes the lowest index of its group, then the survivors are renumbered.
    rep = np.arange(p.shape[1])
    pairs = cKDTree(p.T).query_pairs(1e-9, output_type="ndarray")
    np.minimum.at(rep, pairs[:, 1], pairs[:, 0])
    kept, number = np.unique(rep, return_inverse=True)
    return p[:, kept] * np.asarray(semi_axes, dtype=float)[:, None], number[np.array(quads)]


def _ogrid_plate_mesh(plate, options, quarter, semi_axes, interfaces):
    n = options.elements_per_side
    if n < MIN_OGRID_ELEMENTS:
        raise ParameterError("elements_per_side", n,
                             f"at least {MIN_OGRID_ELEMENTS} for a {plate.planform} (two elements along a radius)")
    k = -(-n // 2)
    p2, quads = _ogrid_2d(k, quarter, semi_axes)
    corners = p2[:, quads[:, [0, 2, 2, 0], [0, 0, 2, 2]]]  # (2, ne, 4), around each quad
    size = float(np.hypot(*(corners - np.roll(corners, 1, axis=2))).max())
    # The largest element is on the outline, not side / n: quote the count that shrinks it enough.
    check_aspect_ratio(size, plate.thickness / plate.width, size * n, n)
    z = _z_levels(interfaces, options.elements_per_layer)
    zq = np.concatenate([np.column_stack([z[:-1], 0.5 * (z[:-1] + z[1:])]).ravel(), z[-1:]])  # half steps
    nzq = len(zq)
    doflocs = np.vstack([np.repeat(p2, nzq, axis=1), np.tile(zq, p2.shape[1])])
    ref = np.rint(2 * ElementHex2.doflocs.T).astype(int)  # (3, 27) the element's nodes, in half steps
    layers = np.arange(len(z) - 1)
    t = (quads[:, ref[0], ref[1]][None, :, :] * nzq + 2 * layers[:, None, None] + ref[2][None, None, :])
    t = t.reshape(-1, 27).T  # element = (layer level, quad): layer-major
    mesh = MeshHex2(doflocs, t)
    zc = mesh.p[2, mesh.t].mean(axis=0)
    layer = np.searchsorted(interfaces[1:-1], zc)
    return PlateMesh(mesh, layer, quarter, plate.width, 0.5 * plate.thickness / plate.width, tuple(semi_axes),
                     interfaces, plate.planform)


@dataclass(frozen=True)
class MeshQuality:
    """Shape quality of a hexahedral mesh, at every element's 27 nodes and 27 Gauss points.

    Attributes
    ----------
    min_jacobian : float
        Smallest ``det(dX/dxi)`` (nondimensional volume per reference volume), signed
        with the mesh's orientation (scikit-fem's tensor grids are left-handed): an
        element inverted against the others has ``<= 0``.
    min_scaled_jacobian : float
        Smallest ``det J / (|J_1| |J_2| |J_3|)`` (1 for a box; ``sin`` of the angle
        between the edges at a parallelogram's corner).
    area : float
        In-plane area of the mesh: its volume over its height (nondimensional).
    """

    min_jacobian: float
    min_scaled_jacobian: float
    area: float


def mesh_quality(mesh: "MeshHex | MeshHex2") -> MeshQuality:
    """:class:`MeshQuality` of a :class:`skfem.MeshHex` or :class:`skfem.MeshHex2`.

    >>> q = mesh_quality(MeshHex.init_tensor(np.linspace(0, 1, 3), np.linspace(0, 2, 3), [0.0, 0.5]))
    >>> round(q.min_scaled_jacobian, 12), round(q.area, 12)
    (1.0, 2.0)
    """
    from skfem import Basis, ElementHex1

    gauss = 0.5 * (np.polynomial.legendre.leggauss(3)[0] + 1.0)
    X = np.hstack([ElementHex2.doflocs.T, np.reshape(np.meshgrid(gauss, gauss, gauss, indexing="ij"), (3, -1))])
    mapping = mesh._mapping()
    J = np.array([[mapping.J(i, j, X) for j in range(3)] for i in range(3)])  # (3, 3, ne, npoints)
    det = mapping.detDF(X, J=J)
    det = det * np.sign(det.sum())
    scaled = det / np.prod(np.linalg.norm(J, axis=0), axis=0)
    volume = Basis(mesh, ElementHex1(), intorder=4).dx.sum()
    height = mesh.p[2].max() - mesh.p[2].min()
    return MeshQuality(float(det.min()), float(scaled.min()), float(volume / height))
