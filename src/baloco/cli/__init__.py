"""The ``baloco`` command line.

Exit status: 0 done, 2 bad input, 3 solved (or checked) but not balanced (``execute``: not executable).
Output paths are checked before any work (a missing folder is created; a
folder, an unwritable place or one of the command's input files is bad input,
exit 2), so a long solve is never lost and an input is never overwritten.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from .. import __version__
from ..balance import check_balance
from ..control.mpc import DEFAULT_HORIZON
from ..exceptions import BalocoError, OptionError
from ..methods import METHODS, solve
from ..model import builtin_names, builtin_text, load_scenario
from ..trajectory import Iteration, Trajectory
from .paths import first_sentence, output_file, write_new_file

EXIT_OK = 0
EXIT_BAD_INPUT = 2
EXIT_NOT_BALANCED = 3

Command = Callable[[argparse.Namespace], int]


def _err(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def _progress(label: str) -> Callable[[Iteration], None]:
    count = [0]

    def report(record: Iteration) -> None:
        count[0] += 1
        _err(
            f"{label}: subproblem {count[0]:3d} {record.kind:6s} objective {record.objective:11.4g}"
            f"  max violation / (M g) {record.max_violation_ratio:10.3g}  {record.seconds * 1e3:7.2f} ms"
        )

    return report


def _summary(trajectory: Trajectory, out: Path | None) -> None:
    print(
        f"{trajectory.scenario}: {trajectory.method} {trajectory.status.value} after "
        f"{len(trajectory.iterations)} subproblems in {trajectory.solve_seconds * 1e3:.1f} ms, "
        f"max residual {trajectory.max_residual:.3g} N ({trajectory.termination.value})"
    )
    if trajectory.message:
        print(f"  {trajectory.message}")
    if trajectory.unbalanced_times:
        shown = ", ".join(f"{t:g}" for t in trajectory.unbalanced_times[:20])
        more = " ..." if len(trajectory.unbalanced_times) > 20 else ""
        print(f"  unbalanced at t = {shown}{more} s")
    if out is not None:
        print(f"  written to {out}")


def _scenario_files(*names: str | None) -> list[str]:
    """The arguments that name existing files (not built-in names): inputs never to overwrite."""
    return [name for name in names if name is not None and Path(name).exists()]


def cmd_solve(args: argparse.Namespace) -> int:
    """Plan a scenario and write the trajectory."""
    scenario = load_scenario(args.scenario)
    out = output_file(args.out or f"{scenario.name}-{args.method}.json", "--out", _scenario_files(args.scenario))
    options: dict[str, object] = {}
    if args.subproblems is not None:
        options["subproblems"] = args.subproblems
    if args.max_subproblems is not None:
        options["max_subproblems"] = args.max_subproblems
    if not args.quiet:
        options["progress"] = _progress(f"{scenario.name} [{args.method}]")
    trajectory = solve(scenario, method=args.method, **options)
    trajectory.save(out)
    _summary(trajectory, out)
    return EXIT_OK if trajectory.is_balanced else EXIT_NOT_BALANCED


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
    for t, r in zip(report.times[report.failing], report.residuals[report.failing], strict=True):
        print(f"  t = {t:7.3f} s  residual {r:.3g} N")
    if trajectory.status.value != verdict:
        print(f"  note: the file says {trajectory.status.value!r}")
    return EXIT_OK if report.balanced else EXIT_NOT_BALANCED


def cmd_plot(args: argparse.Namespace) -> int:
    """Draw a trajectory file."""
    from ..plot.figures import plot_trajectory

    inputs = _scenario_files(args.trajectory, args.scenario, args.open_loop)
    out = output_file(args.out or Path(args.trajectory).with_suffix(".png"), "--out", inputs)
    trajectory = Trajectory.load(args.trajectory)
    scenario = load_scenario(args.scenario) if args.scenario else None
    open_loop = Trajectory.load(args.open_loop) if args.open_loop else None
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
            output_file(target, "--export")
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


def cmd_reproduce(args: argparse.Namespace) -> int:
    """Regenerate the paper's figures and results.md."""
    from ..studies.reproduce import reproduce

    if args.quick:
        results = reproduce(Path(args.out), progress=_err, push_map=False, control_periods=(0.1,))
    else:
        results = reproduce(Path(args.out), progress=_err)
    print(f"figures and {results} written")
    return EXIT_OK


def cmd_bench(args: argparse.Namespace) -> int:
    """Time both methods, against the paper and IPOPT head-on, and write bench.md, bench.json and figures."""
    from ..studies.bench import run_bench

    report = run_bench(Path(args.out), quick=args.quick, progress=_err)
    print(f"benchmarks written to {report} (with bench.json and figures in {report.parent})")
    return EXIT_OK


def cmd_mpc(args: argparse.Namespace) -> int:
    """Run a scenario in closed loop (receding-horizon control of a simulated robot)."""
    import numpy as np

    from ..control.mpc import MpcOptions, run
    from ..control.plant import Disturbances, parse_push

    scenario = load_scenario(args.scenario)
    pushes = tuple(parse_push(text) for text in args.push or ())
    out = output_file(args.out or f"{scenario.name}-mpc-{args.method}.json", "--out", _scenario_files(args.scenario))
    disturbances = Disturbances(pushes=pushes, mass_error=args.mass_error, noise=args.noise, seed=args.seed)
    closed = run(scenario, MpcOptions(method=args.method, horizon=args.horizon).for_sensor(args.noise), disturbances)
    trajectory = closed.trajectory()
    trajectory.save(out)
    seconds = closed.solve_seconds * 1e3
    verdict = (
        f"FELL at t = {closed.fall_time:.2f} s ({closed.fall_reason})" if closed.fell else "survived (did not fall)"
    )
    print(
        f"{scenario.name}: mpc {args.method} H = {args.horizon:g} s, "
        f"{len(closed.periods)} periods of {scenario.dt:g} s: {verdict}"
    )
    print(f"  {_closed_loop_rows(trajectory, [push.time for push in pushes], scenario.dt)}")
    print(
        f"  solve per period: median {np.median(seconds):.1f} ms, max {np.max(seconds):.1f} ms; "
        f"subproblems per period: median {np.median(closed.subproblems):g}, max {np.max(closed.subproblems)}"
    )
    print(f"  written to {out}")
    return EXIT_OK


def _closed_loop_rows(trajectory: Trajectory, push_times: list[float], dt: float) -> str:
    """How the closed loop's rows fare, the rows of the push periods apart (their accelerations hold the impulse)."""
    bad = list(trajectory.unbalanced_times)
    if not push_times:
        return f"rows {trajectory.status.value}, max residual {trajectory.max_residual:.3g} N"
    pushed = [t for t in bad if any(t - 1e-9 <= p < t + dt - 1e-9 for p in push_times)]
    others = [t for t in bad if t not in pushed]
    shown = ", ".join(f"{t:g}" for t in others[:10]) + (" ..." if len(others) > 10 else "")
    rest = f"{len(others)} other row(s) not balanced (t = {shown} s)" if others else "every other row balanced"
    return (
        f"the closed loop's rows include the push impulses: {len(pushed)} push row(s) not balanced by construction, "
        f"{rest}; max residual {trajectory.max_residual:.3g} N"
    )


def _named_time(text: str) -> tuple[str, float]:
    """``NAME=T`` of ``--time``, e.g. ``single=2.25``."""
    name, _, value = text.partition("=")
    try:
        return name.strip(), float(value)
    except ValueError:
        raise OptionError(
            "time", f"expected NAME=T (a label and a time in s), e.g. single=2.25; got {text!r}"
        ) from None


def cmd_push_sweep(args: argparse.Namespace) -> int:
    """Map the largest push each method survives, by bisection."""
    from ..studies.pushsweep import SweepOptions, sweep

    scenario = load_scenario(args.scenario)
    methods = tuple(args.method) if args.method else ("aqp", "fppsca")
    times = dict(_named_time(text) for text in args.time) if args.time else None
    directions = tuple(args.direction) if args.direction else SweepOptions.directions
    options = SweepOptions(
        methods=methods,
        directions=directions,
        horizon=args.horizon,
        seed=args.seed,
        times=times,
        upper=args.upper,
        resolution=args.resolution,
    )
    result = sweep(scenario, options, progress=None if args.quiet else _err)
    paths = result.write(Path(args.out))
    print(result.table())
    print(f"written: {', '.join(str(p) for p in paths)}")
    return EXIT_OK


def _add_solve(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("solve", help="plan a CoM trajectory for a scenario")
    p.add_argument("scenario", help="scenario file or built-in name")
    p.add_argument("--method", choices=sorted(METHODS), default="aqp")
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
    p.set_defaults(func=cmd_plot)


def _add_scenarios(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("scenarios", help="list the built-in scenarios")
    p.add_argument("--export", metavar="DIR", help="write them as YAML files into DIR (never over existing files)")
    p.add_argument("--force", action="store_true", help="with --export: replace existing files (not a link's target)")
    p.set_defaults(func=cmd_scenarios)


def _add_reproduce(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("reproduce", help="regenerate the paper's figures and results.md")
    p.add_argument("--out", default="results", help="output folder (default: results)")
    p.add_argument("--quick", action="store_true", help="skip the push-recovery map and the 0.05 s control period")
    p.set_defaults(func=cmd_reproduce)


def _add_mpc(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("mpc", help="run a scenario in closed loop with a simulated, pushed robot")
    p.add_argument("scenario", help="scenario file or built-in name")
    p.add_argument("--method", choices=sorted(METHODS), default="aqp")
    p.add_argument(
        "--horizon",
        type=float,
        default=DEFAULT_HORIZON,
        metavar="S",
        help=f"preview window [s] (default {DEFAULT_HORIZON:g})",
    )
    p.add_argument(
        "--push", nargs="+", action="extend", metavar="T:IX,IY,IZ", help="impulse [N s] applied at time T [s]"
    )
    p.add_argument("--mass-error", type=float, default=0.0, metavar="R", help="plant mass = M (1 + R)")
    p.add_argument("--noise", type=float, default=0.0, metavar="SIGMA", help="position noise [m] (velocity: SIGMA/dt)")
    p.add_argument("--seed", type=int, default=0, help="seed of the measurement noise")
    p.add_argument("--out", help="closed-loop trajectory file (default SCENARIO-mpc-METHOD.json)")
    p.set_defaults(func=cmd_mpc)


def _add_push_sweep(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("push-sweep", help="map the largest survivable push by bisection")
    p.add_argument("scenario", help="scenario file or built-in name")
    p.add_argument("--method", choices=sorted(METHODS), action="append", help="method to map (repeatable; default all)")
    p.add_argument(
        "--horizon",
        type=float,
        default=DEFAULT_HORIZON,
        metavar="S",
        help=f"preview window [s] (default {DEFAULT_HORIZON:g})",
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the measurement noise")
    p.add_argument(
        "--time",
        action="append",
        metavar="NAME=T",
        help="push time [s] with a label (repeatable; default: mid single support and the double support before it)",
    )
    p.add_argument(
        "--direction",
        action="append",
        choices=["forward", "backward", "left", "right"],
        help="push direction (repeatable; default forward, left, right)",
    )
    p.add_argument("--upper", type=float, default=60.0, metavar="NS", help="largest impulse probed [N s] (default 60)")
    p.add_argument("--resolution", type=float, default=2.0, metavar="NS", help="bisection resolution [N s] (default 2)")
    p.add_argument("--out", default="push-map", metavar="DIR", help="output folder (default push-map)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=cmd_push_sweep)


PARSERS: list[Callable[[argparse._SubParsersAction[argparse.ArgumentParser]], None]] = [
    _add_solve,
    _add_check,
    _add_plot,
    _add_scenarios,
    _add_reproduce,
    _add_mpc,
    _add_push_sweep,
]


def _add_bench(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("bench", help="time both methods against the paper and IPOPT head-on")
    p.add_argument("--out", default="bench", help="output folder (default: bench)")
    p.add_argument("--quick", action="store_true", help="few repeats and small K (well under a minute)")
    p.set_defaults(func=cmd_bench)


PARSERS.append(_add_bench)


def cmd_view(args: argparse.Namespace) -> int:
    """Write the 3D viewer page of a scenario and trajectory files."""
    from ..view import write_view
    from ..view.robot import robot_scene

    scenario = load_scenario(args.scenario)
    trajectories = [Trajectory.load(path) for path in args.trajectory]
    robot = robot_scene(args.whole_body) if args.whole_body else None
    out = write_view(Path(args.out), scenario, trajectories, labels=args.label, robot=robot)
    print(f"viewer written to {out} ({out.stat().st_size / 1e6:.2f} MB, opens offline in a browser)")
    return EXIT_OK


def _add_view(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("view", help="write a self-contained 3D viewer (HTML) of a scenario and trajectories")
    p.add_argument("scenario", help="scenario file or built-in name")
    p.add_argument("trajectory", nargs="*", help="trajectory JSON files to overlay (plans, closed loops)")
    p.add_argument("--label", action="append", help="legend text of each trajectory, in order (repeatable)")
    p.add_argument("--whole-body", metavar="DIR", help="output folder of baloco execute: animate the robot")
    p.add_argument("--out", default="view.html", help="HTML file to write (default view.html)")
    p.set_defaults(func=cmd_view)


PARSERS.append(_add_view)


def cmd_execute(args: argparse.Namespace) -> int:
    """Execute a CoM plan with a robot's whole body and write DIR/whole_body.json with its verdict."""
    import math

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
    whole = execute(scenario, trajectory, robot, motion=motion, tolerances=tolerances)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    whole.save(out / "whole_body.json")
    failing, reasons = whole.failures()
    seconds = whole.ik_seconds if whole.ik_seconds is not None else [0.0]
    print(
        f"{scenario.name} with {robot.name}: {whole.verdict.value} ({len(whole.t)} samples, "
        f"max CoM error {max(whole.com_error) * 1e3:.1f} mm, max trunk tilt {math.degrees(max(whole.trunk_tilt)):.1f} "
        f"deg, IK {sum(seconds) * 1e3 / len(seconds):.2f} ms per sample)"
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
    p.set_defaults(func=cmd_execute)


PARSERS.append(_add_execute)


def parser() -> argparse.ArgumentParser:
    """The argument parser of the ``baloco`` command."""
    root = argparse.ArgumentParser(
        prog="baloco", description="Dynamically balanced CoM trajectories with multiple non-coplanar contacts."
    )
    root.add_argument("--version", action="version", version=f"baloco {__version__}")
    sub = root.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for add in PARSERS:
        add(sub)
    return root


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``baloco`` command; returns the exit status."""
    args = parser().parse_args(argv)
    func: Command = args.func
    try:
        return func(args)
    except BalocoError as exc:
        _err(f"baloco: error: {exc}")
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        _err("baloco: interrupted")
        return 130


if __name__ == "__main__":
    sys.exit(main())
