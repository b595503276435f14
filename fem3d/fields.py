"""The finite-element solution at material points: displacements, deformed positions, middle surfaces.

:func:`field_at` evaluates any nodal field exactly from the polynomial of the element holding
each point; :func:`deformed_points` gives deformed positions (reflections included on a quarter
model); :func:`mid_surface_points` and :func:`geometric_mid_surface_points` are the two middle
surfaces a curvature can be measured on (:data:`MID_SURFACES`, used by
:func:`fem3d.curvature.fit_curvature`).
"""

from typing import TYPE_CHECKING
import weakref

import numpy as np
from numpy.typing import NDArray
from scipy import sparse

if TYPE_CHECKING:
    from .assembly import SwellingProblem

__all__ = ["field_at", "interpolation_matrix", "deformed_points", "deformed_points_map", "mid_surface_points",
           "geometric_mid_surface_points", "MID_SURFACES"]


def deformed_points(problem: "SwellingProblem", u: NDArray[np.float64], X: NDArray[np.float64], Y: NDArray[np.float64],
                    Z: NDArray[np.float64]) -> NDArray[np.float64]:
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
    sx, sy = _reflections(problem, X, Y)
    disp = field_at(problem, u.reshape(-1, 3), X * sx, Y * sy, np.asarray(Z, dtype=float))
    disp[:, 0] *= sx
    disp[:, 1] *= sy
    return np.column_stack([X, Y, Z]) + disp


def _reflections(problem, X, Y):
    """The signs ``(sx, sy)`` that take material points into a quarter model's quadrant (all 1 on a full one);
    the same signs take the displacement components ``u_x``, ``u_y`` back out of it."""
    if not problem.plate_mesh.quarter:
        return np.ones_like(X), np.ones_like(Y)
    return np.where(X < 0, -1.0, 1.0), np.where(Y < 0, -1.0, 1.0)


_GRIDS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def deformed_points_map(problem: "SwellingProblem", X: NDArray[np.float64], Y: NDArray[np.float64],
                        Z: NDArray[np.float64]) -> tuple[NDArray[np.float64], sparse.csr_matrix]:
    """:func:`deformed_points` as the affine map of the displacement it is: ``(P, M)`` with
    ``deformed_points(problem, u, X, Y, Z) = P + (M @ u).reshape(n, 3)``; ``M`` has shape (3 n, ndofs)."""
    sx, sy = _reflections(problem, X, Y)
    E = interpolation_matrix(problem, X * sx, Y * sy, np.asarray(Z, dtype=float))
    signs = np.column_stack([sx, sy, np.ones_like(X)]).ravel()
    M = sparse.diags(signs) @ sparse.kron(E, sparse.identity(3), format="csr")
    return np.column_stack([X, Y, Z]), M.tocsr()


def field_at(problem: "SwellingProblem", U: NDArray[np.float64], X: NDArray[np.float64], Y: NDArray[np.float64],
             Z: NDArray[np.float64]) -> NDArray[np.float64]:
    """The finite-element field ``U`` (nodal rows, shape (nnodes, c)) at material points, shape (n, c).

    Evaluated exactly from the polynomial of the element holding each point. A
    rectangle's mesh is a tensor grid of boxes, so the element follows from a
    bisection per axis and the reference coordinates from the element's affine
    map; scikit-fem's general ``probes`` (a tetrahedral search and a Newton
    inverse map) costs about 60 ms per call, which every curvature fit would pay.
    The curved elements of a disk or an ellipse are searched among the nearest
    element centres by a Newton inverse of each candidate's map
    (``probes`` would search the straight-sided tetrahedra of the corners, which
    miss the strip between a chord and the curved outline).
    """
    cells, phi = _locate(problem, X, Y, Z)
    return np.einsum("kn,knc->nc", phi, U[problem.basis.element_dofs[:, cells]])


def interpolation_matrix(problem: "SwellingProblem", X: NDArray[np.float64], Y: NDArray[np.float64],
                         Z: NDArray[np.float64]) -> sparse.csr_matrix:
    """The matrix ``E`` (shape (n, nnodes)) with ``field_at(problem, U, X, Y, Z) = E @ U``: a field's
    values at material points as a linear map of its nodal values (for derivatives of outputs)."""
    cells, phi = _locate(problem, X, Y, Z)
    rows = np.broadcast_to(np.arange(len(cells)), phi.shape)
    return sparse.csr_matrix((phi.ravel(), (rows.ravel(), problem.basis.element_dofs[:, cells].ravel())),
                             shape=(len(cells), problem.basis.N))


def _locate(problem, X, Y, Z):
    """The element holding each material point and its basis functions' values there, shape (nbfun, n)."""
    grid = _GRIDS.get(problem)
    if grid is None:
        grid = _GRIDS[problem] = _tensor_grid(problem.basis) or _CurvedLocator(problem.basis)
    if isinstance(grid, _CurvedLocator):
        cells, ref = grid.locate(np.vstack([X, Y, Z]))
    else:
        axes, cell_of, origin, inverse = grid
        idx = [np.clip(np.searchsorted(ax, v, side="right") - 1, 0, len(ax) - 2) for v, ax in zip((X, Y, Z), axes)]
        cells = cell_of[idx[0], idx[1], idx[2]]
        ref = np.einsum("nij,nj->in", inverse[cells], np.column_stack([X, Y, Z]) - origin[cells])
    elem = problem.basis.elem
    return cells, np.array([elem.lbasis(ref, k)[0] for k in range(problem.basis.Nbfun)])


class _CurvedLocator:
    """Element and reference coordinates of points in a mesh of 27-node (triquadratic) elements."""

    CANDIDATES = 8  # nearest element centres tried per point
    NEWTON_STEPS = 12

    def __init__(self, basis):
        from scipy.spatial import cKDTree
        from skfem import ElementHex2

        mesh = basis.mesh
        self.nodes = mesh.doflocs[:, mesh.dofs.element_dofs]  # (3, 27, ne): the geometry of each element
        self.powers = np.rint(2 * ElementHex2.doflocs).astype(int)  # (27, 3): node k at (i, j, l) / 2
        self.nelems = self.nodes.shape[2]
        self.tree = cKDTree(self.nodes.mean(axis=1).T)

    def _shape(self, xi):
        """Triquadratic shape functions (27, n) and their reference gradients (3, 27, n) at ``xi`` (3, n)."""
        x = xi[:, None, :]
        lag = np.stack([2 * (x - 0.5) * (x - 1), -4 * x * (x - 1), 2 * x * (x - 0.5)])  # (3 nodes, 3, 1, n)
        dlag = np.stack([4 * x - 3, 4 - 8 * x, 4 * x - 1])
        i, j, k = self.powers.T
        L = [lag[i, 0, 0], lag[j, 1, 0], lag[k, 2, 0]]
        D = [dlag[i, 0, 0], dlag[j, 1, 0], dlag[k, 2, 0]]
        return L[0] * L[1] * L[2], np.stack([D[0] * L[1] * L[2], L[0] * D[1] * L[2], L[0] * L[1] * D[2]])

    def _inverse(self, P, tind):
        """Unclipped Newton inverse of the maps of elements ``tind`` at points ``P`` (3, n)."""
        G = self.nodes[:, :, tind]
        xi = np.full(P.shape, 0.5)
        with np.errstate(all="ignore"):
            for _ in range(self.NEWTON_STEPS):
                N, dN = self._shape(xi)
                J = np.einsum("ikn,jkn->nij", G, dN)
                r = P - np.einsum("ikn,kn->in", G, N)
                xi = xi + np.linalg.solve(J, r.T[:, :, None])[:, :, 0].T
        return xi

    def locate(self, P):
        """``(cells, reference coordinates (3, n))`` of points ``P`` (3, n): the candidate
        whose reference box holds the point, or the one it is nearest outside."""
        _, cand = self.tree.query(P.T, k=min(self.CANDIDATES, self.nelems))
        cand = cand.reshape(P.shape[1], -1)
        cells, ref = cand[:, 0].copy(), np.full(P.shape, 0.5)
        outside = np.full(P.shape[1], np.inf)
        todo = np.arange(P.shape[1])
        for j in range(cand.shape[1]):
            xi = self._inverse(P[:, todo], cand[todo, j])
            d = np.max(np.maximum(-xi, xi - 1.0), axis=0)
            d = np.where(np.isfinite(d), np.maximum(d, 0.0), np.inf)
            better = d < outside[todo]
            sel = todo[better]
            cells[sel], ref[:, sel], outside[sel] = cand[sel, j], xi[:, better], d[better]
            todo = todo[outside[todo] > 1e-9]
            if not len(todo):
                break
        return cells, ref


def _tensor_grid(basis):
    """``(axes, cell index per grid box, map origins, inverse map matrices)`` when the mesh is a
    tensor grid of axis-aligned boxes with affine element maps, else False."""
    mesh = basis.mesh
    axes = [np.unique(c) for c in mesh.p]
    shape = tuple(len(a) - 1 for a in axes)
    ne = mesh.t.shape[1]
    if np.prod(shape) != ne:
        return False
    lo = mesh.p[:, mesh.t].min(axis=1)
    idx = [np.searchsorted(a, l) for a, l in zip(axes, lo)]
    cell_of = np.full(shape, -1)
    cell_of[idx[0], idx[1], idx[2]] = np.arange(ne)
    if (cell_of < 0).any():
        return False
    # Affine map x = origin + A xi from the images of the reference origin and unit vectors,
    # checked at an interior point.
    ref = np.array([[0.0, 1.0, 0.0, 0.0, 0.3], [0.0, 0.0, 1.0, 0.0, 0.6], [0.0, 0.0, 0.0, 1.0, 0.8]])
    x = basis.mapping.F(ref)  # (3, ne, 5)
    origin = x[:, :, 0].T
    A = (x[:, :, 1:4] - x[:, :, :1]).transpose(1, 0, 2)  # (ne, 3, 3), column k: image of unit vector k
    if not np.allclose(np.einsum("nij,j->ni", A, ref[:, 4]) + origin, x[:, :, 4].T, rtol=0, atol=1e-12):
        return False
    return axes, cell_of, origin, np.linalg.inv(A)


def mid_surface_points(problem: "SwellingProblem", u: NDArray[np.float64], X: NDArray[np.float64],
                       Y: NDArray[np.float64]) -> NDArray[np.float64]:
    """Deformed positions of the middle-surface material points ``(X, Y, h/2)``, shape (n, 3)."""
    return deformed_points(problem, u, X, Y, np.full_like(X, problem.plate_mesh.mid_height))


def geometric_mid_surface_points(problem: "SwellingProblem", u: NDArray[np.float64], X: NDArray[np.float64],
                                 Y: NDArray[np.float64]) -> NDArray[np.float64]:
    """Points of the swollen plate's geometric middle surface, shape (n, 3): halfway between the
    deformed bottom and top faces along the material fibre through ``(X, Y)``.

    The material surface ``Z = h/2`` (:func:`mid_surface_points`) lies off it by half the difference
    of the layers' swollen thicknesses: the surface the reduced models describe is this one.
    """
    bottom, top = (deformed_points(problem, u, X, Y, np.full_like(X, z)) for z in problem.plate_mesh.interfaces[[0, -1]])
    return 0.5 * (bottom + top)


#: Surfaces a curvature is measured on: the material one at mid dry thickness, or the geometric one.
MID_SURFACES = {"material": mid_surface_points, "geometric": geometric_mid_surface_points}
