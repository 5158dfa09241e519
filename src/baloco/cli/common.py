"""What the commands share: exit statuses, progress lines, the summary of a plan and its task verdict."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

from ..trajectory import Iteration, Task, Terminal, Trajectory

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
    _task_lines(trajectory.task, trajectory.terminal)
    if out is not None:
        print(f"  written to {out}")


def _task_lines(task: Task | None, terminal: Terminal | None) -> None:
    """Print the task verdict, the capturability certificate and the contact warnings (to stderr)."""
    if task is not None:
        print("  task: done" if task.done else "  task: NOT done")
        for reason in task.reasons:
            print(f"    - {reason}")
        for warning in task.warnings:
            print(f"baloco: warning: {warning}", file=sys.stderr)
    if terminal is not None and terminal.stop is not None:
        stop = terminal.stop
        print(f"  capturable: brought to rest in {stop.duration:.2f} s over {stop.travel * 1e3:.0f} mm")


def _scenario_files(*names: str | None) -> list[str]:
    """The arguments that name existing files (not built-in names): inputs never to overwrite."""
    return [name for name in names if name is not None and Path(name).exists()]
