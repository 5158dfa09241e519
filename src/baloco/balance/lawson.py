"""Lawson-Hanson non-negative least squares in R^3, many rows in one compiled call (numba, loaded lazily), and
the stopping continuation's consistency tests (:func:`stop_errors`).

Each row is min ||G w - b|| over w >= 0 with the columns of G the row's usable generators
(:func:`baloco.balance.criterion.cone_residuals`). The active-set method of Lawson and Hanson
(Solving Least Squares Problems, ch. 23) is exact: it stops when the KKT conditions hold to
round-off, the least squares on the passive set solved by Gram-Schmidt with reorthogonalisation.
Its passive columns stay linearly independent, so there are at most 3 of them. numba is imported
on the first call only, so that ``import baloco`` does not load it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

EPSILON = float(np.finfo(float).eps)
DEPENDENT = 1e-10  # a column whose part orthogonal to the passive ones is this fraction of its norm adds nothing


def _passive_solution(
    matrix: NDArray[np.float64],
    target: NDArray[np.float64],
    passive: NDArray[np.int64],
    count: int,
    q: NDArray[np.float64],
    r: NDArray[np.float64],
    solution: NDArray[np.float64],
) -> bool:
    """Least-squares weights of the ``count`` columns ``passive[:count]`` of ``matrix`` ``(3, m)`` for ``target``
    into ``solution[:count]`` (``q``, ``r``: 3 x 3 scratch); whether the last column is independent of the others."""
    for k in range(count):
        j = passive[k]
        c0, c1, c2 = matrix[0, j], matrix[1, j], matrix[2, j]
        norm = math.sqrt(c0 * c0 + c1 * c1 + c2 * c2)
        for p in range(k):
            r[p, k] = 0.0
        for _ in range(2):  # twice is enough (Kahan): the columns stay orthogonal to round-off
            for p in range(k):
                projection = q[0, p] * c0 + q[1, p] * c1 + q[2, p] * c2
                r[p, k] += projection
                c0 -= projection * q[0, p]
                c1 -= projection * q[1, p]
                c2 -= projection * q[2, p]
        length = math.sqrt(c0 * c0 + c1 * c1 + c2 * c2)
        if length <= DEPENDENT * norm or length == 0.0:
            return False
        r[k, k] = length
        q[0, k], q[1, k], q[2, k] = c0 / length, c1 / length, c2 / length
    for k in range(count - 1, -1, -1):
        value = q[0, k] * target[0] + q[1, k] * target[1] + q[2, k] * target[2]
        for p in range(k + 1, count):
            value -= r[k, p] * solution[p]
        solution[k] = value / r[k, k]
    return True


def _gap(
    matrix: NDArray[np.float64], weights: NDArray[np.float64], target: NDArray[np.float64], gap: NDArray[np.float64]
) -> float:
    """target - matrix weights into ``gap`` ``(3,)``; its norm."""
    g0, g1, g2 = target[0], target[1], target[2]
    for j in range(matrix.shape[1]):
        w = weights[j]
        if w != 0.0:
            g0 -= w * matrix[0, j]
            g1 -= w * matrix[1, j]
            g2 -= w * matrix[2, j]
    gap[0], gap[1], gap[2] = g0, g1, g2
    return math.sqrt(g0 * g0 + g1 * g1 + g2 * g2)


def scratch(n: int) -> tuple[NDArray[np.bool_], NDArray[np.int64], NDArray[np.float64]]:
    """The working arrays of :func:`nnls_columns` for up to ``n`` columns: two masks ``(2, n)``, the passive
    columns ``(3,)`` and the floats ``(8, 3)`` (q, r, the passive solution and the gap), allocated once per
    many-row call."""
    return np.zeros((2, n), dtype=np.bool_), np.zeros(3, dtype=np.int64), np.zeros((8, 3))


def nnls_columns(
    matrix: NDArray[np.float64],
    target: NDArray[np.float64],
    weights: NDArray[np.float64],
    flags: NDArray[np.bool_],
    passive: NDArray[np.int64],
    floats: NDArray[np.float64],
) -> float:
    """argmin ||matrix w - target|| over w >= 0 for ``matrix`` ``(3, m)`` (Lawson-Hanson) into ``weights`` ``(m,)``
    (zero on entry); the distance. ``flags``, ``passive``, ``floats``: :func:`scratch` of at least m columns
    (every value read is written first)."""
    m = matrix.shape[1]
    q, r, solution, gap = floats[0:3], floats[3:6], floats[6], floats[7]
    count = 0
    scale = 0.0
    for j in range(m):
        scale = max(scale, math.sqrt(matrix[0, j] ** 2 + matrix[1, j] ** 2 + matrix[2, j] ** 2))
    size = math.sqrt(target[0] ** 2 + target[1] ** 2 + target[2] ** 2)
    tolerance = 10.0 * (m + 3) * EPSILON * scale * size  # round-off of the gradient
    excluded, in_passive = flags[0, :m], flags[1, :m]
    excluded[:] = False
    in_passive[:] = False
    for _ in range(3 * m + 3):
        _gap(matrix, weights, target, gap)
        entering, best = -1, tolerance
        for j in range(m):
            gradient = matrix[0, j] * gap[0] + matrix[1, j] * gap[1] + matrix[2, j] * gap[2]
            if not in_passive[j] and not excluded[j] and gradient > best:
                entering, best = j, gradient
        if entering < 0 or count == 3:
            break
        passive[count] = entering
        count += 1
        in_passive[entering] = True
        first = True
        while count > 0:
            independent = _passive_solution(matrix, target, passive, count, q, r, solution)
            if first and (not independent or solution[count - 1] <= 0.0):
                count -= 1  # round-off made the entering column useless: try the next one
                in_passive[entering] = False
                excluded[entering] = True
                break
            first = False
            feasible = True
            for k in range(count):
                feasible = feasible and solution[k] > 0.0
            if feasible:
                for k in range(count):
                    weights[passive[k]] = solution[k]
                excluded[:] = False
                break
            step, blocking = 1.0, -1
            for k in range(count):
                if solution[k] <= 0.0:
                    current = weights[passive[k]]
                    ratio = current / (current - solution[k])
                    if ratio < step or blocking < 0:
                        step, blocking = ratio, k
            kept = 0
            for k in range(count):
                j = passive[k]
                weights[j] += step * (solution[k] - weights[j])
                if k == blocking or weights[j] <= 0.0:
                    weights[j] = 0.0
                    in_passive[j] = False
                else:
                    passive[kept] = j
                    kept += 1
            count = kept
    return _gap(matrix, weights, target, gap)


def nnls_rows(
    points: NDArray[np.float64],
    com: NDArray[np.float64],
    usable: NDArray[np.bool_],
    targets: NDArray[np.float64],
    weights: NDArray[np.float64],
    residuals: NDArray[np.float64],
) -> None:
    """Fill ``weights`` ``(r, n)`` and ``residuals`` ``(r,)`` with each row's NNLS of its usable generators.

    Row i solves min ||sum_j w_j g_ij - targets[i]|| over w >= 0 on the j with ``usable[i, j]``, the generators
    g_ij = com[i] - points[i, j] (``points`` ``(r, n, 3)``, ``com`` and ``targets`` ``(r, 3)``); the other
    weights are left as they are (zero).
    """
    rows, n = usable.shape
    columns = np.zeros(n, dtype=np.int64)
    matrix = np.zeros((3, n))
    solution = np.zeros(n)
    flags, passive, floats = scratch(n)
    for i in range(rows):
        m = 0
        for j in range(n):
            if usable[i, j]:
                columns[m] = j
                matrix[0, m] = com[i, 0] - points[i, j, 0]
                matrix[1, m] = com[i, 1] - points[i, j, 1]
                matrix[2, m] = com[i, 2] - points[i, j, 2]
                m += 1
        solution[:m] = 0.0
        residuals[i] = nnls_columns(matrix[:, :m], targets[i], solution[:m], flags, passive, floats)
        for k in range(m):
            weights[i, columns[k]] = solution[k]


def shared_rows(
    points: NDArray[np.float64],
    normals: NDArray[np.float64],
    limits: NDArray[np.float64],
    unbounded: NDArray[np.bool_],
    com: NDArray[np.float64],
    targets: NDArray[np.float64],
    weights: NDArray[np.float64],
    residuals: NDArray[np.float64],
    usable: NDArray[np.bool_],
) -> None:
    """:func:`nnls_rows` of rows that share their points: row i's generators are ``com[i] - points`` and its
    usable points those with ``com[i]`` inside their friction cone, the test of
    :func:`~baloco.balance.criterion.inside_cones` done here in the same arithmetic (``limits`` the finite
    friction coefficients, 0 where ``unbounded``). Fills ``weights`` ``(r, n)``, ``residuals`` ``(r,)`` and
    ``usable`` ``(r, n)``."""
    rows, n = usable.shape
    columns = np.zeros(n, dtype=np.int64)
    matrix = np.zeros((3, n))
    solution = np.zeros(n)
    flags, passive, floats = scratch(n)
    for i in range(rows):
        m = 0
        for j in range(n):
            o0, o1, o2 = com[i, 0] - points[j, 0], com[i, 1] - points[j, 1], com[i, 2] - points[j, 2]
            n0, n1, n2 = normals[j, 0], normals[j, 1], normals[j, 2]
            normal_part = o0 * n0 + o1 * n1 + o2 * n2
            t0, t1, t2 = o0 - normal_part * n0, o1 - normal_part * n1, o2 - normal_part * n2
            tangential = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
            usable[i, j] = normal_part > 0 and (tangential <= limits[j] * normal_part or unbounded[j])
            if usable[i, j]:  # the usable generators, in order, as nnls_rows gathers them
                columns[m] = j
                matrix[0, m], matrix[1, m], matrix[2, m] = o0, o1, o2
                m += 1
        solution[:m] = 0.0
        residuals[i] = nnls_columns(matrix[:, :m], targets[i], solution[:m], flags, passive, floats)
        for k in range(m):
            weights[i, columns[k]] = solution[k]


def stop_errors(
    t: NDArray[np.float64], x: NDArray[np.float64], v: NDArray[np.float64], a: NDArray[np.float64]
) -> tuple[bool, float, float, float]:
    """Whether the times ``t`` ``(n,)`` increase, and, when they do, the largest departure of the positions ``x``
    from the trapezoidal rule on the velocities ``v`` [m] and of each velocity change from dt times an
    acceleration between its two samples' (``a``, all ``(n, 3)``) [m/s]; and the largest |a| component
    (:func:`~baloco.balance.verdict.check_stop`'s consistency tests, in numpy's arithmetic; compiled)."""
    n = len(t)
    peak = 0.0
    for i in range(n):
        for d in range(3):
            peak = max(peak, abs(a[i, d]))
    for i in range(n - 1):
        if not t[i + 1] - t[i] > 0:
            return False, 0.0, 0.0, peak
    position = velocity = 0.0
    for i in range(n - 1):
        step = t[i + 1] - t[i]
        m0 = x[i + 1, 0] - (x[i, 0] + (v[i, 0] + v[i + 1, 0]) * step / 2)
        m1 = x[i + 1, 1] - (x[i, 1] + (v[i, 1] + v[i + 1, 1]) * step / 2)
        m2 = x[i + 1, 2] - (x[i, 2] + (v[i, 2] + v[i + 1, 2]) * step / 2)
        position = max(position, math.sqrt(m0 * m0 + m1 * m1 + m2 * m2))
        r0, r1, r2 = (v[i + 1, 0] - v[i, 0]) / step, (v[i + 1, 1] - v[i, 1]) / step, (v[i + 1, 2] - v[i, 2]) / step
        s0, s1, s2 = a[i + 1, 0] - a[i, 0], a[i + 1, 1] - a[i, 1], a[i + 1, 2] - a[i, 2]
        length = s0 * s0 + s1 * s1 + s2 * s2
        along = (r0 - a[i, 0]) * s0 + (r1 - a[i, 1]) * s1 + (r2 - a[i, 2]) * s2
        w = min(max(along / length, 0.0), 1.0) if length > 0 else 0.0
        g0, g1, g2 = r0 - (a[i, 0] + w * s0), r1 - (a[i, 1] + w * s1), r2 - (a[i, 2] + w * s2)
        velocity = max(velocity, math.sqrt(g0 * g0 + g1 * g1 + g2 * g2) * step)
    return True, position, velocity, peak


_compiled: list[Callable[..., Any]] = []


def _compile() -> None:
    """Compile the kernels (or load them from numba's disk cache), once per process."""
    if _compiled:
        return
    import numba

    options: dict[str, Any] = {"cache": True, "nogil": True, "error_model": "numpy"}
    global _passive_solution, _gap, scratch, nnls_columns, nnls_rows
    _passive_solution = numba.njit(**options, inline="always")(_passive_solution)
    scratch = numba.njit(**options)(scratch)
    _gap = numba.njit(**options, inline="always")(_gap)
    nnls_columns = numba.njit(**options)(nnls_columns)
    nnls_rows = numba.njit(**options)(nnls_rows)
    _compiled.extend([nnls_rows, numba.njit(**options)(shared_rows), numba.njit(**options)(stop_errors)])


def load_kernels() -> None:
    """Compile the check's kernels and the integrator's, which every jerk plan's rows come from (or load them
    from numba's disk cache) now, by one call of each on a row."""
    from ..trajectory.integrator import load_kernels as load_integrator
    from .certified import load_kernels as load_certify

    load_certify()
    load_integrator()
    solve_rows(np.zeros((1, 1, 3)), np.ones((1, 3)), np.ones((1, 1), dtype=np.bool_), np.ones((1, 3)))
    solve_shared_rows(np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]]), np.ones(1), np.ones((1, 3)), np.ones((1, 3)))
    consistency(np.arange(2.0), np.zeros((2, 3)), np.zeros((2, 3)), np.zeros((2, 3)))


def consistency(
    t: NDArray[np.float64], x: NDArray[np.float64], v: NDArray[np.float64], a: NDArray[np.float64]
) -> tuple[bool, float, float, float]:
    """:func:`stop_errors` by its compiled form."""
    _compile()
    increasing, position, velocity, peak = _compiled[2](
        np.ascontiguousarray(t, dtype=float),
        np.ascontiguousarray(x, dtype=float),
        np.ascontiguousarray(v, dtype=float),
        np.ascontiguousarray(a, dtype=float),
    )
    return bool(increasing), float(position), float(velocity), float(peak)


def solve_rows(
    points: NDArray[np.float64], com: NDArray[np.float64], usable: NDArray[np.bool_], targets: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The weights ``(r, n)`` and residual distances ``(r,)`` of :func:`nnls_rows`, by its compiled form."""
    _compile()
    weights = np.zeros(usable.shape)
    residuals = np.zeros(len(usable))
    _compiled[0](
        np.ascontiguousarray(points, dtype=float),
        np.ascontiguousarray(com, dtype=float),
        np.ascontiguousarray(usable, dtype=np.bool_),
        np.ascontiguousarray(targets, dtype=float),
        weights,
        residuals,
    )
    return weights, residuals


def solve_shared_rows(
    points: NDArray[np.float64],
    normals: NDArray[np.float64],
    friction: NDArray[np.float64],
    com: NDArray[np.float64],
    targets: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """The weights ``(r, n)``, residual distances ``(r,)`` and usable masks ``(r, n)`` of :func:`shared_rows`
    (``points``, ``normals`` ``(n, 3)``, ``friction`` ``(n,)``, infinite for no limit; ``com``, ``targets``
    ``(r, 3)``), by its compiled form."""
    _compile()
    bounded = np.isfinite(friction)
    weights = np.zeros((len(com), len(points)))
    residuals = np.zeros(len(com))
    usable = np.zeros(weights.shape, dtype=np.bool_)
    _compiled[1](
        np.ascontiguousarray(points, dtype=float),
        np.ascontiguousarray(normals, dtype=float),
        np.where(bounded, friction, 0.0),
        ~bounded,
        np.ascontiguousarray(com, dtype=float),
        np.ascontiguousarray(targets, dtype=float),
        weights,
        residuals,
        usable,
    )
    return weights, residuals, usable
