"""A first plan: load a built-in scenario, plan it with the default method, judge it and save it.

``walk`` is the paper's Fig. 2 walk (two steps on flat ground). The status comes from the independent check,
never from the solver; the task verdict adds the bounds, the boundary conditions and a proof that the final state
can be brought to rest. Run: python examples/first_plan.py [OUT_DIR]
"""

from __future__ import annotations

import sys
from pathlib import Path

import baloco


def main(out: Path) -> int:
    out.mkdir(parents=True, exist_ok=True)
    scenario = baloco.load_scenario("walk")
    trajectory = baloco.solve(scenario)  # aqp, the default method
    report = baloco.check_balance(scenario, trajectory)  # the same check, run again by hand
    assert trajectory.task is not None and trajectory.terminal is not None
    print(
        f"{scenario.name}: {len(scenario.times)} samples over {scenario.duration:g} s, "
        f"{len(scenario.contacts)} contacts"
    )
    print(f"worst sample {report.max_residual:.2g} N (tolerance {report.tolerance:.2g} N)")
    print(
        f"proven capturable: brought to rest in {trajectory.terminal.stop.duration:.2f} s "
        f"over {trajectory.terminal.stop.travel * 1e3:.0f} mm"
    )
    path = out / "walk-aqp.json"
    trajectory.save(path)
    print(f"status {trajectory.status.value}, task done {trajectory.task.done}, written to {path}")
    return 0 if trajectory.task.done else 3


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1] if len(sys.argv) > 1 else "example-output")))
