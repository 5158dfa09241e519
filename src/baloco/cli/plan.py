"""Commands on one plan: ``solve``, ``check``, ``plot`` and ``scenarios``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from .. import robot_limits, solve
from ..balance import check_balance, limit_reasons_of
from ..balance.verdict import task_verdict
from ..exceptions import OptionError
from ..methods import DEFAULT_METHOD, METHODS
from ..model import builtin_names, builtin_text, load_scenario
from ..trajectory import Trajectory
from .common import (
    EXIT_NOT_BALANCED,
    EXIT_OK,
    print_summary,
    print_task,
    progress_printer,
    scenario_files,
)
from .paths import first_sentence, output_file, write_new_file


def cmd_solve(args: argparse.Namespace) -> int:
    """Plan a scenario (within its robot's kinematic limits, if any) and write the trajectory."""
    scenario = load_scenario(args.scenario)
    out = output_file(args.out or f"{scenario.name}-{args.method}.json", "--out", scenario_files(args.scenario))
    options: dict[str, Any] = {}
    if args.subproblems is not None:
        options["subproblems"] = args.subproblems
    if args.max_subproblems is not None:
        options["max_subproblems"] = args.max_subproblems
    if not args.quiet:
        options["progress"] = progress_printer(f"{scenario.name} [{args.method}]")
    limits = robot_limits(scenario, False if args.no_robot_limits else args.robot)
    trajectory = solve(scenario, method=args.method, robot=False, limits=limits, **options)  # the robot read once
    trajectory.save(out)
    print_summary(trajectory, out)
    if limits is not None:
        reasons = limit_reasons_of(trajectory.task, limits)
        print(f"  kinematic limits of {limits.source}: " + ("; ".join(reasons) if reasons else "met at every sample"))
    return EXIT_OK if trajectory.task is not None and trajectory.task.done else EXIT_NOT_BALANCED


def cmd_check(args: argparse.Namespace) -> int:
    """Judge a trajectory file against a scenario with the independent check."""
    scenario = load_scenario(args.scenario)
    trajectory = Trajectory.load(args.trajectory)
    report = check_balance(scenario, trajectory)
    verdict = "balanced" if report.balanced else "not_balanced"
    print(
        f"{args.trajectory}: {verdict} on {scenario.name} ({len(trajectory.t)} samples, "
        f"{len(report.residuals)} acceleration rows judged), max residual "
        f"{report.max_residual:.3g} N, tolerance {report.tolerance:.3g} N"
    )
    if not report.consistent:
        print(f"  rows depart from their discretization or the initial state by {report.kinematic_error:.3g}")
    if not report.forces_valid:
        print(f"  stored contact_forces depart from a valid force distribution by {report.force_error:.3g} N")
    for t, r in zip(report.times[report.failing], report.residuals[report.failing], strict=True):
        print(f"  t = {t:7.3f} s  residual {r:.3g} N")
    if trajectory.status.value != verdict:
        print(f"  note: the file says {trajectory.status.value!r}")
    if trajectory.scenario != scenario.name:
        print(
            f"baloco: warning: the file was planned for scenario {trajectory.scenario!r}, checked against "
            f"{scenario.name!r}",
            file=sys.stderr,
        )
    task = task_verdict(scenario, trajectory, report)
    print_task(task, trajectory.terminal)
    return EXIT_OK if task.done else EXIT_NOT_BALANCED


def cmd_plot(args: argparse.Namespace) -> int:
    """Draw a trajectory file."""
    from ..plot.figures import plot_trajectory
    from ..plot.forces import plot_forces

    inputs = scenario_files(args.trajectory, args.scenario, args.open_loop)
    out = output_file(args.out or Path(args.trajectory).with_suffix(".png"), "--out", inputs)
    trajectory = Trajectory.load(args.trajectory)
    scenario = load_scenario(args.scenario) if args.scenario else None
    open_loop = Trajectory.load(args.open_loop) if args.open_loop else None
    if args.forces:
        plot_forces(trajectory, out)
    else:
        plot_trajectory(trajectory, scenario, out, closed_loop_of=open_loop)
    print(f"figure written to {out}")
    return EXIT_OK


def cmd_scenarios(args: argparse.Namespace) -> int:
    """List the built-in scenarios, or export them as files."""
    names = builtin_names()
    if args.export:
        folder = Path(args.export)
        targets = [folder / f"{name}.yaml" for name in names]
        for target in targets:
            output_file(target, "--export", replace_link=True)
        existing = [target.name for target in targets if target.exists() or target.is_symlink()]
        if existing and not args.force:
            raise OptionError(
                "--export",
                f"expected no existing files in {str(folder)!r}, found {', '.join(existing)} (--force replaces them)",
            )
        for name, target in zip(names, targets, strict=True):
            write_new_file(target, builtin_text(name), force=args.force)
        print(f"{len(names)} scenarios written to {folder}")
        return EXIT_OK
    for name in names:
        scenario = load_scenario(name)
        first = first_sentence(scenario.description)
        print(f"{name:16s} K={scenario.num_intervals:<4d} dt={scenario.dt:g} s  {first}")
    return EXIT_OK


def _add_solve(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("solve", help="plan a CoM trajectory for a scenario")
    p.add_argument("scenario", help="scenario file or built-in name")
    p.add_argument("--method", choices=sorted(METHODS), default=DEFAULT_METHOD, help="planning method")
    p.add_argument(
        "--subproblems", type=int, default=None, metavar="N", help="solve exactly N convex subproblems (no early stop)"
    )
    p.add_argument(
        "--max-subproblems",
        type=int,
        default=None,
        metavar="N",
        help="stop on the method's tolerance, after at most N subproblems (default: aqp 200, fppsca 5)",
    )
    p.add_argument("--out", help="trajectory file to write (default SCENARIO-METHOD.json)")
    p.add_argument(
        "--robot", help="plan within this built-in robot's kinematic limits (default: the scenario's robot, if any)"
    )
    p.add_argument(
        "--no-robot-limits", action="store_true", help="plan the point mass alone, without any robot's kinematic limits"
    )
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=cmd_solve)


def _add_check(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("check", help="judge a trajectory file with the independent balance check")
    p.add_argument("scenario", help="scenario file or built-in name")
    p.add_argument("trajectory", help="trajectory JSON file")
    p.set_defaults(func=cmd_check)


def _add_plot(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("plot", help="draw a trajectory file")
    p.add_argument("trajectory", help="trajectory JSON file")
    p.add_argument("--out", help="PNG file to write (default: beside the trajectory)")
    p.add_argument("--scenario", help="scenario file or built-in name, for the contact surfaces")
    p.add_argument("--open-loop", help="an open-loop plan to draw beside a closed-loop trajectory")
    p.add_argument(
        "--forces",
        action="store_true",
        help="draw each contact's force [N] (norm and vertical component) against time instead, with the weight",
    )
    p.set_defaults(func=cmd_plot)


def _add_scenarios(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("scenarios", help="list the built-in scenarios")
    p.add_argument("--export", metavar="DIR", help="write them as YAML files into DIR (never over existing files)")
    p.add_argument("--force", action="store_true", help="with --export: replace existing files (not a link's target)")
    p.set_defaults(func=cmd_scenarios)


PARSERS: list[Callable[[argparse._SubParsersAction[argparse.ArgumentParser]], None]] = [
    _add_solve,
    _add_check,
    _add_plot,
    _add_scenarios,
]
