"""aqp's per-subproblem arithmetic on rows without force bounds, compiled (numba, through
:func:`baloco.conic.compile_kernels`): the alpha step, the residuals and the usable test of the CoM step.

Each kernel computes what :mod:`.problem` and :mod:`.steps` compute with numpy, with the same operations in the
same order (the accelerations of eqs. 6-7, M (g - a_i), x_i - c_ij, the cone test of
:func:`~baloco.balance.usable_mask`), so that the masks and multipliers are those of the numpy form; a Python
call costs about as much as one numpy operation, where the numpy form takes a dozen per step.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ...conic import kernel
from ..nnls import load_kernels as load_nnls
from ..nnls import nnls_work, solve_row


@kernel
def acceleration(com: NDArray[np.float64], v0: NDArray[np.float64], dt: float, i: int, d: int) -> float:
    """a_i along axis d of CoM positions ``com``, as :meth:`~.problem.AqpProblem.accelerations` (compiled)."""
    after = (com[i + 1, d] - com[i, d]) / dt
    before = v0[d] if i == 0 else (com[i, d] - com[i - 1, d]) / dt
    return float((after - before) / dt)


@kernel
def usable_point(
    points: NDArray[np.float64],
    normals: NDArray[np.float64],
    friction: NDArray[np.float64],
    scale: float,
    com: NDArray[np.float64],
    i: int,
    j: int,
) -> bool:
    """Whether x_i is strictly inside the friction cone of point j of row i, its coefficient times ``scale``
    (1 - the friction margin), as :func:`~baloco.balance.usable_mask` tests it (compiled)."""
    o0, o1, o2 = com[i, 0] - points[i, j, 0], com[i, 1] - points[i, j, 1], com[i, 2] - points[i, j, 2]
    n0, n1, n2 = normals[i, j, 0], normals[i, j, 1], normals[i, j, 2]
    normal = o0 * n0 + o1 * n1 + o2 * n2
    t0, t1, t2 = o0 - normal * n0, o1 - normal * n1, o2 - normal * n2
    tangential = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
    limit = friction[i, j] * scale
    inside = math.isinf(limit) or tangential <= limit * normal
    return normal > 0 and inside


@kernel
def alpha_rows(
    points: NDArray[np.float64],
    normals: NDArray[np.float64],
    friction: NDArray[np.float64],
    valid: NDArray[np.bool_],
    scale: float,
    com: NDArray[np.float64],
    v0: NDArray[np.float64],
    dt: float,
    mass: float,
    gravity: NDArray[np.float64],
    alpha: NDArray[np.float64],
) -> None:
    """Fill ``alpha`` ``(K, n)`` with the alpha step at ``com``: one NNLS per row on its usable points
    (:func:`~.steps.alpha_step` without force bounds; compiled)."""
    rows, n = valid.shape
    work = nnls_work(n)
    generators = np.zeros((n, 3))
    mask = np.zeros(n, dtype=np.bool_)
    for i in range(rows):
        for j in range(n):
            mask[j] = valid[i, j] and usable_point(points, normals, friction, scale, com, i, j)
            for d in range(3):
                generators[j, d] = points[i, j, d] - com[i, d]
        b0 = mass * (gravity[0] - acceleration(com, v0, dt, i, 0))
        b1 = mass * (gravity[1] - acceleration(com, v0, dt, i, 1))
        b2 = mass * (gravity[2] - acceleration(com, v0, dt, i, 2))
        solve_row(generators, b0, b1, b2, mask, alpha[i], *work)


@kernel
def residual_norms(
    points: NDArray[np.float64],
    com: NDArray[np.float64],
    alpha: NDArray[np.float64],
    v0: NDArray[np.float64],
    dt: float,
    mass: float,
    gravity: NDArray[np.float64],
    norms: NDArray[np.float64],
) -> float:
    """Fill ``norms`` ``(K,)`` with ||eps_i|| (:meth:`~.problem.AqpProblem.residuals`) and return the largest
    |a_i| component (compiled)."""
    rows, n = alpha.shape
    peak = 0.0
    for i in range(rows):
        total = 0.0
        for d in range(3):
            a = acceleration(com, v0, dt, i, d)
            peak = max(peak, abs(a))
            force = 0.0
            for j in range(n):
                force += alpha[i, j] * (points[i, j, d] - com[i, d])
            e = mass * (gravity[d] - a) - force
            total += e * e
        norms[i] = math.sqrt(total)
    return peak


@kernel
def used_usable(
    points: NDArray[np.float64],
    normals: NDArray[np.float64],
    friction: NDArray[np.float64],
    scale: float,
    com: NDArray[np.float64],
    used: NDArray[np.bool_],
) -> bool:
    """Whether every ``used`` point ``(K, n)`` is usable at ``com`` (:func:`~.problem.usable`; compiled)."""
    rows, n = used.shape
    for i in range(rows):
        for j in range(n):
            if used[i, j] and not usable_point(points, normals, friction, scale, com, i, j):
                return False
    return True


@kernel
def peak_acceleration(com: NDArray[np.float64], v0: NDArray[np.float64], dt: float) -> float:
    """The largest |a_i| component of CoM positions ``com`` ``(K+1, 3)`` (compiled)."""
    peak = 0.0
    for i in range(len(com) - 1):
        for d in range(3):
            peak = max(peak, abs(acceleration(com, v0, dt, i, d)))
    return peak


def load_kernels() -> None:
    """Compile these kernels and the NNLS's (or load them from numba's disk cache) now, once per process, so
    that a solver can do it before its timed loop: no ``solve_seconds`` includes it."""
    if _loaded:
        return
    load_nnls()
    points, normals, com = np.zeros((1, 1, 3)), np.zeros((1, 1, 3)), np.zeros((2, 3))
    friction, valid, alpha = np.ones((1, 1)), np.ones((1, 1), dtype=np.bool_), np.zeros((1, 1))
    v0 = gravity = np.zeros(3)
    alpha_rows(points, normals, friction, valid, 1.0, com, v0, 1.0, 1.0, gravity, alpha)
    residual_norms(points, com, alpha, v0, 1.0, 1.0, gravity, np.zeros(1))
    used_usable(points, normals, friction, 1.0, com, valid)
    peak_acceleration(com, v0, 1.0)
    _loaded.append(True)


_loaded: list[bool] = []
