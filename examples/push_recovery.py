"""Push the robot sideways during single support and compare closed-loop MPC with the open-loop plan.

Run: python examples/push_recovery.py [IMPULSE_NS]
"""

from __future__ import annotations

import sys

import numpy as np

import baloco
from baloco.control import mpc
from baloco.control.plant import Disturbances, Push


def main(impulse: float) -> None:
    scenario = baloco.load_scenario("walk-hand")
    push = Disturbances(pushes=(Push(2.25, np.array([0.0, -impulse, 0.0])),))
    plan = mpc.full_plan(scenario, "aqp")
    closed = mpc.run(scenario, mpc.MpcOptions(method="aqp", horizon=1.6), push)
    replayed = mpc.replay(scenario, plan, push)
    print(f"push of {impulse} N s towards the wall at t = 2.25 s (right foot swinging, hand on the wall)")
    for label, run in (("closed loop", closed), ("open loop  ", replayed)):
        print(f"  {label}: " + (f"fell at {run.fall_time:.2f} s" if run.fell else "recovered"))
    print(f"  solve time per period: median {np.median(closed.solve_seconds) * 1e3:.1f} ms")


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 20.0)
