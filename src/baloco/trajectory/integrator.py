"""Exact triple integrator of the CoM: piecewise-constant jerk, state (x, v, a).

Section 4.1 of the paper writes the CoM state s_i = (x_i, v_i, a_i) of one axis
as s_{i+1} = A s_i + B j_i, with j_i the jerk held on [t_i, t_{i+1}]. The same
A, B act on each of the three axes. Stacking the recursion over i = 0..K gives
the prediction matrices of every sample from the initial state and the jerks:

    x = Px s0 + Pu j,   v = Vx s0 + Vu j,   a = Ax s0 + Au j   (one axis).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


def transition(dt: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Discrete A ``(3, 3)`` and B ``(3,)`` of one axis over a step of ``dt`` [s]."""
    a = np.array([[1.0, dt, dt * dt / 2.0], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    b = np.array([dt**3 / 6.0, dt * dt / 2.0, dt])
    return a, b


@dataclass(frozen=True)
class Prediction:
    """Stacked prediction matrices of one axis over K intervals of ``dt``.

    Row i of each matrix gives sample t_i = i dt, i = 0..K. ``state`` matrices
    ``(K+1, 3)`` act on s0 = (x0, v0, a0); ``jerk`` matrices ``(K+1, K)`` on the
    jerks j_0..j_{K-1}. They act on all three axes at once when s0 is ``(3, 3)``
    (rows x0, v0, a0) and the jerks are ``(K, 3)``.

    Attributes:
        dt: Sampling period [s].
        position_state: Px.
        position_jerk: Pu.
        velocity_state: Vx.
        velocity_jerk: Vu.
        acceleration_state: Ax.
        acceleration_jerk: Au.
    """

    dt: float
    position_state: NDArray[np.float64]
    position_jerk: NDArray[np.float64]
    velocity_state: NDArray[np.float64]
    velocity_jerk: NDArray[np.float64]
    acceleration_state: NDArray[np.float64]
    acceleration_jerk: NDArray[np.float64]

    @property
    def num_intervals(self) -> int:
        """Number K of intervals."""
        return int(self.position_jerk.shape[1])

    def states(
        self, initial: NDArray[np.float64], jerk: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Positions, velocities and accelerations ``(K+1, 3)`` from s0 ``(3, 3)`` and jerks ``(K, 3)``."""
        x = self.position_state @ initial + self.position_jerk @ jerk
        v = self.velocity_state @ initial + self.velocity_jerk @ jerk
        a = self.acceleration_state @ initial + self.acceleration_jerk @ jerk
        return x, v, a


def prediction(dt: float, num_intervals: int) -> Prediction:
    """Prediction matrices of the triple integrator over ``num_intervals`` steps of ``dt``.

    Closed form of the recursion: after i steps, the initial state contributes
    (x0 + v0 t + a0 t^2/2, v0 + a0 t, a0) with t = i dt, and the jerk j_k of
    step k < i contributes the exact integral of a unit jerk switched on over
    [t_k, t_{k+1}] and off afterwards.
    """
    k = num_intervals
    t = np.arange(k + 1) * dt
    zero, one = np.zeros(k + 1), np.ones(k + 1)
    position_state = np.stack([one, t, t * t / 2.0], axis=1)
    velocity_state = np.stack([zero, one, t], axis=1)
    acceleration_state = np.stack([zero, zero, one], axis=1)
    # Time from the start and from the end of step k to sample i, clipped at 0 (causality).
    since_start = np.clip(t[:, None] - t[None, :k], 0.0, None)
    since_end = np.clip(t[:, None] - t[None, :k] - dt, 0.0, None)
    position_jerk = (since_start**3 - since_end**3) / 6.0
    velocity_jerk = (since_start**2 - since_end**2) / 2.0
    acceleration_jerk = since_start - since_end
    return Prediction(
        dt, position_state, position_jerk, velocity_state, velocity_jerk, acceleration_state, acceleration_jerk
    )


def integrate(
    initial: NDArray[np.float64], jerk: NDArray[np.float64], dt: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Positions, velocities, accelerations ``(K+1, 3)`` by stepping s_{i+1} = A s_i + B j_i.

    Args:
        initial: Rows x0, v0, a0, ``(3, 3)``.
        jerk: Jerk of each step, ``(K, 3)`` [m/s^3].
        dt: Sampling period [s].
    """
    a_step, b_step = transition(dt)
    k = len(jerk)
    states = np.zeros((k + 1, 3, 3))
    states[0] = initial
    for i in range(k):
        states[i + 1] = a_step @ states[i] + b_step[:, None] * jerk[i][None, :]
    return states[:, 0, :].copy(), states[:, 1, :].copy(), states[:, 2, :].copy()
