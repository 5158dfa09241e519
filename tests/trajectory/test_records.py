"""Trajectory records: the verdict is the independent check's, set whole; the file format is stable."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import baloco
from baloco.balance import check_balance, judge, task_verdict
from baloco.model import Scenario
from baloco.trajectory import Status, Task, Terminal, Trajectory, Verdict
from builders import builtin, examples


@pytest.fixture(scope="module")
def walk() -> tuple[Scenario, Trajectory]:
    scenario = builtin("walk")
    return scenario, baloco.solve(scenario)


FORGED = Verdict(
    status=Status.BALANCED,
    max_residual=0.0,
    unbalanced_times=(),
    residuals=None,
    task=Task(True),
    terminal=Terminal(False, None, "forged"),
)


@settings(max_examples=examples(25), deadline=None)
@given(st.integers(0, 10**6), st.lists(st.floats(-8.0, 8.0), min_size=3, max_size=3))
def test_judged_verdict_is_the_check_of_the_rows(
    walk: tuple[Scenario, Trajectory], row: int, kick: list[float]
) -> None:
    """judge replaces any verdict by the check's: status, residuals, failing times and task equal
    check_balance and task_verdict of the same rows (one acceleration row kicked, the rows re-integrated
    so that they stay consistent); only the certificate the plan carries is kept."""
    scenario, plan = walk
    acceleration = plan.com_acceleration.copy()
    acceleration[row % len(acceleration)] += kick
    velocity = np.vstack([plan.com_velocity[0], plan.com_velocity[0] + np.cumsum(acceleration * plan.dt, axis=0)])
    com = np.vstack([plan.com[0], plan.com[0] + np.cumsum(velocity[1:] * plan.dt, axis=0)])
    rows = plan.with_(com=com, com_velocity=velocity, com_acceleration=acceleration).with_verdict(FORGED)
    judged = judge(scenario, rows)
    report = check_balance(scenario, rows)
    verdict = judged.verdict
    assert verdict.status is (Status.BALANCED if report.balanced else Status.NOT_BALANCED)
    assert judged.is_balanced == report.balanced and judged.status is verdict.status
    assert list(verdict.unbalanced_times) == report.unbalanced_times
    assert verdict.max_residual == report.max_residual == judged.max_residual
    assert verdict.residuals is not None
    np.testing.assert_array_equal(verdict.residuals, report.residuals)
    assert verdict.task == task_verdict(scenario, judged, report, warn=False) == judged.task
    assert verdict.terminal is FORGED.terminal is judged.terminal


def test_judging_keeps_the_plan_and_its_history(walk: tuple[Scenario, Trajectory]) -> None:
    """Judging a judged plan again changes neither its rows, nor its solver history, nor its verdict's
    numbers (the check is deterministic and reads only the rows)."""
    scenario, plan = walk
    again = judge(scenario, plan)
    for key in ("t", "com", "com_velocity", "com_acceleration"):
        np.testing.assert_array_equal(getattr(again, key), getattr(plan, key))
    assert again.solver == plan.solver and again.contact_names == plan.contact_names
    assert again.status is plan.status and again.max_residual == plan.max_residual
    assert again.verdict.unbalanced_times == plan.verdict.unbalanced_times


@pytest.mark.parametrize(
    ("name", "method"),
    [
        ("walk-hand", "aqp"),
        ("walk-footholds", "aqp"),
        pytest.param("stepping-stones", "aqp", marks=pytest.mark.slow),  # its solve takes ~1.4 s
        ("fpp-walk", "fppsca"),
    ],
)
def test_a_saved_plan_loads_and_saves_to_the_same_bytes(tmp_path: Path, name: str, method: str) -> None:
    """save, load, save writes the same file, byte for byte, for a grasp plan, plans with chosen
    footholds (contact_positions) and a jerk plan: loading loses nothing the writer writes."""
    first, second = tmp_path / "first.json", tmp_path / "second.json"
    baloco.solve(builtin(name), method=method).save(first)
    Trajectory.load(first).save(second)
    assert second.read_bytes() == first.read_bytes()


@given(
    st.sampled_from(list(Status)),
    st.one_of(st.floats(0.0, 1e3), st.just(math.nan)),
    st.booleans(),
)
def test_the_shortcuts_read_the_verdict(status: Status, residual: float, done: bool) -> None:
    """status, max_residual, task, terminal and is_balanced are the verdict's own values, whatever it is."""
    scenario = builtin("walk")
    k = scenario.num_intervals
    plan = Trajectory.planned(
        scenario,
        "hand",
        baloco.Discretization.FINITE_DIFFERENCE,
        np.tile(scenario.initial_position, (k + 1, 1)),
        np.zeros((k + 1, 3)),
        np.zeros((k, 3)),
        [np.zeros(s.size) for s in scenario.contact_sets[:k]],
    )
    assert plan.status is Status.NOT_BALANCED and math.isnan(plan.max_residual) and plan.task is None  # not judged
    verdict = Verdict(status=status, max_residual=residual, task=Task(done), terminal=Terminal(False, None))
    judged = plan.with_verdict(verdict)
    assert judged.status is status and judged.is_balanced == (status is Status.BALANCED)
    assert judged.max_residual is residual and judged.task is verdict.task and judged.terminal is verdict.terminal
