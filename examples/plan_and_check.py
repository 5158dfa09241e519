"""Plan the paper's walk with both methods, judge each with the independent check, draw them.

Run: python examples/plan_and_check.py [OUT_DIR]
"""

from __future__ import annotations

import sys
from pathlib import Path

import baloco
from baloco.plot.figures import plot_trajectory


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    uneven = Path(__file__).parent / "scenarios" / "uneven-wall.yaml"  # feet at different heights, hand on a wall
    for name, method in (("walk", "aqp"), ("fpp-walk", "fppsca"), (str(uneven), "fppsca")):
        scenario = baloco.load_scenario(name)
        trajectory = baloco.solve(scenario, method=method)
        report = baloco.check_balance(scenario, trajectory)
        print(
            f"{scenario.name:12s} {method:7s} {trajectory.status.value:13s} "
            f"{len(trajectory.solver.iterations)} subproblems, {trajectory.solver.seconds * 1e3:6.1f} ms, "
            f"worst sample {report.max_residual:.2g} N (tolerance {report.tolerance:.2g} N)"
        )
        trajectory.save(out / f"{scenario.name}-{method}.json")
        plot_trajectory(trajectory, scenario, out / f"{scenario.name}-{method}.png")


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "example-output"))
