"""The progress bar of the long commands: k of N, elapsed and time left on a terminal, nothing elsewhere; ``solve``
quiet by default, ``reproduce`` a line per section."""

from __future__ import annotations

import io
import re
import time
from pathlib import Path

import pytest

from baloco.cli import main
from baloco.cli.common import ProgressBar
from baloco.cli.studies import ReproduceProgress
from baloco.model import load_scenario
from baloco.studies.runner.sections import Event, Section, SectionUpdate
from baloco.trajectory import Trajectory


class Terminal(io.StringIO):
    """An in-memory stream that says whether it is a terminal."""

    def __init__(self, tty: bool) -> None:
        super().__init__()
        self.tty = tty

    def isatty(self) -> bool:
        return self.tty


class Clock:
    """A clock that reads the times it is set to [s]."""

    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def test_bar_on_a_terminal_shows_count_and_time_left() -> None:
    """After three steps of 10 s each out of ten, the last line drawn reads 3/10 and 1:10 (70 s) left."""
    stream, clock = Terminal(tty=True), Clock()
    bar = ProgressBar(10, "cells", stream=stream, clock=clock)
    for step in range(1, 4):
        clock.now = 10.0 * step
        bar.advance(f"cell {step}")
    bar.close()
    last = stream.getvalue().split("\r")[-1]
    assert "3/10" in last
    assert "0:30 elapsed" in last
    assert "1:10 left" in last
    assert "cell 3" in last
    assert stream.getvalue().endswith("\n")


def test_bar_draws_nothing_off_a_terminal() -> None:
    """Off a terminal, advancing and closing the bar writes nothing at all."""
    stream, clock = Terminal(tty=False), Clock()
    with ProgressBar(10, "cells", stream=stream, clock=clock) as bar:
        for step in range(3):
            clock.now = float(step)
            bar.advance("cell")
    assert stream.getvalue() == ""


def test_quiet_bar_draws_nothing_on_a_terminal() -> None:
    """With ``quiet``, neither the bar nor the step lines nor the notes are written, even on a terminal."""
    stream = Terminal(tty=True)
    with ProgressBar(None, "reproduce", stream=stream, quiet=True) as bar:
        bar.advance("a")
        bar.report("b")
        bar.note("c")
    assert stream.getvalue() == ""


def test_report_prints_the_lines_off_a_terminal() -> None:
    """Off a terminal, each reported step is printed as its own line, as the commands did before the bar."""
    stream = Terminal(tty=False)
    with ProgressBar(None, "bench", stream=stream) as bar:
        for text in ("first step", "second step"):
            bar.report(text)
    assert stream.getvalue().splitlines() == ["first step", "second step"]


def test_unknown_total_shows_step_count_and_elapsed() -> None:
    """With no known total, the line shows how many steps are done and the elapsed time, and no "left" estimate."""
    stream, clock = Terminal(tty=True), Clock()
    bar = ProgressBar(None, "reproduce", stream=stream, clock=clock)
    clock.now = 65.0
    bar.report("figure 1")
    bar.report("figure 2")
    last = stream.getvalue().split("\r")[-1]
    assert "2 steps" in last
    assert "1:05" in last
    assert "left" not in last


def test_start_counts_again_from_now() -> None:
    """``start`` resets the count and the clock: one step 5 s after a restart at 100 s of 4 is 1/4, 0:15 left."""
    stream, clock = Terminal(tty=True), Clock()
    bar = ProgressBar(None, "push-sweep", stream=stream, clock=clock)
    clock.now = 100.0
    bar.start(4)
    clock.now = 105.0
    bar.advance()
    last = stream.getvalue().split("\r")[-1]
    assert "1/4" in last
    assert "0:05 elapsed" in last
    assert "0:15 left" in last


def test_solve_is_quiet_off_a_terminal_and_verbose_prints_each_subproblem(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Off a terminal ``baloco solve`` writes no progress (the summary only); with ``-v`` one stderr line per
    subproblem of the plan, its violation in newtons being the recorded fraction of M |g| times walk's weight."""
    out = tmp_path / "walk.json"
    assert main(["solve", "walk", "--out", str(out)]) == 0
    assert capsys.readouterr().err == ""
    assert main(["solve", "walk", "--out", str(out), "-v"]) == 0
    lines = capsys.readouterr().err.splitlines()
    plan = Trajectory.load(out)
    assert len(lines) == len(plan.solver.iterations)
    walk = load_scenario("walk")
    for line, record in zip(lines, plan.solver.iterations, strict=True):
        newtons = float(re.search(r"max violation +([0-9.e+-]+) N", line).group(1))  # type: ignore[union-attr]
        assert newtons == pytest.approx(record.max_violation_ratio * walk.mass * 9.81, rel=2e-3, abs=1e-12)


def test_solve_draws_a_bar_on_a_terminal(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """On a terminal ``baloco solve`` redraws one line per subproblem (the count of subproblems so far) and ends
    it, without a line per subproblem."""
    stream = Terminal(tty=True)
    monkeypatch.setattr("sys.stderr", stream)
    assert main(["solve", "walk", "--out", str(tmp_path / "walk.json")]) == 0
    drawn = stream.getvalue()
    count = len(Trajectory.load(tmp_path / "walk.json").solver.iterations)
    assert drawn.count("\r") >= count and f"{count} subproblems" in drawn.split("\r")[-1]
    assert drawn.endswith("\n") and drawn.count("\n") == 1


class Update:
    """Section updates of a fake run of three sections."""

    @staticmethod
    def of(index: int, event: Event, seconds: float | None = None) -> SectionUpdate:
        section = Section(f"s{index}", f"section {index}", {}, 10.0, lambda _o, _r, _p: None)
        return SectionUpdate(index, 3, section, event, seconds, time.monotonic(), 60.0, 120.0)


def test_reproduce_prints_a_line_per_section_off_a_terminal(capsys: pytest.CaptureFixture[str]) -> None:
    """Off a terminal, ``baloco reproduce`` prints one line per section as it starts (with its estimate and the
    run's time left) or is kept, none per step (unless verbose)."""
    shown = ReproduceProgress(quiet=False, verbose=False)
    shown.section(Update.of(1, Event.KEPT, 5.0))
    shown.section(Update.of(2, Event.STARTED))
    shown.step("a step")
    shown.section(Update.of(2, Event.FINISHED, 61.0))
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 2
    assert lines[0].startswith("[1/3] section 1: kept") and "left in the run" in lines[0]
    assert lines[1].startswith("[2/3] section 2: about 1:00;") and "about 3:00 left" in lines[1]


def test_reproduce_on_a_terminal_counts_the_time_left_down_within_a_section(monkeypatch: pytest.MonkeyPatch) -> None:
    """On a terminal, 20 s into a section expected to take 60 s with 120 s of sections after it, the line drawn
    reads 2:40 left (60 - 20 + 120 s); 90 s in, past its estimate, 2:00 (the sections after it)."""
    stream, clock = Terminal(tty=True), Clock()
    monkeypatch.setattr("sys.stderr", stream)
    monkeypatch.setattr("baloco.studies.runner.sections.time.monotonic", clock)
    shown = ReproduceProgress(quiet=False, verbose=False)
    section = Section("s1", "section 1", {}, 60.0, lambda _o, _r, _p: None)
    shown.section(SectionUpdate(1, 2, section, Event.STARTED, None, clock.now, 60.0, 120.0))
    clock.now = 20.0
    shown.step("a step")
    assert "2:40 left" in stream.getvalue().split("\r")[-1]
    clock.now = 90.0
    shown.step("a later step")
    assert "2:00 left" in stream.getvalue().split("\r")[-1]
