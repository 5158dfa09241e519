"""MPC with a push: receding-horizon control of a robot that is pushed, heavier than modelled and measured
with noise.

``walk-hand`` is pushed 15 N s towards the wall at t = 2.25 s, in single support with the hand on the wall; the
simulated robot is 5 % heavier than the controller's model and its CoM is measured with 1 mm of noise. Every
0.1 s the controller replans 1.6 s ahead from the estimated state and applies the first control. The closed loop
is written as a trajectory file (``baloco plot`` and ``baloco view`` read it).
Run: python examples/mpc_push.py [OUT_DIR]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import baloco
from baloco.control import mpc
from baloco.control.plant import Disturbances, Push


def main(out: Path) -> int:
    out.mkdir(parents=True, exist_ok=True)
    scenario = baloco.load_scenario("walk-hand")
    disturbances = Disturbances(pushes=(Push(2.25, np.array([0.0, -15.0, 0.0])),), mass_error=0.05, noise=0.001)
    options = mpc.MpcOptions(method="aqp", horizon=1.6).for_sensor(disturbances.noise)
    closed = mpc.run(scenario, options, disturbances)
    closed.trajectory().save(out / "walk-hand-mpc.json")
    print(f"{len(closed.periods)} control periods, median solve {np.median(closed.solve_seconds) * 1e3:.1f} ms")
    print(f"largest sideways CoM excursion |y|: {np.max(np.abs(closed.true_com[:, 1])):.3f} m")
    print("survived: " + (f"no, fell at {closed.fall_time:.2f} s ({closed.fall_reason})" if closed.fell else "yes"))
    return 3 if closed.fell else 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1] if len(sys.argv) > 1 else "example-output")))
