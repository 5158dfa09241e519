"""Compiled kernels of the reduced KKT (:mod:`.kkt`): the cones' blocks, assembly, banded L D L', solves.

The cones are the padded blocks of :mod:`.cones`; every cone touches the
kept columns of one stage (``columns``, reduced positions ``slots``) and at
most one eliminated column. The banded matrix is stored by columns in lower
band storage: A[i, j] (i >= j) at (i - j) + j (bandwidth + 1), and a trash
slot after it for entries that land above the diagonal or on padding
(:mod:`.arrays`).
"""

from __future__ import annotations

import numpy as np

from .arrays import BandArrays, ConeArrays, ConeBlocks, Factors
from .compiled import Floats, Ints, U, kernel


@kernel
def cone_blocks(
    data: Floats, entries: Ints, slack_entries: Ints, widths: Ints, slack: Ints, dims: Ints
) -> tuple[Floats, Floats, Floats, Floats, Floats]:  # pragma: no cover - compiled
    """Each cone's coefficients gathered from ``data`` (``A.data`` with a trailing 0) and the scaling-free
    parts of its block, fixed while the data is: G on its kept columns ``(c, M, w)``, g_s on its eliminated
    slack ``(c, M)`` (0 on padding), G'J g_s ``(c, w)`` on its active columns, g_s'J g_s ``(c,)`` and G'JG
    (J = diag(1, -1, ..., -1)) on the pairs i <= j of active columns, packed row by row ``(c, w (w + 1) / 2)``
    (``dims``: each cone's dimension, :func:`~.setup_kernels.cone_layout`)."""
    cones, dim, width = entries.shape
    pairs = width * (width + 1) // 2
    g = np.zeros((cones, dim, width))
    gs = np.zeros((cones, dim))
    gjs = np.zeros((cones, width))
    jss = np.zeros(cones)
    gjg = np.zeros((cones, pairs))
    for c in range(cones):
        d = dims[c]
        for m in range(d):
            for k in range(width):
                g[c, m, k] = data[U(entries[c, m, k])]
            gs[c, m] = data[U(slack_entries[c, m])]
        pair = 0
        for i in range(widths[c]):
            for j in range(i, widths[c]):
                jg = g[c, 0, i] * g[c, 0, j]
                for m in range(1, d):
                    jg -= g[c, m, i] * g[c, m, j]
                gjg[c, pair] = jg
                pair += 1
        if slack[c] >= 0:
            total = gs[c, 0] * gs[c, 0]
            for m in range(1, d):
                total -= gs[c, m] * gs[c, m]
            jss[c] = total
            for k in range(widths[c]):
                jgs = g[c, 0, k] * gs[c, 0]
                for m in range(1, d):
                    jgs -= g[c, m, k] * gs[c, m]
                gjs[c, k] = jgs
    return g, gs, gjs, jss, gjg


@kernel
def factorization(
    data: Floats,
    fixed: Floats,
    blocks: ConeBlocks,
    cones: ConeArrays,
    arrays: BandArrays,
    beta: Floats,
    w: Floats,
    work: Floats,
) -> tuple[Factors, int]:  # pragma: no cover - compiled
    """The reduced KKT for ``data`` (``A.data`` with a trailing 0; ``fixed``: its :func:`fixed_band`) in the
    scaling (``beta``, ``w``), factored: :func:`factor`, then the border's Schur complement
    (:func:`border_factor`); and the row of a vanishing pivot (-1: none; the border is then left empty).
    ``work`` (``arrays.constant``'s length) receives the band."""
    band, pivot, coupling, failed = factor(fixed, blocks, cones, arrays, beta, w, work)
    if failed >= 0:
        empty = np.zeros((0, 0))
        return Factors(band, pivot, coupling, empty, empty, empty), failed
    columns_b, solved_b, inverse = border_factor(band, arrays, data)
    return Factors(band, pivot, coupling, columns_b, solved_b, inverse), -1


@kernel
def factor(
    fixed: Floats, blocks: ConeBlocks, cones: ConeArrays, arrays: BandArrays, beta: Floats, w: Floats, band: Floats
) -> tuple[Floats, Floats, Floats, int]:  # pragma: no cover - compiled
    """The reduced KKT (:func:`assemble`) factored in place as L D L' (lower band storage), the slack
    pivots and couplings, and the row of a vanishing pivot (-1: none); ``band`` is the work array
    (``arrays.constant``'s length) that receives the factors."""
    band, pivot, coupling = assemble(fixed, blocks, cones, arrays, beta, w, band)
    return band, pivot, coupling, ldl(band, arrays.bandwidth, arrays.last)


@kernel
def border_factor(band: Floats, arrays: BandArrays, data: Floats) -> tuple[Floats, Floats, Floats]:  # pragma: no cover
    """The border columns B ``(size, b)``, K^-1 B and (B' K^-1 B)^-1 for factors ``band`` of :func:`ldl`."""
    size, nb = len(arrays.last), len(arrays.border)
    b_data, b_row, b_col = arrays.border_data, arrays.border_rows, arrays.border_columns
    columns_b = np.zeros((size, nb))
    solved_b = np.zeros((size, nb))
    inverse = np.zeros((nb, nb))
    if nb:
        for e in range(len(b_data)):
            columns_b[b_col[e], b_row[e]] += data[b_data[e]]
        for k in range(nb):
            solved_b[:, k] = band_solve(band, arrays.bandwidth, arrays.last, np.ascontiguousarray(columns_b[:, k]))
        inverse[:, :] = np.linalg.inv(columns_b.T @ solved_b)
    return columns_b, solved_b, inverse


@kernel
def ldl(band: Floats, bandwidth: int, last: Ints) -> int:  # pragma: no cover - compiled
    """Factor the symmetric banded matrix in ``band`` (lower storage: A[i, j] at (i - j) + j (bandwidth + 1))
    in place as L D L' without pivoting; the row of a vanishing pivot, or -1.

    ``last[j]``: the last row column j of L can reach (:func:`~.kkt.envelope`; at most j + bandwidth): the
    entries below it are zero and stay zero, so they are skipped.
    """
    rows = U(bandwidth + 1)
    column = np.empty(bandwidth + 1)  # column j of L, apart from the band: the update's loads and stores do not alias
    for j in range(len(last)):
        uj = U(j)
        base = uj * rows
        d = band[base]
        if not abs(d) > 1e-300:  # zero or NaN
            return j
        length = U(last[j] - j)
        # column j of L: l_ij = a_ij / d; then the trailing update a_ik -= l_ij d l_kj
        inverse = 1.0 / d
        for t in range(U(1), length + U(1)):
            value = band[base + t] * inverse
            band[base + t] = value
            column[t] = value
        for t in range(U(1), length + U(1)):
            lkj = column[t] * d
            if lkj != 0.0:
                start = (uj + t) * rows - t  # A[i, j + t] at start + (i - j)
                for i in range(t, length + U(1)):
                    band[start + i] -= column[i] * lkj
    return -1


@kernel
def band_solve(band: Floats, bandwidth: int, last: Ints, rhs: Floats) -> Floats:  # pragma: no cover - compiled
    """Solve L D L' x = rhs with the factors of :func:`ldl` (``last``: its envelope)."""
    rows = U(bandwidth + 1)
    size = U(len(rhs))
    x = rhs.copy()
    for column in range(size):  # L z = rhs by columns, each pivot of D applied once its column is done
        j = U(column)
        xj = x[j]
        if xj != 0.0:
            base = j * rows - j  # L[i, j] at base + i
            for i in range(j + U(1), U(last[j] + 1)):
                x[i] -= band[base + i] * xj
        x[j] = xj / band[j * rows]
    newest = 0.0  # x[j + 1], kept out of memory: it starts the chain of row j's products
    for back in range(size):  # L' x = y
        j = size - U(1) - back
        total = x[j]
        base = j * rows - j
        end = U(last[j] + 1)
        if j + U(1) < end:
            total -= band[base + j + U(1)] * newest
            for i in range(j + U(2), end):
                total -= band[base + i] * x[i]
        x[j] = total
        newest = total
    return x


@kernel
def kkt_solve(
    factors: Factors, arrays: BandArrays, cones: ConeArrays, columns: Floats, equalities: Floats
) -> tuple[Floats, Floats]:  # pragma: no cover - compiled
    """The step of every column and the equality multipliers: slacks substituted, the banded solve,
    the border by its Schur complement, the slacks recovered."""
    kept, column_position, row_position, border = (
        arrays.kept,
        arrays.column_position,
        arrays.row_position,
        arrays.border,
    )
    slack, slots, pivot, coupling = cones.slack, cones.slots, factors.pivot, factors.coupling
    size = factors.border_columns.shape[0]
    reduced = reduce_rhs(columns, equalities, kept, column_position, row_position, slack, slots, pivot, coupling, size)
    solution = band_solve(factors.band, arrays.bandwidth, arrays.last, reduced)
    nb = len(border)
    if nb:
        residual = factors.border_columns.T @ solution
        for k in range(nb):
            residual[k] -= equalities[border[k]]
        border_y = factors.border_inverse @ residual
        solution = solution - factors.border_solved @ border_y
    step = expand(solution, columns, kept, column_position, slack, slots, pivot, coupling, len(columns))
    dual = np.zeros(len(equalities))
    for r in range(len(row_position)):
        if row_position[r] >= 0:
            dual[r] = solution[U(row_position[r])]
    if nb:
        for k in range(nb):
            dual[border[k]] = border_y[k]
    return step, dual


@kernel
def fixed_band(data: Floats, arrays: BandArrays) -> Floats:  # pragma: no cover - compiled
    """The band's entries that stay for ``data`` (``A.data`` with a trailing 0) at any scaling: P's
    (``arrays.constant``) and the banded equality rows' (A_E and A_E'), which no cone's block touches (a row
    of A_E is no column), so that adding them before the cones' (:func:`assemble`) changes no sum."""
    band = arrays.constant.copy()
    for e in range(len(arrays.equality_data)):
        value = data[U(arrays.equality_data[e])]
        band[U(arrays.equality_positions[e])] += value
        band[U(arrays.equality_transposed[e])] += value
    return band


@kernel
def assemble(
    fixed: Floats, blocks: ConeBlocks, cones: ConeArrays, arrays: BandArrays, beta: Floats, w: Floats, band: Floats
) -> tuple[Floats, Floats, Floats]:  # pragma: no cover - compiled
    """The reduced KKT in band storage (flat, with a trash slot last; written into ``band``): the entries that
    do not change in a solve (``fixed``, :func:`fixed_band`) and each cone's block; each cone's slack pivot and
    coupling.

    Per cone, G'W^2G = beta^2 (2 (G'w)(G'w)' - G'JG) on its stage's kept
    columns; with an eliminated slack sigma, H_ss = P_ss + g_s'W^2 g_s and
    H_us = G'W^2 g_s, and the block becomes G'W^2G - H_us H_us' / H_ss
    (``g``, ``gs``, ``gjs``, ``jss``, ``gjg``: :func:`cone_blocks`). Of each pair of
    symmetric entries one lands in the band (``lower``), the other in the trash slot (the largest position).
    """
    g, gs, gjs, jss, gjg = blocks
    slack, lower, widths, dims = cones.slack, cones.lower, cones.widths, cones.dims
    slack_hessian = arrays.slack_hessian
    count, width = g.shape[0], g.shape[2]
    band[:] = fixed
    pivot = np.ones(count)
    coupling = np.zeros((count, width))
    u = np.empty(width)
    for c in range(U(count)):  # unsigned indices: no wraparound of negative ones, fewer live registers
        active, d, sc = U(widths[c]), U(dims[c]), slack[c]
        b2 = beta[c] * beta[c]
        us = 0.0
        for m in range(d):
            us += gs[c, m] * w[c, m]
        for k in range(active):
            total = 0.0
            for m in range(d):
                total += g[c, m, k] * w[c, m]
            u[k] = total
        inverse = 0.0
        if sc >= 0:
            h_ss = slack_hessian[U(sc)] + b2 * (2.0 * us * us - jss[c])
            pivot[c] = h_ss
            inverse = 1.0 / h_ss
            for k in range(active):
                coupling[c, k] = b2 * (2.0 * u[k] * us - gjs[c, k])
        pair = U(0)
        if sc >= 0 and active == U(6):  # the common cone's 21 pairs at a fixed trip count, unrolled: 1.2x faster
            for i in range(U(6)):
                u_i, coupling_i = u[i], coupling[c, i]
                for j in range(i, U(6)):
                    value = b2 * (2.0 * u_i * u[j] - gjg[c, pair]) - coupling_i * coupling[c, j] * inverse
                    band[U(lower[c, pair])] += value
                    pair += U(1)
        elif sc >= 0:
            for i in range(active):
                u_i, coupling_i = u[i], coupling[c, i]
                for j in range(i, active):
                    value = b2 * (2.0 * u_i * u[j] - gjg[c, pair]) - coupling_i * coupling[c, j] * inverse
                    band[U(lower[c, pair])] += value
                    pair += U(1)
        else:
            for i in range(active):
                u_i = u[i]
                for j in range(i, active):
                    band[U(lower[c, pair])] += b2 * (2.0 * u_i * u[j] - gjg[c, pair])
                    pair += U(1)
    return band, pivot, coupling


@kernel
def reduce_rhs(
    columns: Floats,
    equalities: Floats,
    kept: Ints,
    column_position: Ints,
    row_position: Ints,
    slack: Ints,
    slots: Ints,
    pivot: Floats,
    coupling: Floats,
    size: int,
) -> Floats:  # pragma: no cover - compiled
    """The right-hand side of the banded system: the slacks' rows substituted, equalities in place."""
    out = np.zeros(size)
    for col in kept:
        out[U(column_position[col])] = columns[U(col)]
    cones, width = slots.shape
    for c in range(cones):
        if slack[c] >= 0:
            ratio = columns[U(slack[c])] / pivot[c]
            for k in range(width):
                if slots[c, k] >= 0:
                    out[U(slots[c, k])] -= coupling[c, k] * ratio
    for r in range(len(row_position)):
        if row_position[r] >= 0:
            out[U(row_position[r])] = equalities[r]
    return out


@kernel
def expand(
    solution: Floats,
    columns: Floats,
    kept: Ints,
    column_position: Ints,
    slack: Ints,
    slots: Ints,
    pivot: Floats,
    coupling: Floats,
    num_columns: int,
) -> Floats:  # pragma: no cover - compiled
    """All columns of the step: the kept ones from the banded solution, each slack from its cone's row."""
    out = np.zeros(num_columns)
    for col in kept:
        out[U(col)] = solution[U(column_position[col])]
    cones, width = slots.shape
    for c in range(cones):
        if slack[c] >= 0:
            total = columns[U(slack[c])]
            for k in range(width):
                if slots[c, k] >= 0:
                    total -= coupling[c, k] * solution[U(slots[c, k])]
            out[U(slack[c])] = total / pivot[c]
    return out
