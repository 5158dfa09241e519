"""Commands on a robot and a scene: ``view`` (the 3D viewer) and ``execute`` (whole-body execution)."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

from ..exceptions import OptionError
from ..model import load_scenario
from ..trajectory import Trajectory
from .common import (
    EXIT_NOT_BALANCED,
    EXIT_OK,
    scenario_files,
)
from .paths import output_file, output_folder


def cmd_view(args: argparse.Namespace) -> int:
    """Write the 3D viewer page of a scenario and trajectory files."""
    from ..view import write_view
    from ..view.robot import robot_scene, simulation_scene

    if args.whole_body and args.simulation:
        raise OptionError("--simulation", "expected either --whole-body or --simulation, not both")
    inputs = [*scenario_files(args.scenario), *args.trajectory]
    for folder, name in ((args.whole_body, "whole_body.json"), (args.simulation, "simulation.json")):
        if folder:
            inputs.append(Path(folder) if Path(folder).is_file() else Path(folder) / name)
    out = output_file(args.out, "--out", inputs)
    scenario = load_scenario(args.scenario)
    trajectories = [Trajectory.load(path) for path in args.trajectory]
    robot = robot_scene(args.whole_body) if args.whole_body else None
    if args.simulation:
        robot = simulation_scene(args.simulation)
    out = write_view(out, scenario, trajectories, labels=args.label, robot=robot)
    print(f"viewer written to {out} ({out.stat().st_size / 1e6:.2f} MB, opens offline in a browser)")
    return EXIT_OK


def _add_view(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("view", help="write a self-contained 3D viewer (HTML) of a scenario and trajectories")
    p.add_argument("scenario", help="scenario file or built-in name")
    p.add_argument("trajectory", nargs="*", help="trajectory JSON files to overlay (plans, closed loops)")
    p.add_argument("--label", action="append", help="legend text of each trajectory, in order (repeatable)")
    p.add_argument("--whole-body", metavar="DIR", help="output folder of baloco execute: animate the robot")
    p.add_argument(
        "--simulation", metavar="DIR", help="output folder of baloco simulate: animate the simulated robot, its verdict"
    )
    p.add_argument("--out", default="view.html", help="HTML file to write (default view.html)")
    p.set_defaults(func=cmd_view)


def cmd_execute(args: argparse.Namespace) -> int:
    """Execute a CoM plan with a robot's whole body and write DIR/whole_body.json with its verdict."""
    import math

    out = output_folder(args.out, "--out", ["whole_body.json"], [*scenario_files(args.scenario), args.trajectory])
    scenario = load_scenario(args.scenario)
    trajectory = Trajectory.load(args.trajectory)
    try:
        from ..robot.execute import Tolerances, execute
        from ..robot.models import scenario_robot
        from ..robot.motion import MotionOptions
    except ImportError as exc:
        raise OptionError("robot", f"expected the robot extra (pip install 'baloco[robot]'): {exc}") from None
    robot = scenario_robot(scenario, args.robot)
    motion = MotionOptions(clearance=args.clearance)
    tolerances = Tolerances(trunk_tilt=math.radians(args.max_tilt))
    whole = execute(
        scenario, trajectory, robot, motion=motion, tolerances=tolerances, mass_from_plan=args.mass_from_plan
    )
    out.mkdir(parents=True, exist_ok=True)
    whole.save(out / "whole_body.json")
    failing, reasons = whole.failures()
    seconds = whole.ik_seconds if whole.ik_seconds is not None else [0.0]
    print(
        f"{scenario.name} with {robot.name}: {whole.verdict.value} ({len(whole.t)} samples, "
        f"max CoM error {max(whole.com_error) * 1e3:.1f} mm, max trunk tilt {math.degrees(max(whole.trunk_tilt)):.1f} "
        f"deg, IK {sum(seconds) * 1e3 / len(seconds):.2f} ms per sample)"
    )
    dyn = whole.dynamics
    if dyn is not None and len(dyn.torque_ratio):
        joint = dyn.joints[int(dyn.joint_ratio.max(axis=0).argmax())]
        residual = abs(dyn.base_wrench_residual)
        print(
            f"  dynamics: largest torque {max(dyn.torque_ratio):.2f}x its limit ({joint}), base residual up to "
            f"{residual[:, :3].max():.1f} N / {residual[:, 3:].max():.1f} N m (tolerance {dyn.base_tolerance[0]:.1f} N "
            f"/ {dyn.base_tolerance[3]:.1f} N m), joint speed between samples up to "
            f"{max(dyn.velocity_ratio_interpolated):.2f}x its limit"
        )
    for reason in reasons:
        print(f"  {reason}")
    print(f"  written to {out / 'whole_body.json'}")
    return EXIT_OK if not failing.any() else EXIT_NOT_BALANCED


def _add_execute(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("execute", help="execute a CoM plan with a robot's whole body (needs the robot extra)")
    p.add_argument("scenario", help="scenario file or built-in name")
    p.add_argument("trajectory", help="trajectory JSON file planned for it")
    p.add_argument("--robot", help="built-in robot (romeo, talos); default: the scenario's robot.model / robot.urdf")
    p.add_argument("--out", required=True, metavar="DIR", help="folder for whole_body.json")
    p.add_argument("--clearance", type=float, default=0.05, metavar="M", help="swing-foot clearance [m] (default 0.05)")
    p.add_argument("--max-tilt", type=float, default=15.0, metavar="DEG", help="trunk tilt allowed [deg] (default 15)")
    p.add_argument(
        "--mass-from-plan",
        action="store_true",
        help="accept a plan whose mass differs from the robot's by more than 1 %% (refused otherwise, exit 2)",
    )
    p.set_defaults(func=cmd_execute)


PARSERS: list[Callable[[argparse._SubParsersAction[argparse.ArgumentParser]], None]] = [_add_view, _add_execute]
