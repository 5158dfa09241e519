"""The dynamic balance criterion of Section 2 and the independent balance check.

A sample with CoM x, CoM acceleration a and active contact points c_j is
dynamically balanced when (paper, eqs. 4-5)

    M (g - a) = sum_j alpha_j (c_j - x),   alpha_j >= 0,

using only the *usable* points, those whose friction cone contains x - c_j.
The residual of a sample is the distance from M (g - a) to that cone, found by
non-negative least squares. With force limits (``max_force``) or grasps the
multipliers are boxed, lo_j <= alpha_j <= hi_j (:func:`multiplier_bounds`), and
the residual is a bounded least-squares distance. :func:`check_balance` judges any trajectory with
this criterion alone (:mod:`baloco.balance.check`): it reads the CoM rows, takes the contact points from the
scenario and knows nothing of the method that produced the rows.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..model import ContactSet
from .certified import cones_of_rows
from .lawson import solve_rows, solve_shared_rows

TOLERANCE_RATIO = 1e-3  # balance tolerance as a fraction of M |g| (trajectory contract)
GROUND_NORMAL_MIN_Z = 0.9  # a support whose normal has at least this z component counts as ground for eq. 10
ZMP_MAX_TILT = math.radians(60.0)  # beyond it the projected ZMP lies over 1.7 CoM heights away: not shown


def usable_mask(
    points: NDArray[np.float64],
    normals: NDArray[np.float64],
    friction: NDArray[np.float64],
    com: NDArray[np.float64],
    grasp: NDArray[np.bool_] | None = None,
) -> NDArray[np.bool_]:
    """Which contact points have the CoM inside their friction cone (paper, eq. 4).

    x - c is in the cone of point c when its normal component is positive and
    its tangential part is at most mu times the normal one (any positive
    normal component when mu is infinite). A grasp point (``grasp``) is always
    usable: the hand grips, so no cone applies. Shapes: ``points`` and ``normals``
    ``(..., n, 3)``, ``friction`` and ``grasp`` ``(..., n)``, ``com`` ``(..., 3)``.
    """
    bounded = np.isfinite(friction)
    usable = inside_cones(com[..., None, :] - points, normals, np.where(bounded, friction, 0.0), ~bounded)
    if grasp is not None:
        usable = usable | grasp
    return np.asarray(usable, dtype=bool)


def inside_cones(
    offsets: NDArray[np.float64],
    normals: NDArray[np.float64],
    limits: NDArray[np.float64],
    unbounded: NDArray[np.bool_],
) -> NDArray[np.bool_]:
    """The cone test of :func:`usable_mask` on offsets x - c ``(..., 3)`` from the points of unit ``normals``,
    their friction coefficients as ``limits`` where finite (0 elsewhere) and ``unbounded`` where infinite; for a
    caller that tests the same points at many CoM positions and keeps the last two; rows ``(P, 3)`` and
    ``(P,)`` of each are tested by the compiled form (:func:`~.certified.cone_test`, the same arithmetic)."""
    rows = offsets.shape[:1]
    if offsets.shape == normals.shape == (*rows, 3) and limits.shape == unbounded.shape == rows:
        return cones_of_rows(offsets, normals, limits, unbounded)
    normal_part = _dot(offsets, normals)
    tangent = offsets - normal_part[..., None] * normals
    tangential = np.sqrt(_dot(tangent, tangent))
    inside = (tangential <= limits * normal_part) | unbounded
    return np.asarray((normal_part > 0) & inside, dtype=bool)


def vector_norm(vector: NDArray[np.float64]) -> float:
    """Euclidean norm of one vector, as ``np.linalg.norm`` computes it (the square root of its dot product with
    itself), without its overhead."""
    return math.sqrt(float(vector.dot(vector)))


def _dot(first: NDArray[np.float64], second: NDArray[np.float64]) -> NDArray[np.float64]:
    """Dot products along the last axis (of length 3), summed left to right as ``np.sum`` does, faster."""
    return np.asarray(first[..., 0] * second[..., 0] + first[..., 1] * second[..., 1] + first[..., 2] * second[..., 2])


def multiplier_bounds(
    points: NDArray[np.float64],
    com: NDArray[np.float64],
    force_limits: NDArray[np.float64],
    grasp: NDArray[np.bool_],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Bounds lo <= alpha_j <= hi of the multipliers with the CoM at ``com``.

    A point with force limit F_j [N] has |alpha_j| ||x - c_j|| <= F_j, so
    hi_j = F_j / ||x - c_j|| (``inf`` without a limit); lo_j = -hi_j for a grasp
    point (it may pull), else 0. Shapes: ``points`` ``(..., n, 3)``, ``com``
    ``(..., 3)``, ``force_limits`` and ``grasp`` ``(..., n)``; returns two ``(..., n)`` arrays [N/m].
    """
    distance = np.maximum(np.linalg.norm(com[..., None, :] - points, axis=-1), 1e-12)
    with np.errstate(invalid="ignore"):
        high = np.where(np.isinf(force_limits), np.inf, force_limits / distance)
    low = np.where(grasp, -high, 0.0)
    return np.asarray(low, dtype=float), np.asarray(high, dtype=float)


def cone_residual(
    points: NDArray[np.float64],
    normals: NDArray[np.float64],
    friction: NDArray[np.float64],
    com: NDArray[np.float64],
    demand: NDArray[np.float64],
    force_limits: NDArray[np.float64] | None = None,
    grasp: NDArray[np.bool_] | None = None,
    usable: NDArray[np.bool_] | None = None,
) -> tuple[float, NDArray[np.float64], NDArray[np.bool_]]:
    """Distance from ``demand`` [N] to the forces the usable points can exert: the one NNLS of baloco.

    Solves min ||demand - sum_j alpha_j (c_j - x)|| over alpha >= 0 on the
    points whose friction cone contains x - c_j (:func:`usable_mask`), in its
    force form: the contact force on the robot, sum_j alpha_j (x - c_j), as
    close as possible to -demand (with demand = M (g - a), the force M (a - g)
    the acceleration needs). With ``force_limits`` [N] or ``grasp`` points the
    multipliers are boxed by :func:`multiplier_bounds` and it is a bounded least
    squares (scipy ``lsq_linear``, BVLS); without either, plain NNLS (Lawson-Hanson,
    :mod:`.lawson`). The check, the plant and the residual all call it (the check all its rows at
    once, :func:`cone_residuals`). Shapes: ``points``, ``normals``
    ``(n, 3)``, ``friction``, ``force_limits``, ``grasp`` ``(n,)``, ``com`` and ``demand`` ``(3,)``.
    ``usable``: the points' :func:`usable_mask` when the caller has it.

    Returns:
        The distance [N], the multipliers ``(n,)`` [N/m] (zero on unusable
        points) and the usable mask ``(n,)``.
    """
    residuals, alpha, usable = cone_residuals(
        points[None],
        normals[None],
        friction[None],
        com[None],
        demand[None],
        None if force_limits is None else force_limits[None],
        None if grasp is None else grasp[None],
        None if usable is None else usable[None],
    )
    return float(residuals[0]), alpha[0], usable[0]


def cone_residuals(
    points: NDArray[np.float64],
    normals: NDArray[np.float64],
    friction: NDArray[np.float64],
    com: NDArray[np.float64],
    demand: NDArray[np.float64],
    force_limits: NDArray[np.float64] | None = None,
    grasp: NDArray[np.bool_] | None = None,
    usable: NDArray[np.bool_] | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """:func:`cone_residual` of many samples at once: shapes ``(r, n, 3)``, ``(r, n)`` and ``(r, 3)``.

    The rows without force limits or grasps are solved together by one compiled NNLS
    (:func:`.lawson.solve_rows`), the others one by one by :func:`bounded_least_squares`. Padding
    points (where ``usable`` is False) take no part.

    Returns:
        The distances ``(r,)`` [N], the multipliers ``(r, n)`` [N/m] and the usable masks ``(r, n)``.
    """
    if usable is None:
        usable = usable_mask(points, normals, friction, com, grasp)
    usable = np.asarray(usable, dtype=bool)
    bounded = np.zeros(len(points), dtype=bool)
    if force_limits is not None:
        bounded |= np.isfinite(force_limits).any(axis=1)
    if grasp is not None:
        bounded |= grasp.any(axis=1)
    if not bounded.any():
        alpha, residuals = solve_rows(points, com, usable, -demand)
        return residuals, alpha, usable
    alpha = np.zeros(usable.shape)
    residuals = np.zeros(len(points))
    plain = np.flatnonzero(~bounded)
    if len(plain):
        alpha[plain], residuals[plain] = solve_rows(points[plain], com[plain], usable[plain], -demand[plain])
    limits = np.full(usable.shape, np.inf) if force_limits is None else force_limits
    pulls = np.zeros(usable.shape, dtype=bool) if grasp is None else grasp
    for i in np.flatnonzero(bounded):
        mask = usable[i]
        if not mask.any():
            residuals[i] = float(np.linalg.norm(demand[i]))
            continue
        matrix = (com[i] - points[i, mask]).T
        low, high = multiplier_bounds(points[i, mask], com[i], limits[i, mask], pulls[i, mask])
        weights = bounded_least_squares(matrix, -demand[i], low, high)
        alpha[i, mask] = weights
        residuals[i] = float(np.linalg.norm(matrix @ weights + demand[i]))
    return residuals, alpha, usable


def bounded_least_squares(
    matrix: NDArray[np.float64], target: NDArray[np.float64], low: NDArray[np.float64], high: NDArray[np.float64]
) -> NDArray[np.float64]:
    """argmin ||matrix w - target|| over low <= w <= high (``matrix`` ``(3, m)``): scipy's BVLS solution when
    it is optimal (KKT, :func:`_optimal_in_box`), else the better of it and the trust-region reflective one
    (BVLS can stop short where columns repeat or are collinear).

    A column with no finite bound on either side and low = 0 is the NNLS case;
    an unbounded grasp column (low = -inf) is a free variable.
    """
    from scipy.optimize import lsq_linear  # here: scipy.optimize takes most of a bare import's time

    if not len(low):
        return np.zeros(0)
    best = _in_box(lsq_linear(matrix, target, bounds=(low, high), method="bvls", tol=1e-12).x, low, high)
    if _optimal_in_box(matrix, target, best, low, high):
        return best
    other = _in_box(
        lsq_linear(matrix, target, bounds=(low, high), method="trf", tol=1e-12, lsmr_tol="auto").x, low, high
    )
    return other if np.linalg.norm(matrix @ other - target) < np.linalg.norm(matrix @ best - target) else best


def _in_box(weights: Any, low: NDArray[np.float64], high: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.asarray(np.clip(np.asarray(weights, dtype=float), low, high), dtype=float)


def _optimal_in_box(
    matrix: NDArray[np.float64],
    target: NDArray[np.float64],
    weights: NDArray[np.float64],
    low: NDArray[np.float64],
    high: NDArray[np.float64],
) -> bool:
    """Whether ``weights`` meets the KKT conditions of the box-constrained least squares, to round-off: the
    gradient vanishes on free components and points into the box on active bounds."""
    gradient = matrix.T @ (matrix @ weights - target)
    tolerance = 1e-9 * (1.0 + float(np.linalg.norm(matrix)) * (float(np.linalg.norm(target)) + 1.0))
    span = 1e-12 * (1.0 + np.abs(weights))
    at_low, at_high = weights <= low + span, weights >= high - span
    free = ~at_low & ~at_high
    return bool(
        np.all(np.abs(gradient[free]) <= tolerance)
        and np.all(gradient[at_low & ~at_high] >= -tolerance)
        and np.all(gradient[at_high & ~at_low] <= tolerance)
    )


def contact_set_residual(
    contacts: ContactSet, com: NDArray[np.float64], demand: NDArray[np.float64]
) -> tuple[float, NDArray[np.float64], NDArray[np.bool_]]:
    """:func:`cone_residual` of all the points of ``contacts``, with their force limits and grasps."""
    residuals, alpha, usable = contact_set_residuals(contacts, com[None], demand[None])
    return float(residuals[0]), alpha[0], usable[0]


def contact_set_residuals(
    contacts: ContactSet, com: NDArray[np.float64], demand: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """:func:`cone_residuals` of many rows on the same ``contacts`` (``com``, ``demand`` ``(r, 3)``): without
    force limits or grasps the usable masks and NNLS of all rows in one compiled call
    (:func:`.lawson.solve_shared_rows`, the same arithmetic)."""
    if contacts.has_force_bounds:
        rows = len(com)

        def tiled(values: NDArray[Any]) -> NDArray[Any]:
            return np.broadcast_to(values, (rows, *values.shape))

        return cone_residuals(
            tiled(contacts.points),
            tiled(contacts.normals),
            tiled(contacts.friction),
            com,
            demand,
            tiled(contacts.force_limits),
            tiled(contacts.grasp),
        )
    alpha, residuals, usable = solve_shared_rows(contacts.points, contacts.normals, contacts.friction, com, -demand)
    return residuals, alpha, usable


def balance_residual(
    mass: float,
    gravity: NDArray[np.float64],
    com: NDArray[np.float64],
    acceleration: NDArray[np.float64],
    points: NDArray[np.float64],
    normals: NDArray[np.float64],
    friction: NDArray[np.float64],
) -> tuple[float, NDArray[np.float64], NDArray[np.bool_]]:
    """Residual of eq. 5 at one sample, by non-negative least squares.

    Returns:
        The residual min ||M (g - a) - sum alpha_j (c_j - x)|| [N] over alpha >= 0
        on the usable points, the multipliers (zero on unusable points) and the
        usable mask.
    """
    return cone_residual(points, normals, friction, com, mass * (gravity - acceleration))


def projected_zmp(
    com: NDArray[np.float64],
    acceleration: NDArray[np.float64],
    gravity: NDArray[np.float64],
    height: float = 0.0,
    max_tilt: float | None = None,
) -> NDArray[np.float64]:
    """Projected ZMP of eq. 10: where the line from x along g - a meets z = ``height``.

    Rows of ``com`` and ``acceleration`` (shape ``(n, 3)``) give ``(n, 3)``
    points; NaN where g - a does not point down (no such point, e.g. in flight)
    or, with ``max_tilt`` [rad], where it is tilted more than that from the vertical.
    """
    com = np.atleast_2d(com)
    direction = gravity[None, :] - np.atleast_2d(acceleration)
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = (height - com[:, 2]) / direction[:, 2]
    down = direction[:, 2] < -1e-9
    if max_tilt is not None:
        down &= -direction[:, 2] >= math.cos(max_tilt) * np.linalg.norm(direction, axis=1)
    scale = np.where(down, scale, np.nan)
    return np.asarray(com + scale[:, None] * direction)


def ground_height(contacts: ContactSet) -> float | None:
    """Height [m] of the ground plane of eq. 10 for a contact set: the lowest point of its supports on
    horizontal surfaces (normal within about 25 degrees of z; hands on walls do not count), ``None`` without one."""
    ground = [float(s.points[:, 2].min()) for s in contacts.supports if s.normal[2] >= GROUND_NORMAL_MIN_Z]
    return min(ground) if ground else None
