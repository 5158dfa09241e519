"""Free contact timing: a walk whose fixed timing cannot be done is done with its times chosen, judged by
the independent check on the scenario made at the chosen times."""

from __future__ import annotations

from typing import Any

import pytest
import yaml

from baloco import check_balance, solve
from baloco.model import Scenario, builtin_text, parse_scenario
from baloco.model.timing import with_phase_times


def landing(name: str, start: float | dict[str, float], far: bool = False) -> Scenario:
    """Built-in ``name`` with the right foot's second phase starting at ``start`` (a time or a range), and
    with ``far`` the left foot's middle step moved to x = 2.0 m."""
    data: dict[str, Any] = yaml.safe_load(builtin_text(name))
    data["contacts"][1]["phases"][1]["start"] = start
    if far:
        data["contacts"][0]["phases"][1]["position"] = [2.0, 0.1, 0.0]
    return parse_scenario(data, source=f"{name}-landing")


def checked_at_chosen_times(scenario: Scenario, method: str) -> None:
    """The free-timing plan is done; its times lie in the ranges; check_balance on the scenario made at those
    times (a fixed scenario, no ranges involved) passes every row."""
    plan = solve(scenario, method)
    assert plan.task is not None and plan.task.done, plan.task
    assert plan.contact_times is not None
    start = plan.contact_times["right_foot"][1][0]
    assert scenario.contact("right_foot").phases[1].start_range.contains(start)  # type: ignore[union-attr]
    fixed = with_phase_times(scenario, plan.contact_times)
    assert check_balance(fixed, plan).balanced


@pytest.mark.parametrize(
    ("name", "method"), [("walk", "aqp"), pytest.param("fpp-walk", "fppsca", marks=pytest.mark.slow)]
)
def test_a_late_landing_is_done_with_its_landing_free(name: str, method: str) -> None:
    """The right foot landing at 3.4 s, after the left foot lifts at 3.2 s, leaves a flight the bound on the
    acceleration cannot follow (not done); with the landing free in [3.0, 3.8] the plan is done."""
    fixed = solve(landing(name, 3.4), method)
    assert fixed.task is not None and not fixed.task.done
    checked_at_chosen_times(landing(name, {"min": 3.0, "max": 3.8}), method)


@pytest.mark.slow
def test_a_far_step_is_done_with_a_later_landing() -> None:
    """walk with the left foot's middle step at x = 2.0 m cannot be balanced with the right foot landing at
    2.6 s; with the landing free in [2.6, 3.1] aqp chooses a later one and the plan is done."""
    fixed = solve(landing("walk", 2.6, far=True))
    assert fixed.task is not None and not fixed.task.done
    checked_at_chosen_times(landing("walk", {"min": 2.6, "max": 3.1}, far=True), "aqp")


def test_a_chosen_time_outside_its_range_is_a_reason() -> None:
    """A plan made at 2.6 s judged against a scenario whose landing range is [3.0, 3.8] is not done, the
    reason naming contact_times and the range."""
    scenario = landing("walk", {"min": 3.0, "max": 3.8})
    plan = solve(landing("walk", 2.6)).with_(contact_times={"right_foot": ((0.0, 1.9), (2.6, None))})
    report = check_balance(scenario, plan)
    assert any("outside the scenario's range [3, 3.8]" in p for p in report.placement_problems)
