"""Execute on Romeo: a CoM plan made within Romeo's kinematic limits, then judged on the whole body.

``walk-romeo`` names its robot, so ``baloco.solve`` plans it within Romeo's kinematic limits (linear CoM regions
from the URDF's joint limits). Meeting those limits is necessary, not sufficient: ``execute`` solves the
whole-body inverse kinematics sample by sample, judges the configurations (CoM within 10 mm of the plan,
contacts within 5 mm and 3 degrees, joint position and velocity limits, trunk within 15 degrees of vertical),
then the dynamics: the joint torques of whole-body inverse dynamics, with the contact wrenches distributed over
the soles, against the URDF's effort limits. walk-romeo is fitted to Romeo's motors (soles under the ankles,
slow steps, straight knees): the example prints its verdict, executable, and the largest torque ratio
(docs/robot.md, "Robot-fitted scenarios").
Needs the ``robot`` extra. Run: python examples/execute_romeo.py [OUT_DIR]
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import baloco


def main(out: Path) -> int:
    try:
        from baloco.robot.execute import execute
        from baloco.robot.models import scenario_robot
    except ImportError as exc:
        print(f"needs the robot extra (pip install 'baloco[robot]'): {exc}")
        return 0
    out.mkdir(parents=True, exist_ok=True)
    scenario = baloco.load_scenario("walk-romeo")
    robot = scenario_robot(scenario)
    trajectory = baloco.solve(scenario)  # within Romeo's kinematic limits: the scenario names romeo
    assert trajectory.task is not None
    print(f"plan: {trajectory.status.value}, task done {trajectory.task.done} ({robot.name}, {robot.mass:.2f} kg)")
    whole = execute(scenario, trajectory, robot)
    whole.save(out / "whole_body.json")
    _, reasons = whole.failures()
    print(
        f"whole body: {whole.verdict.value}, max CoM error {max(whole.com_error) * 1e3:.1f} mm, "
        f"max trunk tilt {math.degrees(max(whole.trunk_tilt)):.1f} deg",
        *reasons,
        sep="\n  ",
    )
    ratio = max(whole.dynamics.torque_ratio) if whole.dynamics is not None else float("nan")
    print(f"largest joint torque: {ratio:.2f} of its limit")
    return 0 if trajectory.task.done and whole.executable else 3


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1] if len(sys.argv) > 1 else "example-output/romeo")))
