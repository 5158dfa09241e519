"""Reading what a closed-loop or FPP-SCA run adds to a trajectory file: pushes, the fall, the reference.

The one place where figures and viewers read ``Trajectory.details.closed_loop`` and
``Trajectory.details.jerk_plan`` for what they draw.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from ..trajectory import Push, Trajectory


@dataclass(frozen=True)
class FallMark:
    """When and why a closed-loop run fell.

    Attributes:
        time: When the fall criterion was met [s].
        reason: Which condition.
    """

    time: float
    reason: str


def pushes(trajectory: Trajectory) -> list[Push]:
    """The pushes of a closed-loop run, in time order (none for a plan)."""
    block = trajectory.details.closed_loop
    return [] if block is None else sorted(block.pushes, key=lambda push: push.time)


def fall(trajectory: Trajectory) -> FallMark | None:
    """The fall of a closed-loop run, ``None`` when it did not fall (or is a plan)."""
    block = trajectory.details.closed_loop
    if block is None or not block.fell or block.fall_time is None:
        return None
    return FallMark(float(block.fall_time), block.fall_reason)


def push_rows(trajectory: Trajectory) -> NDArray[np.bool_]:
    """Acceleration rows whose period contains a push: their acceleration includes the impulse."""
    rows = np.zeros(len(trajectory.com_acceleration), dtype=bool)
    for mark in pushes(trajectory):
        row = math.floor(mark.time / trajectory.dt + 1e-9)
        if 0 <= row < len(rows):
            rows[row] = True
    return rows


def reference_rows(trajectory: Trajectory) -> NDArray[np.float64] | None:
    """The reference positions [m] the method tracked, one per sample, ``None`` when not stored."""
    return None if trajectory.details.jerk_plan is None else trajectory.details.jerk_plan.reference


def until_fall(trajectory: Trajectory) -> int:
    """Number of samples worth drawing: up to the first sample at or after the fall, all without one
    (after a fall the simulated plant keeps falling, metres below the scene)."""
    fell = fall(trajectory)
    if fell is None:
        return len(trajectory.t)
    return min(len(trajectory.t), math.ceil(fell.time / trajectory.dt - 1e-9) + 1)


def before_fall(trajectory: Trajectory) -> Trajectory:
    """The trajectory cut after :func:`until_fall` samples (itself when it did not fall)."""
    samples = until_fall(trajectory)
    if samples == len(trajectory.t):
        return trajectory
    rows = min(samples, len(trajectory.com_acceleration))
    last = float(trajectory.t[samples - 1])
    verdict = trajectory.verdict
    return trajectory.with_(
        t=trajectory.t[:samples],
        com=trajectory.com[:samples],
        com_velocity=trajectory.com_velocity[:samples],
        com_acceleration=trajectory.com_acceleration[:rows],
        contact_points=trajectory.contact_points[:rows],
        contact_names=trajectory.contact_names[:rows],
        alpha=trajectory.alpha[:rows],
        verdict=replace(
            verdict,
            unbalanced_times=tuple(t for t in verdict.unbalanced_times if t <= last + 1e-9),
            residuals=None if verdict.residuals is None else verdict.residuals[:samples],
        ),
    )
