"""Your own URDF, end to end, on a robot baloco does not build in: Unitree's Go1 quadruped from example-robot-data.

Shows the four things a new robot needs and what baloco reads from each:

- **frames**: each scenario contact names a URDF frame (``robot.contact_frames``: here the ``*_foot`` links);
- **offsets**: the contact point in that frame (Go1's feet are spheres of radius 2 cm around the frame's origin,
  so the point that touches the floor is 2 cm below it);
- **limits**: the joint limits of the URDF bound the CoM inside the planner (``baloco.solve`` plans within the
  robot's kinematic limits) and the whole-body execution; the reference posture comes from an SRDF's
  ``half_sitting`` state, written here from the standing posture that example-robot-data ships;
- **mass**: left out of the scenario, ``robot.mass`` is the sum of the URDF's link masses, printed beside it.
- **margin**: a scenario that names a robot is planned with a balance margin (docs/formats.md,
  ``balance.margin``); Go1's point feet, 0.23 m across from a CoM 0.245 m high, push 0.75 rad from the
  vertical when it stands still, only 0.04 rad inside their friction cones (mu = 1), so the default 0.05 rad
  leaves no plan and this scenario turns the margin off.

The quadruped shifts its CoM over three feet, lifts its front-left foot, puts it 3 cm further forward and comes
back over all four; the plan is executed with the whole body (``baloco.robot.execute``). Needs the ``robot``
extra. Run: python examples/own_urdf.py [OUT_DIR]
"""

from __future__ import annotations

import sys
from pathlib import Path

import baloco
from baloco.model.robot_spec import example_robot_data_dir, urdf_total_mass

STANDING = {"hip": 0.0, "thigh": 0.8, "calf": -1.853}  # [rad] go1.srdf's "standing" state, every leg
LEGS = {"front_left": "FL", "front_right": "FR", "rear_left": "RL", "rear_right": "RR"}
FEET = {  # [m] the feet of that posture (its forward kinematics: 0.376 m apart along x, 0.2535 m along y)
    "front_left": (0.188, 0.12675),
    "front_right": (0.188, -0.12675),
    "rear_left": (-0.188, 0.12675),
    "rear_right": (-0.188, -0.12675),
}
COM_HEIGHT = 0.245  # [m] the CoM's height in that posture


def srdf_text() -> str:
    """An SRDF whose ``half_sitting`` state is Go1's standing posture: baloco's reference posture."""
    joints = "\n".join(
        f'    <joint name="{leg}_{joint}_joint" value="{value}"/>'
        for leg in LEGS.values()
        for joint, value in STANDING.items()
    )
    state = f'  <group_state name="half_sitting" group="all">\n{joints}\n  </group_state>'
    return f'<?xml version="1.0"?>\n<robot name="go1">\n{state}\n</robot>\n'


def scenario_text(urdf: Path) -> str:
    """The scenario: four point feet, the front-left one stepping 3 cm forward between 1.0 s and 1.4 s."""
    frames = "\n".join(f"    {name}: {{frame: {leg}_foot, offset: [0.0, 0.0, -0.02]}}" for name, leg in LEGS.items())
    contacts = []
    for name, (x, y) in FEET.items():
        phases = f"      - {{start: 0.0, position: [{x}, {y}, 0.0]}}"
        if name == "front_left":
            phases = (
                f"      - {{start: 0.0, end: 1.0, position: [{x}, {y}, 0.0]}}\n"
                f"      - {{start: 1.4, position: [{x + 0.03}, {y}, 0.0]}}"
            )
        contacts.append(f"  - name: {name}\n    shape: {{point: true}}\n    friction: 1.0\n    phases:\n{phases}")
    return (
        f"""name: go1-step
description: Go1 shifts over three feet and steps its front-left foot 3 cm forward.
robot:
  urdf: {urdf}
  srdf: go1_half_sitting.srdf
  contact_frames:
{frames}
timing:
  dt: 0.05
  duration: 2.4
com:
  initial_position: [0.0, 0.0, {COM_HEIGHT}]
  final_position: [0.015, 0.0, {COM_HEIGHT}]
  max_acceleration: 3.0
reference:
  waypoints:
    - {{t: 0.0, position: [0.0, 0.0, {COM_HEIGHT}]}}
    - {{t: 0.9, position: [-0.02, -0.035, {COM_HEIGHT}]}}
    - {{t: 1.5, position: [-0.02, -0.035, {COM_HEIGHT}]}}
    - {{t: 2.4, position: [0.015, 0.0, {COM_HEIGHT}]}}
balance:
  margin: {{cop: 0.0, friction_angle: 0.0}}
contacts:
"""
        + "\n".join(contacts)
        + "\n"
    )


def main(out: Path) -> int:
    try:
        from baloco.robot.execute import execute
        from baloco.robot.models import scenario_robot
    except ImportError as exc:
        print(f"needs the robot extra (pip install 'baloco[robot]'): {exc}")
        return 0
    robots = example_robot_data_dir()
    assert robots is not None
    urdf = robots / "go1_description" / "urdf" / "go1.urdf"
    out.mkdir(parents=True, exist_ok=True)
    (out / "go1_half_sitting.srdf").write_text(srdf_text(), encoding="utf-8")
    path = out / "go1-step.yaml"
    path.write_text(scenario_text(urdf), encoding="utf-8")

    scenario = baloco.load_scenario(path)
    robot = scenario_robot(scenario)
    print(
        f"mass: {scenario.mass:.3f} kg in the scenario, {urdf_total_mass(urdf):.3f} kg in the URDF, "
        f"model {robot.mass:.3f} kg"
    )
    for name, frame in robot.contact_frames.items():
        print(f"  {name}: frame {frame.frame}, offset {frame.offset.tolist()} m")
    limits = baloco.robot_limits(scenario, robot)  # the CoM regions Go1's joint limits allow, from the URDF
    trajectory = baloco.solve(scenario, robot=False, limits=limits)
    trajectory.save(out / "go1-step-aqp.json")
    assert trajectory.task is not None
    print(
        f"plan within the kinematic limits of {robot.name}: {trajectory.status.value}, task done: "
        f"{trajectory.task.done}",
        *trajectory.task.reasons,
        sep="\n  ",
    )
    whole = execute(scenario, trajectory, robot)
    whole.save(out / "whole_body.json")
    _, reasons = whole.failures()
    print(f"whole body: {whole.verdict.value}, max CoM error {max(whole.com_error) * 1e3:.1f} mm", *reasons, sep="\n  ")
    return 0 if trajectory.task.done and whole.verdict.value == "executable" else 3


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1] if len(sys.argv) > 1 else "example-output/own-urdf")))
