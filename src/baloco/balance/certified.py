"""The check's compiled passes over a plan's rows (numba, loaded lazily with the check's other kernels): which
points are usable and whether the file's own multipliers certify each row; the file's rows laid out as the
scenario's; the rows' departure from their discretization; the margins they achieve; the cone test of flat
rows; and which contact phases a plan can use (the contact warnings, :mod:`.usage`).

:func:`certify` is :func:`~baloco.balance.check.check_balance`'s use of the file's multipliers
(:func:`~baloco.balance.criterion.usable_mask`, the multipliers clipped to their bounds and kept on the
usable points of the certified rows, their residual) in one compiled pass over the rows, in numpy's
arithmetic and order of operations: the same masks, multipliers and residuals, bit for bit; :func:`laid_out`,
:func:`discretization_errors`, :func:`margins_of_pairs` (:mod:`.margins`), :func:`cones_of_rows`
(:func:`~baloco.balance.criterion.inside_cones`) and :func:`phases_used` (the contact warnings' cone test of
every (sample, point) pair of a phase) are alike. All are the check's own code, apart from every planner's.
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


def cone_test(
    offsets: NDArray[np.float64],
    normals: NDArray[np.float64],
    limits: NDArray[np.float64],
    unbounded: NDArray[np.bool_],
    inside: NDArray[np.bool_],
) -> None:
    """Fill ``inside`` ``(P,)`` with :func:`~baloco.balance.criterion.inside_cones` of offsets ``(P, 3)`` from
    points of ``normals`` ``(P, 3)``, ``limits`` and ``unbounded`` ``(P,)``, in its arithmetic."""
    for p in range(len(inside)):
        o0, o1, o2 = offsets[p, 0], offsets[p, 1], offsets[p, 2]
        n0, n1, n2 = normals[p, 0], normals[p, 1], normals[p, 2]
        along = o0 * n0 + o1 * n1 + o2 * n2
        t0, t1, t2 = o0 - along * n0, o1 - along * n1, o2 - along * n2
        tangential = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
        inside[p] = along > 0 and (tangential <= limits[p] * along or unbounded[p])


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


def row_errors(
    x: NDArray[np.float64],
    v: NDArray[np.float64],
    a: NDArray[np.float64],
    dt: float,
    powers: NDArray[np.float64],
    jerk: bool,
    errors: NDArray[np.float64],
) -> None:
    """Fill ``errors`` ``(2,)`` with the largest departure of the rows from their discretization: positions [m]
    then velocities [m/s] for ``jerk`` rows (``powers``: dt**2, dt**3), else velocities [m/s] then accelerations
    [m/s^2]; each as numpy's ``np.abs(...).max()`` of :func:`~baloco.balance.check.kinematic_error` computes it
    (its arithmetic, and a NaN kept)."""
    first = second = -math.inf
    for i in range(len(x) - 1):
        for d in range(3):
            if jerk:
                head = a[i, d]
                change = (a[i + 1, d] - head) / dt
                one = abs(x[i, d] + v[i, d] * dt + head * powers[0] / 2 + change * powers[1] / 6 - x[i + 1, d])
                two = abs(v[i, d] + head * dt + change * powers[0] / 2 - v[i + 1, d])
            else:
                one = abs(v[i + 1, d] - (x[i + 1, d] - x[i, d]) / dt)
                two = abs(a[i, d] - (v[i + 1, d] - v[i, d]) / dt)
            if not math.isnan(first) and (one > first or math.isnan(one)):
                first = one
            if not math.isnan(second) and (two > second or math.isnan(two)):
                second = two
    errors[0], errors[1] = first, second


def _dot(a0: float, a1: float, a2: float, b0: float, b1: float, b2: float) -> float:
    """a . b in the order numpy's ``einsum("pd,pd->p")`` sums three terms: (a0 b0 + a2 b2) + a1 b1."""
    return (a0 * b0 + a2 * b2) + a1 * b1


def pair_margins(
    com: NDArray[np.float64],
    alpha: NDArray[np.float64],
    stored: NDArray[np.float64],
    pairs: tuple[NDArray[Any], ...],
    load: float,
    cop: NDArray[np.float64],
    angle: NDArray[np.float64],
) -> None:
    """Lower ``cop`` and ``angle`` ``(rows,)`` (NaN on entry) to each loaded (row, support) pair's margins
    (:func:`~baloco.balance.margins.achieved_margins`, in its numpy arithmetic): its force that of the
    multipliers ``alpha`` ``(rows, n)`` on the support's points, or ``stored`` ``(P, 3)`` when it has pairs' rows.
    ``pairs``: each pair's row, columns ``(P, n)``, padded points ``(P, n, 3)``, normal, position, axes
    ``(P, 3)`` each, half-sizes and cone ``(P,)`` each."""
    row, columns, points, normals, positions, along, across, half_along, half_across, cones = pairs
    width = columns.shape[1]
    for p in range(len(row)):
        i = row[p]
        x0, x1, x2 = com[i, 0], com[i, 1], com[i, 2]
        if len(stored):
            f0, f1, f2 = stored[p, 0], stored[p, 1], stored[p, 2]
        else:
            f0 = f1 = f2 = 0.0
            for j in range(width):
                w = alpha[i, j] * columns[p, j]
                f0 += w * (x0 - points[p, j, 0])
                f1 += w * (x1 - points[p, j, 1])
                f2 += w * (x2 - points[p, j, 2])
        n0, n1, n2 = normals[p, 0], normals[p, 1], normals[p, 2]
        pushing = _dot(f0, f1, f2, n0, n1, n2)
        if not pushing > load:
            continue
        c0, c1, c2 = positions[p, 0], positions[p, 1], positions[p, 2]
        scale = _dot(x0 - c0, x1 - c1, x2 - c2, n0, n1, n2) / pushing
        o0, o1, o2 = x0 - f0 * scale - c0, x1 - f1 * scale - c1, x2 - f2 * scale - c2
        first = abs(_dot(o0, o1, o2, along[p, 0], along[p, 1], along[p, 2])) / half_along[p]
        second = abs(_dot(o0, o1, o2, across[p, 0], across[p, 1], across[p, 2])) / half_across[p]
        centre = 1.0 - (first if math.isnan(first) or first >= second else second)  # numpy's maximum: NaN kept
        t0, t1, t2 = f0 - pushing * n0, f1 - pushing * n1, f2 - pushing * n2
        inside = cones[p] - math.atan2(math.sqrt(t0 * t0 + t1 * t1 + t2 * t2), pushing)
        if not math.isnan(centre) and not cop[i] <= centre:  # numpy's fmin: a NaN left out
            cop[i] = centre
        if not math.isnan(inside) and not angle[i] <= inside:
            angle[i] = inside


def scatter_rows(
    flat_points: NDArray[np.float64],
    flat_alpha: NDArray[np.float64],
    sizes: NDArray[np.int64],
    expected: NDArray[np.float64],
    points: NDArray[np.float64],
    alpha: NDArray[np.float64],
    offset: NDArray[np.float64],
) -> None:
    """Lay the rows' points ``(N, 3)`` and multipliers ``(N,)``, concatenated, out as ``points`` ``(R, n, 3)``
    and ``alpha`` ``(R, n)`` (row i's ``sizes[i]`` first, zero after), and fill ``offset`` ``(R,)`` with each
    row's largest distance of its padded points from ``expected`` ``(R, n, 3)`` (numpy's ``einsum`` then
    ``max`` then ``sqrt`` of :func:`~baloco.balance.keys.filed_rows`, a NaN kept)."""
    rows, width = alpha.shape
    k = 0
    for i in range(rows):
        largest = 0.0
        for j in range(width):
            if j < sizes[i]:
                for d in range(3):
                    points[i, j, d] = flat_points[k, d]
                alpha[i, j] = flat_alpha[k]
                k += 1
            g0 = points[i, j, 0] - expected[i, j, 0]
            g1 = points[i, j, 1] - expected[i, j, 1]
            g2 = points[i, j, 2] - expected[i, j, 2]
            square = _dot(g0, g1, g2, g0, g1, g2)
            if not math.isnan(largest) and (square > largest or math.isnan(square)):
                largest = square
        offset[i] = math.sqrt(largest)


_compiled: list[Callable[..., Any]] = []


def _compile() -> None:
    if _compiled:
        return
    import numba

    options: dict[str, Any] = {"cache": True, "nogil": True, "error_model": "numpy"}
    for name in ("in_cone", "_dot"):  # the kernels below call the compiled forms
        globals()[name] = numba.njit(**options)(globals()[name])
    kernels = (certify_rows, pairs_used, row_errors, pair_margins, scatter_rows, cone_test)
    _compiled.extend(numba.njit(**options)(kernel) for kernel in kernels)


def loaded() -> tuple[int, ...]:
    """How many specializations each kernel has loaded or compiled in this process (none before the first)."""
    return tuple(len(kernel.signatures) for kernel in _compiled)  # type: ignore[attr-defined]


def load_kernels() -> None:
    """Compile :func:`certify_rows` (without and with bounds), :func:`pairs_used`, :func:`row_errors`,
    :func:`pair_margins`, :func:`scatter_rows` and :func:`cone_test` (or load them from numba's disk cache)
    now, by one call of each on a row, so that no later call loads them."""
    row, point = np.zeros((1, 1)), np.zeros((1, 1, 3))
    flags = np.zeros((1, 1), dtype=np.bool_)
    for bounds in (None, (row, row)):
        certify(point, point, row, flags, flags, np.zeros((1, 3)), np.zeros((1, 3)), row, bounds, flags[0], 0.0)
    pair = np.zeros(1, dtype=np.int64)
    phases_used(np.zeros((1, 3)), pair, np.zeros((1, 3)), (np.zeros((1, 3)), np.zeros(1), flags[0]), pair, 1)
    for jerk in (False, True):
        discretization_errors(np.zeros((2, 3)), np.zeros((2, 3)), np.zeros((1 + jerk, 3)), 1.0, jerk)
    laid_out(np.zeros((1, 3)), np.zeros(1), pair + 1, point)
    cones_of_rows(np.zeros((1, 3)), np.zeros((1, 3)), np.zeros(1), flags[0])
    single = (pair.copy(), row, point, *(np.zeros((1, 3)),) * 4, *(np.ones(1),) * 3)
    for stored in (None, np.zeros((1, 3))):
        margins_of_pairs(np.zeros((1, 3)), row, stored, single, 0.0, 1)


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


def discretization_errors(
    x: NDArray[np.float64], v: NDArray[np.float64], a: NDArray[np.float64], dt: float, jerk: bool
) -> tuple[float, float]:
    """The two departures of :func:`row_errors` (``x``, ``v`` ``(K+1, 3)``; ``a`` ``(K+1, 3)`` for ``jerk`` rows,
    else ``(K, 3)``), by its compiled form.

    Raises:
        ValueError: for rows of other shapes (as numpy's broadcasting would).
    """
    if x.shape[1:] != (3,) or v.shape != x.shape or a.shape != (len(x) - (not jerk), 3):
        raise ValueError(f"rows of shapes {x.shape}, {v.shape}, {a.shape} do not form a {'jerk' if jerk else ''} plan")
    _compile()
    errors = np.zeros(2)
    arrays = (np.ascontiguousarray(x, dtype=float), np.ascontiguousarray(v, dtype=float))
    _compiled[2](*arrays, np.ascontiguousarray(a, dtype=float), dt, np.array([dt**2, dt**3]), jerk, errors)
    return float(errors[0]), float(errors[1])


def margins_of_pairs(
    com: NDArray[np.float64],
    alpha: NDArray[np.float64],
    stored: NDArray[np.float64] | None,
    pairs: tuple[NDArray[Any], ...],
    load: float,
    rows: int,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The centre-of-pressure and friction margins ``(rows,)`` of :func:`pair_margins`, by its compiled form."""
    _compile()
    cop, angle = np.full(rows, np.nan), np.full(rows, np.nan)
    forces = np.zeros((0, 3)) if stored is None else np.ascontiguousarray(stored, dtype=float)
    arrays = (np.ascontiguousarray(com, dtype=float), np.ascontiguousarray(alpha, dtype=float))
    _compiled[3](*arrays, forces, pairs, float(load), cop, angle)
    return cop, angle


def laid_out(
    flat_points: NDArray[np.float64], flat_alpha: NDArray[np.float64], sizes: NDArray[np.int64], expected: NDArray[Any]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The padded points, multipliers and offsets of :func:`scatter_rows`, by its compiled form (``sizes``
    summing to the concatenated rows' length).

    Raises:
        ValueError: when the concatenated points are not ``(sum(sizes), 3)``.
    """
    if flat_points.shape != (int(sizes.sum()), 3) or flat_alpha.shape != (len(flat_points),):
        raise ValueError(f"{flat_points.shape} points and {flat_alpha.shape} multipliers for {sizes.sum()} entries")
    _compile()
    points, alpha, offset = np.zeros(expected.shape), np.zeros(expected.shape[:2]), np.zeros(len(expected))
    arrays = (flat_points, flat_alpha, sizes, expected)
    _compiled[4](*(np.ascontiguousarray(a) for a in arrays), points, alpha, offset)
    return points, alpha, offset


def cones_of_rows(
    offsets: NDArray[np.float64], normals: NDArray[np.float64], limits: NDArray[np.float64], unbounded: NDArray[Any]
) -> NDArray[np.bool_]:
    """:func:`cone_test` of ``(P, 3)`` offsets and normals and ``(P,)`` limits and flags, by its compiled form."""
    _compile()
    inside = np.empty(len(offsets), dtype=np.bool_)
    arrays = (np.ascontiguousarray(offsets, dtype=float), np.ascontiguousarray(normals, dtype=float))
    _compiled[5](*arrays, np.ascontiguousarray(limits, dtype=float), np.ascontiguousarray(unbounded, bool), inside)
    return inside
