"""Batched non-negative least squares in R^3: many tiny ``min ||G w - b||, w >= 0`` problems at once.

The alpha step of aqp solves one such problem per sample (the contact
multipliers that best produce M (g - a_i)); :func:`batched_nnls` solves all
of them in one compiled call (numba, loaded on first use through
:func:`baloco.conic.compile_kernels`). It is the planner's own: the
independent check solves its NNLS with its own code (:mod:`baloco.balance.lawson`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..conic import compile_kernels, kernel

SINGULAR = 1e-10  # relative size below which a support's columns count as linearly dependent
MAX_ENUMERATED = 12  # points per row up to which batched_nnls enumerates supports (220 triples)

_loaded: list[bool] = []


@kernel
def enumerate_supports(
    generators: NDArray[np.float64], demand: NDArray[np.float64], mask: NDArray[np.bool_], alpha: NDArray[np.float64]
) -> None:
    """Fill ``alpha`` ``(K, n)`` with :func:`batched_nnls`'s solution, row by row (compiled)."""
    rows, n = mask.shape
    work = nnls_work(n)
    for k in range(rows):
        solve_row(generators[k], demand[k, 0], demand[k, 1], demand[k, 2], mask[k], alpha[k], *work)


@kernel
def nnls_work(
    n: int,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Scratch arrays of :func:`solve_row` for rows of ``n`` points (compiled)."""
    return np.zeros((n, 3)), np.zeros(n), np.zeros(n), np.zeros((n, n, 3)), np.zeros((n, n))


@kernel
def solve_row(
    generators: NDArray[np.float64],
    bx: float,
    by: float,
    bz: float,
    mask: NDArray[np.bool_],
    alpha: NDArray[np.float64],
    g: NDArray[np.float64],
    gg: NDArray[np.float64],
    gb: NDArray[np.float64],
    cross: NDArray[np.float64],
    bcross: NDArray[np.float64],
) -> None:
    """One row of :func:`batched_nnls`: ``alpha`` ``(n,)`` minimises ||G w - b|| over w >= 0 on the masked
    columns of ``generators`` ``(n, 3)``, b = (bx, by, bz); the rest are :func:`nnls_work`'s scratch (compiled).

    Supports are tried in the order empty, singles, pairs, triples (each in
    lexicographic order), and a later one wins only with a strictly smaller
    residual.
    """
    n = len(mask)
    tiny = SINGULAR * SINGULAR
    for a in range(n):
        for d in range(3):
            g[a, d] = generators[a, d] if mask[a] else 0.0
        gg[a] = g[a, 0] * g[a, 0] + g[a, 1] * g[a, 1] + g[a, 2] * g[a, 2]
        gb[a] = g[a, 0] * bx + g[a, 1] * by + g[a, 2] * bz
    best = bx * bx + by * by + bz * bz
    kind, first, second, third = 0, 0, 0, 0
    w0, w1, w2 = 0.0, 0.0, 0.0
    for a in range(n):
        if mask[a] and gg[a] > 0:
            w = gb[a] / gg[a]
            if w >= 0:
                rx, ry, rz = bx - w * g[a, 0], by - w * g[a, 1], bz - w * g[a, 2]
                residual = rx * rx + ry * ry + rz * rz
                if residual < best:
                    best, kind, first, w0 = residual, 1, a, w
    for i in range(n):
        for j in range(i + 1, n):
            cx = g[i, 1] * g[j, 2] - g[i, 2] * g[j, 1]
            cy = g[i, 2] * g[j, 0] - g[i, 0] * g[j, 2]
            cz = g[i, 0] * g[j, 1] - g[i, 1] * g[j, 0]
            cross[i, j, 0], cross[i, j, 1], cross[i, j, 2] = cx, cy, cz
            det2 = cx * cx + cy * cy + cz * cz
            gij = g[i, 0] * g[j, 0] + g[i, 1] * g[j, 1] + g[i, 2] * g[j, 2]
            ni = gg[j] * gb[i] - gij * gb[j]
            nj = gg[i] * gb[j] - gij * gb[i]
            b_cross = cx * bx + cy * by + cz * bz
            bcross[i, j] = b_cross
            if det2 > tiny * gg[i] * gg[j] and ni >= 0 and nj >= 0:
                residual = b_cross * b_cross / det2
                if residual < best:
                    best, kind, first, second = residual, 2, i, j
                    w0, w1 = ni / det2, nj / det2
    if best > 0:
        found = False
        for a in range(n):
            for b in range(a + 1, n):
                for c in range(b + 1, n):
                    det3 = g[a, 0] * cross[b, c, 0] + g[a, 1] * cross[b, c, 1] + g[a, 2] * cross[b, c, 2]
                    if not det3 * det3 > tiny * gg[a] * gg[b] * gg[c]:
                        continue
                    if bcross[b, c] * det3 >= 0 and bcross[a, c] * det3 <= 0 and bcross[a, b] * det3 >= 0:
                        kind, first, second, third = 3, a, b, c
                        w0, w1, w2 = bcross[b, c] / det3, -bcross[a, c] / det3, bcross[a, b] / det3
                        found = True
                        break
                if found:
                    break
            if found:
                break
    for a in range(n):
        alpha[a] = 0.0
    if kind >= 1:
        alpha[first] = w0
    if kind >= 2:
        alpha[second] = w1
    if kind == 3:
        alpha[third] = w2


def load_kernels() -> None:
    """Compile the NNLS kernel (or load it from numba's disk cache) now, once per process, so that a solver
    can do it before its timed loop: no ``solve_seconds`` includes it."""
    if not _loaded:
        compile_kernels()
        enumerate_supports(np.zeros((1, 1, 3)), np.zeros((1, 3)), np.zeros((1, 1), dtype=np.bool_), np.zeros((1, 1)))
        _loaded.append(True)


def batched_nnls(
    generators: NDArray[np.float64], demand: NDArray[np.float64], mask: NDArray[np.bool_]
) -> NDArray[np.float64]:
    """Solve ``min ||G_k w - b_k||`` over ``w >= 0`` for many tiny problems in R^3 at once.

    Row k has the columns ``generators[k, j]`` (shape ``(K, n, 3)``) where
    ``mask[k, j]`` and the target ``demand[k]`` (``(K, 3)``); the result is
    ``(K, n)``, zero off the mask. Exact: some optimal ``w`` is supported on at
    most three linearly independent columns (Caratheodory), and on such a
    support the non-negative minimiser, when it exists, is the unconstrained
    least-squares one. So every support of size 0 to 3 is tried, those whose
    least-squares weights are non-negative are kept, and the one with the
    smallest residual wins.
    """
    if generators.shape[1] > MAX_ENUMERATED:
        return looped_nnls(generators, demand, mask)
    load_kernels()
    alpha = np.zeros(mask.shape)
    enumerate_supports(
        np.ascontiguousarray(generators, dtype=float),
        np.ascontiguousarray(demand, dtype=float),
        np.ascontiguousarray(mask, dtype=np.bool_),
        alpha,
    )
    return alpha


def looped_nnls(
    generators: NDArray[np.float64], demand: NDArray[np.float64], mask: NDArray[np.bool_]
) -> NDArray[np.float64]:
    """:func:`batched_nnls` one row at a time with scipy, for rows with many points."""
    from scipy.optimize import nnls  # here: scipy.optimize takes most of a bare import's time

    alpha = np.zeros(mask.shape)
    for k in range(len(demand)):
        columns = np.flatnonzero(mask[k])
        if columns.size:
            alpha[k, columns] = nnls(generators[k, columns].T, demand[k])[0]
    return alpha
