"""The physics section of ``baloco reproduce``: its table, and a skip note without the sim extra."""

from __future__ import annotations

import sys

import pytest
from hypothesis import given
from hypothesis import strategies as st

from baloco.studies.robot.physics import (
    PUSH_RESOLUTION,
    PUSH_UPPER,
    PhysicsRow,
    PushRow,
    largest_push,
    physics_section,
    physics_table,
    push_table,
)
from baloco.studies.runner.results import Results


def test_a_fall_is_reported_with_its_time_and_never_as_survived() -> None:
    """A run that fell reads "no" with its fall time; one that survived "yes" with no fall time."""
    fell = PhysicsRow(
        "walk-romeo", "aqp", "as planned", False, 1.366, 0.238, 0.082, 0.034, 0.002, 1.0, 30, 1.3, ("fell",)
    )
    stood = PhysicsRow("stand", "aqp", "friction 0.5", True, None, 0.001, 0.0007, 0.0005, 0.0003, 0.49, 0, 2.0, ())
    lines = physics_table([fell, stood])
    assert lines[2] == "| walk-romeo | aqp | as planned | no | 1.37 | 238.0 / 82.0 | 34.0 / 2.0 | 1.00 | 30 | 1.30 |"
    assert lines[3] == "| stand | aqp | friction 0.5 | yes | - | 1.0 / 0.7 | 0.5 / 0.3 | 0.49 | 0 | 2.00 |"


def test_without_the_sim_extra_the_section_is_a_note(monkeypatch: pytest.MonkeyPatch) -> None:
    """With MuJoCo not importable the section says it was skipped and names the extra."""
    for name in [m for m in sys.modules if m.startswith("baloco.robot.sim")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "mujoco", None)
    results = Results()
    physics_section(results, lambda _line: None)
    ((title, lines),) = results.sections
    assert "MuJoCo" in title and "baloco[sim]" in lines[0] and lines[0].startswith("Skipped")


@given(st.floats(0.0, 40.0))
def test_the_bisection_finds_the_largest_push_within_its_resolution(threshold: float) -> None:
    """For a robot that stands every push up to a threshold, the bisection's largest push is at most the threshold
    and within the resolution of it (the upper end when the threshold is beyond it), every probe's verdict is the
    threshold's, and the smallest push fallen with lies past the threshold, within the resolution of the largest."""
    largest, probes = largest_push(lambda impulse: impulse <= threshold)
    assert largest is not None and largest <= threshold
    assert min(threshold, PUSH_UPPER) - largest <= PUSH_RESOLUTION + 1e-9
    assert all(fell == (impulse > threshold) for impulse, fell in probes)
    falls_at = PushRow.of("walk", "aqp", 1.0, (largest, probes)).falls_at
    if threshold < PUSH_UPPER:
        assert falls_at is not None and threshold < falls_at <= largest + PUSH_RESOLUTION + 1e-9
    else:
        assert falls_at is None


def test_a_plan_that_falls_unpushed_has_no_largest_push() -> None:
    """A plan that falls without a push gets no largest push, after one probe, and its row says so."""
    largest, probes = largest_push(lambda impulse: False)
    assert largest is None and probes == ((0.0, True),)
    lines = push_table(
        [PushRow.of("walk-romeo", "aqp", 3.85, (largest, probes)), PushRow.of("w", "f", 2.0, (6.0, ((7.0, True),)))]
    )
    assert "falls without one" in lines[2] and "| 6 (falls at 7) |" in lines[3]
