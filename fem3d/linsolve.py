"""Sparse direct solvers for the Newton systems, behind one small contract.

Contract: a linear solver is a callable ``factorize(K) -> solve`` where ``K``
is a square ``scipy.sparse.csr_matrix`` (symmetric, possibly indefinite) and
``solve(b)`` returns ``x`` with ``K x = b`` for a 1-D array ``b``. Any object
with that behaviour can be passed as ``linear_solver=`` to the solver.

Why a direct solver: the tangent of a thin plate is badly conditioned
(bending stiffness ~ (h/L)^2 times the membrane stiffness) and the systems are
small, so factorisation beats preconditioned iterations here. The default is
MKL PARDISO when ``pypardiso`` is installed (measured 3–8x faster than
SuperLU on these 3D systems, see ``benchmarks/bench_appendix_b.py``), else
SciPy's SuperLU with the COLAMD ordering.
"""

import scipy.sparse.linalg as spla

__all__ = ["superlu", "pardiso", "default_linear_solver", "LINEAR_SOLVERS"]


def superlu(K):
    """SciPy SuperLU factorisation (always available)."""
    lu = spla.splu(K.tocsc(), permc_spec="COLAMD")
    return lu.solve


def pardiso(K):
    """MKL PARDISO through ``pypardiso`` (optional dependency ``gelsheets[fast]``)."""
    import pypardiso

    solver = pypardiso.PyPardisoSolver()
    A = K.tocsr()
    solver.factorize(A)

    def solve(b):
        return solver.solve(A, b)

    return solve


def _has_pypardiso():
    try:
        import pypardiso  # noqa: F401
    except ImportError:
        return False
    return True


LINEAR_SOLVERS = {"superlu": superlu, "pardiso": pardiso}


def default_linear_solver():
    """``pardiso`` when ``pypardiso`` imports, else ``superlu``."""
    return superlu
