"""Oracles for the robot of ``baloco view --whole-body``: meshes as triangles, posed by forward kinematics."""

from __future__ import annotations

import base64
import json
import math
from pathlib import Path

import numpy as np
import pytest

from baloco.cli import main
from baloco.view.robot import box, cylinder, robot_scene

LINK = 0.3  # [m] distance from the joint to the second box's centre

URDF = f"""<?xml version="1.0"?>
<robot name="two_boxes">
  <link name="base"><visual><geometry><box size="0.2 0.1 0.1"/></geometry></visual></link>
  <link name="arm"><visual><origin xyz="{LINK} 0 0"/><geometry><cylinder radius="0.02" length="0.1"/></geometry>
  </visual></link>
  <joint name="elbow" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
</robot>
"""


def _floats(text: str) -> np.ndarray:
    return np.frombuffer(base64.b64decode(text), dtype="<f4")


def test_box_and_cylinder_triangles_lie_on_their_surfaces() -> None:
    """Box vertices are the 8 corners and it has 12 triangles; cylinder vertices are at the radius or on the axis."""
    corners, tris = box(np.array([0.1, 0.2, 0.3]))
    assert np.allclose(np.abs(corners), [0.1, 0.2, 0.3]) and tris.shape == (12, 3)
    vertices, tris = cylinder(0.05, 0.1)
    radius = np.linalg.norm(vertices[:, :2], axis=1)
    assert np.all(np.isclose(radius, 0.05) | np.isclose(radius, 0.0))
    assert np.allclose(np.abs(vertices[:, 2]), 0.1) and tris.max() < len(vertices)


def test_poses_follow_forward_kinematics(tmp_path: Path) -> None:
    """With the base at (1, 2, 0.5) and the elbow at angle theta, the arm's mesh is at
    (1 + L cos theta, 2 + L sin theta, 0.5), turned by theta about z (hand-computed kinematics)."""
    pytest.importorskip("pinocchio")
    (tmp_path / "two_boxes.urdf").write_text(URDF, encoding="utf-8")
    angles = [0.0, math.pi / 2, 1.0]
    q = [[1.0, 2.0, 0.5, 0.0, 0.0, 0.0, 1.0, a] for a in angles]
    whole_body = {"format": "baloco-whole-body/1", "robot": "two_boxes", "urdf": "two_boxes.urdf", "t": [0, 0.1, 0.2]}
    (tmp_path / "whole_body.json").write_text(json.dumps({**whole_body, "q": q}), encoding="utf-8")
    robot = robot_scene(tmp_path)
    assert len(_floats(robot["meshes"][0]["positions"])) == 8 * 3
    poses = _floats(robot["poses"]).reshape(len(angles), len(robot["meshes"]), 7)
    for i, theta in enumerate(angles):
        np.testing.assert_allclose(poses[i, 0, :3], [1.0, 2.0, 0.5], atol=1e-6)
        np.testing.assert_allclose(
            poses[i, 1, :3], [1 + LINK * math.cos(theta), 2 + LINK * math.sin(theta), 0.5], atol=1e-6
        )
        quaternion = poses[i, 1, 3:]
        np.testing.assert_allclose(
            np.abs(quaternion), [0, 0, abs(math.sin(theta / 2)), abs(math.cos(theta / 2))], atol=1e-6
        )
    out = tmp_path / "view.html"
    assert main(["view", "walk", "--whole-body", str(tmp_path), "--out", str(out)]) == 0


def test_wrong_configuration_size_is_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A q of the wrong length exits 2 naming the file and the key q."""
    pytest.importorskip("pinocchio")
    (tmp_path / "two_boxes.urdf").write_text(URDF, encoding="utf-8")
    data = {"format": "baloco-whole-body/1", "urdf": "two_boxes.urdf", "t": [0.0], "q": [[0.0, 0.0, 0.0]]}
    (tmp_path / "whole_body.json").write_text(json.dumps(data), encoding="utf-8")
    assert main(["view", "walk", "--whole-body", str(tmp_path), "--out", str(tmp_path / "v.html")]) == 2
    assert "whole_body.json: q" in capsys.readouterr().err


def test_robot_scene_carries_the_runs_verdict(tmp_path: Path) -> None:
    """The robot part of the scene holds the whole-body file's own verdict (executable, reasons) for the legend."""
    pytest.importorskip("pinocchio")
    (tmp_path / "two_boxes.urdf").write_text(URDF, encoding="utf-8")
    reasons = ["CoM off the plan at 3 samples (t = 0.10-0.30 s), worst 20.0 mm > 10 mm"]
    data = {"format": "baloco-whole-body/1", "urdf": "two_boxes.urdf", "t": [0.0], "q": [[0, 0, 0, 0, 0, 0, 1, 0]]}
    (tmp_path / "whole_body.json").write_text(json.dumps({**data, "executable": False, "reasons": reasons}))
    robot = robot_scene(tmp_path)
    assert robot["executable"] is False and robot["reasons"] == reasons
