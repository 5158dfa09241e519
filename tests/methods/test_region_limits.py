"""CoM limits anchored to a contact phase move with a foothold aqp chooses inside its region (robot-free:
hand-made anchored :class:`ComLimits`; Romeo's anchors where the robot extra is installed)."""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import baloco
from baloco.exceptions import OptionError
from baloco.methods.aqp.problem import build
from baloco.methods.aqp.regions import moved, region_terms
from baloco.model import ComConstraint, ComLimits, Scenario, parse_scenario
from builders import examples

REACH = 0.11  # [m] the left foot may be at most this far left of the CoM: p_y - y <= REACH
RIGHT_REACH = 0.155  # [m] the CoM at most this far left of the fixed right foot (y <= 0.005 at y_right = -0.15)
LEFT_REGION = [[0.1, 0.25, 0.0], [-0.1, 0.25, 0.0], [-0.1, 0.05, 0.0], [0.1, 0.05, 0.0]]  # 20 x 20 cm
FOOT = [0.12, 0.08]


def scenario_data() -> dict[str, Any]:
    """Double support, the left foot in a 20 x 20 cm region centred 0.15 m left, the right foot fixed at
    y = -0.15 m; the CoM moves 5 cm forward at 0.6 m."""
    return {
        "name": "anchored",
        "robot": {"mass": 30.0},
        "timing": {"dt": 0.1, "duration": 1.0},
        "com": {
            "initial_position": [0.0, 0.0, 0.6],
            "final_position": [0.05, 0.0, 0.6],
            "final_velocity": [0.0, 0.0, 0.0],
            "max_acceleration": 5.0,
        },
        "contacts": [
            {
                "name": "left_foot",
                "shape": {"rectangle": FOOT},
                "friction": 0.8,
                "phases": [{"start": 0.0, "region": copy.deepcopy(LEFT_REGION), "region_margin": 0.01}],
            },
            {
                "name": "right_foot",
                "shape": {"rectangle": FOOT},
                "friction": 0.8,
                "phases": [{"start": 0.0, "position": [0.0, -0.15, 0.0]}],
            },
        ],
    }


def reach_limits(scenario: Scenario, anchored: bool) -> ComLimits:
    """At every sample: p_left_y - y <= REACH (anchored to the left foot's phase when ``anchored``) and
    y - p_right_y <= RIGHT_REACH (anchored to the fixed right foot), bounds built at the default positions."""
    left = scenario.positions["left_foot"][0]
    rows = np.array([[0.0, -1.0, 0.0], [0.0, 1.0, 0.0]])
    bounds = np.array([REACH - left[1], RIGHT_REACH - 0.15])
    anchors = (("left_foot", 0), ("right_foot", 0)) if anchored else ()
    return ComLimits.of([ComConstraint(rows, bounds, anchors)] * (scenario.num_intervals + 1), "reach")


def test_an_anchored_limit_follows_the_chosen_foothold() -> None:
    """With the left foot's reach anchored to its phase, aqp's plan is done with the foot moved to within REACH
    of every free CoM sample (p_y - y_i <= REACH from the recorded position, which the default 0.15 m cannot
    meet with y_i <= 0.005 m); with the same rows unanchored (the foot's reach fixed at the default) it is not."""
    scenario = parse_scenario(scenario_data())
    plan = baloco.solve(scenario, "aqp", limits=reach_limits(scenario, anchored=True))
    assert plan.task is not None and plan.task.done, plan.task
    assert plan.contact_positions is not None
    chosen = plan.contact_positions["left_foot"][0]
    free = plan.com[1:-1]
    assert np.all(chosen[1] - free[:, 1] <= REACH + 1e-6), (chosen, free[:, 1])
    assert np.all(free[:, 1] <= RIGHT_REACH - 0.15 + 1e-6)
    assert chosen[1] <= REACH + RIGHT_REACH - 0.15 + 1e-6 < scenario.positions["left_foot"][0][1]
    fixed = baloco.solve(scenario, "aqp", limits=reach_limits(scenario, anchored=False))
    assert fixed.task is not None and not fixed.task.done


@settings(max_examples=examples(20), deadline=None)
@given(st.floats(-0.03, 0.03), st.floats(0.10, 0.20))
def test_moved_shifts_each_anchored_bound_by_its_row_times_the_displacement(x: float, y: float) -> None:
    """With the left foothold at (x, y), every limit row anchored to it has its bound shifted by a . (p - p0),
    p - p0 the foothold's displacement from its default; the rows anchored to the fixed right foot keep theirs."""
    scenario = parse_scenario(scenario_data())
    limits = reach_limits(scenario, anchored=True)
    problem = build(scenario).with_limits(limits)
    terms = region_terms(problem)
    assert terms is not None
    hold = terms.phases[0].foothold
    target = np.array([x, y, 0.0])
    at = moved(problem, terms, hold.coordinates(target)[None, :])
    displacement = target - scenario.positions["left_foot"][0]
    left = problem.limit_normals[:, 1] < 0  # the rows -y <= ..., anchored to the left foot
    expected = problem.limit_bounds + np.where(left, problem.limit_normals @ displacement, 0.0)
    np.testing.assert_allclose(at.limit_bounds, expected, atol=1e-12)


def test_anchors_must_be_one_per_row() -> None:
    """Two rows with one anchor are not a constraint: the option names com_limits."""
    with pytest.raises(OptionError, match="com_limits"):
        ComConstraint(np.zeros((2, 3)), np.zeros(2), (("left_foot", 0),))


@pytest.mark.parametrize("anchor", [5, ("left_foot",), (0, "left_foot")])
def test_an_anchor_that_is_not_a_contact_phase_is_rejected(anchor: object) -> None:
    """An anchor must be None or a (contact name, phase index) pair: anything else names com_limits."""
    with pytest.raises(OptionError, match="com_limits"):
        ComConstraint(np.zeros((1, 3)), np.zeros(1), (anchor,))  # type: ignore[arg-type]


def test_stacked_anchors_follow_the_stacked_rows() -> None:
    """The stacked anchors line up with the stacked rows: None for a sample without anchors."""
    a = ComConstraint(np.eye(3)[:2], np.zeros(2), (("left_foot", 0), None))
    b = ComConstraint(np.eye(3)[:1], np.zeros(1))
    samples, _, _ = ComLimits.of([a, b, a]).stacked()
    anchors = ComLimits.of([a, b, a]).stacked_anchors()
    assert len(anchors) == len(samples)
    assert anchors == (("left_foot", 0), None, None, ("left_foot", 0), None)
