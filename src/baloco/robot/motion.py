"""Where each contact frame goes between its placements: swing paths, hand approach and leave phases."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..model import Contact, Phase, Scenario
from ..model.geometry import rectangle_axes
from .ik import FrameTarget, SampleTargets, rotation_z
from .models import RobotModel


@dataclass(frozen=True)
class MotionOptions:
    """How contacts move while not in contact.

    Attributes:
        clearance: Height of a swing path above the higher of its two placements, along the surface normal [m].
        approach_time: Duration of a hand's approach before a contact and of its leave after it [s].
        approach_distance: Stand-off from the surface the approach passes through, along the normal [m].
    """

    clearance: float = 0.05
    approach_time: float = 0.6
    approach_distance: float = 0.05


def phase_normal(contact: Contact, phase: Phase) -> NDArray[np.float64]:
    """Unit surface normal of a phase (its own, else the contact's)."""
    return contact.normal if phase.normal is None else phase.normal


def phase_rotation(contact: Contact, phase: Phase) -> NDArray[np.float64]:
    """Orientation of a rectangle's frame in a phase: columns u (length axis), v (width axis), n (normal)."""
    normal = phase_normal(contact, phase)
    u, v = rectangle_axes(normal, phase.yaw)
    return np.column_stack([u, v, normal])


def smoothstep(s: float) -> float:
    """0 at s <= 0, 1 at s >= 1, with zero slope at both ends."""
    s = min(max(s, 0.0), 1.0)
    return s * s * (3.0 - 2.0 * s)


def heading(scenario: Scenario, t: float) -> float:
    """Yaw [rad] the trunk faces at ``t``: the circular mean of the yaws of the floor rectangles (normal near
    vertical) active at ``t``, else of those nearest in time; 0 without any."""
    yaws: list[float] = []
    best = np.inf
    for contact in scenario.contacts:
        if contact.shape.kind != "rectangle":
            continue
        for phase in contact.phases:
            if phase_normal(contact, phase)[2] < 0.9:
                continue
            gap = 0.0 if phase.is_active(t) else min(abs(t - phase.start), abs(t - (phase.end or np.inf)))
            if gap < best - 1e-9:
                best, yaws = gap, [phase.yaw]
            elif abs(gap - best) <= 1e-9:
                yaws.append(phase.yaw)
    if not yaws:
        return 0.0
    return float(np.arctan2(np.mean(np.sin(yaws)), np.mean(np.cos(yaws))))


def trunk_lean(scenario: Scenario, t: float) -> float:
    """Forward lean [rad] of the trunk at ``t``: the scenario's ``robot.trunk_lean`` waypoints interpolated
    linearly, 0 without any."""
    waypoints = () if scenario.robot is None else scenario.robot.trunk_lean
    if not waypoints:
        return 0.0
    times, angles = zip(*waypoints, strict=True)
    return float(np.interp(t, times, angles))


def _swing(
    contact: Contact,
    before: Phase,
    after: Phase,
    s: float,
    clearance: float,
    rotation_of: Callable[[Contact, Phase], NDArray[np.float64]] = phase_rotation,
) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
    """Point of the swing path from ``before``'s placement to ``after``'s at progress ``s`` in [0, 1] (``rotation_of``
    gives a phase's frame orientation: :func:`phase_rotation`)."""
    lift = phase_normal(contact, before) + phase_normal(contact, after)
    lift = lift / np.linalg.norm(lift)
    p0, p1 = before.position, after.position
    h0, h1 = float(lift @ p0), float(lift @ p1)
    apex = max(h0, h1) + clearance
    height = h0 + (apex - h0) * smoothstep(2 * s) if s < 0.5 else apex + (h1 - apex) * smoothstep(2 * s - 1)
    across = (p0 - h0 * lift) + smoothstep(s) * ((p1 - h1 * lift) - (p0 - h0 * lift))
    position = across + height * lift
    if contact.shape.kind != "rectangle":
        return position, None
    r0, r1 = rotation_of(contact, before), rotation_of(contact, after)
    rotation = r0 @ pin.exp3(smoothstep(s) * pin.log3(r0.T @ r1))
    return position, np.asarray(rotation)


class ContactMotion:
    """The frame targets of every sample of a scenario, for one robot."""

    def __init__(self, scenario: Scenario, robot: RobotModel, options: MotionOptions | None = None) -> None:
        self.scenario = scenario
        self.robot = robot
        self.options = options or MotionOptions()
        data = robot.model.createData()
        com = np.asarray(pin.centerOfMass(robot.model, data, robot.reference), dtype=float)
        pin.updateFramePlacements(robot.model, data)
        self.rest = {name: frame.placement(data)[0] - com for name, frame in robot.contact_frames.items()}
        self.rotations = {
            id(phase): phase_rotation(contact, phase)
            for contact in scenario.contacts
            if contact.shape.kind == "rectangle"
            for phase in contact.phases
        }

    def _rotation(self, contact: Contact, phase: Phase) -> NDArray[np.float64]:
        """:func:`phase_rotation` of one of the scenario's phases (a copy: the targets' arrays are their own)."""
        return self.rotations[id(phase)].copy()

    def _rest(self, name: str, com: NDArray[np.float64], yaw: float) -> NDArray[np.float64]:
        """Where the frame sits in the reference posture, carried along with the CoM and the heading."""
        return np.asarray(com + rotation_z(yaw) @ self.rest[name])

    def _target(
        self, contact: Contact, t: float, com: NDArray[np.float64], yaw: float
    ) -> tuple[NDArray[np.float64], NDArray[np.float64] | None, bool] | None:
        o = self.options
        for phase in contact.phases:
            if phase.is_active(t):
                rotation = self._rotation(contact, phase) if contact.shape.kind == "rectangle" else None
                return phase.position, rotation, True
        before = [p for p in contact.phases if p.end is not None and p.end <= t + 1e-9]
        after = [p for p in contact.phases if p.start > t]
        last = before[-1] if before else None
        following = after[0] if after else None
        if last is not None and following is not None and contact.shape.kind == "rectangle":
            assert last.end is not None
            s = (t - last.end) / (following.start - last.end)
            position, rotation = _swing(contact, last, following, s, o.clearance, self._rotation)
            return position, rotation, False
        rest = self._rest(contact.name, com, yaw)
        if following is not None and t > following.start - o.approach_time:
            return self._approach(contact, following, (following.start - t) / o.approach_time, rest), None, False
        if last is not None and last.end is not None and t < last.end + o.approach_time:
            return self._approach(contact, last, (t - last.end) / o.approach_time, rest), None, False
        if last is not None and contact.shape.kind == "rectangle":
            return self._approach(contact, last, 0.5, rest), self._rotation(contact, last), False
        return None

    def _approach(self, contact: Contact, phase: Phase, away: float, rest: NDArray[np.float64]) -> NDArray[np.float64]:
        """Point of the approach (or leave) path of ``phase`` at ``away`` in [0, 1]: 0 at the contact, 1/2 at the
        stand-off, 1 at the rest position."""
        standoff = phase.position + self.options.approach_distance * phase_normal(contact, phase)
        if away <= 0.5:
            return np.asarray(phase.position + smoothstep(2 * away) * (standoff - phase.position))
        return np.asarray(standoff + smoothstep(2 * away - 1) * (rest - standoff))

    def frame_target(self, name: str, t: float, com: NDArray[np.float64]) -> FrameTarget | None:
        """Where contact ``name``'s frame should be at any time ``t`` [s] with the CoM at ``com`` (``None``: free)."""
        contact = next(c for c in self.scenario.contacts if c.name == name)
        target = self._target(contact, t, com, heading(self.scenario, t))
        return None if target is None else FrameTarget(*target)

    def targets(self, index: int, com: NDArray[np.float64]) -> SampleTargets:
        """Targets of sample ``index`` with the plan's CoM ``com`` there."""
        t = float(self.scenario.times[index])
        yaw = heading(self.scenario, t)
        frames: dict[str, FrameTarget] = {}
        for contact in self.scenario.contacts:
            target = self._target(contact, t, com, yaw)
            if target is not None:
                frames[contact.name] = FrameTarget(*target)
        return SampleTargets(com=com, frames=frames, heading=yaw, lean=trunk_lean(self.scenario, t))
