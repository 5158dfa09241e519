"""Sparse patterns kept by structure: a matrix built again from entries at the same rows and columns (the next
solve of a layout, a control window of the same shape, whatever its scenario) reuses the sorting of the last one
(:func:`baloco.conic.compressed`) and takes only its new numbers."""

from __future__ import annotations

import copy
from collections.abc import Callable, Hashable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from ...conic import compressed
from .memo import Recent

KEPT_PATTERNS = 16
PATTERN_ENTRIES = 100_000  # a larger pattern is one of the few large ones kept (a long walk's layouts: 10 MB each)
KEPT_LARGE_PATTERNS = 2
Entries = tuple[NDArray[np.int64], NDArray[np.int64]]  # rows and columns


@dataclass(frozen=True)
class Pattern:
    """The CSC pattern of the entries at ``rows`` and ``cols`` and of placeholders after them: a matrix of it
    (its numbers not read) and the place of every entry in its data."""

    rows: NDArray[np.int64]
    cols: NDArray[np.int64]
    matrix: sp.csc_matrix
    position: NDArray[np.int64]  # (entries and placeholders,): data[position] = their values

    def fits(self, rows: NDArray[np.int64], cols: NDArray[np.int64], shape: tuple[int, int]) -> bool:
        """Whether entries at ``rows`` and ``cols`` of a ``shape`` matrix have this pattern."""
        return (
            self.matrix.shape == shape
            and (self.rows is rows or np.array_equal(self.rows, rows))
            and (self.cols is cols or np.array_equal(self.cols, cols))
        )

    def filled(self, values: NDArray[np.float64]) -> sp.csc_matrix:
        """The matrix of this pattern with the entries' ``values`` (the placeholders 0): its own data, the index
        arrays shared (no solve writes them)."""
        matrix = copy.copy(self.matrix)
        data = np.zeros(len(self.position))  # the entries alone scattered: at K = 1995 A's facets are 2/3 of it
        data[self.position[: len(values)]] = values
        matrix.data = data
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
    placeholders: tuple[int, Callable[[], Entries]] | None = None,
) -> tuple[sp.csc_matrix, Pattern, bool]:
    """:func:`baloco.conic.compressed` of the entries (no two at the same place) and of the ``placeholders`` after
    them (their number, and their rows and columns, made only when the pattern is built: ``key`` and ``shape`` must
    fix them), which are 0 until the caller writes them; its pattern, and whether that pattern was the one kept
    under ``key``."""
    count = len(rows) + (0 if placeholders is None else placeholders[0])
    kept = PATTERNS if count <= PATTERN_ENTRIES else LARGE_PATTERNS
    found = kept.get(key)
    if found is not None and len(found.position) == count and found.fits(rows, cols, shape):
        return found.filled(values), found, True
    all_rows, all_cols, all_values = rows, cols, values
    if placeholders is not None:
        extra_rows, extra_cols = placeholders[1]()
        all_rows, all_cols = np.concatenate([rows, extra_rows]), np.concatenate([cols, extra_cols])
        all_values = np.concatenate([values, np.zeros(len(extra_rows))])
    matrix, order = compressed(all_rows, all_cols, all_values, shape)
    for index in (matrix.indices, matrix.indptr):
        index.flags.writeable = False  # shared by every matrix of the pattern
    position = np.empty(len(order), dtype=np.int64)
    position[order] = np.arange(len(order))
    found = kept.put(key, Pattern(rows, cols, copy.copy(matrix), position))
    return matrix, found, False
