"""Torque limits of the joints nearest each contact (ankles, wrists), from the URDF, as the planners take them.

A contact's *nearest joints* are the last joints of its limb that share the last one's origin (within
:data:`SAME_ORIGIN`): Romeo's and Talos's ankle pitch and roll for a foot, their three wrist joints for a hand.
Each is read at the robot's reference posture (first order: the axes there, the ankle's roll and pitch angles
nominal), as a point and an axis in the contact's frame, with the URDF's effort limit. Per sample, the rows of
the active contacts are placed in the world as the scenario places the contact: a rectangle by its phase's
frame (u, v, n), which the whole-body motion gives the foot's frame; a point contact by the trunk heading, its
hand in its reference orientation (the motion leaves a hand's orientation free, so this is the nominal one).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..model import Scenario, TorqueConstraint, TorqueLimits
from ..model.torque_limits import NO_TORQUES
from .ik import rotation_z
from .models import RobotModel
from .motion import heading, phase_rotation

SAME_ORIGIN = 0.01  # [m] joints whose origins are this close to the last joint's are one ankle (or wrist)


@dataclass(frozen=True)
class JointAxis:
    """One joint nearest a contact, in the contact's frame at the reference posture.

    Attributes:
        joint: The URDF joint's name.
        point: Its origin relative to the contact centre [m], ``(3,)``.
        axis: Its unit axis ``(3,)``.
        limit: Its effort limit [N m].
    """

    joint: str
    point: NDArray[np.float64]
    axis: NDArray[np.float64]
    limit: float


def nearest_joints(robot: RobotModel, contact: str, surface: bool) -> tuple[JointAxis, ...]:
    """The joints nearest ``contact`` with an effort limit, in its frame (``surface``: the URDF frame's axes,
    for rectangles; else the world axes of the reference posture, for point contacts)."""
    model = robot.model
    data = model.createData()
    q = robot.reference
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    frame = robot.frame(contact)
    centre, rotation = frame.placement(data)
    to_contact = rotation.T if surface else np.eye(3)
    joint = model.frames[frame.frame_id].parentJoint
    chain = [j for j in model.supports[joint] if j > 1]
    last = np.asarray(data.oMi[chain[-1]].translation) if chain else np.zeros(3)
    out: list[JointAxis] = []
    for j in reversed(chain):
        origin = np.asarray(data.oMi[j].translation)
        if np.linalg.norm(origin - last) > SAME_ORIGIN:
            break
        index = model.joints[j].idx_v
        limit = float(model.effortLimit[index])
        if model.joints[j].nv != 1 or not 0 < limit < np.inf:
            continue
        jacobian = pin.getJointJacobian(model, data, j, pin.ReferenceFrame.WORLD)
        axis = np.asarray(jacobian[3:, index], dtype=float)
        axis = axis / np.linalg.norm(axis)
        out.append(JointAxis(model.names[j], to_contact @ (origin - centre), to_contact @ axis, limit))
    return tuple(reversed(out))


def torque_limits(scenario: Scenario, robot: RobotModel) -> TorqueLimits:
    """The torque limits of ``robot``'s joints nearest each contact on every sample of ``scenario`` (world
    frame, each row anchored to its contact phase)."""
    joints = {c.name: nearest_joints(robot, c.name, c.shape.kind == "rectangle") for c in scenario.contacts}
    out: list[TorqueConstraint] = []
    for t in scenario.times:
        names: list[str] = []
        labels: list[str] = []
        points: list[NDArray[np.float64]] = []
        axes: list[NDArray[np.float64]] = []
        limits: list[float] = []
        anchors: list[tuple[str, int]] = []
        for contact in scenario.contacts:
            for k, phase in enumerate(contact.phases):
                if not phase.is_active(float(t)):
                    continue
                if contact.shape.kind == "rectangle":
                    rotation = phase_rotation(contact, phase)
                else:
                    rotation = rotation_z(heading(scenario, float(t)))
                for axis in joints[contact.name]:
                    names.append(contact.name)
                    labels.append(axis.joint)
                    points.append(phase.position + rotation @ axis.point)
                    axes.append(rotation @ axis.axis)
                    limits.append(axis.limit)
                    anchors.append((contact.name, contact.listed[k]))
        if not limits:
            out.append(NO_TORQUES)
            continue
        out.append(
            TorqueConstraint(
                tuple(names), tuple(labels), np.array(points), np.array(axes), np.array(limits), tuple(anchors)
            )
        )
    return TorqueLimits.of(out, robot.name)
