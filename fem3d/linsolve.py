"""Sparse direct solvers for the Newton systems, behind one small contract.

Contract: a linear solver is a callable ``factorize(K) -> solve`` where ``K``
is a square ``scipy.sparse.csr_matrix`` (symmetric, possibly indefinite) and
``solve(b)`` returns ``x`` with ``K x = b`` for a 1-D array ``b``. Any object
with that behaviour can be passed as ``linear_solver=`` to the solver.

Why a direct solver: the tangent of a thin plate is badly conditioned
(bending stiffness ~ (h/L)^2 times the membrane stiffness, condition numbers
1e6-1e13 across the validated envelope), and indefinite away from a minimum.
Measured (``benchmarks/bench_linear_solvers.py``, start tangents, 2 cores
shared with other jobs, so each time is noisy by up to 2x; factorisation s /
solve s):

=====  =======  ===========  ===========  ==========  =====================
case   DOFs     SuperLU      SuperLU      PARDISO     pyamg SA + GMRES 1e-8
                COLAMD       MMD sym                  (set-up + solve, its)
=====  =======  ===========  ===========  ==========  =====================
appB   2,404    0.36 / .007  0.27 / .007  0.57 / .2   0.5 + 2.7 (104)
appB   9,124    3.9 / .04    1.7 / .03    1.1 / .2    1.6 + 6.6 (72)
appB   16,004   10.2 / .11   4.0 / .10    1.6 / .15   7.7 + 22.9 (59)
appB   35,524   71.8 / .39   14.5 / .11   5.6 / .66   15.5 + 35.7 (75)
appB   62,724   --           12.5 / .14   3.1 / .44   --
appB   140,164  --           136 / .83    28 / 3.9    --
fibT3  6,252    3.3 / .04    1.5 / .04    1.8 / .13   1.3 + 6.8 (116)
fibT3  23,724   26.2 / .20   17.2 / .25   3.5 / .22   > 120 (stopped)
fibT3  92,364   --           250 / 1.7    27.6 / 1.4  --
fibT3  163,084  --           --           41.2 / 1.4  --
=====  =======  ===========  ===========  ==========  =====================

``appB``: appendix B plate, quarter, one hex2 per layer; ``fibT3``: fibres
along y, three hex2 per layer. PARDISO's solve times include MKL's default two
steps of iterative refinement, which :func:`pardiso` no longer runs unless a
solve's backward error asks for one (3.5x faster solves, same accuracy).
SuperLU "MMD sym" is :func:`superlu` (:data:`SUPERLU_OPTIONS`): 2-5x faster
than COLAMD, with half the fill.
Smoothed aggregation (rigid-motion near-null space) does converge on the
indefinite tangents, but needs 60-120 GMRES iterations and is 5-10x slower
than SuperLU at every size measured. CHOLMOD (scikit-sparse) has no wheel on
PyPI for any platform and the tangent is indefinite (LDL^T would be needed);
MUMPS (``python-mumps``) has one wheel, for Linux x86-64 and numpy 1 only.
So the default that installs everywhere with ``pip install .`` is SuperLU with
the symmetric ordering; PARDISO (``gelsheets[fast]``, MKL, x86-64 only) is
3-5x faster from ~6k DOFs on per factorisation, and within a Newton solve it analyses the
tangents' common pattern once and then factorises each in about half the
time (:func:`pardiso`). Neither factorisation grows linearly: from 16k
to 163k DOFs PARDISO's time grows like ``nnz^1.25-1.3`` and SuperLU's like
``nnz^1.6`` (solves: about linearly), so at 100k+ DOFs a Newton iteration is
dominated by PARDISO's factorisation (6.3 s at 190k DOFs here, the assembly 1.6 s;
``benchmarks/bench_scaling.py``).

The default, :func:`auto`, uses PARDISO from :data:`PARDISO_FROM` DOFs on when
``pypardiso`` is installed, SciPy's SuperLU otherwise. With the pattern analysed
once per solve the crossover is low: linear-solver seconds of whole Newton solves
(appendix-B plate, medians of 5) were 0.064 (SuperLU) vs 0.084 (PARDISO) at 1,124
DOFs, 0.094 vs 0.090 at 1,196, 0.13 vs 0.09 at 1,704, and on the 2,404-DOF hard
cases 2.46 vs 0.60 s (G_b 1e9, 36 iterations) and 0.73 vs 0.27 s (thin, seeded). MKL's threaded
factorisation is not bitwise reproducible (two factorisations of one tangent solve
alike to ~1e-12 relative), so an iteration count at the stopping test's edge can
differ by one between runs (appendix B: 4 or 5; the state the same to 1e-13).
"""

from collections.abc import Callable
import ctypes
import functools
import glob
import os
import sys
from typing import Any

import numpy as np
from numpy.typing import NDArray
import scipy.sparse as sp
import scipy.sparse.linalg as spla

__all__ = ["superlu", "pardiso", "auto", "release", "backward_error", "default_linear_solver", "LINEAR_SOLVERS",
           "PARDISO_FROM", "REFINE_ABOVE", "SUPERLU_OPTIONS", "Solve", "LinearSolver"]

#: ``solve(b) -> x`` with ``K x = b``, ``b`` and ``x`` 1-D.
Solve = Callable[[NDArray[np.float64]], NDArray[np.float64]]
#: The contract of a linear solver (module docstring): ``factorize(K) -> solve``.
LinearSolver = Callable[[sp.csr_matrix], Solve]

#: Options of :func:`superlu` (also the ones to use for any other factorisation of a tangent).
SUPERLU_OPTIONS = dict(permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=1e-3, options=dict(SymmetricMode=True))

#: Size (DOFs) from which :func:`auto` prefers PARDISO (measured crossover, module docstring).
PARDISO_FROM = 1500
#: Normwise backward error of a PARDISO solve above which :func:`pardiso` refines it once.
REFINE_ABOVE = 1e-13


def backward_error(r: NDArray[np.float64], anorm: float, x: NDArray[np.float64], b: NDArray[np.float64]) -> float:
    """Normwise backward error ``|r| / (|A| |x| + |b|)`` (max norms) of ``x`` with residual ``r = b - A x``.

    ``anorm`` is ``A``'s infinity norm; NaN when ``r`` or ``x`` is not finite, 0 for ``x = b = 0``.

    >>> backward_error(np.array([1e-16]), 2.0, np.array([1.0]), np.array([2.0]))
    2.5e-17
    """
    scale = anorm * np.max(np.abs(x)) + np.max(np.abs(b))
    return 0.0 if scale == 0 else float(np.max(np.abs(r)) / scale)


def superlu(K: sp.csr_matrix) -> Solve:
    """SciPy SuperLU with a symmetric ordering (always available).

    The tangent is symmetric: minimum degree on ``K + K^T`` with SuperLU's
    symmetric mode fills about half as much as COLAMD, which orders for an
    unsymmetric ``K``, but only while the diagonal pivots are kept. At the
    Newton start and the converged appendix B state (9k DOFs) every threshold
    up to 0.01 keeps them (4.2M entries against COLAMD's 7.8M), but on the
    nearly undeformed dry state (``J`` near 1, the stiff-gel limit) a
    threshold of 0.01 swaps enough rows to double the fill (9.8M); 1e-3 gives
    5.0M. One step of iterative refinement restores the accuracy that small
    pivots may cost (a solve is ~1 % of a factorisation).
    """
    lu = spla.splu(K.tocsc(), **SUPERLU_OPTIONS)

    def solve(b):
        x = lu.solve(b)
        return x + lu.solve(b - K @ x)

    return solve


_PARDISO: dict[str, "_PardisoProcess"] = {}


def pardiso(K: sp.csr_matrix) -> Solve:
    """MKL PARDISO through ``pypardiso`` (optional dependency ``gelsheets[fast]``).

    Real symmetric indefinite mode on the upper triangle. One solver instance
    is kept per process (:class:`_PardisoProcess`): creating one costs ~0.4 s
    of MKL set-up, 20x a factorisation of the default mesh's tangent. Not
    thread-safe.

    The instance holds one analysis (fill-reducing ordering and symbolic
    factorisation) and one set of factors. The Newton tangents of a solve
    share one sparsity pattern, so the analysis is redone only when the
    pattern of the upper triangle changes (PARDISO phase 12), otherwise only
    the numerical factorisation is (phase 22). Measured on the Newton
    tangents of two hard cases, interleaved with the former analysis and
    factorisation per call (medians, triangle extraction included):
    "fibres 45 deg" (9,369 DOFs) 60 ms against 131 ms, "architecture T"
    (6,252 DOFs) 57 ms against 117 ms.

    Every returned ``solve`` stays correct: one called after a later call
    of this function replaced the factors factorises its own matrix again
    first (phase 22 if its pattern is the analysed one, 12 otherwise),
    which makes it the current one. So alternating between two live
    ``solve`` closures costs a factorisation per switch; calling the newest
    one, as Newton does, costs only the solve (phase 33). A solve whose
    normwise backward error exceeds :data:`REFINE_ABOVE` is refined once.

    Raises
    ------
    ValueError
        ``K`` is not square, has a non-finite entry or a diagonal entry not
        stored (PARDISO needs all of them), or ``solve`` gets a ``b`` that is not 1-D or 2-D
        with ``K``'s size as its length.
    """
    process = _PardisoProcess.of(_PARDISO)
    A = process.upper(K)
    process.factorize(A)
    knorm = spla.norm(K, np.inf)

    def solve(b):
        x = process.solve(A, b)
        # One step of refinement only where the normwise backward error shows that it is needed
        # (tiny unperturbed pivots; a tangent's is ~1e-16, measured on the hard cases): a matrix-vector
        # product instead of MKL's default two refinement steps on every solve (_PardisoProcess.factorize).
        r = b - K @ x
        if backward_error(r, knorm, x, b) > REFINE_ABOVE:
            x = x + process.solve(A, r)
        return x

    return solve


class _PardisoProcess:
    """The process's ``PyPardisoSolver`` with its analysed pattern and the matrix of its factors.

    Uses pypardiso's private ``_call_pardiso``: its public API only offers
    phase 12 (``factorize``) and a ``solve`` that compares the whole matrix
    with a stored copy before phase 33; there is no public way to run
    phase 22 alone. Without ``_call_pardiso`` (another pypardiso version)
    the public path is taken, with an analysis per factorisation.
    """

    def __init__(self, solver: Any) -> None:
        self.solver = solver
        #: ``(indptr, indices)`` of the upper triangle analysed by PARDISO, None before any.
        self.analysed: tuple[NDArray[np.int32], NDArray[np.int32]] | None = None
        #: The upper triangle whose factors PARDISO holds, None when it holds none.
        self.factored: sp.csr_matrix | None = None
        self._split: tuple[NDArray, NDArray, NDArray[np.bool_], NDArray[np.int32], NDArray[np.int32]] | None = None

    @classmethod
    def of(cls, registry: dict[str, "_PardisoProcess"]) -> "_PardisoProcess":
        """The instance kept in ``registry`` (a module's own), created there on first use."""
        process = registry.get("process")
        if process is None:
            process = registry["process"] = cls(_import_pypardiso().PyPardisoSolver(mtype=-2))
        return process

    @staticmethod
    def release_in(registry: dict[str, "_PardisoProcess"]) -> None:
        """:meth:`release` the instance kept in ``registry``, if there is one."""
        if "process" in registry:
            registry["process"].release()

    def upper(self, K: sp.csr_matrix) -> sp.csr_matrix:
        """The upper triangle of ``K`` (CSR, canonical); ValueError for what PARDISO cannot take.

        The selection is kept for ``K``'s pattern: with it, extracting the triangle of the next
        tangent is one fancy index (2 ms at 9k DOFs, measured) instead of ``sp.triu`` (9 ms).
        """
        if K.shape[0] != K.shape[1]:
            raise ValueError(f"PARDISO: the matrix is not square: {K.shape}")
        if not np.all(np.isfinite(K.data)):
            # Measured: PARDISO factorises a tangent with NaN entries (assembled at a start with
            # J <= 1 somewhere) without an error, and the solve with those factors corrupts the heap.
            raise ValueError("PARDISO: the matrix has non-finite entries")
        split = self._split
        if split is None or not (np.array_equal(K.indptr, split[0]) and np.array_equal(K.indices, split[1])):
            if not K.has_canonical_format:
                K = K.copy()
                K.sum_duplicates()
            n = K.shape[0]
            rows = np.repeat(np.arange(n), np.diff(K.indptr))
            keep = K.indices >= rows
            indptr = np.concatenate([[0], np.cumsum(np.bincount(rows[keep], minlength=n))]).astype(np.int32)
            indices = K.indices[keep].astype(np.int32)
            if np.any(indptr[:-1] == indptr[1:]) or np.any(indices[indptr[:-1]] != np.arange(n)):
                raise ValueError("PARDISO: the matrix has a diagonal entry that is not stored")
            split = self._split = (K.indptr.copy(), K.indices.copy(), keep, indptr, indices)
        _, _, keep, indptr, indices = split
        return sp.csr_matrix((K.data[keep], indices, indptr), shape=K.shape)

    def factorize(self, A: sp.csr_matrix) -> None:
        """Factorise the upper triangle ``A``, analysing it first unless its pattern is the analysed one."""
        try:
            call = self.solver._call_pardiso
        except AttributeError:  # a pypardiso without it: its public path, with an analysis each time
            self.solver.factorize(A)
            return
        analysed = self.analysed
        same = (analysed is not None and np.array_equal(A.indptr, analysed[0])
                and np.array_equal(A.indices, analysed[1]))
        # Phase 22 on new values is as good as phase 12: MKL's defaults for mtype -2 have neither
        # scaling nor weighted matching (iparm(11) = iparm(13) = 0), so the analysis uses the pattern only.
        # Until this call succeeds, nothing the solver holds is known to be valid.
        self.analysed = self.factored = None
        self.solver.set_phase(22 if same else 12)
        call(A, np.zeros(A.shape[0]))
        self.analysed, self.factored = (A.indptr, A.indices), A
        # No iterative refinement unless a pivot was perturbed (MKL's iparm(8) = 0; the first call has
        # filled in the defaults and set iparm[0], so it is honoured). The default two steps made a
        # solve 3.5x slower for the same accuracy, measured on a converged tangent (6,252 DOFs):
        # 10.6 against 2.9 ms, relative residual 1.3e-12 against 1.6e-12.
        self.solver.iparm[7] = 0

    def release(self) -> None:
        """Free PARDISO's analysis and factors; a later ``solve`` analyses and factorises again."""
        self.analysed = self.factored = self._split = None
        self.solver.free_memory(everything=True)

    def solve(self, A: sp.csr_matrix, b: NDArray[np.float64]) -> NDArray[np.float64]:
        """``x`` with ``A x = b`` for the upper triangle ``A`` of a factorisation, refactorising if it is stale."""
        b = np.asarray(b, dtype=np.float64)
        if b.ndim not in (1, 2) or b.shape[0] != A.shape[0]:
            # PARDISO reads and writes n entries per column whatever the arrays' lengths.
            raise ValueError(f"PARDISO: right-hand side of shape {b.shape} for a matrix of size {A.shape[0]}")
        try:
            call = self.solver._call_pardiso
        except AttributeError:  # the public path: pypardiso refactorises a matrix that is not its last
            return self.solver.solve(A, b)
        if self.factored is not A:
            self.factorize(A)
        self.solver.set_phase(33)
        return call(A, np.asfortranarray(b))


def release() -> None:
    """Free what :func:`pardiso` holds for its last factorisation (its factors, analysis and triangle).

    Called when a Newton solve has converged: on architecture T, 24 per side and 3 per layer
    (23,724 DOFs), the process kept 180 MB of them through the stability analysis and the
    curvature extraction (measured). A ``solve`` returned before then factorises again if called.
    """
    _PardisoProcess.release_in(_PARDISO)


def _import_pypardiso():
    """``import pypardiso``, first pointing it at the MKL runtime of this environment when one is there.

    Without ``PYPARDISO_MKL_RT`` every ``PyPardisoSolver`` (one at pypardiso's import, one
    here) searches ``sys.prefix`` recursively for ``mkl_rt``: 0.3 s each in a venv, measured,
    more than the factorisations of a 10k-DOF solve. The MKL wheel puts it in ``sys.prefix/lib``.
    """
    if "PYPARDISO_MKL_RT" not in os.environ:
        for path in sorted(glob.glob(os.path.join(sys.prefix, "lib", "libmkl_rt.*")), key=len):
            try:
                ctypes.CDLL(path)
            except OSError:  # not loadable here: leave the search to pypardiso
                continue
            os.environ["PYPARDISO_MKL_RT"] = path
            break
    import pypardiso
    return pypardiso


@functools.lru_cache(maxsize=None)
def _has_pypardiso():
    try:
        _import_pypardiso()
    except ImportError:
        return False
    return True


def auto(K: sp.csr_matrix) -> Solve:
    """PARDISO for systems of at least :data:`PARDISO_FROM` DOFs when installed, else SuperLU."""
    return (pardiso if K.shape[0] >= PARDISO_FROM and _has_pypardiso() else superlu)(K)


LINEAR_SOLVERS: dict[str, LinearSolver] = {"auto": auto, "superlu": superlu, "pardiso": pardiso}


def default_linear_solver() -> LinearSolver:
    """The measured default, :func:`auto`."""
    return auto
