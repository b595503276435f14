"""The Argyris triangle with its global basis evaluated for all 21 functions at once.

scikit-fem's :class:`~skfem.element.ElementTriArgyris` is defined through global degrees of
freedom: each basis function is a quintic ``sum_n V[e, n, i] x^a_n y^b_n`` with the inverse
Vandermonde matrix ``V`` of each element. Its ``gbasis`` builds one function per call from 21
monomials and their six derivatives, each a Python lambda: a basis of the plate's quarter mesh
cost 0.1-0.2 s, a quarter of a gel plate solve (three meshes, two projections across them).
:class:`ElementTriArgyrisVectorised` evaluates the monomials once per point set and contracts
them with ``V`` in one product, and hands the 21 functions out one by one from that.
"""

import numpy as np
import skfem
from skfem.element.discrete_field import DiscreteField

__all__ = ["ElementTriArgyrisVectorised"]

# exponents (a, b) of the monomials x^a y^b in scikit-fem's order (the columns of V)
_DEGREE = 5
_EXPONENTS = np.array([(a, b) for a in range(_DEGREE + 1) for b in range(_DEGREE + 1) if a + b <= _DEGREE])


def _falling(n: np.ndarray, k: int) -> np.ndarray:
    """``n (n - 1) ... (n - k + 1)``: the factor of the k-th derivative of ``x^n``."""
    out = np.ones_like(n, dtype=float)
    for j in range(k):
        out = out * (n - j)
    return out


def _monomials(x: np.ndarray) -> np.ndarray:
    """Values, gradient and Hessian of every monomial: shape (6, 21, ...) in the order
    ``1, d/dx, d/dy, d2/dx2, d2/dxdy, d2/dy2`` at points ``x`` of shape (2, ...)."""
    powers = [np.stack([x[c] ** k for k in range(_DEGREE + 1)]) for c in range(2)]   # (6, ...) each
    a, b = _EXPONENTS[:, 0], _EXPONENTS[:, 1]
    out = []
    for dx, dy in ((0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2)):
        factor = (_falling(a, dx) * _falling(b, dy)).reshape((-1,) + (1,) * (x.ndim - 1))
        out.append(factor * powers[0][np.maximum(a - dx, 0)] * powers[1][np.maximum(b - dy, 0)])
    return np.stack(out)


class ElementTriArgyrisVectorised(skfem.ElementTriArgyris):
    """:class:`skfem.ElementTriArgyris` with a vectorised ``gbasis`` (same functions, same DOFs).

    The last point set's 21 functions are kept: scikit-fem asks for them one at a time with the
    same arrays.
    """

    _last: tuple | None = None
    # scikit-fem's monomial lambdas, the same for every mesh: made once, not once per basis (10 ms each)
    _shared_pbasis: dict | None = None

    def _pbasis_init(self, *args, **kwargs):
        cls = ElementTriArgyrisVectorised
        if cls._shared_pbasis is None:
            super()._pbasis_init(*args, **kwargs)
            cls._shared_pbasis = self._pbasis
        self._pbasis = cls._shared_pbasis

    def gbasis(self, mapping, X, i, tind=None):
        last = self._last
        if last is None or last[0] is not mapping or last[1] is not X or last[2] is not tind:
            last = self._last = (mapping, X, tind, self._all(mapping, X, tind))
        value, grad, hess = last[3]
        return (DiscreteField(value=value[i], grad=grad[:, i], hess=hess[:, :, i]),)

    def _all(self, mapping, X, tind):
        if tind is None:
            tind = np.arange(mapping.mesh.t.shape[1])
        if self.V is None:
            self._pbasis_init(self.maxdeg, self.dim, self.derivatives, self.tensorial_basis)
            self.V = np.linalg.inv(self._eval_dofs(mapping.mesh))
        x = mapping.F(X, tind=tind)                                  # (2, nel, nqp)
        u = np.einsum("eni,dneq->dieq", self.V[tind], _monomials(x))  # (6, 21, nel, nqp)
        grad = u[1:3]
        hess = np.stack([np.stack([u[3], u[4]]), np.stack([u[4], u[5]])])
        return u[0], grad, hess
