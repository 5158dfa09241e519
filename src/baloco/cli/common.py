"""What the commands share: exit statuses, progress lines, the summary of a plan and its task verdict."""

from __future__ import annotations

import argparse
import shutil
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TextIO

from ..control.mpc import DEFAULT_HORIZON
from ..trajectory import Iteration, Task, Terminal, Trajectory
from .status import EXIT_BAD_INPUT as EXIT_BAD_INPUT
from .status import EXIT_NOT_BALANCED as EXIT_NOT_BALANCED
from .status import EXIT_OK as EXIT_OK

Command = Callable[[argparse.Namespace], int]


def err(text: str) -> None:
    """Print ``text`` to stderr at once."""
    print(text, file=sys.stderr, flush=True)


SPINNER = "|/-\\"


def _clock_text(seconds: float) -> str:
    """``m:ss`` (or ``h:mm:ss``) of a duration [s]."""
    whole = round(seconds)
    hours, rest = divmod(whole, 3600)
    return f"{hours}:{rest // 60:02d}:{rest % 60:02d}" if hours else f"{rest // 60}:{rest % 60:02d}"


class ProgressBar:
    """One redrawn line on a terminal: k of N steps, elapsed time and estimated time left (a spinner with the
    step count and elapsed time when N is unknown); draws nothing when ``stream`` is not a TTY or ``quiet``."""

    def __init__(
        self,
        total: int | None,
        label: str,
        stream: TextIO | None = None,
        quiet: bool = False,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.total = total
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.quiet = quiet
        self.active = not quiet and self.stream.isatty()
        self.clock = clock
        self.count = 0
        self.started = clock()
        self._drawn = False

    def start(self, total: int | None) -> None:
        """Start again from zero steps, now, out of ``total``."""
        self.total = total
        self.count = 0
        self.started = self.clock()

    def line(self, text: str = "") -> str:
        """The line drawn after ``self.count`` steps, ending with ``text``."""
        elapsed = self.clock() - self.started
        if self.total is None:
            head = f"{self.label} {SPINNER[self.count % len(SPINNER)]} {self.count} steps, {_clock_text(elapsed)}"
        else:
            width = 20
            filled = width * min(self.count, self.total) // max(self.total, 1)
            left = elapsed / self.count * max(self.total - self.count, 0) if self.count else None
            eta = _clock_text(left) if left is not None else "?"
            head = (
                f"{self.label} [{'#' * filled}{'.' * (width - filled)}] {self.count}/{self.total} "
                f"{_clock_text(elapsed)} elapsed, {eta} left"
            )
        return f"{head}  {text}" if text else head

    def advance(self, text: str = "") -> None:
        """Count one step done and redraw the line (on a terminal)."""
        self.count += 1
        if self.active:
            columns = shutil.get_terminal_size().columns
            self.stream.write("\r" + self.line(text)[: columns - 1] + "\x1b[K")
            self.stream.flush()
            self._drawn = True

    def report(self, text: str) -> None:
        """A progress line of a step done: advances the bar on a terminal, else printed as is (unless quiet)."""
        if self.active:
            self.advance(text)
        else:
            self.count += 1
            if not self.quiet:
                print(text, file=self.stream, flush=True)

    def note(self, text: str) -> None:
        """A line that is not a step (printed above the bar; nothing when quiet)."""
        if self.quiet:
            return
        if self._drawn:
            self.stream.write("\r\x1b[K")
        print(text, file=self.stream, flush=True)
        self._drawn = False

    def close(self) -> None:
        """End the bar's line, leaving the last drawing on screen."""
        if self._drawn:
            self.stream.write("\n")
            self.stream.flush()
            self._drawn = False

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()


def progress_printer(label: str) -> Callable[[Iteration], None]:
    """A ``progress`` callback that prints one stderr line per subproblem, labelled ``label``."""
    count = [0]

    def report(record: Iteration) -> None:
        count[0] += 1
        err(
            f"{label}: subproblem {count[0]:3d} {record.kind:6s} objective {record.objective:11.4g}"
            f"  max violation / (M g) {record.max_violation_ratio:10.3g}  {record.seconds * 1e3:7.2f} ms"
        )

    return report


def print_summary(trajectory: Trajectory, out: Path | None, certified: bool = True) -> None:
    """Print a plan's verdict, its message, unbalanced times, task and certificate (``certified``: whether its
    stopping continuation passes the check) and where it was written."""
    print(
        f"{trajectory.scenario}: {trajectory.method} {trajectory.status.value} after "
        f"{len(trajectory.solver.iterations)} subproblems in {trajectory.solver.seconds * 1e3:.1f} ms, "
        f"max residual {trajectory.max_residual:.3g} N ({trajectory.solver.termination.value})"
    )
    if trajectory.solver.message:
        print(f"  {trajectory.solver.message}")
    if trajectory.verdict.unbalanced_times:
        shown = ", ".join(f"{t:g}" for t in trajectory.verdict.unbalanced_times[:20])
        more = " ..." if len(trajectory.verdict.unbalanced_times) > 20 else ""
        print(f"  unbalanced at t = {shown}{more} s")
    print_task(trajectory.task, trajectory.terminal, certified)
    if out is not None:
        print(f"  written to {out}")


def print_task(task: Task | None, terminal: Terminal | None, certified: bool = True) -> None:
    """Print the task verdict, the capturability certificate (``certified``: whether its stopping continuation
    passes the check) and the contact warnings (to stderr)."""
    if task is not None:
        print("  task: done" if task.done else "  task: NOT done")
        for reason in task.reasons:
            print(f"    - {reason}")
        for warning in task.warnings:
            print(f"baloco: warning: {warning}", file=sys.stderr)
    if terminal is not None and terminal.stop is not None:
        stop = terminal.stop
        if certified:
            print(f"  capturable: brought to rest in {stop.duration:.2f} s over {stop.travel * 1e3:.0f} mm")
        else:
            print("  capturable: not established (the file's stopping continuation fails the check)")


def scenario_files(*names: str | None) -> list[str]:
    """The arguments that name existing files (not built-in names): inputs never to overwrite."""
    return [name for name in names if name is not None and Path(name).exists()]


def add_horizon(p: argparse.ArgumentParser) -> None:
    """The ``--horizon`` option of the commands that run the controller."""
    p.add_argument(
        "--horizon",
        type=float,
        default=DEFAULT_HORIZON,
        metavar="S",
        help=f"preview window [s] (default {DEFAULT_HORIZON:g})",
    )
