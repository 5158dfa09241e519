"""Comparing the two methods on one scenario: aqp (alternating QPs, Section 3) and fppsca (FPP-SCA, Section 4).

Both plan the paper's ``walk``; both are judged by the same check. Printed per method: status, subproblems, solve
time, worst residual [N] and the largest CoM acceleration. The first fppsca solve of an install compiles its
numba kernels (about 20 s, then cached). Run: python examples/compare_methods.py
"""

from __future__ import annotations

import sys

import numpy as np

import baloco


def main() -> int:
    scenario = baloco.load_scenario("walk")
    done = []
    for method in ("aqp", "fppsca"):
        trajectory = baloco.solve(scenario, method=method)
        assert trajectory.task is not None
        done.append(trajectory.task.done)
        print(
            f"{method:7s} {trajectory.status.value:9s} {len(trajectory.solver.iterations):3d} subproblems "
            f"{trajectory.solver.seconds * 1e3:8.1f} ms  worst {trajectory.max_residual:.2g} N  "
            f"|a| max {np.max(np.linalg.norm(trajectory.com_acceleration, axis=1)):.2f} m/s^2"
        )
    print(f"both done: {all(done)}")
    return 0 if all(done) else 3


if __name__ == "__main__":
    sys.exit(main())
