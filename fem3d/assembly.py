"""Vectorised energy, residual and tangent of the steady-state gel problem.

Everything is assembled with array operations over all elements and
quadrature points at once: one Python callback per basis pair (scikit-fem's
``BilinearForm``) is about 100x slower for a nonlinear tangent with 81 local
DOFs (docs/fem.md). The sparsity pattern is built once; each assembly is then a
single ``np.bincount`` into the CSR data array.

Unknowns are nondimensional displacements (divided by ``L2``), ordered
node-major: DOF ``3 n + i`` is component ``i`` at node ``n``.
"""

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray
import scipy.sparse as sp
from skfem import Basis, ElementHex2, ElementHexS2

from .material import CompositeMaterial, cofactor, gel_material, volume_ratio
from .mixed import DilatationProjection, fbar_derivatives, fbar_energy

if TYPE_CHECKING:
    from platetheory.models import Bath, LayeredPlate

    from .mesh import PlateMesh

__all__ = ["SwellingProblem"]

_ELEMENTS = {"hex2": ElementHex2, "hexs2": ElementHexS2}
# 3x3x3 Gauss points: exact for the triquadratic mass-like terms, and the
# lowest order free of spurious zero-energy modes for both element families;
# scikit-fem's default for Hex2 (intorder 6, 64 points) costs 2.4x more.
INTORDER = 4
BARRIER_STEP = -0.5
"""Relative change of ``J - 1`` below which a Newton step gets the barrier correction (measured:
-0.25, -0.5 and -0.9 gave 35, 36 and 33 iterations at 12 per side on the G 1e9 plate, and -0.9
26 instead of 25 at 4 per side; each correction costs a second factorisation)."""
# Per-element shear moduli, Flory parameters and fibre stiffnesses (None without fibres).
_Materials = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64] | None]


class SwellingProblem:
    """The discrete steady-state energy ``E(u)`` of a layered gel plate and its derivatives.

    Parameters
    ----------
    plate_mesh : fem3d.mesh.PlateMesh
    plate : platetheory.LayeredPlate
    bath : platetheory.Bath
    element : {"hex2", "hexs2"}
    formulation : {"displacement", "mixed"}
        ``"mixed"``: the mixing term on the element-wise linear projection of ``J``
        (:mod:`fem3d.mixed`), for nearly incompressible layers.

    Attributes
    ----------
    ndofs : int
        Number of displacement DOFs (before constraints).
    free : ndarray of int
        Unconstrained DOFs (rigid motions and symmetry planes removed).
    """

    def __init__(self, plate_mesh: "PlateMesh", plate: "LayeredPlate", bath: "Bath", element: str = "hex2",
                 formulation: str = "displacement") -> None:
        if formulation not in ("displacement", "mixed"):
            raise ValueError(f"formulation = {formulation!r}; valid: 'displacement' or 'mixed'")
        mesh = plate_mesh.mesh
        self.plate_mesh = plate_mesh
        self.basis = Basis(mesh, _ELEMENTS[element](), intorder=INTORDER)
        nb = self.basis.Nbfun
        grad = np.stack([self.basis.basis[a][0].grad for a in range(nb)])  # (nb, 3, ne, nq)
        self.grad = np.ascontiguousarray(grad.transpose(2, 3, 0, 1))  # (ne, nq, nb, 3)
        self.dx = self.basis.dx  # (ne, nq)
        self.gradw = self.grad * self.dx[:, :, None, None]
        # Layouts of the element contractions (deformation_gradient, _assemble_matrix,
        # _assemble_vector): grad as (e, q, L, b), weighted grad as (e, a, (q, J)).
        self._grad_Lb = np.ascontiguousarray(self.grad.transpose(0, 1, 3, 2))
        self._gradw_a_qJ = np.ascontiguousarray(self.gradw.transpose(0, 2, 1, 3)).reshape(len(self.dx), nb, -1)
        nodes = self.basis.element_dofs.T  # (ne, nb)
        self.nnodes = self.basis.N
        self.ndofs = 3 * self.nnodes
        self.element_dofs = (3 * nodes[:, :, None] + np.arange(3)).reshape(len(nodes), 3 * nb)
        self.formulation = formulation
        self.dilatation = DilatationProjection(self.basis) if formulation == "mixed" else None

        self.stress_scale = bath.stress_scale  # R T / Omega (Pa)
        layers = plate.layers
        lay = plate_mesh.layer_of_element
        self.g = bath.reduced_modulus(np.array([x.shear_modulus for x in layers])[lay])
        self.chi = np.array([x.chi for x in layers])[lay]
        self.m = bath.reduced_potential
        fib = np.array([x.has_fibres for x in layers])[lay]
        # Fibre terms are evaluated only on reinforced elements.
        self.fibre_elements = np.flatnonzero(fib)
        if len(self.fibre_elements):
            e = np.array([x.fibre_direction if x.has_fibres else (0.0, 0.0, 0.0) for x in layers])[lay]
            gam = np.array([x.fibre_stiffness for x in layers])[lay]
            self.fibre_e = e[self.fibre_elements][:, None, :]
            self.fibre_gamma = gam[self.fibre_elements][:, None]

        self.free = np.setdiff1d(np.arange(self.ndofs), self._constrained_dofs())
        self._build_pattern()

    # -- continuation in the layer contrast ---------------------------------
    def material_arrays(self) -> _Materials:
        """Copy of the per-element material data, for :meth:`set_contrast`."""
        fib = (self.fibre_gamma.copy(),) if len(self.fibre_elements) else (None,)
        return (self.g.copy(), self.chi.copy()) + fib

    def set_contrast(self, s: float, target: _Materials) -> None:
        """Interpolate the materials between a homogeneous plate (``s = 0``) and ``target`` (``s = 1``).

        At ``s = 0`` every element has the volume-weighted geometric mean of
        ``g``, the mean ``chi`` and no fibres, so homogeneous free swelling is the
        exact solution; moduli are interpolated geometrically because the
        swelling depends on ``log G``.
        """
        g, chi, gamma = target
        w = self.dx.sum(axis=1)
        g_ref = np.exp(np.sum(w * np.log(g)) / w.sum())
        self.g = g_ref ** (1.0 - s) * g**s
        self.chi = (1.0 - s) * (np.sum(w * chi) / w.sum()) + s * chi
        if gamma is not None:
            self.fibre_gamma = s * gamma

    # -- constraints -------------------------------------------------------
    def _constrained_dofs(self):
        """Symmetry planes (quarter) and an isostatic set removing rigid motions.

        A statically determinate support of a self-equilibrated body carries no
        reaction, so these constraints do not perturb the solution.
        """
        X = self.basis.doflocs
        tol = 1e-9
        at = lambda cond: np.flatnonzero(cond)  # noqa: E731
        origin = at((np.abs(X[0]) < tol) & (np.abs(X[1]) < tol) & (np.abs(X[2]) < tol))[0]
        if self.plate_mesh.quarter:
            return np.unique(np.concatenate([3 * at(np.abs(X[0]) < tol), 3 * at(np.abs(X[1]) < tol) + 1,
                                             [3 * origin + 2]]))
        top = at((np.abs(X[0]) < tol) & (np.abs(X[1]) < tol) & (np.abs(X[2] - X[2].max()) < tol))[0]
        on_x = at((np.abs(X[1]) < tol) & (np.abs(X[2]) < tol) & (X[0] > tol))
        side = on_x[np.argmin(X[0, on_x])]
        self._support = (origin, top, side)
        return np.array(sorted([3 * origin, 3 * origin + 1, 3 * origin + 2, 3 * top, 3 * top + 1, 3 * side + 1]))

    def rigidly_supported(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Deformed nodal positions ``x``, shape (3, nnodes), moved rigidly onto the support.

        The full plate's isostatic support holds the origin, the x and y of the node above it
        and the y of the nearest node on the x axis: the motion takes the first to the origin,
        the second onto the z axis and the third into the xz-plane, so the supported DOFs of
        the result vanish and its shape is ``x``'s. Zeroing them instead leaves a kink there
        that Newton removes by turning the whole plate, one linearised rotation per iteration:
        with fibres at 45 degrees the start's in-plane shear made that 15 iterations of rotation
        about z, 0.3 rad in all (measured). A quarter plate's supports are its symmetry planes,
        which a symmetric start satisfies: ``x`` is returned as it is.
        """
        if self.plate_mesh.quarter:
            return x
        origin, top, side = self._support
        up, along = x[:, top] - x[:, origin], x[:, side] - x[:, origin]
        e3 = up / np.linalg.norm(up)
        e1 = along - (along @ e3) * e3
        e1 /= np.linalg.norm(e1)
        Q = np.array([e1, np.cross(e3, e1), e3])  # rows: the new axes
        return Q @ (x - x[:, origin:origin + 1])

    def _build_pattern(self):
        self._scatter, self._keep, self._csr, self._nnz = self._pattern(self.free)
        self._patterns = {}

    def _pattern(self, dofs):
        """Scatter map of the element matrices into the CSR matrix on ``dofs``.

        The DOF pattern is the node pattern with 3 x 3 blocks: the ``nb^2`` node pairs of
        each element are sorted, not the ``(3 nb)^2`` DOF pairs (9 times fewer keys; on the
        9k-DOF full plate 0.33 -> 0.14 s for the free DOFs and 0.24 -> 0.10 s for all of
        them, measured), and the positions of the DOF entries follow from each node row's
        start and length. ``dofs`` then keeps the rows and columns it lists, in order.
        """
        nodes = self.basis.element_dofs.T.astype(np.int64)  # (ne, nb)
        ne, nb = nodes.shape
        N = self.nnodes
        keys, pos = np.unique((nodes[:, :, None] * N + nodes[:, None, :]).ravel(), return_inverse=True)
        row_n = keys // N
        start = np.concatenate([[0], np.cumsum(np.bincount(row_n, minlength=N))])  # node CSR indptr
        deg = np.diff(start)
        # Entry (A, B) of the node pattern at position p, block entry (i, k), sits in the DOF
        # pattern at 9 start[A] + 3 i deg[A] + 3 (p - start[A]) + k.
        p = np.arange(len(keys))
        block = (9 * start[row_n] + 3 * (p - start[row_n]))[:, None, None] \
            + 3 * deg[row_n][:, None, None] * np.arange(3)[None, :, None] + np.arange(3)[None, None, :]
        cols_of = np.empty(9 * len(keys), np.int64)  # column of each DOF-pattern entry, in CSR order
        cols_of[block.ravel()] = np.broadcast_to((3 * (keys % N))[:, None, None] + np.arange(3), block.shape).ravel()
        rows_of = np.repeat(np.arange(3 * N), np.repeat(3 * deg, 3))  # DOF row 3 A + i holds 3 deg[A]
        A = nodes[:, :, None]  # node of the element row
        pos = pos.reshape(ne, nb, nb)
        entry = (9 * start[A] + 3 * (pos - start[A]))[:, :, None, :, None] \
            + (3 * deg[nodes])[:, :, None, None, None] * np.arange(3)[:, None, None] + np.arange(3)
        reduced = -np.ones(self.ndofs, dtype=np.int64)
        reduced[dofs] = np.arange(len(dofs))
        kept = (reduced[rows_of] >= 0) & (reduced[cols_of] >= 0)
        new_position = np.cumsum(kept) - 1
        ed = reduced[self.element_dofs]
        keep = ((ed[:, :, None] >= 0) & (ed[:, None, :] >= 0)).ravel()
        scatter = new_position[entry.ravel()[keep]]
        n = len(dofs)
        indptr = np.concatenate([[0], np.cumsum(np.bincount(reduced[rows_of[kept]], minlength=n))])
        c = reduced[cols_of[kept]]
        return scatter, keep, (c.astype(np.int32), indptr.astype(np.int32), (n, n)), int(kept.sum())

    # -- kinematics --------------------------------------------------------
    def deformation_gradient(self, u: NDArray[np.float64]) -> NDArray[np.float64]:
        """``F`` at every quadrature point, shape (nelems, nq, 3, 3), for full DOF vector ``u``."""
        ue = u[self.element_dofs].reshape(len(self.element_dofs), -1, 3)  # (ne, nb, 3)
        # F^T[e,q] = grad[e,q]^T ue[e], a batched matmul (einsum over a: 4x slower, measured)
        F = np.ascontiguousarray(np.matmul(self._grad_Lb, ue[:, None]).swapaxes(-1, -2))
        F += np.eye(3)
        return F

    def deformation_gradient_at(self, u: NDArray[np.float64], point: NDArray[np.float64],
                                inside: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """``F`` exactly from the FE field at nondimensional material points.

        ``point`` is one point, shape (3,), giving ``F`` of shape (3, 3), or several,
        shape (n, 3), giving shape (n, 3, 3). ``F`` jumps across element faces; ``inside``
        (a point) selects the one element whose polynomial is used for every point (points
        on its boundary, or finite-difference stencils within it); without it each point's
        element is found. Points sharing an element share one basis evaluation.
        """
        mesh = self.basis.mesh
        points = np.atleast_2d(np.asarray(point, dtype=float))
        finder = mesh.element_finder()
        if inside is None:
            # one point at a time: on a face the finder's choice of element depends on the batch
            elements = np.array([finder(*p[:, None])[0] for p in points])
        else:
            elements = np.full(len(points), finder(*np.asarray(inside, dtype=float)[:, None])[0])
        F = np.empty((len(points), 3, 3))
        for elem in np.unique(elements):
            which = np.flatnonzero(elements == elem)
            local = self.basis.mapping.invF(points[which].T[:, None, :], tind=np.array([elem]))[:, 0, :]
            at = Basis(mesh, self.basis.elem, quadrature=(local, np.ones(len(which))), elements=np.array([elem]))
            grad = np.stack([at.basis[a][0].grad[:, 0, :] for a in range(at.Nbfun)])  # (nb, 3, k)
            ue = u[self.element_dofs[elem]].reshape(-1, 3)
            F[which] = np.eye(3) + np.einsum("ai,ajk->kij", ue, grad)
        return F[0] if np.ndim(point) == 1 else F

    def material(self, curvature_scale: NDArray[np.float64] | None = None) -> CompositeMaterial:
        """The gel of every element as one composed material (:func:`fem3d.material.gel_material`).

        Built from the current per-element data, so it follows :meth:`set_contrast`;
        the fibre term acts on the reinforced elements only. ``curvature_scale``,
        shape (nelems, nq), scales the Flory-Huggins ``W''`` of the tangent only.
        """
        if not len(self.fibre_elements):
            return gel_material(self.g[:, None], self.chi[:, None], self.m, curvature_scale=curvature_scale)
        return gel_material(self.g[:, None], self.chi[:, None], self.m, self.fibre_gamma, self.fibre_e,
                            fibre_elements=self.fibre_elements, curvature_scale=curvature_scale)

    # -- energy and derivatives -------------------------------------------
    def energy(self, u: NDArray[np.float64]) -> float:
        """Total nondimensional energy ``E(u) / (R T L2^3 / Omega)``; ``+inf`` if ``J <= 1`` anywhere
        (mixed: the projected ``J``, and ``J <= 0``)."""
        F = self.deformation_gradient(u)
        if self.dilatation is None:
            w = self.material().energy(F)
        else:
            w = fbar_energy(self.material(), F, self.dilatation)
        if not np.all(np.isfinite(w)):
            return np.inf
        return float(np.sum(w * self.dx))

    def _stress_and_tangent(self, F, with_tangent, curvature_scale=None):
        """``(P, A, Ke)`` at every quadrature point: stress, pointwise tangent (None without
        ``with_tangent``) and the mixed formulation's element-coupling matrices (else None)."""
        material = self.material(curvature_scale)
        if self.dilatation is None:
            return material.stress(F), material.tangent(F) if with_tangent else None, None
        d = fbar_derivatives(material, F, self.dilatation, with_tangent)
        if not with_tangent:
            return d.stress, None, None
        # Through the projection coefficients c = G^{-1} int psi dJ (D du): the Hessian couples the
        # element's points by M^T D + D^T M + D^T S D, M = int psi W_Ftheta : dF, S = int W_thth psi psi^T.
        D = np.matmul(self.dilatation.inverse_gram, self._moments(d.cofactor))
        M = self._moments(d.mixed)
        cross = np.matmul(M.transpose(0, 2, 1), D)
        coupling = cross + cross.transpose(0, 2, 1) + np.matmul(
            D.transpose(0, 2, 1), np.matmul(self.dilatation.weighted_gram(d.dilatational), D))
        return d.stress, d.tangent, coupling

    def _moments(self, T):
        """``int psi_k T : grad(phi_a e_i) dX`` per element, shape (nelems, 4, 3 nb), of a (ne, nq, 3, 3) field."""
        ne, nq, nb, _ = self.grad.shape
        weighted = self.dilatation.psi[:, :, :, None, None] * T[:, :, None]  # (e, q, k, i, J)
        rows = np.matmul(self._gradw_a_qJ, weighted.transpose(0, 1, 4, 2, 3).reshape(ne, nq * 3, 12))
        return rows.reshape(ne, nb, 4, 3).transpose(0, 2, 1, 3).reshape(ne, 4, -1)

    def residual(self, u: NDArray[np.float64]) -> NDArray[np.float64]:
        """Gradient of the energy with respect to the free DOFs."""
        P, _, _ = self._stress_and_tangent(self.deformation_gradient(u), False)
        return self._assemble_vector(P)

    def residual_and_tangent(self, u: NDArray[np.float64]) -> tuple[NDArray[np.float64], sp.csr_matrix]:
        """``(r, K)``: gradient and Hessian of the energy on the free DOFs (CSR)."""
        P, A, Ke = self._stress_and_tangent(self.deformation_gradient(u), True)
        return self._assemble_vector(P), self._assemble_matrix(A, coupling=Ke)

    def barrier_corrected_tangent(self, u: NDArray[np.float64], d: NDArray[np.float64]) -> sp.csr_matrix | None:
        """The tangent at full DOF vector ``u`` corrected for a Newton step ``d`` (free DOFs) that the barrier cuts.

        Why: near the dry state the Flory-Huggins term behaves like
        ``(J - 1) ln(J - 1)``, whose Newton step in ``J`` overshoots past the
        barrier ``J = 1`` whenever ``J - 1`` has to shrink by more than a factor
        ``e``, while in the variable ``ln(J - 1)`` the same equation is linear.
        A nearly dry stiff layer (``G = 1e9`` Pa: ``J - 1 ~ 1e-4``) then cuts
        every step to 1/4 for a dozen iterations. Where the step predicts a
        relative change ``rho = dJ / (J - 1) < 0`` (linearised ``dJ``), ``W''``
        is multiplied by ``rho / expm1(rho)``, so that the point's own step
        becomes the log-space step ``(J - 1) expm1(rho)``, which never reaches
        ``J = 1``. Only stiffening (the factor is >= 1, and 1 at ``rho = 0``):
        the corrected tangent is positive definite wherever the true one is,
        so the step stays a descent direction; energy and residual are exact,
        so the converged state is the same, and the last iterations are plain
        Newton. Measured on ``bilayer(1e9, 0.05, 0.6, 7e-4)``: 34 -> 25
        iterations at 4 per side, 53 -> 31 at 8, 42 -> 36 at 12 (docs/fem.md).
        The mixed formulation applies the same to its projected ``J``.

        Returns None when no point is predicted to lose more than
        :data:`BARRIER_STEP` of its ``J - 1``: the correction would be small,
        not worth a second factorisation.
        """
        F = self.deformation_gradient(u)
        dF = self.deformation_gradient(self.full_vector(d)) - np.eye(3)
        J = volume_ratio(F)
        dJ = np.einsum("eqij,eqij->eq", cofactor(F), dF)  # dJ = cof F : dF
        if self.dilatation is not None:
            J, dJ = self.dilatation.project(J), self.dilatation.project(dJ)
        rho = dJ / (J - 1.0)
        if not rho.min() < BARRIER_STEP:
            return None
        scale = np.ones_like(rho)
        cut = rho < 0.0
        scale[cut] = rho[cut] / np.expm1(rho[cut])
        _, A, Ke = self._stress_and_tangent(F, True, scale)
        return self._assemble_matrix(A, coupling=Ke)

    def _assemble_vector(self, P):
        # r[e,a,i] = sum_{q,J} gradw[e,q,a,J] P[e,q,i,J] as one batched matmul (einsum: 30x slower, measured)
        ne, nq = self.dx.shape
        re = np.matmul(self._gradw_a_qJ, P.transpose(0, 1, 3, 2).reshape(ne, nq * 3, 3)).reshape(ne, -1)
        r = np.bincount(self.element_dofs.ravel(), weights=re.ravel(), minlength=self.ndofs)
        return r[self.free]

    def _assemble_matrix(self, A, pattern=None, coupling=None):
        scatter, keep, csr, nnz = pattern or (self._scatter, self._keep, self._csr, self._nnz)
        ne, nq, nb, _ = self.grad.shape
        # K[e,(a,i),(b,k)] = sum_{q,J,L} gradw[e,q,a,J] A[e,q,i,J,k,L] grad[e,q,b,L], one (i, k) block at a
        # time: each contraction is a batched matmul whose output is already in the layout the next
        # needs (one transposed copy of the (e, q, a, i, k, L) intermediate cost half the assembly),
        # and the major symmetry A[iJkL] = A[kLiJ] gives the blocks below the diagonal as transposes.
        Ke = np.empty((ne, nb, 3, nb, 3))
        for i in range(3):
            for k in range(i, 3):
                C = np.matmul(A[:, :, i, :, k, :], self._grad_Lb).reshape(ne, nq * 3, nb)  # (e, (q, J), b)
                block = np.matmul(self._gradw_a_qJ, C)  # (e, a, b)
                Ke[:, :, i, :, k] = block
                if k != i:
                    Ke[:, :, k, :, i] = block.transpose(0, 2, 1)
        if coupling is not None:
            Ke += coupling.reshape(Ke.shape)
        data = np.bincount(scatter, weights=Ke.reshape(-1)[keep], minlength=nnz)
        return sp.csr_matrix((data, *csr[:2]), shape=csr[2])

    def full_vector(self, u_free: NDArray[np.float64]) -> NDArray[np.float64]:
        """Embed free-DOF values into a full DOF vector (constrained DOFs zero)."""
        u = np.zeros(self.ndofs)
        u[self.free] = u_free
        return u

    # -- perturbations of a converged state (stability) ----------------------
    def tangent_on(self, u: NDArray[np.float64], dofs: NDArray[np.intp]) -> sp.csr_matrix:
        """Hessian of the energy at full DOF vector ``u`` on the DOF subset ``dofs`` (CSR).

        ``dofs`` (sorted, unique) need not be :attr:`free`: the stability analysis
        uses the DOF sets of its reflection classes.
        """
        key = dofs.tobytes()
        if key not in self._patterns:
            self._patterns[key] = self._pattern(dofs)
        _, A, Ke = self._stress_and_tangent(self.deformation_gradient(u), True)
        return self._assemble_matrix(A, self._patterns[key], Ke)

    def mass_matrix(self, dofs: NDArray[np.intp]) -> sp.csr_matrix:
        """Consistent mass matrix ``int v . w dX`` of displacements on ``dofs`` (dry volume, CSR)."""
        if not hasattr(self, "_mass"):
            phi = np.stack([np.asarray(self.basis.basis[a][0]) for a in range(self.basis.Nbfun)])  # (nb, ne, nq)
            Me = np.einsum("aeq,beq,eq->eab", phi, phi, self.dx)
            nodes = self.basis.element_dofs.T
            rows = np.broadcast_to(nodes[:, :, None], Me.shape).ravel()
            cols = np.broadcast_to(nodes[:, None, :], Me.shape).ravel()
            scalar = sp.csr_matrix((Me.ravel(), (rows, cols)), shape=(self.nnodes, self.nnodes))
            self._mass = sp.kron(scalar, sp.identity(3), format="csr")
        return self._mass[dofs][:, dofs].tocsr()

