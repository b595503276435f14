"""Element arrays to global ones: the vectorised assembly both plate models use.

Element matrices are formed for all local basis functions at once (``einsum`` over the
quadrature points), then summed into the global sparse matrix here.
"""

import numpy as np
from numpy.typing import NDArray
from scipy import sparse

__all__ = ["assemble_matrix", "assemble_vector", "voigt_times"]


def assemble_matrix(rows: NDArray[np.int64], cols: NDArray[np.int64], blocks: NDArray[np.float64],
                    shape: tuple[int, int]) -> sparse.csr_matrix:
    """Global matrix of element blocks, shape (nel, local rows, local columns); ``rows``/``cols`` are the
    element DOF tables, shape (local, nel)."""
    r = np.broadcast_to(rows.T[:, :, None], blocks.shape)
    c = np.broadcast_to(cols.T[:, None, :], blocks.shape)
    return sparse.coo_matrix((blocks.ravel(), (r.ravel(), c.ravel())), shape=shape).tocsr()


def assemble_vector(rows: NDArray[np.int64], blocks: NDArray[np.float64], size: int) -> NDArray[np.float64]:
    """Global vector of element vectors, shape (nel, local)."""
    return np.bincount(rows.T.ravel(), weights=blocks.ravel(), minlength=size).astype(float)


def voigt_times(matrix: NDArray[np.float64], field: NDArray[np.float64]) -> NDArray[np.float64]:
    """``matrix @ field`` of a Voigt matrix (3, 3) with a Voigt field (3, nel, nqp)."""
    return np.einsum("ij,j...->i...", matrix, field)
