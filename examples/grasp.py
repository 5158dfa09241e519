"""A grasp: a hand that grips a rail may pull, which a hand that only presses cannot.

The CoM leans 20 cm to the left, past the edge of the left foot, while the right hand holds a rail 0.45 m to the
right. Pressing on the rail (friction 0.8) can only push the CoM further left: the plan may balance on its way,
but it cannot end where the robot can be brought to rest, so the task is not done. Gripping it (``grasp=True``,
which needs ``max_force``), the hand pulls and holds the lean: done. Run: python examples/grasp.py
"""

from __future__ import annotations

import sys

import numpy as np

import baloco


def lean(grasp: bool) -> baloco.Scenario:
    """Standing still, leaning to the left, the right hand on a rail (normal +y) 0.45 m to the right."""
    rail = baloco.hand("right_hand", normal=[0, 1, 0], friction=None if grasp else 0.8, grasp=grasp, max_force=150.0)
    return baloco.Scenario.build(
        mass=36.66,
        dt=0.1,
        duration=2.0,
        com=[0.0, 0.0, 0.6],
        final_com=[0.0, 0.2, 0.6],
        contacts=[
            baloco.foot("left_foot").phase(0.0, position=[0.0, 0.1, 0.0]),
            baloco.foot("right_foot").phase(0.0, position=[0.0, -0.1, 0.0]),
            rail.phase(0.0, position=[0.0, -0.45, 0.8]),
        ],
    )


def main() -> int:
    verdicts = {}
    for grasp in (False, True):
        scenario = lean(grasp)
        trajectory = baloco.solve(scenario)
        force = trajectory.forces("right_hand")
        pull = -float(np.min(force @ np.array([0.0, 1.0, 0.0])))  # along -normal: away from the rail's surface
        assert trajectory.task is not None
        verdicts[grasp] = trajectory.task.done
        label = "grips  " if grasp else "presses"
        print(f"hand {label}: task done {trajectory.task.done!s:5s} largest pull {max(pull, 0.0):6.1f} N")
        for reason in trajectory.task.reasons:
            print(f"  {reason}")
    print(f"only the grip holds the lean: {verdicts[True] and not verdicts[False]}")
    return 0 if verdicts[True] and not verdicts[False] else 3


if __name__ == "__main__":
    sys.exit(main())
