"""Compiled kernels (:func:`~.cones.kernel`) of building a KKT structure (:meth:`.kkt.KktStructure.of`):
passes over every cone or band entry that numpy would make in a dozen small calls per window."""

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
