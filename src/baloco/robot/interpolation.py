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


def quintic(
    step: NDArray[np.float64],
    v0: NDArray[np.float64],
    v1: NDArray[np.float64],
    a0: NDArray[np.float64],
    a1: NDArray[np.float64],
    h: float,
    s: float | NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Displacement, velocity and acceleration at progress ``s`` in [0, 1] of the quintic over an interval of
    ``h`` [s] with displacement ``step`` and the given end velocities and accelerations (``s`` an array
    broadcasts against them)."""
    c1, c2 = v0 * h, a0 * h * h / 2.0
    rest = np.stack([step - c1 - c2, v1 * h - c1 - 2.0 * c2, a1 * h * h - 2.0 * c2], axis=-1)
    c3, c4, c5 = np.moveaxis(rest @ _END_CONDITIONS.T, -1, 0)
    p = c1 * s + c2 * s**2 + c3 * s**3 + c4 * s**4 + c5 * s**5
    v = c1 + 2 * c2 * s + 3 * c3 * s**2 + 4 * c4 * s**3 + 5 * c5 * s**4
    a = 2 * c2 + 6 * c3 * s + 12 * c4 * s**2 + 20 * c5 * s**3
    return p, v / h, a / (h * h)


def spline_speeds(d: Derivatives, columns: slice = slice(6, None)) -> NDArray[np.float64]:
    """|velocity| of the quintic spline on each interval's grid, ``(K, GRID, n)`` for the tangent ``columns``
    (by default the actuated joints)."""
    velocity, acceleration = d.velocity[:, columns], d.acceleration[:, columns]
    s = np.linspace(0.0, 1.0, GRID)[:, None, None]
    _, speed, _ = quintic(
        d.steps[:, columns], velocity[:-1], velocity[1:], acceleration[:-1], acceleration[1:], d.dt, s
    )
    return np.asarray(np.abs(np.moveaxis(speed, 0, 1)))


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
