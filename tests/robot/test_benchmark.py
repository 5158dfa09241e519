"""The whole-body IK benchmark of ``baloco bench`` (``baloco.robot.benchmark``)."""

from __future__ import annotations

import pytest

pytest.importorskip("pinocchio")
pytest.importorskip("pink")

from baloco.model.robot_spec import example_robot_data_dir

if example_robot_data_dir() is None:
    pytest.skip("example-robot-data is not installed", allow_module_level=True)

from baloco.robot.benchmark import bench_ik


@pytest.mark.slow
def test_the_ik_benchmark_times_the_fitted_plan_the_robot_executes() -> None:
    """The benchmark plans and executes a fitted built-in with the robot as its scenario gives it (contact frames
    included): the motion it times is one the robot executes, as docs/robot.md's fitted-plans table finds."""
    (row,) = bench_ik(("walk-romeo",), ("aqp",))
    assert row.executable
