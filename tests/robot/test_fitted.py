"""The robot-fitted built-ins that their robot can execute: planned done, executed under the dynamic verdict, and
confirmed by an inverse-dynamics check written from the file contracts alone (independent_dynamics.py, found on
``tests/robot``, the test's own folder, which pytest's rootdir import mode puts on sys.path)."""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest

pytest.importorskip("pinocchio")
pytest.importorskip("yaml")

from independent_dynamics import Check, check

from baloco.cli import main
from baloco.cli.common import EXIT_OK
from baloco.model.parse import builtin_text

TALOS = ("walk-talos", "walk-hand-talos", "stairs-talos", "step-up-talos")
EXECUTABLE = [  # the fitted built-ins' plans the robot executes (docs/robot.md)
    *(
        (name, method)
        for name in ("walk-romeo", "walk-hand-romeo", "stairs-romeo", *TALOS)
        for method in ("aqp", "fppsca")
    ),
    ("jump-romeo", "aqp"),
    ("jump-romeo", "fppsca"),
]


def scenario_file(tmp_path: Path, name: str) -> Path:
    """The built-in's YAML as a file (what the check reads: the contacts' friction and normals)."""
    path = tmp_path / f"{name}.yaml"
    path.write_text(builtin_text(name))
    return path


@dataclass(frozen=True)
class Run:
    """One fitted built-in planned and executed, and what the independent check found."""

    solved: int
    executed: int
    plan: Path
    whole: Path
    found: Check


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Callable[[str, str], Run]:
    """Plan, execute and check a built-in with a method, once per module."""
    done: dict[tuple[str, str], Run] = {}

    def go(name: str, method: str) -> Run:
        if (name, method) not in done:
            tmp_path = tmp_path_factory.mktemp(f"{name}-{method}")
            plan = tmp_path / f"{name}-{method}.json"
            solved = main(["solve", name, "--method", method, "--quiet", "--out", str(plan)])
            out = tmp_path / f"{name}-{method}"
            executed = main(["execute", name, str(plan), "--out", str(out)])
            whole = out / "whole_body.json"
            done[name, method] = Run(solved, executed, plan, whole, check(whole, plan, scenario_file(tmp_path, name)))
        return done[name, method]

    return go


@pytest.mark.slow
@pytest.mark.parametrize(("name", "method"), EXECUTABLE)
def test_fitted_built_in_is_done_executable_and_the_independent_check_agrees(
    run: Callable[[str, str], Run], name: str, method: str
) -> None:
    """The built-in solves done (exit 0) and executes (exit 0, the file says executable); the independent check,
    redistributing the plan's own forces over the contacts' corners in friction pyramids, finds every joint
    torque within its URDF effort limit (ratio <= 1.0) at every row."""
    done = run(name, method)
    assert done.solved == EXIT_OK and done.executed == EXIT_OK
    assert json.loads(done.whole.read_text())["executable"] is True
    found = done.found
    assert len(found.torque_ratio) >= len(json.loads(done.plan.read_text())["t"]) - 2
    assert max(found.torque_ratio) <= 1.0, (max(found.torque_ratio), found.joint)


@pytest.mark.slow
@pytest.mark.parametrize(("name", "method"), EXECUTABLE)
def test_plan_forces_leave_no_base_torque_residual(run: Callable[[str, str], Run], name: str, method: str) -> None:
    """With the plan's own contact forces (the per-contact resultants fixed, only their spread over the corners
    free), the least base torque residual is within the whole-body file's tolerance at every row."""
    found = run(name, method).found
    assert max(found.base_torque) <= found.torque_tolerance, (max(found.base_torque), found.torque_tolerance)
