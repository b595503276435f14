"""Stability of a converged state: the smallest eigenvalues of the constrained tangent.

A state is a stable equilibrium when the tangent (the energy's Hessian on the
free DOFs, rigid motions removed) is positive definite. Newton converges just
as happily to a saddle, e.g. the symmetric spherical cap past the
sphere-to-cylinder bifurcation, so every state is checked.

Why shift-invert: the eigenvalues wanted are the smallest of a matrix whose
largest are many decades bigger (bending vs. membrane stiffness of a thin
plate); Lanczos on ``(K - sigma I)^{-1}`` finds the ones nearest ``sigma`` in a
few iterations, while plain Lanczos on ``K`` would need thousands.
"""

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from platetheory.errors import GelsheetsError

__all__ = ["smallest_eigenvalues", "StabilityError", "DENSE_LIMIT"]

#: Largest constrained tangent (DOFs) solved densely when ARPACK does not converge (~0.5 GB).
DENSE_LIMIT = 8000


class StabilityError(GelsheetsError):
    """The smallest eigenvalues of the tangent could not be computed."""


def smallest_eigenvalues(K, k=6):
    """The ``k`` algebraically smallest eigenvalues of the symmetric sparse matrix ``K``.

    The shift ``sigma`` sits below zero by a small fraction of the mean
    diagonal, so that ``K - sigma I`` is nonsingular even when ``K`` has a zero
    eigenvalue, and the eigenvalues nearest ``sigma`` are the smallest ones
    (negative ones included).

    Returns
    -------
    ndarray, shape (k,)
        Sorted ascending.

    Examples
    --------
    >>> K = sp.diags([-1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]).tocsr()
    >>> smallest_eigenvalues(K, k=3).round(6).tolist()
    [-1.0, 2.0, 3.0]
    """
    n = K.shape[0]
    k = min(k, n - 1)
    scale = float(np.mean(np.abs(K.diagonal())))
    sigma = -1e-3 * scale
    lu = spla.splu((K - sigma * sp.identity(n, format="csr")).tocsc())
    op = spla.LinearOperator(K.shape, matvec=lu.solve, dtype=float)
    try:
        vals = spla.eigsh(K, k=k, sigma=sigma, which="LM", OPinv=op, return_eigenvectors=False)
    except spla.ArpackNoConvergence:
        # Seen on nearly dry soft gels, where cond(K) reaches 1e13: the dense
        # symmetric solver has no convergence test to fail.
        if n > DENSE_LIMIT:
            raise StabilityError(f"shift-invert Lanczos did not converge on the {n}-DOF tangent, too large "
                                 f"for the dense fallback (limit {DENSE_LIMIT}); try stability=False or a "
                                 "coarser mesh") from None
        vals = la.eigh(K.toarray(), eigvals_only=True, subset_by_index=[0, k - 1])
    return np.sort(vals)
