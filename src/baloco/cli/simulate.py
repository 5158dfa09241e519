"""``baloco simulate``: run a plan on the full robot in a physics engine (MuJoCo) under the project's whole-body
controller, and say whether it falls."""

from __future__ import annotations

import argparse
import math
from dataclasses import replace
from pathlib import Path

from ..exceptions import OptionError
from ..model import BUILTIN_ROBOTS, RobotSpec, Scenario, load_scenario
from ..trajectory import Trajectory
from .common import EXIT_NOT_BALANCED, EXIT_OK, scenario_files
from .paths import output_folder


def _push(text: str) -> tuple[float, tuple[float, float, float]]:
    """``T:IX,IY,IZ`` as (time [s], impulse [N s])."""
    try:
        time, impulse = text.split(":")
        x, y, z = (float(v) for v in impulse.split(","))
        t = float(time)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected T:IX,IY,IZ (seconds, then an impulse in N s), got {text!r}"
        ) from None
    if not all(math.isfinite(v) for v in (t, x, y, z)) or t < 0:
        raise argparse.ArgumentTypeError(f"expected a time >= 0 and a finite impulse, got {text!r}")
    return t, (x, y, z)


def _urdf_spec(name: str, scenario: Scenario) -> RobotSpec:
    """``--robot`` naming a URDF path: that model with the scenario's contact frames."""
    if not name.endswith(".urdf"):
        known = ", ".join(sorted(BUILTIN_ROBOTS))
        raise OptionError("--robot", f"expected a built-in robot ({known}) or a .urdf file, got {name!r}")
    frames = scenario.robot.contact_frames if scenario.robot is not None else {}
    return RobotSpec(model=None, urdf=str(Path(name).resolve()), contact_frames=frames)


def cmd_simulate(args: argparse.Namespace) -> int:
    """Simulate a plan on the robot and write DIR/simulation.json."""
    inputs = [*scenario_files(args.scenario), args.trajectory]
    out = output_folder(args.out, "--out", ["simulation.json"], inputs)
    scenario = load_scenario(args.scenario)
    trajectory = Trajectory.load(args.trajectory)
    try:
        from ..robot.execute import execute
        from ..robot.models import check_mass, load_robot, scenario_robot
        from ..robot.sim.engine import Perturbation
        from ..robot.sim.reference import load_motion, load_verdict
        from ..robot.sim.result import ExecuteVerdict, Push
        from ..robot.sim.run import SimOptions, robot_mpc, simulate
    except ImportError as exc:
        raise OptionError("simulate", f"expected the sim extra (pip install 'baloco[sim]': MuJoCo): {exc}") from None
    if args.robot is None or args.robot in BUILTIN_ROBOTS:
        # The scenario's own robot (its fitted contact frames) when --robot names the built-in it names, as execute.
        robot = scenario_robot(scenario, args.robot)
    else:
        robot = load_robot(_urdf_spec(args.robot, scenario), "--robot")
    check_mass(trajectory.mass, robot, f"the plan for {trajectory.scenario}", "mass", "plan")
    if args.whole_body is not None:
        motion = load_motion(args.whole_body, robot, trajectory.t)
        verdict = load_verdict(args.whole_body)
        source = str(args.whole_body)
    else:
        whole = execute(scenario, trajectory, robot)
        motion = whole.q
        verdict = ExecuteVerdict(whole.executable, tuple(whole.failures()[1]))
        source = "baloco execute's IK, computed now"
    for name in (c.name for c in scenario.contacts):
        robot.frame(name)
    if args.sole_scale <= 0 or (args.friction is not None and args.friction <= 0) or args.stand < 0:
        raise OptionError("--sole-scale/--friction/--stand", "expected a sole scale > 0, a friction > 0, a stand >= 0")
    options = SimOptions(
        mpc=robot_mpc(trajectory.method) if args.mpc else None,
        stand=args.stand,
        pushes=tuple(Push(t, impulse) for t, impulse in args.push),
        perturbation=Perturbation(args.mass_error, args.friction, args.sole_scale, args.seed),
    )
    sim = replace(simulate(scenario, trajectory, robot, motion, options), execute=verdict)
    out.mkdir(parents=True, exist_ok=True)
    sim.save(out / "simulation.json")
    m = sim.metrics
    outcome = "survived" if sim.survived else "fell" if sim.fell else "did not track the plan"
    print(
        f"{scenario.name} on {robot.name} (MuJoCo, whole-body motion: {source}): {outcome}; CoM error max "
        f"{m.com_error_max * 1e3:.1f} mm, rms {m.com_error_rms * 1e3:.1f} mm, slip {m.slip_max * 1e3:.1f} mm, "
        f"largest torque {m.torque_ratio_max:.2f}x its limit, {m.qp_failures} QP failures, "
        f"{m.real_time_factor:.2f}x real time"
    )
    for reason in sim.failures():
        print(f"  {reason}")
    if not verdict.executable:
        print(
            f"  not passed: execute's verdict calls the plan not executable "
            f"({verdict.reasons[0] if verdict.reasons else 'no reason recorded'})"
            + ("; it survived here all the same" if sim.survived else "")
        )
    print(f"  written to {out / 'simulation.json'}")
    return EXIT_OK if sim.survived and verdict.executable else EXIT_NOT_BALANCED


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``simulate``."""
    p = sub.add_parser(
        "simulate",
        help="run a plan on the full robot in MuJoCo under a whole-body controller (the sim extra)",
    )
    p.add_argument("scenario", help="scenario file or built-in name")
    p.add_argument("trajectory", help="trajectory JSON file planned for it")
    p.add_argument("--robot", help="romeo, talos or a URDF file; default: the scenario's robot.model / robot.urdf")
    p.add_argument("--out", required=True, metavar="DIR", help="folder for simulation.json")
    p.add_argument(
        "--whole-body",
        metavar="DIR",
        help="baloco execute's output folder (or its whole_body.json) to track; default: computed now by the same IK",
    )
    p.add_argument(
        "--push",
        type=_push,
        action="append",
        default=[],
        metavar="T:IX,IY,IZ",
        help="impulse [N s] on the trunk at T [s] (repeatable)",
    )
    p.add_argument(
        "--mass-error", type=float, default=0.0, help="error of the simulated robot's mass [fraction of the URDF's]"
    )
    p.add_argument("--friction", type=float, help="friction coefficient of every contact [-] (default: each contact's)")
    p.add_argument("--sole-scale", type=float, default=1.0, help="factor on the size of the contact boxes [-]")
    p.add_argument("--seed", type=int, default=0, help="seed of the mass error's distribution over the links")
    p.add_argument("--stand", type=float, default=1.0, metavar="S", help="standing period after the plan [s]")
    p.add_argument(
        "--mpc",
        action="store_true",
        help="replan the CoM every plan period from the simulated robot's measured state (baloco mpc's controller, "
        "the plan's method, each window within the robot's kinematic and torque limits and balance margin) and "
        "track the newest plan",
    )
    p.set_defaults(func=cmd_simulate)
