"""Element arrays to global ones: the vectorised assembly both plate models use.

Element matrices are formed for all local basis functions at once (``einsum`` over the
quadrature points), then summed into the global sparse matrix here.
"""

import numpy as np
from numpy.typing import NDArray
from scipy import sparse

__all__ = ["assemble_matrix", "assemble_vector", "voigt_times", "MatrixPattern", "restricted", "contract"]

# contraction orders planned by einsum_path, by subscripts and operand shapes (a mesh's few shapes)
_PATHS: dict[tuple, list] = {}
_MAX_PATHS = 256


def assemble_matrix(rows: NDArray[np.int64], cols: NDArray[np.int64], blocks: NDArray[np.float64],
                    shape: tuple[int, int]) -> sparse.csr_matrix:
    """Global matrix of element blocks, shape (nel, local rows, local columns); ``rows``/``cols`` are the
    element DOF tables, shape (local, nel)."""
    r = np.broadcast_to(rows.T[:, :, None], blocks.shape)
    c = np.broadcast_to(cols.T[:, None, :], blocks.shape)
    return sparse.coo_matrix((blocks.ravel(), (r.ravel(), c.ravel())), shape=shape).tocsr()


class MatrixPattern:
    """The sparsity of element blocks summed into a global matrix, found once per mesh.

    Each assembly on it is one weighted ``bincount`` into the CSR data: the COO route of
    :func:`assemble_matrix` sorts every entry again (at 2,082 Koiter DOFs, 0.5M entries: 20 ms of
    a 90 ms Hessian). ``rows``/``cols``: element DOF tables, shape (local, nel).
    """

    def __init__(self, rows: NDArray[np.int64], cols: NDArray[np.int64], shape: tuple[int, int]):
        block = (rows.shape[1], rows.shape[0], cols.shape[0])
        r = np.broadcast_to(rows.T[:, :, None], block).astype(np.int64).ravel()
        c = np.broadcast_to(cols.T[:, None, :], block).astype(np.int64).ravel()
        unique, self._slot = np.unique(r * shape[1] + c, return_inverse=True)
        self._indices = (unique % shape[1]).astype(np.int32)
        counts = np.bincount(unique // shape[1], minlength=shape[0])
        self._indptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int32)
        self.shape = shape
        self.block_shape = block
        self._restrictions: dict[bytes, tuple] = {}

    def assemble(self, blocks: NDArray[np.float64]) -> sparse.csr_matrix:
        """The global matrix of element blocks of shape :attr:`block_shape` (nel, local rows, local columns)."""
        if blocks.shape != self.block_shape:
            raise ValueError(f"element blocks of shape {blocks.shape}, the pattern's are {self.block_shape}")
        data = np.bincount(self._slot, weights=blocks.ravel(), minlength=self._indices.size)
        matrix = sparse.csr_matrix((data, self._indices, self._indptr), shape=self.shape)
        matrix.has_sorted_indices = True
        matrix.pattern = self
        return matrix

    def restriction(self, free: NDArray[np.int64]) -> tuple[NDArray[np.int64], NDArray[np.int32], NDArray[np.int32]]:
        """The gather of this pattern's data into the CSC matrix of the rows and columns ``free``, and that
        matrix's indices and indptr: found once per set of free DOFs (a reflection class's)."""
        key = free.tobytes()
        if key not in self._restrictions:
            template = sparse.csr_matrix((np.arange(1.0, self._indices.size + 1), self._indices, self._indptr),
                                         shape=self.shape)
            sub = template[free][:, free].tocsc()
            self._restrictions[key] = (sub.data.astype(np.int64) - 1, sub.indices, sub.indptr)
        return self._restrictions[key]


def restricted(matrix: sparse.spmatrix, free: NDArray[np.int64]) -> sparse.csc_matrix:
    """The rows and columns ``free`` of a matrix, in CSC; a gather of the data of one assembled on a
    :class:`MatrixPattern` (no sparse indexing: 0.4 ms of a 4 ms Newton iteration at 87 DOFs)."""
    pattern = getattr(matrix, "pattern", None)
    if not isinstance(pattern, MatrixPattern) or matrix.data.size != pattern._indices.size:
        return matrix[free][:, free].tocsc()
    gather, indices, indptr = pattern.restriction(free)
    return sparse.csc_matrix((matrix.data[gather], indices, indptr), shape=(free.size, free.size))


def contract(subscripts: str, *operands: NDArray[np.float64]) -> NDArray[np.float64]:
    """``np.einsum`` in the order ``einsum_path`` plans, planned once per subscripts and shapes (planning
    each call cost a sixth of a Newton iteration on the coarsest meshes)."""
    key = (subscripts, *(o.shape for o in operands))
    path = _PATHS.get(key)
    if path is None:
        if len(_PATHS) >= _MAX_PATHS:
            _PATHS.clear()
        path = _PATHS[key] = np.einsum_path(subscripts, *operands, optimize="greedy")[0]
    return np.einsum(subscripts, *operands, optimize=path)


def assemble_vector(rows: NDArray[np.int64], blocks: NDArray[np.float64], size: int) -> NDArray[np.float64]:
    """Global vector of element vectors, shape (nel, local)."""
    return np.bincount(rows.T.ravel(), weights=blocks.ravel(), minlength=size).astype(float)


def voigt_times(matrix: NDArray[np.float64], field: NDArray[np.float64]) -> NDArray[np.float64]:
    """``matrix @ field`` of a Voigt matrix (3, 3) with a Voigt field (3, nel, nqp)."""
    return np.einsum("ij,j...->i...", matrix, field)
