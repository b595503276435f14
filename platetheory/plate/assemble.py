"""Element arrays to global ones: the vectorised assembly both plate models use.

Element matrices are formed for all local basis functions at once (``einsum`` over the
quadrature points), then summed into the global sparse matrix here.
"""

import numpy as np
from numpy.typing import NDArray
from scipy import sparse

__all__ = ["assemble_matrix", "assemble_vector", "voigt_times", "MatrixPattern"]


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

    def assemble(self, blocks: NDArray[np.float64]) -> sparse.csr_matrix:
        """The global matrix of element blocks of shape :attr:`block_shape` (nel, local rows, local columns)."""
        if blocks.shape != self.block_shape:
            raise ValueError(f"element blocks of shape {blocks.shape}, the pattern's are {self.block_shape}")
        data = np.bincount(self._slot, weights=blocks.ravel(), minlength=self._indices.size)
        matrix = sparse.csr_matrix((data, self._indices, self._indptr), shape=self.shape)
        matrix.has_sorted_indices = True
        return matrix


def assemble_vector(rows: NDArray[np.int64], blocks: NDArray[np.float64], size: int) -> NDArray[np.float64]:
    """Global vector of element vectors, shape (nel, local)."""
    return np.bincount(rows.T.ravel(), weights=blocks.ravel(), minlength=size).astype(float)


def voigt_times(matrix: NDArray[np.float64], field: NDArray[np.float64]) -> NDArray[np.float64]:
    """``matrix @ field`` of a Voigt matrix (3, 3) with a Voigt field (3, nel, nqp)."""
    return np.einsum("ij,j...->i...", matrix, field)
