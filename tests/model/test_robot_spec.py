"""The scenario keys that name a robot (robot.model, robot.urdf, ...), read by the core parser without the extra."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import pytest

from baloco.exceptions import ScenarioError
from baloco.model import load_scenario, parse_scenario


def base(robot: dict[str, Any]) -> dict[str, Any]:
    return {
        "robot": robot,
        "timing": {"dt": 0.1, "duration": 1.0},
        "com": {"initial_position": [0.0, 0.0, 0.6], "max_acceleration": 10.0},
        "contacts": [],
    }


INERTIA = '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>'
TWO_LINKS = f"""<?xml version="1.0"?>
<robot name="two">
  <link name="a"><inertial><mass value="1.5"/>{INERTIA}</inertial></link>
  <link name="b"><inertial><mass value="2.5"/>{INERTIA}</inertial></link>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""


@pytest.mark.slow
def test_fitted_builtins_load_without_pinocchio() -> None:
    """The robot-fitted built-ins name robot.model and load in a process where Pinocchio cannot be imported."""
    code = textwrap.dedent(
        """
        import sys
        sys.modules["pinocchio"] = None
        sys.modules["pink"] = None
        from baloco.model import load_scenario
        for name in ("walk-romeo", "walk-hand-romeo", "stairs-romeo", "jump-romeo"):
            scenario = load_scenario(name)
            assert scenario.robot is not None and scenario.robot.model == "romeo", name
            assert scenario.mass > 40.0, name
        print("ok")
        """
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "ok"


def test_mass_comes_from_the_urdf_links(tmp_path: Path) -> None:
    """Without robot.mass, a scenario naming a URDF gets the sum of its link masses (1.5 + 2.5 kg)."""
    (tmp_path / "two.urdf").write_text(TWO_LINKS, encoding="utf-8")
    scenario = parse_scenario(base({"urdf": "two.urdf"}), base_dir=str(tmp_path))
    assert scenario.mass == pytest.approx(4.0)
    assert scenario.robot is not None and scenario.robot.name == "two"


def test_relative_urdf_is_taken_from_the_scenario_folder(tmp_path: Path) -> None:
    """A relative robot.urdf is looked up beside the scenario file, not in the working directory."""
    (tmp_path / "robots").mkdir()
    (tmp_path / "robots" / "two.urdf").write_text(TWO_LINKS, encoding="utf-8")
    path = tmp_path / "s.yaml"
    path.write_text(
        "robot: {urdf: robots/two.urdf}\ntiming: {dt: 0.1, duration: 1.0}\n"
        "com: {initial_position: [0, 0, 0.6], max_acceleration: 10}\ncontacts: []\n",
        encoding="utf-8",
    )
    assert load_scenario(path).mass == pytest.approx(4.0)


def test_given_mass_wins_over_the_model() -> None:
    """robot.mass, when given, is the scenario's mass even with a robot named."""
    scenario = parse_scenario(base({"model": "romeo", "mass": 12.5}))
    assert scenario.mass == 12.5


@pytest.mark.parametrize(
    ("robot", "key", "phrase"),
    [
        ({"model": "romeo", "urdf": "x.urdf", "mass": 1.0}, "robot.urdf", "not both"),
        ({"model": "asimo", "mass": 1.0}, "robot.model", "built-in robot"),
        ({"mass": 1.0, "srdf": "x.srdf"}, "robot.srdf", "robot.model or robot.urdf"),
        ({"urdf": "missing.urdf"}, "robot.mass", "not found"),
        ({}, "robot.mass", "required key is missing"),
        ({"model": "romeo", "mass": 1.0, "contact_frames": {"left_foot": {"offset": [0, 0, 0]}}}, "robot", "frame"),
        ({"mass": 1.0, "trunk_lean": 0.1}, "robot.trunk_lean", "robot.model or robot.urdf"),
        ({"model": "romeo", "mass": 1.0, "trunk_lean": 0.9}, "robot.trunk_lean", "-0.5"),
        ({"model": "romeo", "mass": 1.0, "trunk_lean": "x"}, "robot.trunk_lean", "{t, angle}"),
        ({"model": "romeo", "mass": 1.0, "trunk_lean": [{"t": 0.0}]}, "robot.trunk_lean[0]", "t and angle"),
        (
            {"model": "romeo", "mass": 1.0, "trunk_lean": [{"t": 1.0, "angle": 0.1}, {"t": 1.0, "angle": 0.2}]},
            "robot.trunk_lean[1].t",
            "after 1",
        ),
    ],
)
def test_bad_robot_keys_are_rejected(robot: dict[str, Any], key: str, phrase: str) -> None:
    """Each malformed robot mapping is a ScenarioError naming the key and what was expected."""
    with pytest.raises(ScenarioError) as info:
        parse_scenario(base(robot), source="bad.yaml")
    assert info.value.key.startswith(key)
    assert phrase in str(info.value)


def test_trunk_lean_reads_an_angle_or_waypoints_and_writes_them_back() -> None:
    """robot.trunk_lean: one angle is held from t = 0, waypoints are kept in order, and the written scenario
    reads back to the same waypoints."""
    from baloco.model.write import scenario_mapping

    held = parse_scenario(base({"model": "romeo", "mass": 40.0, "trunk_lean": 0.15}))
    assert held.robot is not None and held.robot.trunk_lean == ((0.0, 0.15),)
    lean = [{"t": 0.5, "angle": 0.0}, {"t": 1.0, "angle": 0.2}]
    scenario = parse_scenario(base({"model": "romeo", "mass": 40.0, "trunk_lean": lean}))
    assert scenario.robot is not None and scenario.robot.trunk_lean == ((0.5, 0.0), (1.0, 0.2))
    again = parse_scenario(scenario_mapping(scenario))
    assert again.robot is not None and again.robot.trunk_lean == scenario.robot.trunk_lean
