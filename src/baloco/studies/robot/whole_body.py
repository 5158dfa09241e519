"""The whole-body section of ``baloco reproduce``: the paper's and the Romeo-fitted plans executed by Romeo, and
the Talos built-ins by Talos.

Every plan is executed by whole-body IK (:func:`baloco.robot.execute.execute`) and judged sample by sample,
kinematically and dynamically (joint torques against the URDF's effort limits with the best contact wrenches, the
base wrench no contact can supply, joint speeds on the interpolation between samples). The
paper's scenarios are planned as the paper plans them (no robot limits) and also within Romeo's kinematic limits
(as ``baloco solve NAME --robot romeo --mass-from-plan`` does: their mass is the paper's 36.66 kg, Romeo's
40.53 kg); the fitted ones, which name their robot (and its contact frames), within its limits. The section
also measures what the limits cost the planners (time per solve and subproblems, with and without them) and
draws one side view per fitted scenario. It is skipped, with a note, when the ``robot`` extra is not installed.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ...balance import check_limits, limit_reasons
from ...methods import solve
from ...model import ComLimits, Scenario, load_scenario
from ...model.robot_spec import EXTRA_HINT, example_robot_data_dir
from ...trajectory import Trajectory
from ..runner.results import Progress, Results

if TYPE_CHECKING:
    from ...robot.execute import WholeBody
    from ...robot.models import RobotModel

TITLE = "Whole-body execution on Romeo"
FITTED = ("walk-romeo", "walk-hand-romeo", "stairs-romeo", "jump-romeo")
TALOS = ("walk-talos", "walk-hand-talos", "stairs-talos", "step-up-talos")
PAPER = ("walk", "walk-hand", "stairs", "jump")
METHODS = ("aqp", "fppsca")
COST_SCENARIOS = (*FITTED, "walk")


@dataclass(frozen=True)
class WholeBodyRow:
    """One plan executed by the robot.

    Attributes:
        scenario: Built-in scenario name.
        method: Planning method.
        limits: Whether it was planned within the robot's kinematic limits.
        balanced: The balance check's verdict on the plan.
        limit_hits: Samples outside the kinematic limits (:func:`baloco.balance.limits.check_limits`).
        max_com_error: Largest CoM error of the execution [m].
        max_contact_error: Largest distance of an active contact from its placement [m].
        max_velocity_ratio: Largest joint speed over its limit.
        max_trunk_tilt: Largest trunk tilt [rad].
        max_torque_ratio: Largest joint torque over its effort limit, over the acceleration rows.
        torque_joint: The joint where it is reached.
        torque_rows_over: Acceleration rows with a joint torque over its limit.
        max_base_force: Largest force component of the base wrench residual [N].
        max_base_torque: Largest torque component of the base wrench residual [N m].
        max_velocity_ratio_interpolated: Largest joint speed over its limit between samples.
        executable: The whole-body verdict (kinematic and dynamic).
        reasons: Why it is not executable, and the limit reasons.
    """

    scenario: str
    method: str
    limits: bool
    balanced: bool
    limit_hits: int
    max_com_error: float
    max_contact_error: float
    max_velocity_ratio: float
    max_trunk_tilt: float
    max_torque_ratio: float
    torque_joint: str
    torque_rows_over: int
    max_base_force: float
    max_base_torque: float
    max_velocity_ratio_interpolated: float
    executable: bool
    reasons: tuple[str, ...]


@dataclass(frozen=True)
class LimitCost:
    """What the kinematic limits cost one method on one scenario: median solve time and subproblems."""

    scenario: str
    method: str
    rows: int  # limit rows over all samples
    build_seconds: float  # building the rows from the cached regions (planner_limits)
    seconds_free: float
    seconds_limited: float
    subproblems_free: int
    subproblems_limited: int


def _nan_max(values: np.ndarray) -> float:
    finite = values[np.isfinite(values)]
    return float(np.max(finite)) if finite.size else 0.0


def execute_row(
    scenario: Scenario, method: str, robot: RobotModel, limits: ComLimits | None
) -> tuple[WholeBodyRow, Trajectory, WholeBody]:
    """Plan ``scenario`` with ``method`` (within ``limits`` when given), execute it with ``robot``, and judge it."""
    from ...robot.execute import execute
    from ...robot.limits import planner_limits

    plan = solve(scenario, method=method, limits=limits)
    kinematic = limits if limits is not None else planner_limits(scenario, robot)
    whole = execute(scenario, plan, robot, mass_from_plan=scenario.name in PAPER)  # the paper's robot: 36.66 kg
    _, reasons = whole.failures()
    contact = max((_nan_max(errors) for errors in whole.contact_errors.values()), default=0.0)
    dyn = whole.dynamics
    assert dyn is not None
    residual = np.abs(dyn.base_wrench_residual)
    row = WholeBodyRow(
        scenario=scenario.name,
        method=method,
        limits=limits is not None,
        balanced=plan.is_balanced,
        limit_hits=len(check_limits(scenario, plan, kinematic).violating_times),
        max_com_error=float(np.max(whole.com_error)),
        max_contact_error=contact,
        max_velocity_ratio=_nan_max(whole.velocity_ratio),
        max_trunk_tilt=float(np.max(whole.trunk_tilt)),
        max_torque_ratio=float(np.max(dyn.torque_ratio, initial=0.0)),
        torque_joint=dyn.joints[int(np.argmax(np.max(dyn.joint_ratio, axis=0)))],
        torque_rows_over=int(np.sum(dyn.torque_ratio > 1.0)),
        max_base_force=float(np.max(residual[:, :3], initial=0.0)),
        max_base_torque=float(np.max(residual[:, 3:], initial=0.0)),
        max_velocity_ratio_interpolated=float(np.max(dyn.velocity_ratio_interpolated, initial=0.0)),
        executable=whole.executable,
        reasons=(*reasons, *limit_reasons(scenario, plan, kinematic)),
    )
    return row, plan, whole


def limit_cost(scenario: Scenario, method: str, robot: RobotModel, repeats: int) -> LimitCost:
    """Median solve time and subproblems of ``method`` on ``scenario`` without and with ``robot``'s limits, and the
    median time to build the limits' rows (processor times: the machine may be shared)."""
    from ...robot.limits import planner_limits

    builds = []
    for _ in range(repeats):
        start = time.process_time()
        limits = planner_limits(scenario, robot)
        builds.append(time.process_time() - start)
    measured: dict[bool, tuple[float, int]] = {}
    for limited in (False, True):
        seconds, counts = [], []
        for _ in range(repeats):
            start = time.process_time()
            plan = solve(scenario, method=method, limits=limits if limited else None)
            seconds.append(time.process_time() - start)
            counts.append(len(plan.solver.iterations))
        measured[limited] = (float(np.median(seconds)), int(np.median(counts)))
    rows = sum(len(c.b) for c in limits.samples)
    return LimitCost(
        scenario.name,
        method,
        rows,
        float(np.median(builds)),
        measured[False][0],
        measured[True][0],
        measured[False][1],
        measured[True][1],
    )


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def row_table(rows: list[WholeBodyRow]) -> list[str]:
    """The Markdown table of the executed plans."""
    lines = [
        "| scenario | method | planned within limits | balanced | limit hits | max CoM error | max contact error "
        "| max velocity ratio (samples / between) | max trunk tilt | max torque ratio (joint, rows over) "
        "| max base residual | executable | reasons |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r.scenario} | {r.method} | {'yes' if r.limits else 'no'} | {'yes' if r.balanced else 'no'} | "
            f"{r.limit_hits} | {r.max_com_error * 1e3:.1f} mm | {r.max_contact_error * 1e3:.1f} mm | "
            f"{r.max_velocity_ratio:.2f} / {r.max_velocity_ratio_interpolated:.2f} | "
            f"{math.degrees(r.max_trunk_tilt):.1f}° | "
            f"{r.max_torque_ratio:.2f} ({r.torque_joint}, {r.torque_rows_over}) | "
            f"{r.max_base_force:.1f} N, {r.max_base_torque:.1f} N m | "
            f"{'yes' if r.executable else 'no'} | {_cell('; '.join(r.reasons)) or '—'} |"
        )
    return lines


def cost_table(costs: list[LimitCost]) -> list[str]:
    """The Markdown table of :func:`limit_cost`'s rows."""
    lines = [
        "| scenario | method | limit rows | building them [ms] | solve without [ms] | solve with [ms] "
        "| subproblems without | subproblems with |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for c in costs:
        lines.append(
            f"| {c.scenario} | {c.method} | {c.rows} | {c.build_seconds * 1e3:.1f} | {c.seconds_free * 1e3:.1f} | "
            f"{c.seconds_limited * 1e3:.1f} | "
            f"{c.subproblems_free} | {c.subproblems_limited} |"
        )
    return lines


def whole_body_section(out: Path, results: Results, progress: Progress, repeats: int = 3) -> None:
    """Execute the paper's and the fitted plans with Romeo, measure the limits' cost, draw the side views, and
    add the section (or the note that it was skipped) to ``results``."""
    try:
        from ...plot.robot_side import draw_side_view
        from ...robot.limits import planner_limits
        from ...robot.models import load_robot, scenario_robot
    except ImportError as exc:
        results.sections.append((TITLE, [f"Skipped: the robot extra is not installed ({EXTRA_HINT}): {exc}."]))
        return
    if example_robot_data_dir() is None:
        results.sections.append((TITLE, [f"Skipped: example-robot-data is not installed ({EXTRA_HINT})."]))
        return
    robot = load_robot("romeo")
    rows: list[WholeBodyRow] = []
    for name in (*PAPER, *FITTED, *TALOS):
        scenario = load_scenario(name)
        own = robot if name in PAPER else scenario_robot(scenario)
        limits = planner_limits(scenario, own)
        for method in METHODS:
            for limited in (False, True) if name in PAPER else (True,):
                progress(f"whole body: {name} {method}{' within the limits' if limited else ''}")
                row, plan, whole = execute_row(scenario, method, own, limits if limited else None)
                rows.append(row)
                if name in FITTED and method == "aqp":
                    figure = f"{name}-side.png"
                    draw_side_view(scenario, whole, plan.com, out / figure)
                    results.figures.append((f"{name} executed by Romeo (aqp plan), side view", figure))
    costs = []
    for name in COST_SCENARIOS:
        for method in METHODS:
            progress(f"limit cost: {name} {method}")
            scenario = load_scenario(name)
            own = robot if name in PAPER else scenario_robot(scenario)
            costs.append(limit_cost(scenario, method, own, repeats))
    results.sections.append(
        (
            TITLE,
            [
                "Each plan executed by whole-body IK on Romeo (`baloco execute`), judged at every sample: CoM within "
                "10 mm, contacts within 5 mm and 3°, joints within their position and velocity limits, trunk within "
                '15° of vertical; and dynamically (docs/robot.md, "Dynamic verdict"): at every acceleration row '
                "every joint torque within its URDF effort limit with the best contact wrenches (corner forces in "
                "friction pyramids), the base wrench residual within 1 % of M g per force component and M g x 5 mm "
                "per torque component, and joint speeds within their limits on the interpolation between samples. "
                "*Limit hits*: samples outside Romeo's kinematic limits (a necessary condition). The Talos "
                "built-ins (walk-talos, walk-hand-talos, stairs-talos, step-up-talos) are executed by Talos. Where a "
                "row is not executable, its reasons name the binding joint and its ratio: Romeo cannot lean on its "
                "wrist (0.6-0.9 N m, stairs-romeo) nor jump with its knees' 38.2 N m "
                "(jump-romeo); the paper's scenarios are not executable on Romeo (docs/robot.md).",
                "",
                *row_table(rows),
                "",
                f"What the kinematic limits cost the planners (median processor time of {repeats} solves):",
                "",
                *cost_table(costs),
            ],
        )
    )
    results.numbers["whole_body"] = [asdict(r) for r in rows]
    results.numbers["limit_cost"] = [asdict(c) for c in costs]
