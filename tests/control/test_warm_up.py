"""The controller's warm-up: a process's first controller of a method plans its first windows once, discarded."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from baloco.control import controller, mpc
from baloco.model import Scenario, with_foothold_regions
from baloco.trajectory import Trajectory
from builders import builtin


def planned(scenario: Scenario, options: mpc.MpcOptions, warmed: set[str]) -> tuple[mpc.ClosedLoop, float]:
    """A closed loop of ``scenario`` whose controller starts in a process that has warmed up ``warmed``, and the
    seconds its controller spent before its first period."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(controller, "WARMED", set(warmed))
        run = mpc.start(scenario, options)
        return run.finish(), run.controller.load_seconds


def same_plans(first: mpc.ClosedLoop, second: mpc.ClosedLoop) -> bool:
    """Whether both loops planned the same windows and moved the plant the same, bit for bit."""
    plans = [(p.plan, q.plan) for p, q in zip(first.periods, second.periods, strict=True)]
    return np.array_equal(first.true_com, second.true_com) and all(
        a is not None
        and b is not None
        and a.trajectory is not None
        and b.trajectory is not None
        and np.array_equal(a.trajectory.com, b.trajectory.com)
        and np.array_equal(a.trajectory.com_acceleration, b.trajectory.com_acceleration)
        and a.subproblems == b.subproblems
        for a, b in plans
    )


@pytest.mark.parametrize(
    ("scenario", "method"),
    [
        pytest.param(builtin("walk"), "fppsca", id="walk-fppsca", marks=pytest.mark.slow),
        pytest.param(with_foothold_regions(builtin("walk"), 1.6), "aqp", id="walk-regions-aqp"),
    ],
)
def test_the_warm_up_changes_no_plan(scenario: Scenario, method: str) -> None:
    """A closed loop whose controller warmed up first (its process had not planned this method's windows) plans
    every window and moves the plant exactly as one whose controller skipped it (the process had), bit for bit:
    the warm-up's plans, footholds chosen and caches leave no trace in the periods (aqp's region walk: the
    footholds chosen during the warm-up are not the controller's)."""
    options = mpc.MpcOptions(method=method)
    warmed, waited = planned(scenario, options, set())
    skipped, _ = planned(scenario, options, {method})
    assert waited > 0
    assert same_plans(warmed, skipped)


def test_only_a_processs_first_controller_of_a_method_warms_up(monkeypatch: pytest.MonkeyPatch) -> None:
    """The first controller of a method plans WARM_UP_PERIODS windows before its first period (none of them its
    own: it has no previous plan, no chosen foothold), a second one of the same method none."""
    monkeypatch.setattr(controller, "WARMED", set())
    calls: list[float] = []
    solve = controller.solve

    def counted(window: Scenario, **kwargs: Any) -> Trajectory:
        calls.append(window.duration)
        return solve(window, **kwargs)

    monkeypatch.setattr(controller, "solve", counted)
    first = mpc.Controller(builtin("walk"), mpc.MpcOptions(method="aqp"))
    assert len(calls) == mpc.WARM_UP_PERIODS
    assert first.previous is None and first.chosen == {} and "aqp" in controller.WARMED
    mpc.Controller(builtin("walk"), mpc.MpcOptions(method="aqp"))
    assert len(calls) == mpc.WARM_UP_PERIODS
