"""The cost of the torque limits in ``baloco bench``."""

from __future__ import annotations

import sys

import pytest

from baloco.studies.bench.timing import Budget
from baloco.studies.bench.torque_limits import bench_torque_limits, torque_markdown


def test_without_the_robot_extra_the_block_is_a_skip(monkeypatch: pytest.MonkeyPatch) -> None:
    """With Pinocchio unimportable the block says it was skipped, naming the install command, and so does its
    section."""
    monkeypatch.setitem(sys.modules, "pinocchio", None)
    block = bench_torque_limits(Budget(0, 1, 1, 1), lambda _line: None)
    assert "baloco[robot]" in str(block["skipped"])
    assert torque_markdown(block)[-1].startswith("Skipped:")


@pytest.mark.slow
def test_the_block_compares_the_default_call_with_and_without_the_limits() -> None:
    """With the extra, one row per method on walk-romeo: both plans done, the ratio the quotient of the two
    medians, and one table row per method in the section."""
    pytest.importorskip("pinocchio")
    block = bench_torque_limits(Budget(0, 1, 1, 1), lambda _line: None)
    rows = block["rows"]
    assert [r["method"] for r in rows] == ["aqp", "fppsca"]
    for r in rows:
        assert r["done"] == [True, True]
        assert r["ratio"] == pytest.approx(r["with"]["median"] / r["without"]["median"])
    assert sum(line.startswith("| walk-romeo |") for line in torque_markdown(block)) == 2
