"""The CoM's initial height that scales the controller's min_height: read from the contacts at t = 0 alone."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
import pytest

from baloco.control import controller, mpc
from baloco.control.plant import State
from baloco.exceptions import BalocoError
from baloco.methods import WindowRequest
from baloco.model import Scenario, builtin_names
from builders import builtin


@pytest.mark.parametrize("name", builtin_names())
def test_initial_height_is_that_of_the_first_samples_contact_set(name: str) -> None:
    """On every built-in, initial_height is the initial CoM's height above the lowest point of the first
    sample's contact set (contact_sets[0], computed independently here), along -g."""
    scenario = builtin(name)
    points = builtin(name).contact_sets[0].points
    up = -scenario.gravity / np.linalg.norm(scenario.gravity)
    expected = float(scenario.initial_position @ up - np.min(points @ up)) if len(points) else 0.0
    assert mpc.initial_height(scenario) == expected


def test_each_window_asks_for_its_scenarios_height_computed_once_per_scenario(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every window asks the method for min_height = min_height_ratio x the initial height of the scenario it is
    cut from: the height is computed once for a scenario, and afresh (its new value) when the scenario changes."""
    heights: list[Scenario] = []
    asked: list[float] = []

    def counted(scenario: Scenario) -> float:
        heights.append(scenario)
        return mpc.initial_height(scenario)

    walk = builtin("walk")
    options = mpc.MpcOptions(method="aqp")
    planner = controller.Controller(walk, options)

    def window_options(request: WindowRequest) -> dict[str, float]:
        asked.append(request.min_height)
        return {}

    method = replace(planner.method, window_options=window_options)
    monkeypatch.setattr(controller, "initial_height", counted)
    monkeypatch.setattr(controller.Controller, "method", property(lambda self: method))
    monkeypatch.setattr(controller, "solve", lambda *args, **kwargs: _unsolved())
    state = State(0.0, walk.initial_position, walk.initial_velocity, np.zeros(3))
    for _ in range(3):
        planner.plan(state)
    assert heights == [planner.scenario]
    assert asked == [options.min_height_ratio * mpc.initial_height(walk)] * 3
    raised = replace(walk, initial_position=walk.initial_position + np.array([0.0, 0.0, 0.1]))
    planner.scenario = planner.original = raised
    planner.plan(state)
    assert len(heights) == 2 and heights[-1] is raised
    assert asked[-1] == pytest.approx(options.min_height_ratio * (mpc.initial_height(walk) + 0.1), abs=1e-12)


def _unsolved() -> Any:
    raise BalocoError("no plan in this test")
