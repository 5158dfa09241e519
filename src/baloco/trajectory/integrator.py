"""Exact triple integrator of the CoM: piecewise-constant jerk, state (x, v, a).

Section 4.1 of the paper writes the CoM state s_i = (x_i, v_i, a_i) of one axis
as s_{i+1} = A s_i + B j_i, with j_i the jerk held on [t_i, t_{i+1}]. The same
A, B act on each of the three axes.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def transition(dt: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Discrete A ``(3, 3)`` and B ``(3,)`` of one axis over a step of ``dt`` [s]."""
    a = np.array([[1.0, dt, dt * dt / 2.0], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    b = np.array([dt**3 / 6.0, dt * dt / 2.0, dt])
    return a, b


def integrate(
    initial: NDArray[np.float64], jerk: NDArray[np.float64], dt: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Positions, velocities, accelerations ``(K+1, 3)`` of the steps s_{i+1} = A s_i + B j_i.

    Args:
        initial: Rows x0, v0, a0, ``(3, 3)``.
        jerk: Jerk of each step, ``(K, 3)`` [m/s^3].
        dt: Sampling period [s].
    """
    x0, v0, a0 = np.asarray(initial, dtype=float)
    jerk = np.asarray(jerk, dtype=float).reshape(-1, 3)
    steps = np.zeros((len(jerk) + 1, 3))
    # The steps of s_{i+1} = A s_i + B j_i, summed: a first, then v (which needs a_i), then x.
    np.multiply(dt, jerk, out=steps[1:])
    acc = a0 + np.cumsum(steps, axis=0)
    steps[1:] = dt * acc[:-1] + (dt * dt / 2.0) * jerk
    vel = v0 + np.cumsum(steps, axis=0)
    steps[1:] = dt * vel[:-1] + (dt * dt / 2.0) * acc[:-1] + (dt**3 / 6.0) * jerk
    com = x0 + np.cumsum(steps, axis=0)
    return com, vel, acc
