"""Sparse direct solvers for the Newton systems, behind one small contract.

Contract: a linear solver is a callable ``factorize(K) -> solve`` where ``K``
is a square ``scipy.sparse.csr_matrix`` (symmetric, possibly indefinite) and
``solve(b)`` returns ``x`` with ``K x = b`` for a 1-D array ``b``. Any object
with that behaviour can be passed as ``linear_solver=`` to the solver.

Why a direct solver: the tangent of a thin plate is badly conditioned
(bending stiffness ~ (h/L)^2 times the membrane stiffness, condition numbers
1e6–1e13 across the validated envelope) and the systems are small, so
factorisation beats preconditioned iterations here.

The default, :func:`auto`, was measured on the appendix B mesh ladder
(``benchmarks/bench_appendix_b.py``, 2 cores, time of the 8 factorisations of
one solve): SuperLU and PARDISO tie up to ~2,400 DOFs (0.38 vs 0.36 s), PARDISO
wins above (4,164 DOFs: 0.31 vs 1.00 s; 9,124: 0.76 vs 4.19 s; 16,004: 1.70 vs
12.25 s). So PARDISO is used from :data:`PARDISO_FROM` DOFs on when
``pypardiso`` is installed; SciPy's SuperLU (COLAMD ordering) otherwise.
"""

import functools

import scipy.sparse as sp
import scipy.sparse.linalg as spla

__all__ = ["superlu", "pardiso", "auto", "default_linear_solver", "LINEAR_SOLVERS", "PARDISO_FROM",
           "SUPERLU_OPTIONS"]

#: Options of :func:`superlu` (also the ones to use for any other factorisation of a tangent).
SUPERLU_OPTIONS = dict(permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.01, options=dict(SymmetricMode=True))

#: Size (DOFs) from which :func:`auto` prefers PARDISO (measured crossover, module docstring).
PARDISO_FROM = 3000


def superlu(K):
    """SciPy SuperLU with a symmetric ordering (always available).

    The tangent is symmetric: minimum degree on ``K + K^T`` with SuperLU's
    symmetric mode (diagonal pivots preferred, threshold 0.01 for the
    indefinite tangents) fills about half as much as COLAMD, which orders for
    an unsymmetric ``K``.
    """
    return spla.splu(K.tocsc(), **SUPERLU_OPTIONS).solve


_PARDISO = {}


def pardiso(K):
    """MKL PARDISO through ``pypardiso`` (optional dependency ``gelsheets[fast]``).

    Real symmetric indefinite mode on the upper triangle. One solver instance
    is kept per process: creating one costs ~0.4 s of MKL set-up, 20x a
    factorisation of the default mesh's tangent. Not thread-safe.
    """
    import pypardiso

    solver = _PARDISO.get("solver")
    if solver is None:
        solver = _PARDISO["solver"] = pypardiso.PyPardisoSolver(mtype=-2)
    A = sp.triu(K, format="csr")
    solver.factorize(A)

    def solve(b):
        return solver.solve(A, b)

    return solve


@functools.lru_cache(maxsize=None)
def _has_pypardiso():
    try:
        import pypardiso  # noqa: F401
    except ImportError:
        return False
    return True


def auto(K):
    """PARDISO for systems of at least :data:`PARDISO_FROM` DOFs when installed, else SuperLU."""
    return (pardiso if K.shape[0] >= PARDISO_FROM and _has_pypardiso() else superlu)(K)


LINEAR_SOLVERS = {"auto": auto, "superlu": superlu, "pardiso": pardiso}


def default_linear_solver():
    """The measured default, :func:`auto`."""
    return auto
