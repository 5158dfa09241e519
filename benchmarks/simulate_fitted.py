"""Plan each fitted built-in with both methods, execute it with its robot, and simulate every executable plan in
MuJoCo (``baloco simulate``'s run) nominally and under the perturbations of issue 26 (friction 0.5, soles at 0.9x,
a 5 % mass error); print one table row per run.

    PYTHONPATH=src python benchmarks/simulate_fitted.py [SCENARIO ...] [--method aqp] [--plans DIR]
        [--case nominal --case friction ...] [--out DIR]

SCENARIO is a built-in's name (default: every fitted built-in that ``execute`` calls executable). With --plans,
each plan and whole-body motion is kept in DIR/NAME-METHOD/ and read from there when present (a re-run simulates
the same motions); with --out, each run's simulation.json is written to DIR/NAME-METHOD-CASE/.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from baloco import Trajectory, load_scenario, solve
from baloco.robot.execute import execute
from baloco.robot.models import scenario_robot
from baloco.robot.sim.engine import Perturbation
from baloco.robot.sim.reference import load_motion
from baloco.robot.sim.run import SimOptions, simulate

FITTED = (  # the fitted built-ins execute calls executable with both methods (docs/robot.md)
    "walk-romeo",
    "walk-hand-romeo",
    "stairs-romeo",
    "walk-talos",
    "walk-hand-talos",
    "stairs-talos",
    "step-up-talos",
    "jump-romeo",
)
ONE_METHOD: dict[str, tuple[str, ...]] = {}  # a built-in executable with these methods only
CASES = {
    "nominal": Perturbation(),
    "friction": Perturbation(friction=0.5),
    "soles": Perturbation(sole_scale=0.9),
    "mass": Perturbation(mass_error=0.05),
}


def plan(name: str, method: str, folder: Path | None) -> tuple[Trajectory, np.ndarray, bool]:
    """The plan, its whole-body motion and whether execute calls it executable (kept in / read from ``folder``)."""
    scenario = load_scenario(name)
    robot = scenario_robot(scenario)
    if folder is not None and (folder / "whole_body.json").exists():
        trajectory = Trajectory.load(folder / "trajectory.json")
        motion = load_motion(folder, robot, trajectory.t)
        executable = bool((folder / "executable").read_text().strip() == "yes")
        return trajectory, motion, executable
    trajectory = solve(scenario, method)
    whole = execute(scenario, trajectory, robot)
    if folder is not None:
        folder.mkdir(parents=True, exist_ok=True)
        trajectory.save(folder / "trajectory.json")
        whole.save(folder / "whole_body.json")
        (folder / "executable").write_text("yes\n" if whole.executable else "no\n")
    return trajectory, whole.q, whole.executable


def row(name: str, method: str, case: str, trajectory: Trajectory, motion: np.ndarray, out: Path | None) -> str:
    """One simulated run as a table row."""
    scenario = load_scenario(name)
    robot = scenario_robot(scenario)
    sim = simulate(scenario, trajectory, robot, motion, SimOptions(perturbation=CASES[case]))
    if out is not None:
        folder = out / f"{name}-{method}-{case}"
        folder.mkdir(parents=True, exist_ok=True)
        sim.save(folder / "simulation.json")
    m = sim.metrics
    outcome = "survived" if sim.survived else f"fell {sim.fall_time:.2f} s" if sim.fell else "did not track"
    failed = "; ".join(r for r in sim.failures() if not r.startswith("fell")) or "-"
    return (
        f"| {name} | {method} | {case} | {outcome} | {m.com_error_max * 1e3:.1f} / {m.com_error_rms * 1e3:.1f} |"
        f" {m.slip_max * 1e3:.1f} | {m.touchdown_error_max * 1e3:.1f} | {m.torque_ratio_max:.2f} |"
        f" {m.qp_failures} | {m.real_time_factor:.2f} | {failed} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenario", nargs="*")
    parser.add_argument("--method", action="append", choices=["aqp", "fppsca"])
    parser.add_argument("--case", action="append", choices=sorted(CASES))
    parser.add_argument("--plans", type=Path, help="folder keeping the plans and motions (read when present)")
    parser.add_argument("--out", type=Path, help="folder for each run's simulation.json")
    args = parser.parse_args()
    names = args.scenario or [*FITTED, *ONE_METHOD]
    print(
        "| scenario | method | case | outcome | CoM error max / rms [mm] | slip [mm] | touchdown [mm] |"
        " torque ratio | QP failures | real-time factor | failed |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for name in names:
        for method in args.method or ONE_METHOD.get(name, ("aqp", "fppsca")):
            folder = None if args.plans is None else args.plans / f"{name}-{method}"
            trajectory, motion, executable = plan(name, method, folder)
            if not executable:
                print(f"| {name} | {method} | - | not executable (execute) | | | | | | | |", flush=True)
                continue
            for case in args.case or list(CASES):
                print(row(name, method, case, trajectory, motion, args.out), flush=True)


if __name__ == "__main__":
    main()
