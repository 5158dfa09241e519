"""Commands on one plan: ``solve``, ``check``, ``plot`` and ``scenarios``."""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from .. import robot_limits, solve
from ..balance import check_balance, limit_reasons_of
from ..balance.placement import placement
from ..balance.torques import torque_reasons_of
from ..balance.verdict import capturability_reason, task_verdict
from ..control.verdict import closed_loop_task
from ..exceptions import BalocoError, OptionError, ScenarioError, TrajectoryMismatchError
from ..methods import DEFAULT_METHOD, METHODS
from ..model import ComLimits, Scenario, builtin_names, builtin_text, load_scenario
from ..trajectory import Trajectory
from .common import (
    EXIT_NOT_BALANCED,
    EXIT_OK,
    print_summary,
    print_task,
    progress_printer,
    scenario_files,
)
from .margin import add_margin, margin_text, with_margin
from .paths import first_sentence, output_file, write_new_file

METHOD_COMMENT = re.compile(r"#\s*method:\s*([\w-]+)\s*$")


def named_method(scenario_arg: str) -> str | None:
    """The method a scenario file names in a leading ``# method: NAME`` comment line, if any."""
    path = Path(scenario_arg)
    if not path.is_file():
        return None
    with path.open(encoding="utf-8", errors="replace") as lines:
        for line in lines:
            if not line.startswith("#"):
                return None
            match = METHOD_COMMENT.match(line.strip())
            if match:
                if match.group(1) not in METHODS:
                    raise ScenarioError(
                        str(path), "# method", f"expected one of {', '.join(sorted(METHODS))}, got {match.group(1)!r}"
                    )
                return match.group(1)
    return None


def with_method_hint(exc: ScenarioError, method: str, scenario: Scenario, limits: ComLimits | None) -> ScenarioError:
    """``exc`` (raised by ``method``'s transcription) naming the registered methods that transcribe the scenario."""
    if type(exc) is not ScenarioError:  # a subclass (a robot's error) is not about what the method needs
        return exc
    others = []
    for name in sorted(METHODS):
        if name == method:
            continue
        try:
            METHODS[name].build(scenario, limits)
        except BalocoError:
            continue
        others.append(name)
    if not others:
        return exc
    hint = "; ".join(f"{name} plans without it: --method {name}" for name in others)
    return ScenarioError(exc.source, exc.key, f"{exc.expected}; {hint}")


def cmd_solve(args: argparse.Namespace) -> int:
    """Plan a scenario (within its robot's kinematic limits, if any) and write the trajectory."""
    scenario = with_margin(load_scenario(args.scenario), args)
    args.method = args.method or named_method(args.scenario) or DEFAULT_METHOD
    out = output_file(args.out or f"{scenario.name}-{args.method}.json", "--out", scenario_files(args.scenario))
    options: dict[str, Any] = {}
    if args.subproblems is not None:
        options["subproblems"] = args.subproblems
    if args.max_subproblems is not None:
        options["max_subproblems"] = args.max_subproblems
    if not args.quiet:
        options["progress"] = progress_printer(f"{scenario.name} [{args.method}]")
    limits = robot_limits(
        scenario,
        False if args.no_robot_limits else args.robot,
        mass_from_plan=args.mass_from_plan,
        torques=not args.no_torque_limits,
    )
    try:
        trajectory = solve(scenario, method=args.method, robot=False, limits=limits, **options)  # the robot read once
    except ScenarioError as exc:
        raise with_method_hint(exc, args.method, scenario, limits) from None
    trajectory.save(out)
    certified = capturability_reason(placement(scenario, trajectory).scenario, trajectory) is None
    print_summary(trajectory, out, certified)
    margin = scenario.margin
    if not margin.is_zero:
        print(f"  planned with balance margin cop {margin.cop:g}, friction_angle {margin.friction_angle:g} rad")
    achieved = margin_text(trajectory.verdict.margins)
    if achieved is not None:
        print(f"  {achieved}")
    if limits is not None:
        reasons = limit_reasons_of(trajectory.task, limits)
        print(f"  kinematic limits of {limits.source}: " + ("; ".join(reasons) if reasons else "met at every sample"))
    if limits is not None and limits.torques is not None:
        found = [] if trajectory.task is None else torque_reasons_of(trajectory.task.reasons, limits.torques)
        print(f"  torque limits of {limits.source} (ankles, wrists): " + ("; ".join(found) or "met at every sample"))
    return EXIT_OK if trajectory.task is not None and trajectory.task.done else EXIT_NOT_BALANCED


def cmd_check(args: argparse.Namespace) -> int:
    """Judge a trajectory file against a scenario with the independent check: every key of the file.

    A closed-loop file (``baloco mpc``) is judged by the closed-loop task (push rows named, not counted).
    Exit 0 only when the task is done with valid stored forces, 3 when the plan is not done (with the
    reasons), 2 when the file is not a plan of the scenario (another time grid, mass, gravity or contacts).
    """
    scenario = load_scenario(args.scenario)
    trajectory = Trajectory.load(args.trajectory)
    try:
        report = check_balance(scenario, trajectory, require_forces=True)
    except TrajectoryMismatchError as error:
        raise TrajectoryMismatchError(args.trajectory, error.key, error.expected) from None
    verdict = "balanced" if report.balanced else "not_balanced"
    print(
        f"{args.trajectory}: {verdict} on {scenario.name} ({len(trajectory.t)} samples, "
        f"{len(report.residuals)} acceleration rows judged), max residual "
        f"{report.max_residual:.3g} N, tolerance {report.tolerance:.3g} N"
    )
    if not report.consistent:
        print(f"  rows depart from their discretization or the initial state by {report.kinematic_error:.3g}")
    for t, r in zip(report.times[report.failing], report.residuals[report.failing], strict=True):
        print(f"  t = {t:7.3f} s  residual {r:.3g} N")
    achieved = margin_text(report.margins)
    if achieved is not None:
        print(f"  {achieved}")
    if trajectory.status.value != verdict:
        print(f"  note: the file says {trajectory.status.value!r}")
    if trajectory.scenario != scenario.name:
        print(
            f"baloco: warning: the file was planned for scenario {trajectory.scenario!r}, checked against "
            f"{scenario.name!r}",
            file=sys.stderr,
        )
    closed = trajectory.details.closed_loop is not None
    task = closed_loop_task(scenario, trajectory, report) if closed else task_verdict(scenario, trajectory, report)
    stop = capturability_reason(placement(scenario, trajectory).scenario, trajectory, report.tolerance)
    print_task(task, trajectory.terminal, certified=stop is None)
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
    p.add_argument(
        "--method",
        choices=sorted(METHODS),
        default=None,
        help=f"planning method (default: the file's '# method: NAME' line, else {DEFAULT_METHOD})",
    )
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
    p.add_argument(
        "--no-torque-limits",
        action="store_true",
        help="plan within the robot's kinematic limits only, not the torque limits of its ankles and wrists",
    )
    p.add_argument(
        "--mass-from-plan",
        action="store_true",
        help="accept a scenario whose mass differs from the robot's by more than 1 %% (refused otherwise, exit 2)",
    )
    add_margin(p)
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
