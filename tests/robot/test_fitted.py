"""The robot-fitted built-ins that their robot can execute: planned done, executed under the dynamic verdict, and
confirmed by an inverse-dynamics check written from the file contracts alone (independent_dynamics.py, found on
``tests/robot``, the test's own folder, which pytest's rootdir import mode puts on sys.path)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

pytest.importorskip("pinocchio")
pytest.importorskip("yaml")

from independent_dynamics import check

from baloco.cli import main
from baloco.cli.common import EXIT_OK
from baloco.model.parse import builtin_text

TALOS = ("walk-talos", "walk-hand-talos", "stairs-talos", "step-up-talos")
EXECUTABLE = [  # the fitted built-ins' plans the robot executes (docs/robot.md)
    *((name, method) for name in ("walk-romeo", "walk-hand-romeo", *TALOS) for method in ("aqp", "fppsca")),
]


def scenario_file(tmp_path: Path, name: str) -> Path:
    """The built-in's YAML as a file (what the check reads: the contacts' friction and normals)."""
    path = tmp_path / f"{name}.yaml"
    path.write_text(builtin_text(name))
    return path


def plan_and_execute(tmp_path: Path, name: str, method: str) -> tuple[int, int, Path, Path]:
    plan = tmp_path / f"{name}-{method}.json"
    solved = main(["solve", name, "--method", method, "--quiet", "--out", str(plan)])
    out = tmp_path / f"{name}-{method}"
    executed = main(["execute", name, str(plan), "--out", str(out)])
    return solved, executed, plan, out / "whole_body.json"


@pytest.mark.slow
@pytest.mark.parametrize(("name", "method"), EXECUTABLE)
def test_fitted_built_in_is_done_executable_and_the_independent_check_agrees(
    tmp_path: Path, name: str, method: str
) -> None:
    """The built-in solves done (exit 0) and executes (exit 0, the file says executable); the independent check,
    redistributing the plan's own forces over the contacts' corners in friction pyramids, finds every joint
    torque within its URDF effort limit (ratio <= 1.0) at every row."""
    solved, executed, plan, whole = plan_and_execute(tmp_path, name, method)
    assert solved == EXIT_OK and executed == EXIT_OK
    assert json.loads(whole.read_text())["executable"] is True
    found = check(whole, plan, scenario_file(tmp_path, name))
    assert len(found.torque_ratio) >= len(json.loads(plan.read_text())["t"]) - 2
    assert max(found.torque_ratio) <= 1.0, (max(found.torque_ratio), found.joint)


RESIDUAL_FREE = [("walk-talos", "aqp"), ("walk-talos", "fppsca"), ("walk-romeo", "fppsca")]  # docs/robot.md


@pytest.mark.slow
@pytest.mark.parametrize(("name", "method"), RESIDUAL_FREE)
def test_plan_forces_leave_no_base_torque_residual(tmp_path: Path, name: str, method: str) -> None:
    """With the plan's own contact forces (the per-contact resultants fixed, only their spread over the corners
    free), the least base torque residual is within the whole-body file's tolerance at every row."""
    _, _, plan, whole = plan_and_execute(tmp_path, name, method)
    found = check(whole, plan, scenario_file(tmp_path, name))
    assert max(found.base_torque) <= found.torque_tolerance


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="the plan's own forces leave 4.0 N m at one touchdown row (docs/robot.md)")
def test_walk_romeo_aqp_plan_forces_leave_no_base_torque_residual(tmp_path: Path) -> None:
    """The same for walk-romeo planned by aqp. Known to fail (docs/robot.md): at one touchdown row the plan's
    forces leave the whole body's angular momentum no room within the soles."""
    _, _, plan, whole = plan_and_execute(tmp_path, "walk-romeo", "aqp")
    found = check(whole, plan, scenario_file(tmp_path, "walk-romeo"))
    assert max(found.base_torque) <= found.torque_tolerance
