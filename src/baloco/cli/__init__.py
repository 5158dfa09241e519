"""The ``baloco`` command line.

Exit status: 0 done, 2 bad input, 3 solved (or checked) but not balanced.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from .. import __version__
from ..balance import check_balance
from ..exceptions import BalocoError, OptionError
from ..methods import METHODS, solve
from ..model import builtin_names, builtin_text, load_scenario
from ..trajectory import Iteration, Trajectory

if TYPE_CHECKING:
    from ..studies.runner import RunnerOptions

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
            f"  max violation {record.max_violation:10.3g}  {record.seconds * 1e3:7.2f} ms"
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


def cmd_solve(args: argparse.Namespace) -> int:
    """Plan a scenario and write the trajectory."""
    scenario = load_scenario(args.scenario)
    options: dict[str, object] = {}
    if args.subproblems is not None:
        options["subproblems"] = args.subproblems
    if not args.quiet:
        options["progress"] = _progress(f"{scenario.name} [{args.method}]")
    trajectory = solve(scenario, method=args.method, **options)
    out = Path(args.out) if args.out else Path(f"{scenario.name}-{args.method}.json")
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
        f"{args.trajectory}: {verdict} on {scenario.name} ({len(report.residuals)} samples), max residual "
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

    trajectory = Trajectory.load(args.trajectory)
    scenario = load_scenario(args.scenario) if args.scenario else None
    open_loop = Trajectory.load(args.open_loop) if args.open_loop else None
    out = Path(args.out) if args.out else Path(args.trajectory).with_suffix(".png")
    plot_trajectory(trajectory, scenario, out, closed_loop_of=open_loop)
    print(f"figure written to {out}")
    return EXIT_OK


def cmd_scenarios(args: argparse.Namespace) -> int:
    """List the built-in scenarios, or export them as files."""
    names = builtin_names()
    if args.export:
        folder = Path(args.export)
        folder.mkdir(parents=True, exist_ok=True)
        for name in names:
            (folder / f"{name}.yaml").write_text(builtin_text(name), encoding="utf-8")
        print(f"{len(names)} scenarios written to {folder}")
        return EXIT_OK
    for name in names:
        scenario = load_scenario(name)
        first = scenario.description.strip().split(". ")[0]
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
    disturbances = Disturbances(pushes=pushes, mass_error=args.mass_error, noise=args.noise, seed=args.seed)
    closed = run(scenario, MpcOptions(method=args.method, horizon=args.horizon), disturbances)
    trajectory = closed.trajectory()
    out = Path(args.out) if args.out else Path(f"{scenario.name}-mpc-{args.method}.json")
    trajectory.save(out)
    seconds = closed.solve_seconds * 1e3
    verdict = f"FELL at t = {closed.fall_time:.2f} s ({closed.fall_reason})" if closed.fell else "did not fall"
    print(
        f"{scenario.name}: mpc {args.method} H = {args.horizon:g} s, "
        f"{len(closed.periods)} periods of {scenario.dt:g} s: "
        f"{verdict}; rows {trajectory.status.value}, max residual {trajectory.max_residual:.3g} N"
    )
    print(
        f"  solve per period: median {np.median(seconds):.1f} ms, max {np.max(seconds):.1f} ms; "
        f"subproblems per period: median {np.median(closed.subproblems):g}, max {np.max(closed.subproblems)}"
    )
    print(f"  written to {out}")
    return EXIT_OK


def _named_time(text: str) -> tuple[str, float]:
    """``NAME=T`` of ``--time``, e.g. ``single=2.25``."""
    name, _, value = text.partition("=")
    try:
        return name.strip(), float(value)
    except ValueError:
        raise OptionError(
            "time", f"expected NAME=T (a label and a time in s), e.g. single=2.25; got {text!r}"
        ) from None


def _runner(args: argparse.Namespace) -> RunnerOptions:
    from ..studies.runner import runner_options

    return runner_options(workers=args.workers, scheduler=args.scheduler)


def _report_unfinished(rows: Sequence[dict[str, str]], table: Path) -> None:
    for row in rows:
        _err(f"  {row['cell']}: {row['status']}: {row['message']}")
    if any(row["status"] == "lost" for row in rows):
        _err(f"  lost cells are re-run by the same command with --resume (finished cells are kept in {table})")


def cmd_push_sweep(args: argparse.Namespace) -> int:
    """Map the largest push each method survives, by bisection, on the study runner."""
    from ..studies.pushstudy import push_study
    from ..studies.pushsweep import SweepOptions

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
    runner = _runner(args)
    if not args.quiet:
        _err(f"push-sweep {scenario.name}: {runner.describe()}")
    study = push_study(
        scenario, options, runner, Path(args.out), resume=args.resume, progress=None if args.quiet else _err
    )
    paths = study.map.write(Path(args.out))
    print(study.map.table())
    print(f"written: {study.table}, {', '.join(str(p) for p in paths)}")
    if study.failed:
        _err(f"{len(study.failed)} cells gave no result:")
        _report_unfinished(study.failed, study.table)
    return EXIT_OK


def cmd_feasibility(args: argparse.Namespace) -> int:
    """Plan a scenario over a grid of its parameters and map where it is balanced."""
    from ..studies.feasibility import feasibility_study, load_mapping, parse_axis

    axes = [parse_axis(text) for text in args.vary]
    base, source, name = load_mapping(args.scenario)
    runner = _runner(args)
    if not args.quiet:
        cells = 1
        for axis in axes:
            cells *= len(axis.values)
        _err(f"feasibility {name}: {cells} cells, {args.method}, {runner.describe()}")
    folder = Path(args.out)
    result = feasibility_study(
        base,
        source,
        name,
        axes,
        args.method,
        runner,
        folder,
        seed=args.seed,
        resume=args.resume,
        progress=None if args.quiet else _err,
    )
    print(result.markdown())
    print(f"written: {result.table}, {folder / 'feasibility.md'}, {folder / 'feasibility.png'}")
    lost = [row for row in result.rows if row["status"] == "lost"]
    if lost:
        _report_unfinished(lost, result.table)
    return EXIT_OK


def _add_runner_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="local worker processes (default: one per core; 1 runs sequentially, without Dask)",
    )
    p.add_argument(
        "--scheduler",
        metavar="tcp://HOST:PORT",
        help="run on an existing Dask cluster (default: $DASK_SCHEDULER_ADDRESS when set, else a local one)",
    )
    p.add_argument("--resume", action="store_true", help="keep the cells already in the output table, run the rest")


def _add_solve(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("solve", help="plan a CoM trajectory for a scenario")
    p.add_argument("scenario", help="scenario file or built-in name")
    p.add_argument("--method", choices=sorted(METHODS), default="aqp")
    p.add_argument("--subproblems", type=int, default=None, help="solve exactly N convex subproblems")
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
    p.add_argument("--export", metavar="DIR", help="write them as YAML files into DIR")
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
    p.add_argument("--horizon", type=float, default=1.6, metavar="S", help="preview window [s] (default 1.6)")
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
    p.add_argument("--horizon", type=float, default=1.6, metavar="S", help="preview window [s] (default 1.6)")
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
    _add_runner_options(p)
    p.set_defaults(func=cmd_push_sweep)


def _add_feasibility(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("feasibility", help="map where a scenario can be balanced over a grid of its parameters")
    p.add_argument("scenario", help="scenario file or built-in name")
    p.add_argument(
        "--vary",
        action="append",
        required=True,
        metavar="KEY=START:STOP:N",
        help="a key path into the scenario and N grid values (repeatable), e.g. "
        "contacts.right_foot.phases.1.position.z=0:0.3:7, robot.mass=30:45:4, reference.height=0.5:0.8:4",
    )
    p.add_argument("--method", choices=sorted(METHODS), default="aqp")
    p.add_argument("--seed", type=int, default=0, help="seed recorded with every cell")
    p.add_argument("--out", default="feasibility", metavar="DIR", help="output folder (default feasibility)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    _add_runner_options(p)
    p.set_defaults(func=cmd_feasibility)


PARSERS: list[Callable[[argparse._SubParsersAction[argparse.ArgumentParser]], None]] = [
    _add_solve,
    _add_check,
    _add_plot,
    _add_scenarios,
    _add_reproduce,
    _add_mpc,
    _add_push_sweep,
    _add_feasibility,
]


def _add_bench(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("bench", help="time both methods against the paper and IPOPT head-on")
    p.add_argument("--out", default="bench", help="output folder (default: bench)")
    p.add_argument("--quick", action="store_true", help="few repeats and small K (well under a minute)")
    p.set_defaults(func=cmd_bench)


PARSERS.append(_add_bench)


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
