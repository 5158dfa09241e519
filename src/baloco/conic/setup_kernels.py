"""Compiled kernels (:func:`~.compiled.kernel`) of a problem's per-sparsity setup: compressed matrices
(:mod:`.pattern`) and the KKT structure (:meth:`.kkt.KktStructure.of`). Each is one pass over the entries
where numpy would make a dozen small calls, for every new sparsity (e.g. every control window)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from .compiled import Floats, Ints, kernel


@kernel
def cone_layout(
    indptr: Ints,
    indices: Ints,
    equalities: int,
    cone_of_row: Ints,
    cone_start: Ints,
    cone_dim: Ints,
    columns: Ints,
    slots: Ints,
    slack: Ints,
    band_rows: int,
    last: Ints,
) -> tuple[Ints, Ints, Ints, Ints, Ints, Ints]:  # pragma: no cover - compiled
    """Where each cone's coefficients are in a CSC matrix's data (``indptr``/``indices``) and in the band, from
    the cone of every inequality row (``cone_of_row``; the matrix's row is ``equalities`` further), each cone's
    first inequality row and dimension ``(c,)``, its stage's kept columns ``columns`` and their reduced positions
    ``slots`` ``(c, w)`` (-1: padding; the same for every cone of a stage) and its eliminated column ``slack``
    ``(c,)`` (-1: none).

    Returns, per cone, with the columns holding a coefficient first (in their order) and the rest padding:
    the data positions on those columns ``(c, M, w)`` and on the slack ``(c, M)`` (the data's length where
    there is none; M the largest dimension), the columns and slots ``(c, w)``, how many hold a coefficient
    ``(c,)`` and the band position ``(hi - lo) + lo band_rows`` of each packed pair i <= j of their slots
    ``(c, w (w + 1) / 2)``; ``last`` (the last row of each band column) is raised to every pair's row.
    """
    cones, width = columns.shape
    dim = 1
    for c in range(cones):
        dim = max(dim, cone_dim[c])
    missing = len(indices)
    index_of = np.full(len(indptr) - 1, -1, dtype=np.int64)  # a kept column's place among its stage's
    for c in range(cones):
        for k in range(width):
            if columns[c, k] >= 0:
                index_of[columns[c, k]] = k
    entries = np.full((cones, dim, width), missing, dtype=np.int64)  # by stage column first, compacted below
    slack_entries = np.full((cones, dim), missing, dtype=np.int64)
    for j in range(len(indptr) - 1):
        place = index_of[j]  # read once: the stores below may alias it for the compiler
        for e in range(indptr[j], indptr[j + 1]):
            row = indices[e] - equalities
            if row < 0:
                continue
            c = cone_of_row[row]
            m = row - cone_start[c]
            if j == slack[c]:
                slack_entries[c, m] = e
            elif place >= 0 and columns[c, place] == j:
                entries[c, m, place] = e
    out_columns = np.full((cones, width), -1, dtype=np.int64)
    out_slots = np.full((cones, width), -1, dtype=np.int64)
    widths = np.zeros(cones, dtype=np.int64)
    lower = np.zeros((cones, width * (width + 1) // 2), dtype=np.int64)
    for c in range(cones):
        at = 0
        for k in range(width):
            if columns[c, k] < 0:
                continue
            active = False
            for m in range(dim):
                active = active or entries[c, m, k] != missing
            if not active:
                continue
            for m in range(dim):  # moved left in place: at <= k
                entries[c, m, at] = entries[c, m, k]
            out_columns[c, at] = columns[c, k]
            out_slots[c, at] = slots[c, k]
            at += 1
        for k in range(at, width):
            for m in range(dim):
                entries[c, m, k] = missing
        widths[c] = at
        pair = 0
        for i in range(at):
            for j in range(i, at):
                low, high = min(out_slots[c, i], out_slots[c, j]), max(out_slots[c, i], out_slots[c, j])
                lower[c, pair] = (high - low) + low * band_rows
                if high > last[low]:
                    last[low] = high
                pair += 1
    return entries, slack_entries, out_columns, out_slots, widths, lower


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
def reduced_order(
    rows: Ints,
    cols: Ints,
    num_equalities: int,
    cone_of_row: Ints,
    num_cones: int,
    eliminable: NDArray[np.bool_],
    hessian_links: NDArray[np.bool_],
    stage: Ints,
    border_span: int,
) -> tuple[NDArray[np.bool_], Ints, Ints, NDArray[np.bool_], Ints, Ints, Ints, bool]:  # pragma: no cover - compiled
    """The eliminated columns and the reduced order of :meth:`.kkt.KktStructure.of` from A's entries
    (``rows``, ``cols``; rows below ``num_equalities`` are equalities, the others in the cones ``cone_of_row``).

    A candidate column is eliminated when it is in no equality, has no off-diagonal Hessian entry, and is in
    one cone only, that cone's only such column. A cone's stage is that of its kept columns, an equality's
    the middle of the stages it spans (banded when it spans at most ``border_span``). The reduced order holds,
    stage by stage, its kept columns, then its banded equalities (each by index). Returns the eliminated mask,
    each cone's eliminated column (-1: none), each cone's stage, the banded rows, the reduced positions of the
    columns and rows (-1: none), the stages' kept reduced positions ``(stages, width)`` (-1: padding), and
    whether a cone touches kept columns of two stages (then the rest is undefined).
    """
    n = len(stage)
    nnz = len(rows)
    in_equality = np.zeros(n, dtype=np.bool_)
    lowest = np.full(n, num_cones, dtype=np.int64)
    highest = np.full(n, -1, dtype=np.int64)
    for k in range(nnz):
        c = cols[k]
        if rows[k] < num_equalities:
            in_equality[c] = True
        else:
            cone = cone_of_row[rows[k] - num_equalities]
            lowest[c] = min(lowest[c], cone)
            highest[c] = max(highest[c], cone)
    eliminated = np.zeros(n, dtype=np.bool_)
    per_cone = np.zeros(num_cones + 1, dtype=np.int64)
    for c in range(n):
        if eliminable[c] and not in_equality[c] and not hessian_links[c] and lowest[c] == highest[c]:
            eliminated[c] = True
            per_cone[lowest[c]] += 1
    cone_slack = np.full(num_cones, -1, dtype=np.int64)
    for c in range(n):
        if eliminated[c]:
            if per_cone[lowest[c]] == 1:
                cone_slack[lowest[c]] = c
            else:
                eliminated[c] = False
    big = np.iinfo(np.int64).max
    cone_low = np.full(num_cones, big, dtype=np.int64)
    cone_high = np.full(num_cones, -1, dtype=np.int64)
    row_low = np.full(num_equalities, big, dtype=np.int64)
    row_high = np.full(num_equalities, -1, dtype=np.int64)
    for k in range(nnz):
        c, r = cols[k], rows[k]
        s = stage[c]
        if r < num_equalities:
            row_low[r] = min(row_low[r], s)
            row_high[r] = max(row_high[r], s)
        elif not eliminated[c]:
            cone = cone_of_row[r - num_equalities]
            cone_low[cone] = min(cone_low[cone], s)
            cone_high[cone] = max(cone_high[cone], s)
    split = False
    cone_stage = np.zeros(num_cones, dtype=np.int64)
    for cone in range(num_cones):
        if cone_high[cone] >= 0:
            split = split or cone_low[cone] != cone_high[cone]
            cone_stage[cone] = cone_high[cone]
    num_stages = 1
    for c in range(n):
        num_stages = max(num_stages, stage[c] + 1)
    banded = np.zeros(num_equalities, dtype=np.bool_)
    row_stage = np.zeros(num_equalities, dtype=np.int64)
    for r in range(num_equalities):
        high = max(row_high[r], 0)
        low = min(row_low[r], high)
        banded[r] = high - low <= border_span
        row_stage[r] = (low + high) // 2
    # Counting sort by key 2 stage (kept columns) or 2 stage + 1 (banded rows), by index within a key.
    start = np.zeros(2 * num_stages + 1, dtype=np.int64)
    per_stage = np.zeros(num_stages, dtype=np.int64)
    for c in range(n):
        if not eliminated[c]:
            start[2 * stage[c] + 1] += 1
            per_stage[stage[c]] += 1
    for r in range(num_equalities):
        if banded[r]:
            start[2 * row_stage[r] + 2] += 1
    for key in range(2 * num_stages):
        start[key + 1] += start[key]
    width = 1
    for s in range(num_stages):
        width = max(width, per_stage[s])
    slots = np.full((num_stages, width), -1, dtype=np.int64)
    column_position = np.full(n, -1, dtype=np.int64)
    row_position = np.full(num_equalities, -1, dtype=np.int64)
    per_stage[:] = 0
    for c in range(n):
        if not eliminated[c]:
            s = stage[c]
            column_position[c] = start[2 * s]
            start[2 * s] += 1
            slots[s, per_stage[s]] = column_position[c]
            per_stage[s] += 1
    for r in range(num_equalities):
        if banded[r]:
            key = 2 * row_stage[r] + 1
            row_position[r] = start[key]
            start[key] += 1
    return eliminated, cone_slack, cone_stage, banded, column_position, row_position, slots, split


@kernel
def band_entries(
    p_row: Ints,
    p_col: Ints,
    p_data: Floats,
    eliminated: NDArray[np.bool_],
    column_position: Ints,
    row_position: Ints,
    banded_row: NDArray[np.bool_],
    rows: Ints,
    cols: Ints,
    num_equalities: int,
    slots: Ints,
    cone_stage: Ints,
    size: int,
) -> tuple[int, Floats, Ints, Floats, Ints, Ints, Ints, Ints, Ints, Ints]:  # pragma: no cover - compiled
    """Where the fixed numbers of :meth:`.kkt.KktStructure.of`'s band go, from P's upper entries (``p_row``,
    ``p_col``, ``p_data``), A's entries (``rows``, ``cols``) and the reduced order of :func:`reduced_order`
    (``cone_stage``: each cone's stage; ``size``: the band's order).

    Returns the bandwidth (the largest spread of an entry the band can hold: P's, the banded equalities' and
    every pair of a cone's stage's slots, at least 1); the band's constant values (P on the kept columns, its
    lower entries and the transposes of its upper ones, summed in that order; entries above the diagonal in
    the trash slot) and their flat positions; P's diagonal on the eliminated columns (0 elsewhere); the
    banded equality entries (positions in A's data, in order) with the band positions of each and its
    transpose; and the border's entries (likewise), their border row and reduced column position.
    """
    n = len(eliminated)
    spread = 0
    for k in range(len(p_row)):
        if not eliminated[p_row[k]] and not eliminated[p_col[k]]:
            spread = max(spread, abs(column_position[p_row[k]] - column_position[p_col[k]]))
    banded_count = 0
    border_count = 0
    for k in range(len(rows)):
        r = rows[k]
        if r < num_equalities:
            if banded_row[r]:
                spread = max(spread, abs(row_position[r] - column_position[cols[k]]))
                banded_count += 1
            else:
                border_count += 1
    num_stages, width = slots.shape
    has_cone = np.zeros(num_stages, dtype=np.bool_)
    for c in range(len(cone_stage)):
        has_cone[cone_stage[c]] = True
    for s in range(num_stages):
        if has_cone[s]:
            high = slots[s, 0]
            for k in range(width):
                high = max(high, slots[s, k])
            low = high
            for k in range(width):
                if slots[s, k] >= 0:
                    low = min(low, slots[s, k])
            spread = max(spread, high - low)
    bandwidth = max(spread, 1)
    band_rows = bandwidth + 1
    trash = band_rows * size
    kept = 0
    off = 0
    for k in range(len(p_row)):
        if not eliminated[p_row[k]] and not eliminated[p_col[k]]:
            kept += 1
            if column_position[p_row[k]] != column_position[p_col[k]]:
                off += 1
    where = np.empty(kept + off, dtype=np.int64)
    weights = np.empty(kept + off)
    at = 0
    for k in range(len(p_row)):
        if not eliminated[p_row[k]] and not eliminated[p_col[k]]:
            i, j = column_position[p_row[k]], column_position[p_col[k]]
            where[at] = (i - j) + j * band_rows if i >= j else trash
            weights[at] = p_data[k]
            at += 1
    for k in range(len(p_row)):
        if not eliminated[p_row[k]] and not eliminated[p_col[k]]:
            i, j = column_position[p_row[k]], column_position[p_col[k]]
            if i != j:
                where[at] = (j - i) + i * band_rows if j >= i else trash
                weights[at] = p_data[k]
                at += 1
    constant = np.zeros(trash + 1)
    for t in range(len(where)):
        constant[where[t]] += weights[t]
    slack_hessian = np.zeros(n)
    for k in range(len(p_row)):
        if p_row[k] == p_col[k]:
            slack_hessian[p_row[k]] = p_data[k]
    for c in range(n):
        if not eliminated[c]:
            slack_hessian[c] = 0.0
    e_data = np.empty(banded_count, dtype=np.int64)
    e_pos = np.empty(banded_count, dtype=np.int64)
    e_pos_t = np.empty(banded_count, dtype=np.int64)
    border_index = np.full(num_equalities, -1, dtype=np.int64)
    count = 0
    for r in range(num_equalities):
        if not banded_row[r]:
            border_index[r] = count
            count += 1
    b_data = np.empty(border_count, dtype=np.int64)
    b_row = np.empty(border_count, dtype=np.int64)
    b_col = np.empty(border_count, dtype=np.int64)
    at = 0
    at_border = 0
    for k in range(len(rows)):
        r = rows[k]
        if r < num_equalities:
            i, j = row_position[r], column_position[cols[k]]
            if banded_row[r]:
                e_data[at] = k
                e_pos[at] = (i - j) + j * band_rows if i >= j else trash
                e_pos_t[at] = (j - i) + i * band_rows if j >= i else trash
                at += 1
            else:
                b_data[at_border] = k
                b_row[at_border] = border_index[r]
                b_col[at_border] = j
                at_border += 1
    return bandwidth, constant, where, slack_hessian, e_data, e_pos, e_pos_t, b_data, b_row, b_col


@kernel
def cone_geometry(nonneg: int, soc: Ints, inequalities: int) -> tuple[Ints, Ints, Ints, Ints]:  # pragma: no cover
    """The cones of ``nonneg`` non-negative rows (each a cone of dimension 1) and second-order cones of dimensions
    ``soc``, in that order, over ``inequalities`` inequality rows: the cone of every inequality row, each cone's
    first row and dimension ``(c,)``, and its rows padded to the largest dimension ``(c, M)`` (padding:
    ``inequalities``)."""
    count = nonneg + len(soc)
    cone_start = np.empty(count, dtype=np.int64)
    cone_dim = np.empty(count, dtype=np.int64)
    dim = 1
    row = 0
    for c in range(count):
        size = 1 if c < nonneg else soc[c - nonneg]
        cone_start[c] = row
        cone_dim[c] = size
        dim = max(dim, size)
        row += size
    cone_of_row = np.empty(row, dtype=np.int64)
    cone_rows = np.full((count, dim), inequalities, dtype=np.int64)
    for c in range(count):
        for m in range(cone_dim[c]):
            cone_of_row[cone_start[c] + m] = c
            cone_rows[c, m] = cone_start[c] + m
    return cone_of_row, cone_start, cone_dim, cone_rows


@kernel
def stage_columns(
    slots: Ints, cone_stage: Ints, column_position: Ints, size: int
) -> tuple[Ints, Ints]:  # pragma: no cover
    """Each cone's stage's reduced positions ``slots[cone_stage]`` ``(c, w)`` and the columns at them (-1 stays
    -1), from the reduced position of every column (-1: eliminated) and the band's order ``size``."""
    column_at = np.full(size, -1, dtype=np.int64)
    for j in range(len(column_position)):
        if column_position[j] >= 0:
            column_at[column_position[j]] = j
    cones, width = len(cone_stage), slots.shape[1]
    cone_slots = np.empty((cones, width), dtype=np.int64)
    columns = np.full((cones, width), -1, dtype=np.int64)
    for c in range(cones):
        for k in range(width):
            slot = slots[cone_stage[c], k]
            cone_slots[c, k] = slot
            if slot >= 0:
                columns[c, k] = column_at[slot]
    return cone_slots, columns


@kernel
def csc_entries(
    indptr: NDArray[np.integer[Any]], indices: NDArray[np.integer[Any]]
) -> tuple[Ints, Ints]:  # pragma: no cover - compiled
    """The row and column of every entry of a CSC matrix, in storage order."""
    rows = np.empty(len(indices), dtype=np.int64)
    cols = np.empty(len(indices), dtype=np.int64)
    for j in range(len(indptr) - 1):
        for k in range(indptr[j], indptr[j + 1]):
            rows[k] = indices[k]
            cols[k] = j
    return rows, cols


@kernel
def upper_csc_entries(
    indptr: NDArray[np.integer[Any]], indices: NDArray[np.integer[Any]], data: Floats
) -> tuple[Ints, Ints, Floats, NDArray[np.bool_]]:  # pragma: no cover - compiled
    """Rows, columns and values of a square CSC matrix's entries on and above the diagonal, in storage order, and
    which columns hold an entry of them off the diagonal (in its row or column)."""
    n = len(indptr) - 1
    count = 0
    for j in range(n):
        for k in range(indptr[j], indptr[j + 1]):
            if indices[k] <= j:
                count += 1
    rows = np.empty(count, dtype=np.int64)
    cols = np.empty(count, dtype=np.int64)
    values = np.empty(count)
    links = np.zeros(n, dtype=np.bool_)
    at = 0
    for j in range(n):
        for k in range(indptr[j], indptr[j + 1]):
            i = indices[k]
            if i <= j:
                rows[at], cols[at], values[at] = i, j, data[k]
                at += 1
                if i != j:
                    links[i] = True
                    links[j] = True
    return rows, cols, values, links
