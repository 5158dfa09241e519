"""Phase times given as ranges (``start: {min, max}``): read, written back, refused with their key path."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from baloco import ScenarioError, load_scenario, save_scenario
from baloco.model import builtin_text, parse_scenario
from baloco.model.ranges import TimeRange
from baloco.model.timing import free_times, with_free_times


def walk_data() -> dict[str, Any]:
    """The built-in walk as a mapping."""
    data: dict[str, Any] = yaml.safe_load(builtin_text("walk"))
    return data


def test_a_range_is_read_at_its_middle_and_listed_as_a_free_time() -> None:
    """The right foot's landing in [2.4, 2.8]: the phase starts at 2.6 (the middle) and is the one free time."""
    data = walk_data()
    data["contacts"][1]["phases"][1]["start"] = {"min": 2.4, "max": 2.8}
    scenario = parse_scenario(data, source="ranges.yaml")
    phase = scenario.contact("right_foot").phases[1]
    assert phase.start == pytest.approx(2.6) and phase.start_range == TimeRange(2.4, 2.8)
    (free,) = free_times(scenario)
    assert (free.contact, free.index, free.end) == ("right_foot", 1, False)


def test_ranges_are_written_back_as_ranges(tmp_path: Path) -> None:
    """A scenario with a start and an end range saved and loaded again is equal, its file keeping min and max."""
    data = walk_data()
    data["contacts"][0]["phases"][1]["end"] = {"min": 3.0, "max": 3.4}
    data["contacts"][1]["phases"][1]["start"] = {"min": 2.4, "max": 2.8}
    scenario = parse_scenario(data, source="ranges.yaml")
    path = save_scenario(scenario, tmp_path / "ranges.yaml")
    assert load_scenario(path) == scenario
    written = yaml.safe_load(path.read_text())
    assert written["contacts"][0]["phases"][1]["end"] == {"min": 3.0, "max": 3.4}


@pytest.mark.parametrize(
    ("value", "key"),
    [
        ({"min": 2.4}, "start.max"),
        ({"min": 2.8, "max": 2.4}, "start.max"),
        ({"min": 2.4, "max": 2.8, "mid": 2.6}, "start.mid"),
        ({"min": "soon", "max": 2.8}, "start.min"),
        ({"min": -1.0, "max": 2.8}, "start.min"),
    ],
)
def test_a_bad_range_names_its_key(value: dict[str, Any], key: str) -> None:
    """Each malformed range is refused at contacts[1].phases[1].<key>, naming the file."""
    data = copy.deepcopy(walk_data())
    data["contacts"][1]["phases"][1]["start"] = value
    with pytest.raises(ScenarioError) as error:
        parse_scenario(data, source="bad.yaml")
    assert error.value.key == f"contacts[1].phases[1].{key}"
    assert error.value.source == "bad.yaml"


@given(st.floats(0.0, 5.0), st.floats(0.0, 2.0), st.sampled_from([0.05, 0.1, 0.25]))
def test_the_grid_of_a_range_is_its_samples(low: float, width: float, dt: float) -> None:
    """Every grid time is a multiple of dt inside the range, and every such multiple is listed (property)."""
    span = TimeRange(low, low + width)
    grid = span.grid(dt)
    inside = [k * dt for k in range(int((low + width) / dt) + 2) if span.contains(k * dt)]
    if inside:
        assert grid == pytest.approx(inside)
    else:
        assert grid == (span.nominal,)


def test_free_times_set_the_phases_and_refuse_an_overlap() -> None:
    """Setting the free landing to 2.9 makes the phase start there; setting the left foot's free end past
    its next phase's start is refused as an overlap."""
    data = walk_data()
    data["contacts"][1]["phases"][1]["start"] = {"min": 2.4, "max": 3.0}
    data["contacts"][0]["phases"][1]["end"] = {"min": 3.0, "max": 4.2}
    scenario = parse_scenario(data, source="ranges.yaml")
    free = free_times(scenario)
    made = with_free_times(scenario, free, (3.2, 2.9))
    assert made.contact("right_foot").phases[1].start == pytest.approx(2.9)
    with pytest.raises(ScenarioError):
        with_free_times(scenario, free, (4.0, 2.9))
