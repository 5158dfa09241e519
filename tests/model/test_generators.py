"""Oracles for the scenario generators of :mod:`baloco.model.generators`: long walks, stepping stones, foothold
regions."""

from __future__ import annotations

import numpy as np
import pytest

from baloco.exceptions import OptionError
from baloco.model import (
    Scenario,
    load_scenario,
    long_walk,
    stepping_stones,
    with_foothold_regions,
)
from baloco.model.generators.footholds import FOOTHOLD_REGION, next_footholds
from baloco.model.generators.stepping_stones import STONE

GRAVITY = 9.81


def region_walk(after: float = 1.6) -> Scenario:
    """walk with its foot phases after ``after`` [s] in the default foothold regions."""
    return with_foothold_regions(load_scenario("walk"), after)


# --- long walks ------------------------------------------------------------------------------------


def test_three_step_long_walk_is_walk() -> None:
    """long_walk(3) has walk's K = 45, its phases (times and positions) and its initial and final CoM."""
    generated, walk = long_walk(3), load_scenario("walk")
    assert generated.num_intervals == walk.num_intervals == 45
    for mine, theirs in zip(generated.contacts, walk.contacts, strict=True):
        assert mine.name == theirs.name
        for a, b in zip(mine.phases, theirs.phases, strict=True):
            assert (a.start, a.end) == (b.start, b.end)
            np.testing.assert_allclose(a.position, b.position, atol=1e-12)
    np.testing.assert_allclose(generated.initial_position, walk.initial_position)
    assert generated.final_position is not None and walk.final_position is not None
    np.testing.assert_allclose(generated.final_position, walk.final_position, atol=1e-12)


@pytest.mark.parametrize("steps", [1, 2, 7, 20])
def test_long_walk_has_six_plus_thirteen_samples_per_step(steps: int) -> None:
    """K = 6 + 13 steps at dt = 0.1 s (0.6 s of double support, then 0.7 s + 0.6 s per step)."""
    assert long_walk(steps).num_intervals == 6 + 13 * steps


@pytest.mark.parametrize("steps", [0, -1, 2.0, True])
def test_long_walk_refuses_a_step_count_that_is_not_a_positive_integer(steps: object) -> None:
    """A step count that is not a positive integer is an OptionError naming ``steps``."""
    with pytest.raises(OptionError) as info:
        long_walk(steps)  # type: ignore[arg-type]
    assert info.value.option == "steps"


# --- stepping stones -------------------------------------------------------------------------------


def test_stepping_stones_builtin_is_the_generated_walk() -> None:
    """The stepping-stones built-in has the generator's regions: 20 x 20 cm squares, one per stepped foothold."""
    builtin, generated = load_scenario("stepping-stones"), stepping_stones()
    assert len(builtin.free_phases) == len(generated.free_phases) == 4
    for a, b in zip(builtin.free_phases, generated.free_phases, strict=True):
        region = builtin.contacts[a.contact_index].phases[a.phase_index].region
        assert region is not None
        np.testing.assert_allclose(np.ptp(region.vertices, axis=0), [STONE, STONE, 0.0])
        np.testing.assert_allclose(a.foothold.centre, b.foothold.centre)


# --- foothold regions -----------------------------------------------------------------------------


def test_variant_regions_are_30_by_20_cm_centred_on_the_original_positions() -> None:
    """Each foot phase starting after the given time gets a 30 x 20 cm region centred on its original position."""
    walk, variant = load_scenario("walk"), region_walk()
    expected = {("right_foot", 1), ("left_foot", 2)}  # walk's foot phases starting after 1.6 s (2.6 s and 3.9 s)
    assert {(f.contact, f.listed) for f in variant.free_phases} == expected
    for free in variant.free_phases:
        region = variant.contact(free.contact).phases[free.phase_index].region
        assert region is not None and region.margin == 0.0
        original = walk.contact(free.contact).phases[free.phase_index].position
        np.testing.assert_allclose(np.ptp(region.vertices, axis=0), [*FOOTHOLD_REGION, 0.0], atol=1e-12)
        np.testing.assert_allclose(region.vertices.mean(axis=0), original, atol=1e-12)
        np.testing.assert_allclose(variant.positions[free.contact][free.listed], original, atol=1e-12)


def test_builtin_walk_footholds_is_the_variant() -> None:
    """The built-in walk-footholds has the regions and positions with_foothold_regions(walk, 1.6) gives."""
    builtin, variant = load_scenario("walk-footholds"), region_walk()
    for mine, theirs in zip(builtin.contacts, variant.contacts, strict=True):
        assert mine.name == theirs.name
        for a, b in zip(mine.phases, theirs.phases, strict=True):
            np.testing.assert_allclose(a.position, b.position, atol=1e-12)
            assert (a.region is None) == (b.region is None)
            if a.region is not None and b.region is not None:
                np.testing.assert_allclose(a.region.vertices, b.region.vertices, atol=1e-12)


def test_next_footholds_are_the_foot_phases_after_the_time() -> None:
    """next_footholds lists exactly the rectangle phases whose start is after the time (walk at 2.25 s: 2.6, 3.9)."""
    walk = load_scenario("walk")
    found = next_footholds(walk, 2.25)
    starts = sorted(walk.contact(name).phases[walk.contact(name).listed.index(k)].start for name, k in found)
    assert starts == [2.6, 3.9]
