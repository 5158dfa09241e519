"""The check's first pass over a plan's rows, compiled (numba, loaded lazily with the check's other kernels):
which points are usable and whether the file's own multipliers certify each row; and which contact phases a
plan can use (the contact warnings, :mod:`.usage`).

:func:`certify` is :func:`~baloco.balance.check.check_balance`'s use of the file's multipliers
(:func:`~baloco.balance.criterion.usable_mask`, the multipliers clipped to their bounds and kept on the
usable points of the certified rows, their residual) in one compiled pass over the rows, in numpy's
arithmetic and order of operations: the same masks, multipliers and residuals, bit for bit; :func:`phases_used`
is the contact warnings' cone test of every (sample, point) pair of a phase alike. Both are the check's own code,
apart from every planner's.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray


def in_cone(com: NDArray[np.float64], point: NDArray[np.float64], normal: NDArray[np.float64], limit: float) -> bool:
    """Whether x - p (``com`` less ``point``, ``(3,)``) lies strictly above the plane of unit ``normal`` and inside
    its friction cone |t| <= mu n (``limit`` mu; not finite: no friction bound), in the arithmetic of
    :func:`~baloco.balance.criterion.inside_cones`: the one cone test of both kernels."""
    o0, o1, o2 = com[0] - point[0], com[1] - point[1], com[2] - point[2]
    along = o0 * normal[0] + o1 * normal[1] + o2 * normal[2]
    t0, t1, t2 = o0 - along * normal[0], o1 - along * normal[1], o2 - along * normal[2]
    return along > 0 and (not math.isfinite(limit) or math.sqrt(t0 * t0 + t1 * t1 + t2 * t2) <= limit * along)


def certify_rows(
    points: NDArray[np.float64],
    normals: NDArray[np.float64],
    friction: NDArray[np.float64],
    grasp: NDArray[np.bool_],
    valid: NDArray[np.bool_],
    com: NDArray[np.float64],
    demand: NDArray[np.float64],
    alpha: NDArray[np.float64],
    bounds: tuple[NDArray[np.float64], NDArray[np.float64]] | None,
    certified: NDArray[np.bool_],
    tolerance: float,
    usable: NDArray[np.bool_],
    kept: NDArray[np.float64],
    residuals: NDArray[np.float64],
) -> None:
    """Fill ``usable`` ``(R, n)`` (x_i inside the point's friction cone, or a grasp; on valid points),
    ``kept`` (the multipliers ``alpha`` clipped to ``bounds`` (low, high; ``None``: 0 and inf) on the usable
    points of the ``certified`` rows, 0 elsewhere) and ``residuals`` ``(R,)`` (|demand - sum_j kept_ij
    (c_ij - x_i)| on the certified rows where it is at most ``tolerance``, inf elsewhere)."""
    rows, width = valid.shape
    for i in range(rows):
        s0 = s1 = s2 = 0.0
        for j in range(width):
            inside = in_cone(com[i], points[i, j], normals[i, j], friction[i, j])
            usable[i, j] = (inside or grasp[i, j]) and valid[i, j]
            value = 0.0
            if usable[i, j] and certified[i]:
                value = alpha[i, j]
                low, high = (0.0, math.inf) if bounds is None else (bounds[0][i, j], bounds[1][i, j])
                if not math.isnan(value):  # numpy's clip: max then min, a NaN kept
                    value = value if value > low else low
                    value = value if value < high else high
            kept[i, j] = value
            s0 += value * (points[i, j, 0] - com[i, 0])
            s1 += value * (points[i, j, 1] - com[i, 1])
            s2 += value * (points[i, j, 2] - com[i, 2])
        g0, g1, g2 = demand[i, 0] - s0, demand[i, 1] - s1, demand[i, 2] - s2
        gap = math.sqrt(g0 * g0 + g1 * g1 + g2 * g2)
        residuals[i] = gap if certified[i] and gap <= tolerance else math.inf


def pairs_used(
    com: NDArray[np.float64],
    sample: NDArray[np.int64],
    points: NDArray[np.float64],
    normals: NDArray[np.float64],
    limits: NDArray[np.float64],
    unbounded: NDArray[np.bool_],
    phase: NDArray[np.int64],
    used: NDArray[np.bool_],
) -> None:
    """Set ``used[phase[p]]`` for every (sample, point) pair p whose point is usable at ``com[sample[p]]``
    (:func:`~baloco.balance.criterion.inside_cones`: friction ``limits``, 0 where ``unbounded``)."""
    for p in range(len(sample)):
        if in_cone(com[sample[p]], points[p], normals[p], math.inf if unbounded[p] else limits[p]):
            used[phase[p]] = True


_compiled: list[Callable[..., Any]] = []


def _compile() -> None:
    if _compiled:
        return
    import numba

    options: dict[str, Any] = {"cache": True, "nogil": True, "error_model": "numpy"}
    globals()["in_cone"] = numba.njit(**options)(in_cone)  # the kernels below call the compiled form
    _compiled.extend([numba.njit(**options)(certify_rows), numba.njit(**options)(pairs_used)])


def loaded() -> tuple[int, ...]:
    """How many specializations each kernel has loaded or compiled in this process (none before the first)."""
    return tuple(len(kernel.signatures) for kernel in _compiled)  # type: ignore[attr-defined]


def load_kernels() -> None:
    """Compile :func:`certify_rows` (without and with bounds) and :func:`pairs_used` (or load them from numba's
    disk cache) now, by one call of each on a row, so that no later call loads them."""
    row, point = np.zeros((1, 1)), np.zeros((1, 1, 3))
    flags = np.zeros((1, 1), dtype=np.bool_)
    for bounds in (None, (row, row)):
        certify(point, point, row, flags, flags, np.zeros((1, 3)), np.zeros((1, 3)), row, bounds, flags[0], 0.0)
    pair = np.zeros(1, dtype=np.int64)
    phases_used(np.zeros((1, 3)), pair, np.zeros((1, 3)), (np.zeros((1, 3)), np.zeros(1), flags[0]), pair, 1)


def certify(
    points: NDArray[np.float64],
    normals: NDArray[np.float64],
    friction: NDArray[np.float64],
    grasp: NDArray[np.bool_],
    valid: NDArray[np.bool_],
    com: NDArray[np.float64],
    demand: NDArray[np.float64],
    alpha: NDArray[np.float64],
    bounds: tuple[NDArray[np.float64], NDArray[np.float64]] | None,
    certified: NDArray[np.bool_],
    tolerance: float,
) -> tuple[NDArray[np.bool_], NDArray[np.float64], NDArray[np.float64]]:
    """The usable mask, kept multipliers and certified residuals of :func:`certify_rows`, by its compiled form
    (shapes: ``points``, ``normals`` ``(R, n, 3)``; ``friction``, ``grasp``, ``valid``, ``alpha`` and the
    bounds ``(R, n)``; ``com``, ``demand`` ``(R, 3)``; ``certified`` ``(R,)``)."""
    _compile()
    usable = np.zeros(valid.shape, dtype=np.bool_)
    kept = np.zeros(valid.shape)
    residuals = np.zeros(len(valid))
    contiguous = [np.ascontiguousarray(a) for a in (points, normals, friction, grasp, valid, com, demand, alpha)]
    pair = None if bounds is None else (np.ascontiguousarray(bounds[0]), np.ascontiguousarray(bounds[1]))
    _compiled[0](*contiguous, pair, np.ascontiguousarray(certified), tolerance, usable, kept, residuals)
    return usable, kept, residuals


def phases_used(
    com: NDArray[np.float64],
    sample: NDArray[np.int64],
    points: NDArray[np.float64],
    cones: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]],
    phase: NDArray[np.int64],
    count: int,
) -> NDArray[np.bool_]:
    """Which of ``count`` phases have a usable point at some sample of ``com`` (:func:`pairs_used`, compiled;
    ``cones``: the pairs' normals, finite friction limits and unbounded flags)."""
    _compile()
    used = np.zeros(count, dtype=np.bool_)
    arrays = (com, sample, points, *cones, phase)
    _compiled[1](*(np.ascontiguousarray(a) for a in arrays), used)
    return used
