"""Torque limits from the URDF: the joints nearest each contact, their axes and effort limits."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest

pytest.importorskip("pinocchio")

from baloco import robot_limits
from baloco.robot.models import load_robot
from baloco.robot.torques import nearest_joints
from builders import builtin


def urdf_efforts(path: str) -> dict[str, float]:
    """Each joint's effort limit as the URDF file writes it (read with ElementTree, not Pinocchio)."""
    root = ET.parse(path).getroot()
    return {
        j.get("name", ""): float(limit.get("effort", "nan"))
        for j in root.iter("joint")
        if (limit := j.find("limit")) is not None
    }


@pytest.mark.parametrize(("contact", "side"), [("left_foot", "L"), ("right_foot", "R")])
def test_romeo_feet_have_their_ankle_pitch_and_roll(contact: str, side: str) -> None:
    """A Romeo foot's nearest joints are its ankle pitch (axis y of the sole) and roll (axis x), at one point
    behind the foot's centre and above the sole, with the URDF file's effort limits."""
    robot = load_robot("romeo")
    efforts = urdf_efforts(str(robot.urdf_path))
    joints = nearest_joints(robot, contact, surface=True)
    assert [j.joint for j in joints] == [f"{side}AnklePitch", f"{side}AnkleRoll"]
    np.testing.assert_allclose([j.limit for j in joints], [efforts[j.joint] for j in joints])
    np.testing.assert_allclose(np.abs(joints[0].axis), [0, 1, 0], atol=1e-6)
    np.testing.assert_allclose(np.abs(joints[1].axis), [1, 0, 0], atol=1e-6)
    np.testing.assert_allclose(joints[0].point, joints[1].point)
    assert joints[0].point[0] < -0.03 and 0.05 < joints[0].point[2] < 0.1


def test_romeo_hands_have_their_wrist() -> None:
    """A Romeo hand's nearest joints are its three wrist joints, with the URDF file's effort limits."""
    robot = load_robot("romeo")
    efforts = urdf_efforts(str(robot.urdf_path))
    joints = nearest_joints(robot, "right_hand", surface=False)
    assert sorted(j.joint for j in joints) == ["RWristPitch", "RWristRoll", "RWristYaw"]
    assert all(j.limit == efforts[j.joint] for j in joints)


def test_a_named_robot_brings_torque_limits_unless_turned_off() -> None:
    """walk-romeo's robot limits carry a pitch and a roll row per active foot at every sample (four in double
    support at t = 0), and none with torques=False."""
    scenario = builtin("walk-romeo")
    limits = robot_limits(scenario)
    assert limits is not None and limits.torques is not None
    assert limits.torques.num_samples == scenario.num_intervals + 1
    assert limits.torques.samples[0].num_rows == 4
    off = robot_limits(scenario, torques=False)
    assert off is not None and off.torques is None
