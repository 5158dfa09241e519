"""The progress bar of the long commands: k of N, elapsed and time left on a terminal, nothing elsewhere."""

from __future__ import annotations

import io

from baloco.cli.common import ProgressBar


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
