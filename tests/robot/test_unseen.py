"""Walks the project has never seen, fitted to Romeo and to Talos (a seeded generator of step lengths, timings and
CoM heights, none a built-in's): ``baloco execute``'s verdict agrees with the inverse-dynamics and kinematics
check written from the file contracts alone (independent_dynamics.py), both ways."""

from __future__ import annotations

import json
import random
from collections.abc import Callable
from dataclasses import dataclass

import pytest
import yaml

pytest.importorskip("pinocchio")

from independent_dynamics import check, kinematic_failures

from baloco.cli import EXIT_NOT_BALANCED, EXIT_OK, main
from builders import fitted_walk

SEED = 7
COUNT = 10
RANGES = {  # half step [m], single support [s], double support [s], CoM height [m]
    "romeo": ((0.08, 0.18), (1.0, 1.7), (0.5, 1.0), (0.62, 0.69)),
    "talos": ((0.1, 0.3), (0.4, 1.0), (0.4, 0.9), (0.72, 0.9)),
}


def walks() -> list[tuple[str, tuple[float, float, float, float]]]:
    """The generated walks, Romeo and Talos in turn: (robot, (half step, single, double, height))."""
    rng = random.Random(SEED)
    out = []
    for k in range(COUNT):
        robot = ("romeo", "talos")[k % 2]
        half, single, double, height = RANGES[robot]
        out.append(
            (
                robot,
                (
                    round(rng.uniform(*half), 3),
                    round(rng.uniform(*single), 1),
                    round(rng.uniform(*double), 1),
                    round(rng.uniform(*height), 3),
                ),
            )
        )
    return out


CASES = walks()
IDS = [f"{k}-{robot}-{'-'.join(str(v) for v in values)}" for k, (robot, values) in enumerate(CASES)]
EXECUTABLE = [1, 3, 6, 7, 9]  # the cases execute finds executable (measured; docs/robot.md)


@dataclass(frozen=True)
class Outcome:
    """execute's verdict and what the independent check found on one walk."""

    executable: bool
    torque_ratio: float
    base_torque: float
    tolerance: float
    kinematic: list[str]


@pytest.fixture(scope="module")
def outcome(tmp_path_factory: pytest.TempPathFactory) -> Callable[[int], Outcome]:
    """Plan (aqp), execute and check case k, once per module."""
    done: dict[int, Outcome] = {}

    def run(k: int) -> Outcome:
        if k not in done:
            folder = tmp_path_factory.mktemp(f"unseen-{k}")
            robot, values = CASES[k]
            scenario = folder / "walk.yaml"
            scenario.write_text(yaml.safe_dump(fitted_walk(robot, *values)), encoding="utf-8")
            plan = folder / "plan.json"
            assert main(["solve", str(scenario), "--quiet", "--out", str(plan)]) == EXIT_OK
            status = main(["execute", str(scenario), str(plan), "--out", str(folder / "run")])
            whole = folder / "run" / "whole_body.json"
            executable = json.loads(whole.read_text())["executable"]
            assert status == (EXIT_OK if executable else EXIT_NOT_BALANCED)
            found = check(whole, plan, scenario)
            done[k] = Outcome(
                executable,
                float(found.torque_ratio.max()),
                float(found.base_torque.max()),
                found.torque_tolerance,
                kinematic_failures(whole, plan, scenario),
            )
        return done[k]

    return run


@pytest.mark.slow
@pytest.mark.parametrize("k", range(COUNT), ids=IDS)
def test_execute_verdict_agrees_with_the_independent_check(outcome: Callable[[int], Outcome], k: int) -> None:
    """An executable walk has, with the plan's own forces spread over the soles, every joint torque within its
    URDF effort limit and every kinematic criterion of the contract met; a walk execute refuses has a torque over
    its limit, a base torque residual over the tolerance, or a kinematic criterion failed, by the check."""
    found = outcome(k)
    if found.executable:
        assert found.torque_ratio <= 1.0 and not found.kinematic, found
    else:
        assert found.torque_ratio > 1.0 or found.base_torque > found.tolerance or found.kinematic, found


@pytest.mark.slow
@pytest.mark.parametrize("k", EXECUTABLE, ids=[IDS[k] for k in EXECUTABLE])
def test_executable_walks_plan_forces_leave_no_base_torque_residual(outcome: Callable[[int], Outcome], k: int) -> None:
    """Each walk execute finds executable is also executable with the plan's own contact forces: the least base
    torque residual (the resultants fixed, only their spread over the corners free) is within the tolerance."""
    found = outcome(k)
    assert found.executable and found.base_torque <= found.tolerance, found


@pytest.mark.slow
def test_the_unseen_walks_are_both_executable_and_not_for_both_robots(outcome: Callable[[int], Outcome]) -> None:
    """Among the generated walks, each robot has one its motors execute and one they cannot, so that both
    directions of the agreement above are exercised for both."""
    verdicts = {(robot, outcome(k).executable) for k, (robot, _) in enumerate(CASES)}
    assert verdicts == {("romeo", True), ("romeo", False), ("talos", True), ("talos", False)}
