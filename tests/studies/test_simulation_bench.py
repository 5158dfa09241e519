"""The simulation section of ``baloco bench``: what it reports of its rows, and a skip when the extra is missing."""

from __future__ import annotations

import sys

import pytest

from baloco.studies.bench.simulation import bench_simulation, simulation_markdown


def test_each_row_is_reported_with_its_outcome() -> None:
    """Every measured run is a table row with its real-time factor and whether it survived (a fall with its time)."""
    rows = [
        {"scenario": "walk-romeo", "method": "aqp", "simulated": 1.27, "real_time_factor": 1.5, "survived": False,
         "fall_time": 1.27},
        {"scenario": "stand", "method": "aqp", "simulated": 2.0, "real_time_factor": 2.25, "survived": True,
         "fall_time": None},
    ]  # fmt: skip
    lines = simulation_markdown({"rows": rows})
    table = [line for line in lines if line.startswith("| walk-romeo") or line.startswith("| stand")]
    assert table == ["| walk-romeo | aqp | 1.27 | 1.50 | no | 1.27 |", "| stand | aqp | 2.00 | 2.25 | yes | - |"]


def test_without_the_sim_extra_the_section_says_skipped(monkeypatch: pytest.MonkeyPatch) -> None:
    """With MuJoCo not importable the block is a skip naming the extra, and the section says so."""
    for name in [m for m in sys.modules if m.startswith("baloco.robot.sim")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "mujoco", None)
    block = bench_simulation(lambda _line: None)
    assert "baloco[sim]" in str(block["skipped"])
    assert any(line.startswith("Skipped: the sim extra") for line in simulation_markdown(block))
