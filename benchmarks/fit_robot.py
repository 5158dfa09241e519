"""Solve a scenario with both methods, execute each plan with its robot, and print the dynamic verdict's worst
torque ratio (and joint), worst interpolated speed ratio (and joint), base residual and the exit verdict.

    PYTHONPATH=src python benchmarks/fit_robot.py SCENARIO [SCENARIO ...] [--method aqp] [--out DIR]

SCENARIO is a file or a built-in's name. With --out, each plan and whole_body.json is written to DIR/NAME-METHOD/.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from baloco import load_scenario, solve
from baloco.robot.execute import execute
from baloco.robot.ik import IkOptions
from baloco.robot.models import scenario_robot


def run(name: str, method: str, out: Path | None, ik: IkOptions | None = None) -> str:
    """One scenario and method: solve, execute, and the table row."""
    scenario = load_scenario(name)
    robot = scenario_robot(scenario)
    start = time.perf_counter()
    plan = solve(scenario, method)
    solved = time.perf_counter() - start
    row = f"| {scenario.name} | {method} | {plan.status.value} |"
    whole = execute(scenario, plan, robot, ik=ik)
    dyn = whole.dynamics
    assert dyn is not None
    tj = int(dyn.joint_ratio.max(axis=0).argmax())
    sj = int(dyn.speed_ratio.max(axis=0).argmax())
    over = int((dyn.torque_ratio > 1.0).sum())
    excess = float(np.max(np.abs(dyn.base_wrench_residual) / dyn.base_tolerance, initial=0.0))
    _, reasons = whole.failures()
    kinds = "; ".join(r.split(" at ")[0] for r in reasons) or "-"
    row += (
        f" {dyn.torque_ratio.max():.2f} {dyn.joints[tj]} | {over}/{len(dyn.torque_ratio)} |"
        f" {dyn.velocity_ratio_interpolated.max():.2f} {dyn.joints[sj]} | {excess:.2f} |"
        f" {whole.verdict.value} | {kinds} | {solved:.1f} s |"
    )
    if out is not None:
        folder = out / f"{scenario.name}-{method}"
        folder.mkdir(parents=True, exist_ok=True)
        plan.save(folder / "trajectory.json")
        whole.save(folder / "whole_body.json")
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenario", nargs="+")
    parser.add_argument("--method", action="append", choices=["aqp", "fppsca"])
    parser.add_argument("--out", type=Path)
    parser.add_argument("--swing-cost", type=float, help="the IK's weight on swing feet (IkOptions.swing_cost)")
    args = parser.parse_args()
    print(
        "| scenario | method | plan | worst torque ratio | samples over | worst speed ratio (interp.) |"
        " base residual / tol | verdict | failed criteria | solve |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name in args.scenario:
        for method in args.method or ["aqp", "fppsca"]:
            ik = None if args.swing_cost is None else IkOptions(swing_cost=args.swing_cost)
            print(run(name, method, args.out, ik), flush=True)


if __name__ == "__main__":
    main()
