"""The torques a plan's contact forces ask of the joints nearest the contacts, judged against their limits.

The limits are data (:class:`~baloco.model.TorqueLimits`, world-frame joint axes per sample, from a robot's URDF);
the forces are the plan's multipliers as judged (the method's where they certify a row, else the check's), so
each joint's torque is e . sum_k alpha_k (c_k - p) x (x - p), to first order: no mass nor inertia beyond the
joint, the axes at the robot's nominal posture (docs/robot.md, "Torque limits").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..model import Scenario, TorqueLimits
from ..trajectory import Trajectory
from .keys import times_text

TORQUE_TOLERANCE = 1e-6  # relative excess of a torque over its limit still within it


@dataclass(frozen=True)
class TorqueReport:
    """Per acceleration row, the largest |e . tau| / L of the plan's forces, and which joint it is.

    Attributes:
        t: The rows' times [s].
        ratio: The largest ratio of each row (0 without a limited contact).
        contacts: The contact of each row's largest ratio (empty without one).
        joints: Its joint.
        limits: Its limit [N m] (0 without one).
    """

    t: NDArray[np.float64]
    ratio: NDArray[np.float64]
    contacts: tuple[str, ...]
    joints: tuple[str, ...]
    limits: NDArray[np.float64]

    @property
    def violating_times(self) -> list[float]:
        """Times [s] of the rows past a limit."""
        return [float(t) for t in self.t[self.ratio > 1.0 + TORQUE_TOLERANCE]]

    @property
    def worst(self) -> int:
        """The row of the largest ratio."""
        return int(np.argmax(self.ratio)) if len(self.ratio) else 0


def check_torques(scenario: Scenario, trajectory: Trajectory, torques: TorqueLimits) -> TorqueReport:
    """The torques of ``trajectory``'s multipliers against ``torques`` at every acceleration row (``scenario``
    with its contacts where the file placed them, ``torques`` moved with them)."""
    rows = len(trajectory.alpha)
    ratio, limits = np.zeros(rows), np.zeros(rows)
    contacts, joints = [""] * rows, [""] * rows
    sets = scenario.contact_sets
    for i in range(min(rows, torques.num_samples, len(sets))):
        constraint, alpha = torques.samples[i], np.asarray(trajectory.alpha[i], dtype=float)
        if not constraint.num_rows or len(alpha) != sets[i].size:
            continue
        each = np.abs(constraint.torques(sets[i], trajectory.com[i], alpha)) / constraint.limits
        k = int(np.argmax(each))
        ratio[i], limits[i] = float(each[k]), float(constraint.limits[k])
        contacts[i], joints[i] = constraint.contacts[k], constraint.joints[k]
    return TorqueReport(np.asarray(trajectory.t[:rows], dtype=float), ratio, tuple(contacts), tuple(joints), limits)


def torque_reasons(scenario: Scenario, trajectory: Trajectory, torques: TorqueLimits) -> list[str]:
    """The reason of a plan whose forces ask a joint for more than its limit, with the times and the binding
    joint, contact, time and ratio (none when within)."""
    report = check_torques(scenario, trajectory, torques)
    times = report.violating_times
    if not times:
        return []
    k = report.worst
    return [
        f"{_exceeded(torques)}{times_text(times)} (largest {report.joints[k]} of {report.contacts[k]}: "
        f"{report.ratio[k]:.3g} x its {report.limits[k]:.3g} N m at t = {report.t[k]:.3g} s)"
    ]


def _exceeded(torques: TorqueLimits) -> str:
    what = f" of {torques.source}" if torques.source else ""
    return f"the contact forces exceed the torque limits{what} (ankles, wrists) at "


def torque_reasons_of(reasons: tuple[str, ...], torques: TorqueLimits) -> list[str]:
    """The ``reasons`` that :func:`torque_reasons` gave for ``torques``."""
    return [reason for reason in reasons if reason.startswith(_exceeded(torques))]
