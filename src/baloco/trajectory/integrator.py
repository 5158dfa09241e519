"""Exact triple integrator of the CoM: piecewise-constant jerk, state (x, v, a).

Section 4.1 of the paper writes the CoM state s_i = (x_i, v_i, a_i) of one axis
as s_{i+1} = A s_i + B j_i, with j_i the jerk held on [t_i, t_{i+1}]. The same
A, B act on each of the three axes.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray


def transition(dt: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Discrete A ``(3, 3)`` and B ``(3,)`` of one axis over a step of ``dt`` [s]."""
    a = np.array([[1.0, dt, dt * dt / 2.0], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    b = np.array([dt**3 / 6.0, dt * dt / 2.0, dt])
    return a, b


def steps(
    initial: NDArray[np.float64],
    jerk: NDArray[np.float64],
    dt: float,
    cube: float,
    com: NDArray[np.float64],
    vel: NDArray[np.float64],
    acc: NDArray[np.float64],
) -> None:
    """Fill ``com``, ``vel``, ``acc`` ``(K+1, 3)`` from ``initial`` ``(3, 3)`` and ``jerk`` ``(K, 3)``
    (``cube``: dt**3 / 6): each quantity its initial value plus the running sum of its steps, a first, then v
    (which needs a_i), then x, in the arithmetic of numpy's sums of the steps (``cumsum``; compiled)."""
    half = dt * dt / 2.0
    for d in range(3):
        da = dv = dx = 0.0  # the running sums of the steps, the first step zero
        acc[0, d], vel[0, d], com[0, d] = initial[2, d] + da, initial[1, d] + dv, initial[0, d] + dx
        for i in range(1, len(acc)):
            j = jerk[i - 1, d]
            da += dt * j
            dv += dt * acc[i - 1, d] + half * j
            dx += dt * vel[i - 1, d] + half * acc[i - 1, d] + cube * j
            acc[i, d], vel[i, d], com[i, d] = initial[2, d] + da, initial[1, d] + dv, initial[0, d] + dx


_compiled: list[Callable[..., Any]] = []


def load_kernels() -> None:
    """Compile :func:`steps` (or load it from numba's disk cache) now, by one call, so that no plan loads it."""
    integrate(np.zeros((3, 3)), np.zeros((1, 3)), 1.0)


def integrate(
    initial: NDArray[np.float64], jerk: NDArray[np.float64], dt: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Positions, velocities, accelerations ``(K+1, 3)`` of the steps s_{i+1} = A s_i + B j_i (:func:`steps`,
    compiled: numba is imported on the first call).

    Args:
        initial: Rows x0, v0, a0, ``(3, 3)``.
        jerk: Jerk of each step, ``(K, 3)`` [m/s^3].
        dt: Sampling period [s].
    """
    if not _compiled:
        import numba

        _compiled.append(numba.njit(cache=True, nogil=True, error_model="numpy")(steps))
    start = np.ascontiguousarray(initial, dtype=float).reshape(3, 3)
    jerk = np.ascontiguousarray(jerk, dtype=float).reshape(-1, 3)
    com, vel, acc = np.empty((len(jerk) + 1, 3)), np.empty((len(jerk) + 1, 3)), np.empty((len(jerk) + 1, 3))
    _compiled[0](start, jerk, float(dt), dt**3 / 6.0, com, vel, acc)
    return com, vel, acc
