"""The balance margin of the scenario format (``balance.margin``): reading, writing, defaults and the margin
contacts the planners use."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from baloco.exceptions import ScenarioError
from baloco.model import load_scenario, parse_scenario, save_scenario
from baloco.model.margin import DEFAULT_MARGIN, NO_MARGIN, BalanceMargin
from builders import examples, foot, point_contact, scenario_data


def _data(margin: Any = None, **extra: Any) -> dict[str, Any]:
    data = scenario_data(
        [foot("left_foot", (0.0, 0.1, 0.0)), point_contact("hand", (0.3, 0.0, 1.0), normal=(-1, 0, 0), friction=0.5)],
        final_position=(0.0, 0.0, 0.6),
        **extra,
    )
    if margin is not None:
        data["balance"] = {"margin": margin}
    return data


def test_margin_round_trips_through_a_file(tmp_path: Path) -> None:
    """A scenario with ``balance.margin`` written and read back is equal to it, margin included."""
    scenario = parse_scenario(_data({"cop": 0.2, "friction_angle": 0.03}))
    assert scenario.balance_margin == BalanceMargin(0.2, 0.03)
    again = load_scenario(save_scenario(scenario, tmp_path / "s.yaml"))
    assert again == scenario
    assert again.balance_margin == BalanceMargin(0.2, 0.03)


def test_scenario_without_margin_round_trips_without_one(tmp_path: Path) -> None:
    """A scenario that gives no margin is written without ``balance`` and reads back with none given."""
    scenario = parse_scenario(_data())
    path = save_scenario(scenario, tmp_path / "s.yaml")
    assert "balance" not in path.read_text()
    assert load_scenario(path).balance_margin is None


def test_missing_members_are_zero() -> None:
    """A margin that names only ``cop`` keeps forces anywhere in their cones (friction_angle 0), and ``{}``
    is no margin at all."""
    assert parse_scenario(_data({"cop": 0.1})).margin == BalanceMargin(0.1, 0.0)
    assert parse_scenario(_data({})).margin.is_zero


@pytest.mark.parametrize(
    ("margin", "key", "words"),
    [
        ({"cop": 1.0}, "balance.margin.cop", "below 1"),
        ({"cop": -0.1}, "balance.margin.cop", "[0, 1]"),
        ({"cop": "wide"}, "balance.margin.cop", "number"),
        ({"friction_angle": 0.5}, "balance.margin.friction_angle", "atan(mu) = 0.4636 rad of contacts[1].friction"),
        ({"friction_angle": -0.01}, "balance.margin.friction_angle", "number"),
        ({"cop": 0.1, "angle": 0.1}, "balance.margin.angle", "unknown key"),
        (0.15, "balance.margin", "cop, friction_angle"),
    ],
)
def test_bad_margins_name_their_key(margin: Any, key: str, words: str) -> None:
    """A bad margin is refused at its key path, saying what was expected (the hand's mu = 0.5 allows
    angles below atan(0.5) = 0.4636 rad)."""
    with pytest.raises(ScenarioError) as raised:
        parse_scenario(_data(margin), source="s.yaml")
    assert raised.value.source == "s.yaml"
    assert raised.value.key == key
    assert words in raised.value.expected


def test_null_margin_is_refused_with_the_way_to_turn_it_off() -> None:
    """``margin: null`` is not the format's way to turn the margin off; the error says which is."""
    data = _data()
    data["balance"] = {"margin": None}
    with pytest.raises(ScenarioError) as raised:
        parse_scenario(data)
    assert raised.value.key == "balance.margin"
    assert "{cop: 0, friction_angle: 0}" in raised.value.expected


def test_default_margin_only_with_a_robot() -> None:
    """Without ``balance.margin`` a scenario plans with no margin, one that names a robot with the documented
    default; an explicit zero margin turns it off, and then the planners use the real contact sets."""
    assert parse_scenario(_data()).margin is NO_MARGIN
    romeo = load_scenario("walk-romeo")
    assert romeo.balance_margin is None and romeo.margin == DEFAULT_MARGIN
    off = romeo.with_margin(BalanceMargin(0.0, 0.0))
    assert off.margin.is_zero
    assert off.planner_contact_sets is off.contact_sets
    assert off.planner_stacked_contacts is off.stacked_contacts


def test_margin_contacts_of_a_rectangle_and_a_point() -> None:
    """The planners' foot is the rectangle of half-sizes (1 - cop) times the real ones about the same centre,
    with mu reduced to tan(atan(mu) - angle); the point hand keeps its point and gets the friction margin."""
    scenario = parse_scenario(_data({"cop": 0.25, "friction_angle": 0.1}))
    real, planned = scenario.contact_sets[0], scenario.planner_contact_sets[0]
    foot_points = real.support_index == 0
    centre = real.supports[0].position
    assert np.allclose(planned.points[foot_points] - centre, 0.75 * (real.points[foot_points] - centre))
    assert np.allclose(planned.points[~foot_points], real.points[~foot_points])
    assert np.allclose(planned.friction[foot_points], math.tan(math.atan(0.8) - 0.1))
    assert np.allclose(planned.friction[~foot_points], math.tan(math.atan(0.5) - 0.1))


def test_grasps_keep_their_contact() -> None:
    """A grasp is planned as it is: it pulls, with no cone to keep a force inside."""
    hand = point_contact("hand", (0.3, 0.0, 1.0), normal=(-1, 0, 0))
    hand.update(max_force=100.0, grasp=True)
    data = scenario_data([foot("left_foot", (0.0, 0.1, 0.0)), hand], final_position=(0.0, 0.0, 0.6))
    data["balance"] = {"margin": {"cop": 0.2, "friction_angle": 0.05}}
    scenario = parse_scenario(data)
    assert scenario.planner_contact_sets[0].supports[1] == scenario.contact_sets[0].supports[1]


@settings(max_examples=examples(60), deadline=None)
@given(
    cop=st.floats(0.0, 0.95),
    weights=st.lists(st.floats(0.0, 100.0), min_size=4, max_size=4),
    com=st.tuples(st.floats(-0.5, 0.5), st.floats(-0.5, 0.5), st.floats(0.1, 1.0)),
)
def test_multipliers_on_the_real_corners_exert_the_same_force(
    cop: float, weights: list[float], com: tuple[float, float, float]
) -> None:
    """Multipliers of the margin corners written on the real corners are non-negative and exert the same
    force, sum alpha'_j (x - c'_j) = sum alpha_j (x - c_j), and their centre of pressure (the weighted mean of
    the corners) lies in the margin rectangle."""
    margin = BalanceMargin(cop, 0.0)
    scenario = parse_scenario(_data()).with_margin(margin)
    real, planned = scenario.contact_sets[0], scenario.planner_contact_sets[0]
    planned_alpha = np.array([*weights, 0.0])
    alpha = margin.multipliers(real, planned_alpha)
    x = np.array(com)
    assert np.all(alpha >= 0)
    assert np.allclose(alpha @ (x - real.points), planned_alpha @ (x - planned.points), atol=1e-9)
    if sum(weights) > 1e-6:
        pressure = alpha[:4] @ real.points[:4] / alpha[:4].sum() - real.supports[0].position
        half = np.array(real.supports[0].size) / 2
        assert np.all(np.abs(real.supports[0].axes @ pressure) <= (1 - cop) * half + 1e-9)


def test_default_margin_must_fit_the_friction_too() -> None:
    """A robot scenario whose contact has mu = 0.04 (atan 0.04 < the default's 0.05 rad) is refused at
    ``balance.margin.friction_angle``, saying the default applied and how to choose another."""
    data = scenario_data([foot("left_foot", (0.0, 0.1, 0.0), friction=0.04)], final_position=(0.0, 0.0, 0.6))
    data["robot"]["model"] = "romeo"
    with pytest.raises(ScenarioError) as raised:
        parse_scenario(data)
    assert raised.value.key == "balance.margin.friction_angle"
    assert "the default of a scenario that names a robot" in raised.value.expected
    data["balance"] = {"margin": {"cop": 0.15, "friction_angle": 0.01}}
    assert parse_scenario(data).margin == BalanceMargin(0.15, 0.01)
