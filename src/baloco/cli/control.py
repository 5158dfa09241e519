"""The ``mpc`` command: a scenario in closed loop with a simulated, pushed robot."""

from __future__ import annotations

import argparse
from collections.abc import Callable

import numpy as np

from ..control.mpc import MIN_SWING
from ..control.records import push_rows
from ..methods import DEFAULT_METHOD, METHODS
from ..model import load_scenario
from ..trajectory import Trajectory
from .common import (
    EXIT_NOT_BALANCED,
    EXIT_OK,
    ProgressBar,
    add_horizon,
    print_task,
    scenario_files,
)
from .margin import add_margin, margin_text, with_margin
from .paths import output_file


def cmd_mpc(args: argparse.Namespace) -> int:
    """Run a scenario in closed loop (receding-horizon control of a simulated robot): exit 0 only when the
    robot survived and the closed-loop task is done (:func:`baloco.control.verdict.closed_loop_task`)."""
    from ..control.mpc import MpcOptions, start
    from ..control.plant import Disturbances, parse_push

    scenario = with_margin(load_scenario(args.scenario), args)
    pushes = tuple(parse_push(text) for text in args.push or ())
    out = output_file(args.out or f"{scenario.name}-mpc-{args.method}.json", "--out", scenario_files(args.scenario))
    disturbances = Disturbances(pushes=pushes, mass_error=args.mass_error, noise=args.noise, seed=args.seed)
    options = MpcOptions(
        method=args.method, horizon=args.horizon, step_timing=args.step_timing, min_swing=args.min_swing
    ).for_sensor(args.noise)
    loop = start(scenario, options, disturbances)
    with ProgressBar(loop.total_periods, f"mpc {scenario.name}", quiet=args.quiet) as bar:
        while not loop.done:
            period = loop.step()
            bar.advance(f"t = {period.record.end.time:.2f} s")
    closed = loop.result()
    trajectory = closed.trajectory()
    trajectory.save(out)
    seconds = closed.solve_seconds * 1e3
    fate = f"FELL at t = {closed.fall_time:.2f} s" if closed.fell else "survived (did not fall)"
    print(
        f"{scenario.name}: mpc {args.method} H = {args.horizon:g} s, "
        f"{len(closed.periods)} periods of {scenario.dt:g} s: {fate}"
    )
    print(f"  {_closed_loop_rows(trajectory)}")
    print(
        f"  solve per period: median {np.median(seconds):.1f} ms, max {np.max(seconds):.1f} ms; "
        f"subproblems per period: median {np.median(closed.subproblems):g}, max {np.max(closed.subproblems)}"
    )
    achieved = margin_text(trajectory.verdict.margins)
    if achieved is not None:
        print(f"  {achieved}")
    print_task(trajectory.task, trajectory.terminal)
    print(f"  written to {out}")
    return EXIT_OK if not closed.fell and trajectory.task is not None and trajectory.task.done else EXIT_NOT_BALANCED


def _closed_loop_rows(trajectory: Trajectory) -> str:
    """How the closed loop's rows fare, the rows of the push periods apart (their accelerations hold the impulse)."""
    failing = np.isin(trajectory.t[: len(trajectory.com_acceleration)], trajectory.verdict.unbalanced_times)
    pushed = push_rows(trajectory)
    if not pushed.any():
        return f"rows {trajectory.status.value}, max residual {trajectory.max_residual:.3g} N"
    others = int(np.count_nonzero(failing & ~pushed))
    rest = f"{others} other row(s) not balanced (see the task)" if others else "every other row balanced"
    hit = int(np.count_nonzero(failing & pushed))
    push = (
        f"{hit} of them not balanced (their accelerations include the impulse; not counted against the task)"
        if hit
        else "balanced"
    )
    return f"{int(np.count_nonzero(pushed))} push row(s), {push}, {rest}; max residual {trajectory.max_residual:.3g} N"


def _add_mpc(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("mpc", help="run a scenario in closed loop with a simulated, pushed robot")
    p.add_argument("scenario", help="scenario file or built-in name")
    p.add_argument("--method", choices=sorted(METHODS), default=DEFAULT_METHOD, help="planning method")
    add_horizon(p)
    p.add_argument(
        "--push", nargs="+", action="extend", metavar="T:IX,IY,IZ", help="impulse [N s] applied at time T [s]"
    )
    p.add_argument(
        "--mass-error", type=float, default=0.0, metavar="R", help="plant mass = M (1 + R); R is a ratio [-]"
    )
    p.add_argument("--noise", type=float, default=0.0, metavar="SIGMA", help="position noise [m] (velocity: SIGMA/dt)")
    p.add_argument("--seed", type=int, default=0, help="seed of the measurement noise")
    p.add_argument(
        "--step-timing",
        action="store_true",
        help="adapt the step timing: when a window's plan is not balanced, make the next step earlier",
    )
    p.add_argument(
        "--min-swing",
        type=float,
        default=MIN_SWING,
        metavar="S",
        help=f"shortest swing of a step made earlier [s] (default {MIN_SWING:g})",
    )
    add_margin(p)
    p.add_argument("--out", help="closed-loop trajectory file (default SCENARIO-mpc-METHOD.json)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_mpc)


PARSERS: list[Callable[[argparse._SubParsersAction[argparse.ArgumentParser]], None]] = [_add_mpc]
