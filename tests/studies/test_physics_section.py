"""The physics section of ``baloco reproduce``: its table, and a skip note without the sim extra."""

from __future__ import annotations

import sys

import pytest

from baloco.studies.robot.physics import PhysicsRow, physics_section, physics_table
from baloco.studies.runner.results import Results


def test_a_fall_is_reported_with_its_time_and_never_as_survived() -> None:
    """A run that fell reads "no" with its fall time; one that survived "yes" with no fall time."""
    fell = PhysicsRow("walk-romeo", "aqp", "as planned", False, 1.366, 0.238, 0.082, 0.034, 1.0, 30, 1.3, ("fell",))
    stood = PhysicsRow("stand", "aqp", "friction 0.5", True, None, 0.001, 0.0007, 0.0005, 0.49, 0, 2.0, ())
    lines = physics_table([fell, stood])
    assert lines[2] == "| walk-romeo | aqp | as planned | no | 1.37 | 238.0 / 82.0 | 34.0 | 1.00 | 30 | 1.30 |"
    assert lines[3] == "| stand | aqp | friction 0.5 | yes | - | 1.0 / 0.7 | 0.5 | 0.49 | 0 | 2.00 |"


def test_without_the_sim_extra_the_section_is_a_note(monkeypatch: pytest.MonkeyPatch) -> None:
    """With MuJoCo not importable the section says it was skipped and names the extra."""
    for name in [m for m in sys.modules if m.startswith("baloco.robot.sim")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "mujoco", None)
    results = Results()
    physics_section(results, lambda _line: None)
    ((title, lines),) = results.sections
    assert "MuJoCo" in title and "baloco[sim]" in lines[0] and lines[0].startswith("Skipped")
