"""A scenario from the builder: contacts and phases written in code, edited, planned and saved as YAML.

Every builder call validates as the YAML reader does (the same key paths in its errors) and returns a new
scenario; the saved file loads back to an equal scenario. Run: python examples/builder.py [OUT_DIR]
"""

from __future__ import annotations

import sys
from pathlib import Path

import baloco


def main(out: Path) -> int:
    out.mkdir(parents=True, exist_ok=True)
    scenario = baloco.Scenario.build(
        mass=36.66,
        dt=0.1,
        duration=2.0,
        com=[0.0, 0.0, 0.6],
        final_com=[0.3, 0.0, 0.6],
        contacts=[
            baloco.foot("left_foot").phase(0.0, position=[0.0, 0.1, 0.0]),
            baloco.foot("right_foot")
            .phase(0.0, 0.8, position=[0.0, -0.1, 0.0])
            .phase(1.2, position=[0.3, -0.1, 0.0]),  # one step forward
        ],
    )
    heavier = scenario.with_mass(40.0).move_phase("right_foot", 1, position=[0.32, -0.1, 0.0])
    trajectory = baloco.solve(heavier)
    path = out / "one-step.yaml"
    baloco.save_scenario(heavier, path)
    baloco.save_scenario(baloco.load_scenario(path), out / "again.yaml")
    same = path.read_text(encoding="utf-8") == (out / "again.yaml").read_text(encoding="utf-8")
    assert trajectory.task is not None
    print(f"one step of {heavier.mass:g} kg: {trajectory.status.value}, task done {trajectory.task.done}")
    print(f"saved to {path}; loads back to the same scenario: {same}")
    return 0 if trajectory.task.done and same else 3


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1] if len(sys.argv) > 1 else "example-output")))
