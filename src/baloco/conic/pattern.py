"""Compressed sparse matrices straight from their entries, without scipy's general conversions.

A problem's matrices are built once per sparsity from triplets that hold no
duplicate; :func:`compressed` sorts them once (by major, then minor index,
ties in entry order) and wraps the arrays, which is what ``scipy.sparse``'s
COO conversion computes, at a fraction of its overhead on small matrices
(a compiled counting sort, :func:`~.setup_kernels.compressed_order`).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from . import setup_kernels
from .compiled import compile_kernels


def compressed(
    rows: NDArray[np.int64],
    cols: NDArray[np.int64],
    values: NDArray[np.float64],
    shape: tuple[int, int],
    form: Literal["csc", "csr"] = "csc",
) -> tuple[sp.csc_matrix | sp.csr_matrix, NDArray[np.int64]]:
    """The ``form`` matrix of ``shape`` with the entries (``rows``, ``cols``, ``values``) (no two at the same place),
    with sorted indices, and the order of the entries in its data (``data = values[order]``)."""
    compile_kernels()
    major, minor = (cols, rows) if form == "csc" else (rows, cols)
    count = shape[1] if form == "csc" else shape[0]
    indptr, order = setup_kernels.compressed_order(
        np.asarray(major, dtype=np.int64), np.asarray(minor, dtype=np.int64), count
    )
    index = np.int32 if max(shape[0], shape[1], len(rows)) < np.iinfo(np.int32).max else np.int64
    kind = sp.csc_matrix if form == "csc" else sp.csr_matrix
    matrix = kind((values[order], minor[order].astype(index), indptr.astype(index)), shape=shape)
    matrix.has_sorted_indices = True
    return matrix, order
