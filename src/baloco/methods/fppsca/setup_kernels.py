"""Compiled kernels (:func:`~.cones.kernel`) of a subproblem's per-layout setup: its compressed matrices
(:mod:`.pattern`), its rows' names (:mod:`.rows`) and its KKT structure (:meth:`.kkt.KktStructure.of`). Each is
one pass over the entries where numpy would make a dozen small calls, every control window."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .cones import kernel

Ints = NDArray[np.int64]


@kernel
def active_first(
    entries: Ints, columns: Ints, slots: Ints, missing: int
) -> tuple[Ints, Ints, Ints, Ints]:  # pragma: no cover - compiled
    """Each cone's columns with a coefficient first, in their order: the cone's ``entries`` ``(c, M, w)``
    (``missing`` where none), ``columns`` and ``slots`` ``(c, w)`` (-1 after the active ones) reordered, and
    the number of active columns ``(c,)``."""
    cones, dim, width = entries.shape
    out_entries = np.full((cones, dim, width), missing, dtype=np.int64)
    out_columns = np.full((cones, width), -1, dtype=np.int64)
    out_slots = np.full((cones, width), -1, dtype=np.int64)
    widths = np.zeros(cones, dtype=np.int64)
    for c in range(cones):
        at = 0
        for k in range(width):
            if columns[c, k] < 0:
                continue
            active = False
            for m in range(dim):
                if entries[c, m, k] != missing:
                    active = True
                    break
            if not active:
                continue
            for m in range(dim):
                out_entries[c, m, at] = entries[c, m, k]
            out_columns[c, at] = columns[c, k]
            out_slots[c, at] = slots[c, k]
            at += 1
        widths[c] = at
    return out_entries, out_columns, out_slots, widths


@kernel
def last_rows(last: Ints, positions: Ints, rows: int) -> None:  # pragma: no cover - compiled
    """Raise ``last[j]`` to the row of every flat lower band position in column j (``rows`` per column;
    positions past the band, the trash slot, ignored)."""
    size = len(last)
    for p in positions:
        column = p // rows
        if column < size:
            row = column + p % rows
            if row > last[column]:
                last[column] = row


@kernel
def compressed_order(major: Ints, minor: Ints, count: int) -> tuple[Ints, Ints]:  # pragma: no cover - compiled
    """Pointers ``(count + 1,)`` of entries with these ``major`` indices in 0..count-1, and the entries' order
    sorted by major, then minor index, ties in entry order (a counting sort, then an insertion sort within each
    major index: the entries come nearly sorted)."""
    n = len(major)
    indptr = np.zeros(count + 1, dtype=np.int64)
    for k in range(n):
        indptr[major[k] + 1] += 1
    for j in range(count):
        indptr[j + 1] += indptr[j]
    fill = indptr[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    for k in range(n):
        j = major[k]
        at = fill[j]
        fill[j] += 1
        while at > indptr[j] and minor[order[at - 1]] > minor[k]:
            order[at] = order[at - 1]
            at -= 1
        order[at] = k
    return indptr, order


@kernel
def row_names(
    family: Ints, entry_rows: Ints, entry_samples: Ints, num_families: int
) -> Ints:  # pragma: no cover - compiled
    """``(m, 3)`` names of m rows (:func:`.rows.row_keys`): family, the latest sample of the row's entries (0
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
