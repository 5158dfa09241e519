"""Tests of the closed-loop task verdict (baloco.control.verdict) and of what a fall says."""

from __future__ import annotations

import re
from dataclasses import replace
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from baloco.balance import check_balance
from baloco.balance.verdict import check_stop
from baloco.cli import main
from baloco.control import mpc
from baloco.control.plant import Disturbances, Plant, Push
from baloco.control.records import push_rows
from baloco.control.verdict import FINAL_POSITION_TOLERANCE, closed_loop_task
from baloco.model import Scenario, parse_scenario
from baloco.trajectory import StopRows, Terminal, Trajectory
from builders import SHORT, builtin


def short() -> Scenario:
    return parse_scenario(SHORT)


@cache
def short_closed_loop() -> Trajectory:
    """The short step's undisturbed closed loop (aqp, H = 0.8 s)."""
    return mpc.run(short(), mpc.MpcOptions(horizon=0.8)).trajectory()


def test_an_undisturbed_short_closed_loop_is_done_and_its_certificate_passes_the_check() -> None:
    """Undisturbed, the short step survives, every row is balanced, its final state carries a stopping
    continuation that check_stop accepts, and it ends within the closed-loop tolerance: the task is done."""
    trajectory = short_closed_loop()
    terminal = trajectory.terminal
    assert terminal is not None and terminal.capturable and terminal.stop is not None
    assert check_stop(short(), trajectory, terminal.stop).valid
    assert np.linalg.norm(trajectory.com[-1] - short().final_position) <= FINAL_POSITION_TOLERANCE
    assert trajectory.task is not None and trajectory.task.done, trajectory.task


def test_a_saved_closed_loop_is_judged_from_the_file_alone(tmp_path: Path) -> None:
    """The verdict reads only the file and the scenario: the loaded file gets the run's verdict."""
    trajectory = short_closed_loop()
    trajectory.save(tmp_path / "cl.json")
    assert closed_loop_task(short(), Trajectory.load(tmp_path / "cl.json")) == trajectory.task


def _tampered(trajectory: Trajectory, stop: StopRows | None) -> Trajectory:
    terminal = None if stop is None else Terminal(True, stop)
    return trajectory.with_verdict(replace(trajectory.verdict, terminal=terminal))


@pytest.mark.parametrize(
    ("change", "reason"),
    [
        ("positions", "the stopping continuation fails the check"),
        ("rest", "the stopping continuation fails the check"),
        ("start", "the stopping continuation fails the check"),
        ("missing", "no terminal block"),
    ],
)
def test_a_tampered_certificate_fails_the_independent_check(change: str, reason: str) -> None:
    """The certificate is judged by check_stop, not trusted: its positions moved 5 mm off the trapezoidal
    rule, its last velocity 0.1 m/s from rest, its start 1 mm from the final state, or no certificate at
    all, each makes the task not done with the check's reason."""
    trajectory = short_closed_loop()
    assert trajectory.terminal is not None and trajectory.terminal.stop is not None
    stop = trajectory.terminal.stop
    if len(stop.t) < 3:
        pytest.skip("the run ended at rest: a one-sample certificate")
    com, velocity = stop.com.copy(), stop.com_velocity.copy()
    if change == "positions":
        com[1:] += np.array([0.005, 0.0, 0.0])
    elif change == "rest":
        velocity[-1] += np.array([0.1, 0.0, 0.0])
    elif change == "start":
        com[0] += np.array([0.0, 0.001, 0.0])
    forged = None if change == "missing" else StopRows(stop.t, com, velocity, stop.com_acceleration)
    task = closed_loop_task(short(), _tampered(trajectory, forged))
    assert not task.done
    assert any(reason in r for r in task.reasons), task.reasons


@pytest.mark.parametrize("shift", [0.0, 0.5, 0.9, 1.1, 2.0, 5.0])
def test_a_survivor_ending_off_its_target_is_not_done(shift: float) -> None:
    """The same closed-loop file judged against a target moved sideways: it is done exactly when its last
    row ends within the closed-loop tolerance of the target (the distance computed here)."""
    trajectory = short_closed_loop()
    scenario = short()
    tolerance = FINAL_POSITION_TOLERANCE
    moved = replace(scenario, final_position=trajectory.com[-1] + np.array([0.0, shift * tolerance, 0.0]))
    task = closed_loop_task(moved, trajectory)
    far = [r for r in task.reasons if "from its target" in r]
    assert bool(far) == (shift > 1)
    assert task.done == (shift <= 1)


def test_a_pushed_fall_is_not_done_and_says_why() -> None:
    """An 80 N s push on the short step is a fall: the task is not done, its first reason is the fall
    with the criterion's numbers, and the push row is named as a warning, not a reason."""
    scenario = short()
    closed = mpc.run(scenario, mpc.MpcOptions(horizon=0.8), Disturbances(pushes=(Push(0.3, np.array([0, 80.0, 0])),)))
    assert closed.fell
    task = closed.trajectory().task
    assert task is not None and not task.done
    assert task.reasons[0].startswith(f"the robot fell at t = {closed.fall_time:.2f} s (uncatchable: ")
    assert any("push rows at t = 0.3 s" in w for w in task.warnings)


@pytest.mark.slow
def test_push_rows_are_named_and_other_unbalanced_rows_make_the_task_not_done() -> None:
    """walk, aqp, 15 N s forward at 1.6 s: it survives, and the rows the check finds unbalanced split into
    the push rows (warnings, not counted) and the others, whose times are exactly those of the reason."""
    scenario = builtin("walk")
    closed = mpc.run(scenario, mpc.MpcOptions(), Disturbances(pushes=(Push(1.6, np.array([15.0, 0, 0])),)))
    assert not closed.fell
    trajectory = closed.trajectory()
    report = check_balance(scenario, trajectory)
    others = report.times[report.failing & ~push_rows(trajectory)]
    task = trajectory.task
    assert task is not None
    assert len(others)  # measured: 5 rows (t = 2.7, 3.5-3.8 s), the plant realising every command there
    listed = [r for r in task.reasons if r.startswith("not balanced outside the push periods")]
    assert len(listed) == 1 and not task.done
    shown = re.search(r"at t = ([\d., ]+) s", listed[0])
    assert shown is not None
    assert [float(t) for t in shown.group(1).split(", ")] == pytest.approx(list(others[:8]))


@pytest.mark.slow
@pytest.mark.parametrize("method", ["aqp", "fppsca"])
@pytest.mark.parametrize("name", ["walk", "walk-hand"])
def test_undisturbed_walks_in_closed_loop_are_done(name: str, method: str) -> None:
    """The built-in walks, undisturbed, in closed loop with either method: survived, every row balanced,
    capturable by a certificate the check accepts, within the tolerance of the target: done."""
    scenario = builtin(name)
    trajectory = mpc.run(scenario, mpc.MpcOptions(method=method)).trajectory()
    assert trajectory.task is not None and trajectory.task.done, trajectory.task
    assert trajectory.terminal is not None and trajectory.terminal.stop is not None
    assert check_stop(scenario, trajectory, trajectory.terminal.stop).valid


@pytest.mark.slow
def test_cli_mpc_exits_0_only_when_done(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`baloco mpc walk` (undisturbed) exits 0 with `task: done`; the issue's `--push 2.0:0,-60,0` falls and
    exits 3 with the fall as the reason."""
    assert main(["mpc", "walk", "--quiet", "--out", str(tmp_path / "a.json")]) == 0
    assert "  task: done" in capsys.readouterr().out.splitlines()
    assert main(["mpc", "walk", "--quiet", "--push", "2.0:0,-60,0", "--out", str(tmp_path / "b.json")]) == 3
    out = capsys.readouterr().out
    assert "FELL at t = 2.04 s" in out and "- the robot fell at t = 2.04 s (uncatchable: " in out


def test_the_fall_message_gives_the_criterion_and_its_numbers() -> None:
    """A CoM 0.4 mm past the front edge of the walk's last feet, moving forward at 0.3 m/s, is uncatchable
    and the message says 0.4 mm and 0.3 m/s (it said "0 mm" before); a CoM 0.25 m above the feet (half the
    initial 0.6 m is 0.3 m) is a collapse and the message gives both heights."""
    walk = builtin("walk")
    front = float(walk.contact_sets[-1].points[:, 0].max())
    reason = Plant(walk).fall_check(4.4, np.array([front + 4e-4, 0.0, 0.6]), np.array([0.3, 0.0, 0.0]))
    assert reason.startswith("uncatchable: ")
    assert "0.4 mm outside" in reason and "0.3 m/s" in reason
    reason = Plant(walk).fall_check(4.4, np.array([0.85, 0.0, 0.25]), np.zeros(3))
    assert reason.startswith("collapse: ") and "0.250 m" in reason and "0.300 m" in reason


def test_max_acceleration_bounds_the_rows_but_not_the_push_rows() -> None:
    """The short step's closed loop judged with max_acceleration just below its largest |a|_inf row is not
    done, naming max_acceleration; a push declared in that row's period exempts it (its acceleration holds
    the impulse)."""
    trajectory = short_closed_loop()
    peak = np.abs(trajectory.com_acceleration).max(axis=1)
    row = int(np.argmax(peak))
    tight = replace(short(), max_acceleration=float(peak[row]) * 0.99)
    assert int(np.count_nonzero(peak > tight.max_acceleration * (1 + 1e-6))) == 1  # that row only
    task = closed_loop_task(tight, trajectory)
    assert not task.done and any(r.startswith("|a| exceeds max_acceleration") for r in task.reasons), task.reasons
    block = trajectory.details.closed_loop
    assert block is not None
    pushed = replace(block, pushes=(Push(float(trajectory.t[row]) + 0.01, np.zeros(3)),))
    exempt = trajectory.with_(details=replace(trajectory.details, closed_loop=pushed))
    assert not any(r.startswith("|a| exceeds") for r in closed_loop_task(tight, exempt).reasons)


@pytest.mark.slow
def test_cli_check_judges_a_closed_loop_file_by_the_closed_loop_task(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """`baloco check` of the files `baloco mpc` wrote agrees with mpc's exit code: the survivor of a 20 N s
    side push on walk-hand is done (its push row named, not counted), the 60 N s fall on walk is not, with the
    fall as its reason."""
    survived, fell = tmp_path / "survived.json", tmp_path / "fell.json"
    assert main(["mpc", "walk-hand", "--quiet", "--push", "2.25:0,-20,0", "--out", str(survived)]) == 0
    assert main(["mpc", "walk", "--quiet", "--push", "2.0:0,-60,0", "--out", str(fell)]) == 3
    capsys.readouterr()
    assert main(["check", "walk-hand", str(survived)]) == 0
    assert "  task: done" in capsys.readouterr().out.splitlines()
    assert main(["check", "walk", str(fell)]) == 3
    assert "- the robot fell at t = 2.04 s" in capsys.readouterr().out
