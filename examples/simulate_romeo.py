"""Romeo in a physics engine: a plan run on the full robot in MuJoCo under baloco's whole-body controller.

Romeo stands on both feet and moves its CoM 4 cm to the left in 1.5 s; the plan is executed with the whole body
(the IK of ``baloco execute``), then simulated (``baloco.robot.sim``: MuJoCo at 1 ms, the whole-body QP at 500 Hz
with the URDF's torque limits) twice: as planned, and with a 5 N s push to the right on the trunk at 0.75 s. It
prints, for each run, whether the robot survived, its CoM error against the plan, the stance slip and the largest
torque over its limit, and writes each run's ``simulation.json``. Needs the ``sim`` extra
(``pip install 'baloco[sim]'``). Run: python examples/simulate_romeo.py [OUT_DIR]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import baloco


def scenario_text(feet: dict[str, tuple[float, float, float]], com: np.ndarray) -> str:
    """Both feet down where Romeo's reference posture puts them, the CoM from above their middle 4 cm left."""
    contacts = "\n".join(
        f"  - name: {name}\n    shape: {{rectangle: [0.283, 0.1045]}}\n    friction: 0.8\n"
        f"    phases:\n      - {{start: 0.0, position: [{x:.5f}, {y:.5f}, 0.0], yaw: {yaw:.6f}}}"
        for name, (x, y, yaw) in feet.items()
    )
    start = ", ".join(f"{v:.5f}" for v in com)
    end = ", ".join(f"{v:.5f}" for v in com + np.array([0.0, 0.04, 0.0]))
    return (
        "name: romeo-sway\nrobot:\n  model: romeo\ntiming:\n  dt: 0.1\n  duration: 1.5\n"
        f"com:\n  initial_position: [{start}]\n  final_position: [{end}]\n  max_acceleration: 5.0\n"
        f"contacts:\n{contacts}\n"
    )


def main(out: Path) -> int:
    try:
        import pinocchio as pin

        from baloco.robot.execute import execute
        from baloco.robot.models import load_robot
        from baloco.robot.sim.result import Push
        from baloco.robot.sim.run import SimOptions, simulate
    except ImportError as exc:
        print(f"needs the sim extra (pip install 'baloco[sim]'): {exc}")
        return 0
    robot = load_robot("romeo")
    data = robot.model.createData()
    com = np.asarray(pin.centerOfMass(robot.model, data, robot.reference))
    pin.updateFramePlacements(robot.model, data)
    feet = {}
    for name in ("left_foot", "right_foot"):
        centre, rotation = robot.frame(name).placement(data)
        feet[name] = (float(centre[0]), float(centre[1]), float(np.arctan2(rotation[1, 0], rotation[0, 0])))
    out.mkdir(parents=True, exist_ok=True)
    path = out / "romeo-sway.yaml"
    path.write_text(scenario_text(feet, com), encoding="utf-8")
    scenario = baloco.load_scenario(path)
    trajectory = baloco.solve(scenario)
    whole = execute(scenario, trajectory, robot)
    print(f"plan: {trajectory.status.value}; whole body: {whole.verdict.value}")
    status = 0
    for label, pushes in (("as planned", ()), ("pushed 5 N s", (Push(0.75, (0.0, -5.0, 0.0)),))):
        sim = simulate(scenario, trajectory, robot, whole.q, SimOptions(stand=1.0, pushes=pushes))
        folder = out / label.split()[0]
        folder.mkdir(exist_ok=True)
        sim.save(folder / "simulation.json")
        m = sim.metrics
        print(
            f"{label}: {'survived' if sim.survived else 'fell'}, CoM error max {m.com_error_max * 1e3:.1f} mm "
            f"(rms {m.com_error_rms * 1e3:.1f}), slip {m.slip_max * 1e3:.1f} mm, largest torque "
            f"{m.torque_ratio_max:.2f} of its limit, {m.qp_failures} QP failures",
            *sim.failures(),
            sep="\n  ",
        )
        status = status if sim.survived else 3
    return status


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1] if len(sys.argv) > 1 else "example-output/simulate-romeo")))
