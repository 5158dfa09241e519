"""The whole-body section of ``baloco reproduce`` and the IK benchmark of ``baloco bench``."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import pytest

from baloco.studies.bench.whole_body_ik import bench_whole_body_ik, ik_markdown
from baloco.studies.robot.whole_body import TITLE, whole_body_section
from baloco.studies.runner.results import Results


def test_without_the_robot_extra_the_section_is_a_skip_note(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """With the robot layer unimportable, the section holds only a note naming the install command, no figure is
    written, and the bench block says it was skipped."""
    monkeypatch.setitem(sys.modules, "baloco.robot.models", None)
    monkeypatch.setitem(sys.modules, "baloco.robot.benchmark", None)
    results = Results()
    whole_body_section(tmp_path, results, lambda _line: None)
    assert [title for title, _ in results.sections] == [TITLE]
    assert "baloco[robot]" in results.sections[0][1][0] and results.figures == []
    assert list(tmp_path.iterdir()) == []
    block = bench_whole_body_ik(lambda _line: None)
    assert "baloco[robot]" in str(block["skipped"])
    assert ik_markdown(block)[-1].startswith("Skipped:")


@pytest.mark.slow
def test_the_section_executes_every_plan_and_draws_the_fitted_ones(tmp_path: Path) -> None:
    """With the extra, the section has one row per plan (paper's scenarios without and with the limits, fitted
    ones with them, both methods), one side view per Romeo-fitted scenario; every fitted built-in (the four Romeo
    and four Talos ones) is executable and tracked within the kinematic tolerances, the paper's walk is not."""
    pytest.importorskip("pinocchio")
    pytest.importorskip("pink")
    results = Results()
    whole_body_section(tmp_path, results, lambda _line: None, repeats=1)
    rows = results.numbers["whole_body"]
    assert len(rows) == 4 * 2 * 2 + 8 * 2
    fitted = [r for r in rows if r["scenario"].endswith(("-romeo", "-talos"))]
    assert len(fitted) == 16 and all(r["executable"] and r["max_torque_ratio"] <= 1.0 for r in fitted)
    assert all(r["max_com_error"] <= 0.010 and r["max_trunk_tilt"] <= math.radians(15.0) for r in fitted)
    assert not any(r["executable"] for r in rows if r["scenario"] == "walk")
    assert sorted(p.name for p in tmp_path.glob("*-side.png")) == sorted(
        f"{name}-side.png" for name in ("walk-romeo", "walk-hand-romeo", "stairs-romeo", "jump-romeo")
    )
