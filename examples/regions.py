"""Regions and stepping stones: a phase gives a convex polygon instead of a position, and aqp chooses where.

``stepping-stones`` crosses a gap on three stones; each foot's phases after the first give the stone as a
region. aqp chooses the contact positions jointly with the CoM (``trajectory.contact_positions``), and the check
judges the plan on the positions it chose. Run: python examples/regions.py
"""

from __future__ import annotations

import sys

import baloco


def main() -> int:
    scenario = baloco.load_scenario("stepping-stones")
    trajectory = baloco.solve(scenario, method="aqp")  # fppsca plans fixed contacts only: it refuses regions
    assert trajectory.contact_positions is not None and trajectory.task is not None
    for name, rows in trajectory.contact_positions.table.items():
        chosen = ", ".join(f"({x:.2f}, {y:.2f}, {z:.2f})" for x, y, z in rows)
        print(f"{name:10s} {chosen}")
    report = baloco.check_balance(scenario, trajectory)
    print(f"check on the chosen footholds: balanced {report.balanced}, worst {report.max_residual:.2g} N")
    print(f"task done: {trajectory.task.done}")
    return 0 if trajectory.task.done and report.balanced else 3


if __name__ == "__main__":
    sys.exit(main())
