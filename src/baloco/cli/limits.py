"""Robot kinematic limits on the ``baloco solve`` path: which robot's limits apply, and the plan's verdict.

A scenario that names a robot (``robot.model`` / ``robot.urdf``), or ``--robot NAME``, is planned with that
robot's kinematic limits (:func:`baloco.robot.limits.planner_limits`) as the method option ``com_limits``;
``--no-robot-limits`` plans the point mass alone. The limits need the ``robot`` extra: without it such a solve
is bad input (exit 2) naming the install command, unless ``--no-robot-limits`` is given.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

from ..balance import check_balance
from ..balance.placement import placement
from ..balance.verdict import task_verdict
from ..exceptions import OptionError
from ..model import Scenario
from ..model.robot_spec import EXTRA_HINT
from ..trajectory import Trajectory

if TYPE_CHECKING:
    from ..robot.models import RobotModel


def planning_robot(scenario: Scenario, name: str | None, disabled: bool) -> RobotModel | None:
    """The robot whose kinematic limits ``scenario`` is planned with: ``name`` (``--robot``), else the one the
    scenario names; ``None`` when neither names one or ``disabled`` (``--no-robot-limits``).

    Raises:
        OptionError: when the robot extra is not installed.
        RobotError: when the robot cannot be loaded or lacks a frame for a contact.
    """
    if disabled or (name is None and scenario.robot is None):
        return None
    named = name if name is not None else scenario.robot.name if scenario.robot is not None else ""
    try:
        from ..robot.models import scenario_robot
    except ImportError as exc:
        raise OptionError(
            "robot",
            f"the kinematic limits of {named} need the robot extra ({EXTRA_HINT}): {exc}; "
            "--no-robot-limits plans without them",
        ) from None
    return scenario_robot(scenario, name)


def limit_options(scenario: Scenario, robot: RobotModel | None) -> dict[str, object]:
    """The method options that enforce ``robot``'s kinematic limits (none without a robot)."""
    if robot is None:
        return {}
    from ..robot.limits import planner_limits

    return {"com_limits": planner_limits(scenario, robot)}


def judge_limits(scenario: Scenario, trajectory: Trajectory, robot: RobotModel | None) -> tuple[Trajectory, list[str]]:
    """``trajectory`` and the reasons it leaves ``robot``'s kinematic limits (with their times).

    A plan outside them carries the task verdict with these reasons (``task.done`` false).
    """
    if robot is None:
        return trajectory, []
    from ..robot.limits import limit_reasons

    original = scenario
    scenario = placement(scenario, trajectory).scenario  # where and when the file made its contacts
    reasons = limit_reasons(scenario, trajectory, robot)
    if not reasons:
        return trajectory, []
    task = task_verdict(original, trajectory, check_balance(original, trajectory), extra_reasons=reasons)
    return trajectory.with_verdict(replace(trajectory.verdict, task=task)), reasons
