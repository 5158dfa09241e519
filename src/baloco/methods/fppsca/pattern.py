"""Sparse patterns kept by structure: a matrix built again from entries at the same rows and columns (the next
solve of a layout, a control window of the same shape, whatever its scenario) reuses the sorting of the last one
(:func:`baloco.conic.compressed`) and takes only its new numbers."""

from __future__ import annotations

import copy
from collections.abc import Hashable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from ...conic import compressed
from .memo import Recent

KEPT_PATTERNS = 16
PATTERN_ENTRIES = 100_000  # a larger pattern is one of the few large ones kept (a long walk's layouts: 10 MB each)
KEPT_LARGE_PATTERNS = 2


@dataclass(frozen=True)
class Pattern:
    """The CSC pattern of the entries at ``rows`` and ``cols``: a matrix of it (its numbers not read) and the
    entries' order in its data."""

    rows: NDArray[np.int64]
    cols: NDArray[np.int64]
    matrix: sp.csc_matrix
    order: NDArray[np.int64]

    def fits(self, rows: NDArray[np.int64], cols: NDArray[np.int64], shape: tuple[int, int]) -> bool:
        """Whether entries at ``rows`` and ``cols`` of a ``shape`` matrix have this pattern."""
        return self.matrix.shape == shape and np.array_equal(self.rows, rows) and np.array_equal(self.cols, cols)

    def filled(self, values: NDArray[np.float64]) -> sp.csc_matrix:
        """The matrix of this pattern with the entries' ``values``: its own data, the index arrays shared (no
        solve writes them)."""
        matrix = copy.copy(self.matrix)
        matrix.data = values[self.order]
        return matrix


PATTERNS: Recent[Hashable, Pattern] = Recent(KEPT_PATTERNS)
"""The last patterns built, by the caller's key (checked against the entries, so a key need only tell most apart)."""
LARGE_PATTERNS: Recent[Hashable, Pattern] = Recent(KEPT_LARGE_PATTERNS)
"""The same for patterns of more than :data:`PATTERN_ENTRIES` entries (one long solve's layouts)."""


def patterned(
    rows: NDArray[np.int64],
    cols: NDArray[np.int64],
    values: NDArray[np.float64],
    shape: tuple[int, int],
    key: Hashable,
) -> tuple[sp.csc_matrix, Pattern, bool]:
    """:func:`baloco.conic.compressed` of the entries (no two at the same place), its pattern, and whether that
    pattern was the one kept under ``key``."""
    kept = PATTERNS if len(rows) <= PATTERN_ENTRIES else LARGE_PATTERNS
    found = kept.get(key)
    if found is not None and found.fits(rows, cols, shape):
        return found.filled(values), found, True
    matrix, order = compressed(rows, cols, values, shape)
    found = kept.put(key, Pattern(rows, cols, copy.copy(matrix), order))
    return matrix, found, False
