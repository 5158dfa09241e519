"""Oracles for the optimality study's seeded random scenarios (:mod:`baloco.studies.bench.random_scenarios`)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baloco.model import parse_scenario, scenario_mapping
from baloco.studies.bench.random_scenarios import random_scenarios

GRAVITY = 9.81


def test_random_scenarios_are_the_same_for_a_seed_and_differ_across_seeds() -> None:
    """Two draws with one seed give identical mappings; another seed gives other scenarios."""
    first, again, other = random_scenarios(12, seed=3), random_scenarios(12, seed=3), random_scenarios(12, seed=4)
    assert [r.mapping for r in first] == [r.mapping for r in again]
    assert [r.mapping for r in first] != [r.mapping for r in other]


def test_random_scenarios_are_valid_and_survive_a_write_read_round_trip() -> None:
    """Every random scenario parses, stays within dt 0.1 s and 4 s, and reads back identically once written."""
    for drawn in random_scenarios():
        scenario = drawn.scenario()
        assert scenario.dt == pytest.approx(0.1) and scenario.duration <= 4.0 + 1e-9
        written = scenario_mapping(scenario)
        reread = parse_scenario(written, source="<round trip>")
        assert scenario_mapping(reread) == written
        assert np.allclose(reread.stacked_contacts.points, scenario.stacked_contacts.points)


def test_infeasible_random_scenarios_meet_their_stated_condition() -> None:
    """Each infeasible-by-construction scenario meets its condition, recomputed from the parsed scenario."""
    drawn = random_scenarios()
    kinds = {r.kind for r in drawn if r.infeasible_for}
    assert kinds == {"slippery", "overstretched", "wall"}
    for r in drawn:
        scenario = r.scenario()
        if r.kind == "slippery":  # from rest, |a_horizontal| <= mu (|g| + a_max): x_K - x_0 <= that dt^2 K (K+1) / 2
            mu = max(c.friction or math.inf for c in scenario.contacts)
            k = scenario.num_intervals
            reach = mu * (GRAVITY + scenario.max_acceleration) * scenario.dt**2 * k * (k + 1) / 2
            assert scenario.final_position is not None
            assert np.linalg.norm((scenario.final_position - scenario.initial_position)[:2]) > reach
        elif r.kind == "overstretched":
            left, right = (c.phases[0].position for c in scenario.contacts)
            assert np.linalg.norm(left - right) > 2 * max(c.reach or 0.0 for c in scenario.contacts)
        elif r.kind == "wall":
            (hand,) = scenario.contacts
            assert abs(hand.normal[2]) < 1e-12
            assert hand.friction is not None
            assert (GRAVITY - scenario.max_acceleration) / hand.friction > scenario.max_acceleration
