"""Tests of the window scenario :func:`~baloco.control.window.cut_window` builds without validating again what
it takes from a valid scenario (:func:`~baloco.model.scenario.cut_scenario`)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from baloco.control.plant import State
from baloco.control.window import cut_window
from baloco.exceptions import ScenarioError
from baloco.model import Scenario, builtin_names, load_scenario
from baloco.model.builder import foot
from baloco.model.scenario import cut_scenario


def at_rest(scenario: Scenario, t: float) -> State:
    acceleration = np.zeros(3) if scenario.initial_acceleration is None else scenario.initial_acceleration
    return State(t, scenario.initial_position, scenario.initial_velocity, acceleration)


def validated(window: Scenario) -> Scenario:
    """``window``'s fields given to :class:`Scenario` afresh: validated by every rule of a scenario."""
    fields = {f.name: getattr(window, f.name) for f in dataclasses.fields(Scenario)}
    contacts = tuple(dataclasses.replace(contact) for contact in window.contacts)
    return Scenario(**{**fields, "contacts": contacts})


@pytest.mark.parametrize("name", builtin_names())
def test_a_window_is_the_scenario_its_fields_validated_afresh_make(name: str) -> None:
    """Every window of a built-in scenario (starts over its duration and past it, feet shrunk or not, touch-downs
    delayed or not) equals the scenario its fields make when validated by every rule, contact by contact
    with the same listed phases and footholds, and has the same contact sets."""
    scenario = load_scenario(name)
    starts = np.arange(0.0, scenario.duration + 0.5, 3 * scenario.dt)
    for start in starts:
        for margin, delay in ((0.0, 0.0), (0.01, scenario.dt)):
            window = cut_window(scenario, float(start), 1.6, at_rest(scenario, float(start)), margin, True, delay)
            fresh = validated(window)
            assert window == fresh
            for mine, theirs in zip(window.contacts, fresh.contacts, strict=True):
                assert mine.listed == theirs.listed
                assert [hold is None for hold in mine.footholds] == [hold is None for hold in theirs.footholds]
                for hold, other in zip(mine.footholds, theirs.footholds, strict=True):
                    if hold is not None and other is not None:
                        np.testing.assert_array_equal(hold.centre, other.centre)
                        np.testing.assert_array_equal(hold.b, other.b)
            for mine_set, theirs_set in zip(window.contact_sets, fresh.contact_sets, strict=True):
                assert mine_set.names == theirs_set.names
                np.testing.assert_array_equal(mine_set.points, theirs_set.points)


@pytest.mark.parametrize("key", ["initial_position", "initial_velocity", "initial_acceleration"])
def test_a_bad_state_is_refused_as_a_scenario_built_afresh_refuses_it(key: str) -> None:
    """A window from a state with a NaN raises the ScenarioError (source, key, text) a scenario built with that
    state raises."""
    scenario = load_scenario("walk")
    state = at_rest(scenario, 0.3)
    bad = dataclasses.replace(state, **{key.removeprefix("initial_"): np.array([0.0, math.nan, 0.0])})
    with pytest.raises(ScenarioError) as expected:
        dataclasses.replace(scenario, **{key: np.array([0.0, math.nan, 0.0])})
    with pytest.raises(ScenarioError) as raised:
        cut_window(scenario, 0.3, 1.6, bad)
    assert str(raised.value) == str(expected.value)
    assert raised.value.key == f"com.{key}[1]"


def test_a_delayed_touch_down_covering_no_sample_is_refused_as_a_scenario_refuses_it() -> None:
    """A phase the touch-down delay leaves covering no sample (made at 0.85 s, broken at 0.98 s, delayed by dt =
    0.1 s) is refused at its start, as a scenario given that phase is."""
    left = foot("left").phase(0.0, position=(0.0, 0.1, 0.0))
    right = foot("right").phase(0.0, 0.5, position=(0.0, -0.1, 0.0)).phase(0.85, 0.98, position=(0.2, -0.1, 0.0))
    scenario = Scenario.build(mass=40.0, dt=0.1, duration=2.0, com=(0.0, 0.0, 0.8), contacts=[left, right])
    with pytest.raises(ScenarioError) as raised:
        cut_window(scenario, 0.0, 1.6, at_rest(scenario, 0.0), touch_down_delay=0.1)
    assert raised.value.key == "contacts[1].phases[1].start"
    late = right.with_phases([right.phases[0], dataclasses.replace(right.phases[1], start=0.95)])
    with pytest.raises(ScenarioError) as expected:
        Scenario.build(mass=40.0, dt=0.1, duration=1.6, com=(0.0, 0.0, 0.8), contacts=[left, late])
    assert raised.value.expected == expected.value.expected


def test_a_cut_changes_only_what_a_cut_changes() -> None:
    """A change a cut does not make (the mass) is refused."""
    with pytest.raises(TypeError, match="mass"):
        cut_scenario(load_scenario("walk"), mass=10.0)
