"""Quarter-plate meshes and the reflection classes of the plate model.

The plate's planforms are symmetric about both axes, so a state of one reflection class is
exact on the quarter ``x, y >= 0`` with the class's conditions on the two cut lines. A class
is named by its parity under ``x -> -x`` and then ``y -> -y`` (``S`` symmetric, ``A``
antisymmetric) of the transverse displacement ``w``; the in-plane displacement transforms
as a vector: for ``S`` in ``x``, ``u_1`` is odd in ``x`` and ``u_2`` even, for ``A`` the reverse.
The symmetric shapes (dome, cap, side roll) are ``SS``; the twist is ``AA``.
"""

import numpy as np
import skfem
from numpy.typing import NDArray
from scipy import sparse
from scipy.sparse import linalg as splinalg
from scipy.spatial import cKDTree

from .._validate import check_real
from ..errors import ParameterError
from ..models import PLANFORMS

__all__ = ["REFLECTION_CLASSES", "quarter_mesh", "class_constraints", "argyris_parity_dofs", "line_vertices",
           "evaluation_matrix", "L2Projection"]

REFLECTION_CLASSES = ("SS", "AS", "SA", "AA")

MAX_REFINEMENTS = 7

# a rectangle's quarter is graded towards its free edges by x -> x + c x^2 (1 - x) on the unit
# square: the centre's elements keep their size, the edge's shrink to 1 - c of it, for the boundary
# layers (width sqrt(h / kappa)) where a thin sheet's roll curls its edges. Measured on the paper's
# square at h/L 0.02, 1 %: the ladder of refinements 0-2 meets it (it needed 0-3 uniform)
EDGE_GRADING = 0.7

# Argyris vertex DOFs that vanish on a cut line, by the parity of w across it; index 0 of
# each pair is the cut normal to x (the line x = 0), 1 the line y = 0
_ARGYRIS_ZERO = {
    "S": (("u_x", "u_xy"), ("u_y", "u_xy")),
    "A": (("u", "u_y", "u_xx", "u_yy"), ("u", "u_x", "u_xx", "u_yy")),
}
_ARGYRIS_ORDER = ("u", "u_x", "u_y", "u_xx", "u_xy", "u_yy")


def quarter_mesh(planform: str, length: float, width: float, refinements: int,
                 grading: float = EDGE_GRADING) -> skfem.MeshTri:
    """The quarter ``[0, length/2] x [0, width/2]`` of a planform, triangulated.

    A disk or ellipse is the first quadrant of scikit-fem's circle mesh (edges on both axes,
    symmetric about the diagonal) scaled to the semi-axes, 16 triangles at one refinement; a
    rectangle is the diagonal-symmetric square mesh scaled to the half sides, 8 triangles at one.
    Each further refinement quarters every triangle. Refinement 0, the coarsest probe of a mesh
    ladder, is the quadrant of the coarsest circle mesh (4 triangles) or the square cut along its
    diagonal (2). A rectangle's vertices are then moved towards its free edges by ``grading``
    (:data:`EDGE_GRADING`), by the same smooth map at every refinement, so that a ladder's meshes still
    halve their element size everywhere. The circle mesh is not graded: on the disk, grading changed the
    values of a ladder by less than its bars and did not shorten it.

    Parameters
    ----------
    planform : str
        ``"rectangle"``, ``"disk"`` or ``"ellipse"``.
    length, width : float
        Full extents along x and y (m); a disk's are its diameter.
    refinements : int
        0 to 7.
    grading : float
        Of a rectangle, in [0, 1): its edge elements are ``1 - grading`` of the centre's size; 0 is uniform.

    >>> quarter_mesh("disk", 2.0, 2.0, 2).t.shape
    (3, 64)
    >>> [float(x) for x in sorted(set(quarter_mesh("rectangle", 2.0, 2.0, 2).p[0].round(4)))]
    [0.0, 0.2828, 0.5875, 0.8484, 1.0]
    """
    if planform not in PLANFORMS:
        raise ParameterError("planform", planform, ", ".join(PLANFORMS))
    a = check_real("length", length, 0, lo_open=True, unit="m") / 2
    b = check_real("width", width, 0, lo_open=True, unit="m") / 2
    if planform == "disk" and a != b:
        raise ParameterError("width", width, f"equal to length ({length}) for a disk")
    if isinstance(refinements, bool) or not isinstance(refinements, int) or not 0 <= refinements <= MAX_REFINEMENTS:
        raise ParameterError("refinements", refinements, f"an integer in [0, {MAX_REFINEMENTS}]")
    grading = check_real("grading", grading, 0, 1, hi_open=True)
    if planform == "rectangle":
        mesh = skfem.MeshTri() if refinements == 0 else skfem.MeshTri.init_sqsymmetric().refined(refinements - 1)
    else:
        full = skfem.MeshTri.init_circle(refinements + 1)
        centroids = full.p[:, full.t].mean(axis=1)
        mesh = full.restrict(np.nonzero((centroids[0] > 0) & (centroids[1] > 0))[0])
    p = _graded(mesh.p, grading) if planform == "rectangle" else mesh.p
    return skfem.MeshTri(p * np.array([[a], [b]]), mesh.t)


def _graded(x, grading: float):
    """The grading map of the unit interval, ``x + c x^2 (1 - x)``: slope 1 at 0, ``1 - c`` at 1."""
    return x + grading * x ** 2 * (1 - x)


def _line_facets(mesh: skfem.MeshTri, axis: int) -> NDArray[np.int64]:
    tol = 1e-12 * np.abs(mesh.p).max()
    return mesh.facets_satisfying(lambda x: np.abs(x[axis]) <= tol)


def line_vertices(mesh: skfem.MeshTri, axis: int) -> NDArray[np.int64]:
    """The vertices on the cut line ``x_axis = 0``, ordered along it."""
    on = np.nonzero(np.abs(mesh.p[axis]) <= 1e-12 * np.abs(mesh.p).max())[0]
    return on[np.argsort(mesh.p[1 - axis, on])]


def argyris_parity_dofs(mesh: skfem.MeshTri, basis: skfem.Basis, parities: tuple[str, str]) -> NDArray[np.int64]:
    """The Argyris DOFs of a scalar field that vanish for its parities across the two cut lines.

    ``parities[0]`` is the parity under ``x -> -x`` (``"S"`` even, ``"A"`` odd), ``parities[1]``
    under ``y -> -y``: an odd field vanishes on the line with its tangential derivatives and its
    second normal derivative, an even one has zero normal slope (vertex and mid-edge DOFs).
    """
    fixed = []
    for axis, parity in enumerate(parities):
        names = list(_ARGYRIS_ZERO[parity][axis]) + (["u_n"] if parity == "S" else [])
        fixed.append(basis.get_dofs(_line_facets(mesh, axis)).all(names))
    return np.unique(np.concatenate(fixed)).astype(np.int64)


def class_constraints(mesh: skfem.MeshTri, ubasis: skfem.Basis, wbasis: skfem.Basis,
                      reflection_class: str) -> NDArray[np.int64]:
    """Indices, in the unknown vector ``[u; w]``, fixed at zero for a reflection class.

    The cut-line conditions of the class, and one DOF for each rigid motion the class
    contains, so that the Hessian on the other DOFs has the inertia of the full one:
    ``SS`` the translation in ``w``, ``AS`` (``SA``) the rotation about the y (x) axis and the
    in-plane translation along x (y), ``AA`` the in-plane rotation.
    """
    if reflection_class not in REFLECTION_CLASSES:
        raise ParameterError("reflection_class", reflection_class, ", ".join(REFLECTION_CLASSES))
    offset = ubasis.N
    fixed = []
    for axis, parity in enumerate(reflection_class):
        facets = _line_facets(mesh, axis)
        # u_axis is odd across the line when w is even (S), the other component when w is odd
        component = f"u^{axis + 1}" if parity == "S" else f"u^{2 - axis}"
        fixed.append(ubasis.get_dofs(facets).all([component]))
    fixed.append(offset + argyris_parity_dofs(mesh, wbasis, (reflection_class[0], reflection_class[1])))
    origin = int(np.argmin(np.hypot(*mesh.p)))
    rigid_w = {"SS": "u", "AS": "u_x", "SA": "u_y"}
    rigid_u = {"AS": 0, "SA": 1}
    if reflection_class in rigid_w:
        fixed.append([offset + wbasis.nodal_dofs[_ARGYRIS_ORDER.index(rigid_w[reflection_class]), origin]])
    if reflection_class in rigid_u:
        fixed.append([ubasis.nodal_dofs[rigid_u[reflection_class], origin]])
    if reflection_class == "AA":
        # u_1 = -y of the rotation, fixed at the far vertex of the line x = 0
        fixed.append([ubasis.nodal_dofs[0, line_vertices(mesh, 0)[-1]]])
    return np.unique(np.concatenate([np.asarray(f, dtype=np.int64) for f in fixed]))


def evaluation_matrix(basis: skfem.Basis, points: NDArray[np.float64], neighbours: int = 8) -> sparse.coo_matrix:
    """The matrix that takes a scalar field's DOFs to its values at ``points`` (shape (2, n), m).

    Each point is evaluated in the element containing it; a point just outside the mesh (a finer
    mesh of a disk puts its boundary nodes on the circle, outside the coarser mesh's chords) in the
    nearest element's polynomial, extrapolated by a fraction of an element.
    """
    mesh = basis.mesh
    centroids = mesh.p[:, mesh.t].mean(axis=1).T
    _, near = cKDTree(centroids).query(points.T, k=min(neighbours, mesh.t.shape[1]))
    cells = near[:, 0].copy()
    found = np.zeros(points.shape[1], dtype=bool)
    for column in range(near.shape[1]):
        candidates = near[:, column]
        ref = basis.mapping.invF(points[:, :, None], tind=candidates)[:, :, 0]
        inside = (ref.min(axis=0) >= -1e-10) & (ref.sum(axis=0) <= 1 + 1e-10) & ~found
        cells[inside] = candidates[inside]
        found |= inside
    ref = basis.mapping.invF(points[:, :, None], tind=cells)
    values = np.array([basis.elem.gbasis(basis.mapping, ref, k, tind=cells)[0] for k in range(basis.Nbfun)])
    rows = np.tile(np.arange(points.shape[1]), basis.Nbfun)
    cols = basis.element_dofs[:, cells].ravel()
    return sparse.coo_matrix((values.ravel(), (rows, cols)), shape=(points.shape[1], basis.N))


class L2Projection:
    """The L2 projection of a scalar field of ``source`` onto ``target`` (another mesh of the plate).

    The operator is formed once (the ladder carries two states per level, Koiter three
    components each): ``M^-1 Phi^T W E`` with ``Phi`` the target's basis values and ``W`` the weights
    at its quadrature points, ``E`` the source's :func:`evaluation_matrix` there.
    """

    def __init__(self, target: skfem.Basis, source: skfem.Basis):
        self.source = source
        values = np.stack([np.asarray(phi[0]) for phi in target.basis])        # (local, nel, nqp)
        rows = np.broadcast_to(np.arange(values[0].size).reshape(values.shape[1:])[None], values.shape)
        cols = np.broadcast_to(target.element_dofs[:, :, None], values.shape)
        phi = sparse.coo_matrix((values.ravel(), (rows.ravel(), cols.ravel())),
                                shape=(values[0].size, target.N)).tocsr()
        weighted = phi.T @ sparse.diags(target.dx.ravel())
        points = np.asarray(target.global_coordinates()).reshape(2, -1)
        self._load = (weighted @ evaluation_matrix(source, points)).tocsr()
        self._mass = splinalg.splu((weighted @ phi).tocsc())

    def __call__(self, y: NDArray[np.float64]) -> NDArray[np.float64]:
        """The target's DOFs of the projection of the source field with DOFs ``y``."""
        return self._mass.solve(self._load @ y)
