"""The motion a whole-body file implies between its samples: finite differences at the samples, a C2 quintic
Hermite spline through them.

At each acceleration row i = 0..K-1 (sample t_i), in the tangent space at ``q[i]``:

- ``v_i^+ = difference(q[i], q[i+1]) / dt`` (the interval after t_i), ``v_i^- = v_{i-1}^+`` (before it; for
  i = 0, the robot's velocity before t_0: the least-norm velocity that gives the CoM the plan's initial velocity
  and keeps the active contacts still, zero for a plan that starts at rest);
- velocity ``(v_i^- + v_i^+) / 2`` and acceleration ``(v_i^+ - v_i^-) / dt``: the contract's default finite
  differences on the configuration manifold.

Between samples the motion is, on each interval and in the tangent space at its first sample, the quintic whose
position, velocity and acceleration at both ends are these (at t_K: the last interval's velocity, zero
acceleration, the motion continuing as it ends). It passes through every ``q[i]``, is C2, and its velocity and
acceleration at the samples are the finite differences the inverse dynamics uses; its joint speeds are checked
on a grid of :data:`GRID` points per interval.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

GRID = 41  # points per interval (ends included) where the spline's joint speeds are checked
NAME = "quintic-hermite-on-finite-differences"
_END_CONDITIONS = np.linalg.inv(np.array([[1.0, 1.0, 1.0], [3.0, 4.0, 5.0], [6.0, 12.0, 20.0]]))


@dataclass(frozen=True)
class Derivatives:
    """Finite-difference velocities and accelerations of a sampled motion.

    Attributes:
        steps: ``difference(q[i], q[i+1])`` per interval, ``(K, nv)``.
        velocity: Velocity at samples t_0..t_K, ``(K+1, nv)`` (at t_K the last interval's).
        acceleration: Acceleration at samples t_0..t_K, ``(K+1, nv)`` (zero at t_K); rows 0..K-1 are the
            acceleration rows.
        dt: Sample period [s].
    """

    steps: NDArray[np.float64]
    velocity: NDArray[np.float64]
    acceleration: NDArray[np.float64]
    dt: float


def derivatives(model: object, q: NDArray[np.float64], dt: float, start: NDArray[np.float64]) -> Derivatives:
    """The finite differences of ``q`` ``(K+1, nq)`` with ``start`` ``(nv,)`` the velocity before t_0."""
    steps = np.array([np.asarray(pin.difference(model, a, b)) for a, b in itertools.pairwise(q)])
    after = steps / dt
    before = np.vstack([start[None, :], after[:-1]])
    velocity = np.vstack([(before + after) / 2.0, after[-1:]])
    acceleration = np.vstack([(after - before) / dt, np.zeros((1, after.shape[1]))])
    return Derivatives(steps, velocity, acceleration, dt)


def spline_speeds(d: Derivatives, columns: slice = slice(6, None)) -> NDArray[np.float64]:
    """|velocity| of the quintic spline on each interval's grid, ``(K, GRID, n)`` for the tangent ``columns``
    (by default the actuated joints)."""
    h = d.dt
    p = d.steps[:, columns]
    v0, v1 = d.velocity[:-1, columns] * h, d.velocity[1:, columns] * h
    a0, a1 = d.acceleration[:-1, columns] * h * h, d.acceleration[1:, columns] * h * h
    c1, c2 = v0, a0 / 2.0
    rest = np.stack([p - c1 - c2, v1 - c1 - 2.0 * c2, a1 - 2.0 * c2], axis=-1)
    c3, c4, c5 = np.moveaxis(rest @ _END_CONDITIONS.T, -1, 0)
    s = np.linspace(0.0, 1.0, GRID)[None, :, None]
    slope = c1[:, None] + 2 * c2[:, None] * s + 3 * c3[:, None] * s**2 + 4 * c4[:, None] * s**3 + 5 * c5[:, None] * s**4
    return np.asarray(np.abs(slope) / h)


def describe(dt: float) -> dict[str, object]:
    """The ``interpolation`` key of the whole-body file."""
    return {
        "kind": NAME,
        "dt": dt,
        "velocity": "row i: (v_i^- + v_i^+) / 2, v_i^+ = difference(q[i], q[i+1]) / dt, v_i^- = v_{i-1}^+ "
        "(v_0^-: least-norm velocity giving the CoM the plan's initial velocity with the contacts still)",
        "acceleration": "row i = 0..K-1: (v_i^+ - v_i^-) / dt, in the tangent space at q[i]",
        "between_samples": "per interval, in the tangent space at its first sample, the quintic with these "
        "velocities and accelerations at both ends (at t_K: the last interval's velocity, zero acceleration)",
        "velocity_grid": GRID,
    }
