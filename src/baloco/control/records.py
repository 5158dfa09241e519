"""Reading what a closed-loop or FPP-SCA run adds to a trajectory file: pushes, the fall, the reference.

The one place where figures and viewers look into ``Trajectory.extra``
(``closed_loop`` block of :meth:`baloco.control.mpc.ClosedLoop.block`, the
``reference`` rows of FPP-SCA), so that a change of how those are stored is
made here only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..trajectory import Trajectory


@dataclass(frozen=True)
class PushMark:
    """A push a closed-loop run received.

    Attributes:
        time: When it acted [s].
        impulse: Impulse [N s], world frame.
    """

    time: float
    impulse: NDArray[np.float64]


@dataclass(frozen=True)
class FallMark:
    """When and why a closed-loop run fell.

    Attributes:
        time: When the fall criterion was met [s].
        reason: Which condition.
    """

    time: float
    reason: str


def closed_loop_block(trajectory: Trajectory) -> dict[str, Any] | None:
    """The ``closed_loop`` block of a closed-loop trajectory, ``None`` for a plan."""
    block = trajectory.extra.get("closed_loop")
    return block if isinstance(block, dict) else None


def pushes(trajectory: Trajectory) -> list[PushMark]:
    """The pushes of a closed-loop run, in time order (none for a plan)."""
    block = closed_loop_block(trajectory)
    if block is None:
        return []
    marks = [PushMark(float(p["time"]), np.asarray(p["impulse"], dtype=float).reshape(3)) for p in block["pushes"]]
    return sorted(marks, key=lambda mark: mark.time)


def fall(trajectory: Trajectory) -> FallMark | None:
    """The fall of a closed-loop run, ``None`` when it did not fall (or is a plan)."""
    block = closed_loop_block(trajectory)
    if block is None or not block.get("fell") or block.get("fall_time") is None:
        return None
    return FallMark(float(block["fall_time"]), str(block.get("fall_reason", "")))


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
    ref = trajectory.extra.get("reference")
    return None if ref is None else np.asarray(ref, dtype=float).reshape(-1, 3)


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
    return trajectory.with_(
        t=trajectory.t[:samples],
        com=trajectory.com[:samples],
        com_velocity=trajectory.com_velocity[:samples],
        com_acceleration=trajectory.com_acceleration[:rows],
        contact_points=trajectory.contact_points[:rows],
        contact_names=trajectory.contact_names[:rows],
        alpha=trajectory.alpha[:rows],
        unbalanced_times=[t for t in trajectory.unbalanced_times if t <= last + 1e-9],
        residuals=None if trajectory.residuals is None else trajectory.residuals[:samples],
    )
