"""A grasp: a hand that grips a rail may pull, which a hand that only presses cannot.

The robot stands leaning 20 cm to the left, past the edge of its left foot, its right hand on a rail 0.45 m to
the right. Pressing on the rail (friction 0.8) could only push the CoM further left: no sample is balanced.
Gripping it (``grasp=True``, which needs ``max_force``), the hand pulls and holds the lean: balanced, and done.
Run: python examples/grasp.py
"""

from __future__ import annotations

import sys

import numpy as np

import baloco

LEAN = [0.0, 0.2, 0.6]  # [m] the CoM, held still


def lean(grasp: bool) -> baloco.Scenario:
    """Standing still, leaning to the left, the right hand on a rail (normal +y) 0.45 m to the right."""
    rail = baloco.hand("right_hand", normal=[0, 1, 0], friction=None if grasp else 0.8, grasp=grasp, max_force=150.0)
    return baloco.Scenario.build(
        mass=36.66,
        dt=0.1,
        duration=1.0,
        com=LEAN,
        final_com=LEAN,
        contacts=[
            baloco.foot("left_foot").phase(0.0, position=[0.0, 0.1, 0.0]),
            baloco.foot("right_foot").phase(0.0, position=[0.0, -0.1, 0.0]),
            rail.phase(0.0, position=[0.0, -0.45, 0.8]),
        ],
    )


def main() -> int:
    # pressing: not balanced at any sample, so no capturability proof is searched for (terminal=False)
    pressing = baloco.solve(lean(grasp=False), terminal=False)
    print(f"hand presses: {pressing.status.value}, largest residual {pressing.max_residual:.1f} N")
    gripping = baloco.solve(lean(grasp=True))
    assert gripping.task is not None
    pull = -float(np.min(gripping.forces("right_hand") @ np.array([0.0, 1.0, 0.0])))  # against the rail's normal
    print(f"hand grips: {gripping.status.value}, task done {gripping.task.done}, largest pull {pull:.1f} N")
    held = gripping.task.done and not pressing.is_balanced
    print(f"only the grip holds the lean: {held}")
    return 0 if held else 3


if __name__ == "__main__":
    sys.exit(main())
