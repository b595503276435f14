"""The Koiter plate on a quarter mesh: large rotations, energy, residual and Hessian.

The mid-surface position ``phi = X + U`` of the flat reference ``X = (x, y, 0)`` is unknown in
all three components, each on C1 Argyris quintic triangles. With ``g_a = d phi/d x_a``, the
unit normal ``n = g_1 x g_2 / |g_1 x g_2|``, the metric ``a_ab = g_a . g_b`` and the second
fundamental form ``b_ab = phi_,ab . n``, the energy of the quarter plate (J) is

    Pi = int 1/2 (e - e0)^T s A (e - e0) + 1/2 (k - k0)^T s^3 D (k - k0) dA,
    e = (a - I)/2,      k = b,

in Voigt form (engineering shear), as for :mod:`~platetheory.plate.vonkarman` but without
its moderate-rotation approximation: the energy is invariant under every rigid motion, so
rolls of any curvature are in range while the membrane strain stays small. The derivatives
of ``n`` (``dn = P dm / |m|``, ``P = I - n n``, with its second derivative) are written out in
:meth:`KoiterPlate.hessian`; the tests check them against finite differences.
"""

import numpy as np
import skfem
from numpy.typing import NDArray
from scipy import sparse

from .argyris import ElementTriArgyrisVectorised
from .mesh import REFLECTION_CLASSES, L2Projection, argyris_parity_dofs, line_vertices
from .section import PlateSection
from ..errors import ParameterError
from .assemble import MatrixPattern, assemble_matrix, assemble_vector, contract, voigt_times
from .vonkarman import DEFAULT_INTORDER

__all__ = ["KoiterPlate"]

_E = np.eye(3)
# Levi-Civita symbol
_LEVI = np.zeros((3, 3, 3))
for _i, _j, _k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
    _LEVI[_i, _j, _k], _LEVI[_j, _i, _k] = 1.0, -1.0

# parity of each displacement component under x -> -x in a class symmetric (S) in x: u_1 odd,
# u_2 and w even; an antisymmetric class flips all three
_PARITY_S = (("A", "S", "S"), ("S", "A", "S"))
_FLIP = {"S": "A", "A": "S"}
# elements per product of the Hessian: bounds its work arrays (16 terms of every local DOF) to tens of MB
_CHUNK = 512


def _dot(a, b):
    """Inner product along the component axis -3 (broadcasting a leading axis of local DOFs)."""
    return np.sum(a * b, axis=-3)


def _cross(a, b):
    """Cross product along the component axis -3 (fields end in (nel, nqp))."""
    a0, a1, a2 = (a[..., k, :, :] for k in range(3))
    b0, b1, b2 = (b[..., k, :, :] for k in range(3))
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-3)


def _element_major(terms, part: slice):
    """The terms (each (L, n, nel, nqp)) of the elements ``part`` joined as one (nel, L, sum n, nqp) array."""
    nel = terms[0][0, 0, part].shape[0]
    out = np.empty((nel, terms[0].shape[0], sum(t.shape[1] for t in terms), terms[0].shape[-1]))
    row = 0
    for t in terms:
        out[:, :, row:row + t.shape[1]] = t[:, :, part].transpose(2, 0, 1, 3)
        row += t.shape[1]
    return out


class KoiterPlate:
    """A Koiter (large-rotation) plate of one section on one quarter mesh.

    Parameters
    ----------
    mesh : skfem.MeshTri
        The quarter plate (:func:`~platetheory.plate.mesh.quarter_mesh`), in m.
    section : PlateSection
    intorder : int
        Quadrature order.

    Notes
    -----
    The unknown vector is ``x = [U_1; U_2; U_3]``, each an Argyris DOF vector of
    :attr:`n_scalar` entries (``U_3`` the deflection).
    """

    def __init__(self, mesh: skfem.MeshTri, section: PlateSection, intorder: int = DEFAULT_INTORDER):
        self.mesh = mesh
        self.basis = skfem.Basis(mesh, ElementTriArgyrisVectorised(), intorder=intorder)
        self.n_scalar = int(self.basis.N)
        self.size = 3 * self.n_scalar
        self.section = section
        x = np.asarray(self.basis.global_coordinates())
        self._s = section.profile(x[0], x[1])
        self._dx = self.basis.dx
        self._val = np.stack([np.asarray(phi[0]) for phi in self.basis.basis])
        self._grad = np.stack([phi[0].grad for phi in self.basis.basis])
        self._hess = np.stack([phi[0].hess for phi in self.basis.basis])
        nb = len(self.basis.basis)
        # local DOF L = c nb + i: component c of scalar function i
        self._dofs = np.concatenate([self.basis.element_dofs + c * self.n_scalar for c in range(3)])
        self._component = np.repeat(np.arange(3), nb)
        self._function = np.tile(np.arange(nb), 3)
        # the variations of the tangents by local DOF do not depend on the state: formed once
        self._grad_local = self._grad[self._function]                       # (L, 2, nel, nqp)
        self._hess_local = self._hess[self._function]                       # (L, 2, 2, nel, nqp)
        self._unit = _E[self._component][:, :, None, None]                  # (L, 3, 1, 1)
        # what depends on the mesh alone (the Hessian's sparsity, each class's constraints), found once
        # and shared with every copy of another section (a continuation makes one per step)
        self._mesh_cache: dict = {}

    def with_section(self, section: PlateSection) -> "KoiterPlate":
        """The same mesh and basis with another section."""
        other = object.__new__(KoiterPlate)
        other.__dict__.update(self.__dict__)
        other.__dict__.pop("_last", None)
        other.section = section
        if section.thickness_profile is not self.section.thickness_profile:
            x = np.asarray(self.basis.global_coordinates())
            other._s = section.profile(x[0], x[1])
        return other

    def _state(self, x):
        """Tangents ``g`` (2, 3, nel, nqp), second derivatives (2, 2, 3, nel, nqp), ``m``, ``J``, ``n``."""
        coeff = x.reshape(3, self.n_scalar)[:, self.basis.element_dofs]  # (3, nb, nel)
        g = np.einsum("cie,iaeq->aceq", coeff, self._grad) + _E[:2, :, None, None]
        second = np.einsum("cie,iabeq->abceq", coeff, self._hess)
        m = _cross(g[0], g[1])
        jac = np.sqrt(_dot(m, m))
        return g, second, m, jac, m / jac

    def _strains(self, g, second, n):
        sec = self.section
        strain = np.stack([(_dot(g[0], g[0]) - 1) / 2, (_dot(g[1], g[1]) - 1) / 2, _dot(g[0], g[1])])
        b = np.einsum("abceq,ceq->abeq", second, n)
        bend = np.stack([b[0, 0], b[1, 1], 2 * b[0, 1]])
        return strain - sec.natural_strain[:, None, None], bend - sec.natural_curvature[:, None, None], b

    def energy(self, x: NDArray[np.float64]) -> float:
        """Elastic energy of the quarter plate (J)."""
        g, second, _, _, n = self._state(x)
        strain, bend, _ = self._strains(g, second, n)
        sec = self.section
        density = (self._s * _dot(voigt_times(sec.stretching, strain), strain)
                   + self._s ** 3 * _dot(voigt_times(sec.bending, bend), bend))
        return float((density * self._dx).sum() / 2)

    def _variations(self, x):
        """Everything the residual and the Hessian share, per local DOF ``L`` (leading axis).

        Newton asks for the residual and then the Hessian at one state: the last is kept.
        """
        cached = self.__dict__.get("_last")
        if cached is not None and cached[1] is self.section and np.array_equal(cached[0], x):
            return cached[2]
        out = self._compute_variations(x)
        self._last = (x.copy(), self.section, out)
        return out

    def _compute_variations(self, x):
        g, second, m, jac, n = self._state(x)
        strain, bend, b = self._strains(g, second, n)
        sec = self.section
        force = self._s * voigt_times(sec.stretching, strain)
        moment = self._s ** 3 * voigt_times(sec.bending, bend)
        c, grad = self._component, self._grad_local
        de = np.stack([grad[:, 0] * g[0][c], grad[:, 1] * g[1][c],
                       grad[:, 1] * g[0][c] + grad[:, 0] * g[1][c]], axis=1)
        dm = self._tangent_cross(0, g[1]) - self._tangent_cross(1, g[0])   # dg_1 x g_2 + g_1 x dg_2
        n_dm = _dot(n, dm)
        p_dm = (dm - n * n_dm[:, None]) / jac
        # c_ab = P phi_ab / J: the normal's variation seen by b_ab
        c_ab = (second - n * b[:, :, None]) / jac
        db = self._hess_local * n[c][:, None, None] + np.einsum("abkeq,Lkeq->Labeq", c_ab, dm)
        dk = np.stack([db[:, 0, 0], db[:, 1, 1], 2 * db[:, 0, 1]], axis=1)
        return dict(g=g, second=second, jac=jac, n=n, b=b, force=force, moment=moment, de=de, dm=dm,
                    n_dm=n_dm, p_dm=p_dm, dk=dk)

    def _tangent_cross(self, a: int, vector):
        """``dg_a x vector`` for every local DOF (L, 3, nel, nqp): ``dg_a = d psi/d x_a e_c`` of DOF ``L``
        (component ``c``), so three cross products ``e_c x vector`` serve every DOF."""
        return self._grad_local[:, a][:, None] * _cross(_E[:, :, None, None], vector)[self._component]

    def residual(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Gradient of :meth:`energy` (N, or N m for derivative DOFs)."""
        v = self._variations(x)
        r = contract("aeq,Laeq,eq->eL", v["force"], v["de"], self._dx) \
            + contract("aeq,Laeq,eq->eL", v["moment"], v["dk"], self._dx)
        return assemble_vector(self._dofs, r, self.size)

    def hessian(self, x: NDArray[np.float64]) -> sparse.csr_matrix:
        """Hessian of :meth:`energy`, symmetric, shape (size, size)."""
        v = self._variations(x)
        sec, dx = self.section, self._dx
        force, moment, jac, n = v["force"], v["moment"], v["jac"], v["n"]
        # bending: M : d2b, with M_hat the tensor of the Voigt moment (2 M_12 pairs with 2 b_12)
        m_hat = np.array([[moment[0], moment[2]], [moment[2], moment[1]]])
        mu = np.einsum("abeq,Labeq->Leq", m_hat, self._hess_local)[:, None] * self._unit   # (L, 3, nel, nqp)
        phi_hat = np.einsum("abeq,abceq->ceq", m_hat, v["second"])
        beta = _dot(phi_hat, n)
        c_vec = (phi_hat - n * beta) / jac
        # C . d2m with d2m = dg1_L x dg2_K + dg1_K x dg2_L
        w2 = self._tangent_cross(1, c_vec)
        # the Hessian is Q + Q^T, Q = sum over the terms of left_L . right_K: the symmetric products
        # (stretching, bending, the normal's curvature term) at half weight, the others whole; one
        # batched product over all of them instead of one einsum per term: 42 ms against 92 at 2,082 DOFs
        left = (self._s * np.einsum("ab,Lbeq->Laeq", sec.stretching / 2, v["de"]),
                self._s ** 3 * np.einsum("ab,Lbeq->Laeq", sec.bending / 2, v["dk"]),
                -v["dm"] * (beta / (2 * jac)), mu, self._grad_local[:, 0][:, None] * self._unit,
                -(_dot(c_vec, v["dm"]) / jac)[:, None])
        right = (v["de"], v["dk"], v["p_dm"], v["p_dm"], w2, v["n_dm"][:, None])
        nel, size = dx.shape[0], left[0].shape[0]
        k = np.empty((nel, size, size))
        for start in range(0, nel, _CHUNK):
            part = slice(start, start + _CHUNK)
            # element-major operands written term by term (a copy of the joined terms cost more than the product)
            lw, rw = (_element_major(terms, part) for terms in (left, right))
            lw *= dx[part, None, None, :]
            q = lw.reshape(lw.shape[0], size, -1) @ rw.reshape(lw.shape[0], size, -1).transpose(0, 2, 1)
            k[part] = q + q.transpose(0, 2, 1)
        # membrane: N . d2e is (grad psi_i . N grad psi_j) on equal components, one scalar block
        n_tensor = np.array([[force[0], force[2]], [force[2], force[1]]])
        scalar = contract("iaeq,abeq,jbeq,eq->eij", self._grad, n_tensor, self._grad, dx)
        nb = scalar.shape[1]
        for c in range(3):
            k[:, c * nb:(c + 1) * nb, c * nb:(c + 1) * nb] += scalar
        if "pattern" not in self._mesh_cache:
            self._mesh_cache["pattern"] = MatrixPattern(self._dofs, self._dofs, (self.size, self.size))
        return self._mesh_cache["pattern"].assemble(k)

    def mass(self) -> sparse.csr_matrix:
        """The L2 mass matrix of the three components (m^2)."""
        mw = contract("ieq,jeq,eq->eij", self._val, self._val, self._dx)
        one = assemble_matrix(self.basis.element_dofs, self.basis.element_dofs, mw, (self.n_scalar,) * 2)
        return sparse.block_diag([one, one, one], format="csr")

    def cylinder(self, curvature: float) -> NDArray[np.float64]:
        """The unstretched cylinder of ``curvature`` (1/m) bent about the y axis, projected (a start)."""
        k = float(curvature)
        if k == 0:
            return np.zeros(self.size)
        points = np.asarray(self.basis.global_coordinates())
        x = points[0]
        fields = (np.sin(k * x) / k - x, np.zeros_like(x), (1 - np.cos(k * x)) / k)
        return np.concatenate([self.basis.project(f) for f in fields])

    def transfer_from(self, other: "KoiterPlate", x: NDArray[np.float64]) -> NDArray[np.float64]:
        """A state of ``other`` (another mesh of the same plate) L2-projected onto this model's basis."""
        projection = self.__dict__.get("_projection")
        if projection is None or projection.source is not other.basis:
            self._projection = projection = L2Projection(self.basis, other.basis)
        coeff = x.reshape(3, other.n_scalar)
        return np.concatenate([projection(coeff[c]) for c in range(3)])

    def constraints(self, reflection_class: str) -> NDArray[np.int64]:
        """Indices of ``x`` fixed at zero in a reflection class, rigid motions included.

        Each component takes the Argyris conditions of its parity on the two cut lines; the
        rigid motions a class contains are fixed at the centre: ``SS`` the translation along z,
        ``AS`` (``SA``) the rotation about the y (x) axis and the translation along x (y), ``AA``
        the rotation about z (``U_1`` at the far end of the line x = 0).
        """
        if reflection_class not in REFLECTION_CLASSES:
            raise ParameterError("reflection_class", reflection_class, ", ".join(REFLECTION_CLASSES))
        key = ("constraints", reflection_class)
        if key not in self._mesh_cache:
            self._mesh_cache[key] = self._constraints_of(reflection_class)
        return self._mesh_cache[key]

    def _constraints_of(self, reflection_class: str) -> NDArray[np.int64]:
        fixed = []
        for c in range(3):
            px, py = (_PARITY_S[axis][c] if reflection_class[axis] == "S" else _FLIP[_PARITY_S[axis][c]]
                      for axis in range(2))
            parities = (px, py)
            fixed.append(c * self.n_scalar + argyris_parity_dofs(self.mesh, self.basis, parities))
        origin = int(np.argmin(np.hypot(*self.mesh.p)))
        nodal = self.basis.nodal_dofs
        pins = {"SS": [(2, 0, origin)], "AS": [(2, 1, origin), (0, 0, origin)], "SA": [(2, 2, origin), (1, 0, origin)],
                "AA": [(0, 0, line_vertices(self.mesh, 0)[-1])]}
        for c, dof, vertex in pins[reflection_class]:
            fixed.append(np.array([c * self.n_scalar + nodal[dof, vertex]]))
        return np.unique(np.concatenate(fixed)).astype(np.int64)

    def deflection(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """``U_3`` at the mesh vertices (m)."""
        return x[2 * self.n_scalar:][self.basis.nodal_dofs[0]]

    def measure(self, x: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
        """Centre curvature ``(S_11, S_22, S_12)`` of the shape operator ``a^-1 b`` (1/m), its plate
        average, and the largest rotation of the normal from z (rad, up to pi where an edge curls over)."""
        g, second, _, _, n = self._state(x)
        b = np.einsum("abceq,ceq->abeq", second, n)
        metric = np.einsum("aceq,bceq->abeq", g, g)
        shape = np.einsum("abeq,bceq->aceq", np.linalg.inv(metric.transpose(2, 3, 0, 1)).transpose(2, 3, 0, 1), b)
        avg = np.array([(s * self._dx).sum() for s in (shape[0, 0], shape[1, 1], (shape[0, 1] + shape[1, 0]) / 2)])
        origin = int(np.argmin(np.hypot(*self.mesh.p)))
        nodal = self.basis.nodal_dofs[:, origin]
        u = x.reshape(3, self.n_scalar)[:, nodal]                 # (3 components, 6 nodal DOFs)
        g0 = np.stack([_E[0] + u[:, 1], _E[1] + u[:, 2]])
        n0 = np.cross(g0[0], g0[1])
        n0 /= np.linalg.norm(n0)
        b0 = np.array([[u[:, 3] @ n0, u[:, 4] @ n0], [u[:, 4] @ n0, u[:, 5] @ n0]])
        s0 = np.linalg.solve(g0 @ g0.T, b0)
        centre = np.array([s0[0, 0], s0[1, 1], (s0[0, 1] + s0[1, 0]) / 2])
        return centre, avg / self._dx.sum(), float(np.arctan2(np.hypot(n[0], n[1]), n[2]).max())

