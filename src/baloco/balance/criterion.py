"""The dynamic balance criterion of Section 2 and the independent balance check.

A sample with CoM x, CoM acceleration a and active contact points c_j is
dynamically balanced when (paper, eqs. 4-5)

    M (g - a) = sum_j alpha_j (c_j - x),   alpha_j >= 0,

using only the *usable* points, those whose friction cone contains x - c_j.
The residual of a sample is the distance from M (g - a) to that cone, found by
non-negative least squares. :func:`check_balance` judges any trajectory with
this criterion alone (:mod:`baloco.balance.check`): it reads the CoM rows, takes the contact points from the
scenario and knows nothing of the method that produced the rows.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import nnls

from ..model import ContactSet

TOLERANCE_RATIO = 1e-3  # balance tolerance as a fraction of M |g| (trajectory contract)
GROUND_NORMAL_MIN_Z = 0.9  # a support whose normal has at least this z component counts as ground for eq. 10
ZMP_MAX_TILT = math.radians(60.0)  # beyond it the projected ZMP lies over 1.7 CoM heights away: not shown


def usable_mask(
    points: NDArray[np.float64],
    normals: NDArray[np.float64],
    friction: NDArray[np.float64],
    com: NDArray[np.float64],
) -> NDArray[np.bool_]:
    """Which contact points have the CoM inside their friction cone (paper, eq. 4).

    x - c is in the cone of point c when its normal component is positive and
    its tangential part is at most mu times the normal one (any positive
    normal component when mu is infinite). Shapes: ``points`` and ``normals``
    ``(..., n, 3)``, ``friction`` ``(..., n)``, ``com`` ``(..., 3)``.
    """
    d = com[..., None, :] - points
    normal_part = np.sum(d * normals, axis=-1)
    tangential = np.linalg.norm(d - normal_part[..., None] * normals, axis=-1)
    with np.errstate(invalid="ignore"):
        inside = np.where(np.isinf(friction), True, tangential <= friction * normal_part)
    return np.asarray((normal_part > 0) & inside, dtype=bool)


def cone_residual(
    points: NDArray[np.float64],
    normals: NDArray[np.float64],
    friction: NDArray[np.float64],
    com: NDArray[np.float64],
    demand: NDArray[np.float64],
) -> tuple[float, NDArray[np.float64], NDArray[np.bool_]]:
    """Distance from ``demand`` [N] to the cone of the usable points: the one NNLS of baloco.

    Solves min ||demand - sum_j alpha_j (c_j - x)|| over alpha >= 0 on the
    points whose friction cone contains x - c_j (:func:`usable_mask`), in its
    force form: the contact force on the robot, sum_j alpha_j (x - c_j), as
    close as possible to -demand (with demand = M (g - a), the force M (a - g)
    the acceleration needs). The check, the plant and the residual all call it. Shapes:
    ``points``, ``normals`` ``(n, 3)``, ``friction`` ``(n,)``, ``com`` and ``demand`` ``(3,)``.

    Returns:
        The distance [N], the multipliers ``(n,)`` [N/m] (zero on unusable
        points) and the usable mask ``(n,)``.
    """
    usable = usable_mask(points, normals, friction, com)
    alpha = np.zeros(len(points))
    if not usable.any():
        return float(np.linalg.norm(demand)), alpha, usable
    weights, residual = nnls((com[None, :] - points[usable]).T, -demand)
    alpha[usable] = weights
    return float(residual), alpha, usable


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
