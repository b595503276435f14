"""The von Kármán plate on a quarter mesh: energy, residual and Hessian.

Unknowns: the in-plane displacement ``u`` (vector quartic Lagrange, enough to cancel the
compatible part of ``1/2 grad w (x) grad w`` for a quadratic ``w`` exactly) and the
transverse displacement ``w`` (C1 Argyris quintic triangles, so the curvature ``grad grad w``
is square-integrable). The energy of the quarter plate (J) is

    Pi = int 1/2 (e - e0)^T s A (e - e0) + 1/2 (k - k0)^T s^3 D (k - k0) dA,
    e = sym grad u + 1/2 grad w (x) grad w,      k = grad grad w,

in Voigt form (engineering shear), ``s`` the thickness profile, ``e0`` and ``k0`` the
section's natural strain and curvature. Moderate rotations: the membrane strain keeps only
the quadratic term of ``w``, so slopes must stay small (``|grad w| << 1``).
"""

import numpy as np
import skfem
from numpy.typing import NDArray
from scipy import sparse

from .argyris import ElementTriArgyrisVectorised
from .assemble import assemble_matrix, assemble_vector, contract, voigt_times
from .mesh import L2Projection, class_constraints
from .section import PlateSection

__all__ = ["VonKarmanPlate", "DEFAULT_INTORDER"]

# Quadrature order of the triangle rules: products of quartic slopes, exact for the
# quadratic shapes of the uniform-curvature tests; raising it to 10 changes the Mansfield
# critical curvature by < 1e-9 (tests/test_plate.py)
DEFAULT_INTORDER = 8


# Field arrays end in (nel, nqp); the Voigt helpers act on the axes just before those, so a
# leading axis of local basis functions passes through

def _voigt_of_gradient(g):
    """Voigt strain of a displacement gradient ``g[..., i, j, :, :] = d u_i / d x_j``."""
    return np.stack([g[..., 0, 0, :, :], g[..., 1, 1, :, :], g[..., 0, 1, :, :] + g[..., 1, 0, :, :]], axis=-3)


def _voigt_of_slopes(a, b):
    """Voigt form of ``sym(a (x) b)`` (engineering shear ``a_1 b_2 + a_2 b_1``) of two slope fields."""
    a0, a1, b0, b1 = a[..., 0, :, :], a[..., 1, :, :], b[..., 0, :, :], b[..., 1, :, :]
    return np.stack([a0 * b0, a1 * b1, a0 * b1 + a1 * b0], axis=-3)


def _voigt_of_hessian(h):
    return np.stack([h[..., 0, 0, :, :], h[..., 1, 1, :, :], 2 * h[..., 0, 1, :, :]], axis=-3)


def _dot(a, b):
    return np.einsum("i...,i...->...", a, b)


class VonKarmanPlate:
    """A von Kármán plate of one section on one quarter mesh.

    Parameters
    ----------
    mesh : skfem.MeshTri
        The quarter plate (:func:`~platetheory.plate.mesh.quarter_mesh`), in m.
    section : PlateSection
        Stiffness, thickness profile, natural strain and curvature.
    intorder : int
        Quadrature order.

    Notes
    -----
    The unknown vector is ``x = [u; w]`` (``u`` first, :attr:`n_u` entries); every method
    takes and returns SI quantities of the quarter plate.
    """

    def __init__(self, mesh: skfem.MeshTri, section: PlateSection, intorder: int = DEFAULT_INTORDER):
        self.mesh = mesh
        self.ubasis = skfem.Basis(mesh, skfem.ElementVector(skfem.ElementTriP4()), intorder=intorder)
        self.wbasis = skfem.Basis(mesh, ElementTriArgyrisVectorised(), quadrature=self.ubasis.quadrature)
        self.n_u = int(self.ubasis.N)
        self.size = self.n_u + int(self.wbasis.N)
        self.section = section
        x = np.asarray(self.ubasis.global_coordinates())
        self._s = section.profile(x[0], x[1])
        self._dx = self.ubasis.dx
        # the local basis functions at the quadrature points, local index first
        self._uval = np.stack([np.asarray(phi[0]) for phi in self.ubasis.basis])
        self._ugrad = np.stack([phi[0].grad for phi in self.ubasis.basis])
        self._wval = np.stack([np.asarray(phi[0]) for phi in self.wbasis.basis])
        self._wgrad = np.stack([phi[0].grad for phi in self.wbasis.basis])
        self._whess = np.stack([phi[0].hess for phi in self.wbasis.basis])
        self._bu = _voigt_of_gradient(self._ugrad)
        self._bk = _voigt_of_hessian(self._whess)
        self._uu_cache: tuple[NDArray[np.float64], sparse.csr_matrix] | None = None

    def with_section(self, section: PlateSection) -> "VonKarmanPlate":
        """The same mesh and bases with another section (same thickness profile: bases reused)."""
        other = object.__new__(VonKarmanPlate)
        other.__dict__.update(self.__dict__)
        other.section = section
        if section.thickness_profile is not self.section.thickness_profile:
            x = np.asarray(self.ubasis.global_coordinates())
            other._s = section.profile(x[0], x[1])
            other._uu_cache = None
        return other

    def split(self, x: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(u, w)`` DOF vectors of the unknown vector."""
        return x[:self.n_u], x[self.n_u:]

    def _fields(self, x):
        """Slopes, strains and stress resultants at the quadrature points (shapes (2|3, nel, nqp))."""
        u, w = self.split(x)
        sec = self.section
        ue, we = u[self.ubasis.element_dofs], w[self.wbasis.element_dofs]
        ugrad = np.einsum("ie,iabeq->abeq", ue, self._ugrad)
        slope = np.einsum("ie,iaeq->aeq", we, self._wgrad)
        hess = np.einsum("ie,iabeq->abeq", we, self._whess)
        strain = _voigt_of_gradient(ugrad) + _voigt_of_slopes(slope, slope) / 2 - sec.natural_strain[:, None, None]
        bend = _voigt_of_hessian(hess) - sec.natural_curvature[:, None, None]
        force = self._s * voigt_times(sec.stretching, strain)
        moment = self._s ** 3 * voigt_times(sec.bending, bend)
        return slope, strain, bend, force, moment

    def energy(self, x: NDArray[np.float64]) -> float:
        """Elastic energy of the quarter plate (J)."""
        _, strain, bend, force, moment = self._fields(x)
        return float(((_dot(force, strain) + _dot(moment, bend)) * self._dx).sum() / 2)

    def residual(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Gradient of :meth:`energy` (N, or N m for the derivative DOFs of ``w``)."""
        slope, _, _, force, moment = self._fields(x)
        ru = contract("aeq,iaeq,eq->ei", force, self._bu, self._dx)
        bw = _voigt_of_slopes(slope, self._wgrad)
        rw = (contract("aeq,iaeq,eq->ei", force, bw, self._dx)
              + contract("aeq,iaeq,eq->ei", moment, self._bk, self._dx))
        return np.concatenate([assemble_vector(self.ubasis.element_dofs, ru, self.n_u),
                               assemble_vector(self.wbasis.element_dofs, rw, self.wbasis.N)])

    def hessian(self, x: NDArray[np.float64]) -> sparse.csr_matrix:
        """Hessian of :meth:`energy`, symmetric, shape (size, size)."""
        slope, _, _, force, _ = self._fields(x)
        sec = self.section
        bw = _voigt_of_slopes(slope, self._wgrad)
        abw = self._s * np.einsum("ab,ibeq->iaeq", sec.stretching, bw)
        wu = contract("jaeq,iaeq,eq->eij", abw, self._bu, self._dx)
        # geometric term: N : sym(grad dw (x) grad v)
        n_tensor = np.array([[force[0], force[2]], [force[2], force[1]]])
        ww = (contract("jaeq,iaeq,eq->eij", abw, bw, self._dx)
              + contract("iaeq,abeq,jbeq,eq->eij", self._wgrad, n_tensor, self._wgrad, self._dx)
              + contract("iaeq,ab,jbeq,eq->eij", self._bk, sec.bending, self._bk, self._s ** 3 * self._dx))
        ue, we = self.ubasis.element_dofs, self.wbasis.element_dofs
        shape_uw = (self.n_u, self.wbasis.N)
        uw = assemble_matrix(ue, we, wu, shape_uw)
        return sparse.bmat([[self._uu(), uw], [uw.T, assemble_matrix(we, we, ww, (self.wbasis.N,) * 2)]],
                           format="csr")

    def _uu(self) -> sparse.csr_matrix:
        """The in-plane block: linear, the same at every state of one section's stiffness."""
        if self._uu_cache is None or self._uu_cache[0] is not self.section.stretching:
            k = contract("iaeq,ab,jbeq,eq->eij", self._bu, self.section.stretching, self._bu, self._s * self._dx)
            self._uu_cache = (self.section.stretching,
                              assemble_matrix(self.ubasis.element_dofs, self.ubasis.element_dofs, k, (self.n_u,) * 2))
        return self._uu_cache[1]

    def cylinder(self, curvature: float) -> NDArray[np.float64]:
        """The unstretched (to second order) cylinder ``w = k x^2/2`` about the y axis (a start)."""
        k = float(curvature)
        points = np.asarray(self.ubasis.global_coordinates())
        x = points[0]
        u = self.ubasis.project(np.stack([-k ** 2 * x ** 3 / 6, np.zeros_like(x)]))
        return np.concatenate([u, self.wbasis.project(k * x ** 2 / 2)])

    def transfer_from(self, other: "VonKarmanPlate", x: NDArray[np.float64]) -> NDArray[np.float64]:
        """A state of ``other`` (another mesh of the same plate) L2-projected onto this model's bases."""
        cached = self.__dict__.get("_projections")
        if cached is None or cached[0] is not other.wbasis:
            # the vector basis interleaves its two components' DOFs: each is a scalar quartic field
            scalars = [skfem.Basis(m.mesh, skfem.ElementTriP4(), quadrature=m.ubasis.quadrature) for m in (self, other)]
            self._projections = cached = (other.wbasis, L2Projection(*scalars), L2Projection(self.wbasis, other.wbasis))
        _, in_plane, deflection = cached
        u, w = other.split(x)
        projected = np.empty(self.n_u)
        for comp in range(2):
            projected[comp::2] = in_plane(u[comp::2])
        return np.concatenate([projected, deflection(w)])

    def constraints(self, reflection_class: str) -> NDArray[np.int64]:
        """Indices of ``x`` fixed at zero in a reflection class (:func:`~platetheory.plate.mesh.class_constraints`)."""
        return class_constraints(self.mesh, self.ubasis, self.wbasis, reflection_class)

    def deflection(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """``w`` at the mesh vertices (m)."""
        return self.split(x)[1][self.wbasis.nodal_dofs[0]]

    def measure(self, x: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
        """Centre curvature ``(w_xx, w_yy, w_xy)``, its plate average (1/m) and the largest rotation
        ``arctan |grad w|`` (rad)."""
        _, w = self.split(x)
        origin = int(np.argmin(np.hypot(*self.mesh.p)))
        centre = w[self.wbasis.nodal_dofs[3:, origin]][[0, 2, 1]]
        hess = np.einsum("ie,iabeq->abeq", w[self.wbasis.element_dofs], self._whess)
        slope = np.einsum("ie,iaeq->aeq", w[self.wbasis.element_dofs], self._wgrad)
        mean = np.array([(h * self._dx).sum() for h in (hess[0, 0], hess[1, 1], hess[0, 1])]) / self._dx.sum()
        return centre, mean, float(np.arctan(np.sqrt((slope ** 2).sum(axis=0)).max()))

    def mass(self) -> sparse.csr_matrix:
        """The L2 mass matrix of ``[u; w]`` (m^2), the metric of the stability eigenproblem."""
        mu = contract("iaeq,jaeq,eq->eij", self._uval, self._uval, self._dx)
        mw = contract("ieq,jeq,eq->eij", self._wval, self._wval, self._dx)
        ue, we = self.ubasis.element_dofs, self.wbasis.element_dofs
        return sparse.block_diag([assemble_matrix(ue, ue, mu, (self.n_u,) * 2),
                                  assemble_matrix(we, we, mw, (self.wbasis.N,) * 2)], format="csr")
