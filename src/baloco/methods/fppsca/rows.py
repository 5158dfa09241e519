"""Names of a subproblem's constraint rows, so that another subproblem's rows can find their multipliers.

A row is named by its family (:data:`ROW_FAMILIES`), its sample and its
place among that family's rows of that sample
(:class:`~baloco.trajectory.RowMultipliers`): the same name in another
layout of the same window, or shifted by one sample in the next control
period's window, is the same constraint at the same time (up to the facets'
and used points' changes, which only make a start worse, never an answer).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...conic import compile_kernels, kernel
from ...trajectory import RowMultipliers

Ints = NDArray[np.int64]

ROW_FAMILIES = (
    "dynamics",
    "flight",
    "final",
    "acceleration",
    "start facets",
    "distance",
    "limits",
    "friction",
    "reach",
    "facets",
)
"""The kinds of constraint rows, in the order :func:`assemble` writes them."""


def row_keys(
    family: NDArray[np.int64], entry_rows: NDArray[np.int64], entry_samples: NDArray[np.int64]
) -> NDArray[np.int64]:
    """``(m, 3)`` names of the rows (:class:`~baloco.trajectory.RowMultipliers`): each row's family, its sample
    (the latest of its entries' columns: a dynamics row of x_i, x_{i+1}, x_{i+2} is i+2's) and its place among
    the rows of that family and sample, in row order."""
    compile_kernels()
    return np.asarray(row_names(family, entry_rows, entry_samples, len(ROW_FAMILIES)), dtype=np.int64)


@kernel
def row_names(
    family: Ints, entry_rows: Ints, entry_samples: Ints, num_families: int
) -> Ints:  # pragma: no cover - compiled
    """``(m, 3)`` names of m rows (:func:`row_keys`): family, the latest sample of the row's entries (0
    for none), and the number of earlier rows with the same family and sample."""
    m = len(family)
    sample = np.zeros(m, dtype=np.int64)
    for k in range(len(entry_rows)):
        r = entry_rows[k]
        if entry_samples[k] > sample[r]:
            sample[r] = entry_samples[k]
    top = 0
    for r in range(m):
        top = max(top, sample[r])
    seen = np.zeros((num_families, top + 1), dtype=np.int64)
    out = np.empty((m, 3), dtype=np.int64)
    for r in range(m):
        f, s = family[r], sample[r]
        out[r, 0] = f
        out[r, 1] = s
        out[r, 2] = seen[f, s]
        seen[f, s] += 1
    return out


def _codes(keys: NDArray[np.integer[Any]]) -> NDArray[np.int64]:
    wide = keys.astype(np.int64)
    return np.asarray((wide[:, 0] << 42) | (wide[:, 1] << 21) | wide[:, 2], dtype=np.int64)


def matched(row_keys: NDArray[np.int64], known: RowMultipliers) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """The multipliers of ``known`` on the rows named ``row_keys`` (0 elsewhere) and which rows have one."""
    values = np.zeros(len(row_keys))
    if not len(known.keys) or not len(row_keys):
        return values, np.zeros(len(row_keys), dtype=bool)
    codes = _codes(known.keys)
    order = np.argsort(codes)
    codes = codes[order]
    wanted = _codes(row_keys)
    compile_kernels()
    at = first_not_below(codes, wanted)
    found = codes[at] == wanted
    values[found] = known.values[order[at[found]]]
    return values, found


@kernel
def first_not_below(codes: Ints, wanted: Ints) -> Ints:  # pragma: no cover - compiled
    """``np.searchsorted(codes, wanted)`` of sorted, non-empty ``codes``, clamped to their last index: a merge
    while ``wanted`` ascends (rows name their samples in order), a binary search where it does not."""
    out = np.empty(len(wanted), dtype=np.int64)
    j = 0
    for i in range(len(wanted)):
        if i and wanted[i] < wanted[i - 1]:
            j = np.searchsorted(codes, wanted[i])
        while j < len(codes) and codes[j] < wanted[i]:
            j += 1
        out[i] = min(j, len(codes) - 1)
    return out
