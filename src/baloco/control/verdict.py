"""The closed-loop task verdict: did the simulated robot do the scenario's task?

A closed loop (``baloco mpc``) is *done* (``task.done`` of its file) only when

- the robot survived: the plant's fall criterion was never met (``closed_loop.fell``);
- every acceleration row is balanced except the push rows: a row whose period holds a push includes the
  impulse, an external force the contacts did not exert, so it is named (``task.warnings``) and not counted;
  the rows are consistent with their discretization and the contacts made where and when the file says,
  and they respect ``max_acceleration`` (the push rows apart) and every contact's ``reach``;
- the final state is capturable: the file carries a stopping continuation (``terminal.stop``, searched by
  :func:`baloco.methods.terminal.terminal` as for plans) that the independent check
  (:func:`baloco.balance.verdict.check_stop`) accepts on the contacts of the last sample;
- the final position is within :data:`FINAL_POSITION_TOLERANCE` of its target (the scenario's final
  position, else its reference's end).

The verdict reads only the file (its rows, its ``closed_loop`` and ``terminal`` blocks) and the scenario, so
a loaded closed-loop file is judged as the run that wrote it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..balance import BalanceReport, check_balance
from ..balance.keys import times_text
from ..balance.placement import placement
from ..balance.verdict import bound_reasons, capturability_reason, final_target
from ..model import Scenario
from ..trajectory import Task, Trajectory
from .records import push_rows

FINAL_POSITION_TOLERANCE = 0.02  # [m] how close to its target a closed loop must end (docs/mpc.md)
REALISED = 1e-6  # [m/s^2] a period's shortfall below this: the plant realised the command


def closed_loop_task(
    scenario: Scenario,
    trajectory: Trajectory,
    report: BalanceReport | None = None,
    tolerance: float = FINAL_POSITION_TOLERANCE,
) -> Task:
    """Whether the closed loop ``trajectory`` did ``scenario``'s task, one reason per failing condition.

    ``report`` is the independent check of ``trajectory`` (:func:`~baloco.balance.check_balance`), computed
    when not given. The push rows that are not balanced are a warning; so is each phase made at another time
    than the scenario's (step timing adaptation).
    """
    block = trajectory.details.closed_loop
    if report is None:
        report = check_balance(scenario, trajectory)
    placed = placement(scenario, trajectory)
    reasons: list[str] = []
    warnings: list[str] = list(placed.retimed)
    if block is None:
        reasons.append("not a closed loop: the file has no closed_loop block")
    elif block.fell:
        when = "" if block.fall_time is None else f" at t = {block.fall_time:.2f} s"
        reasons.append(f"the robot fell{when} ({block.fall_reason})")
    reasons += report.placement_problems
    if not report.consistent:
        reasons.append(
            f"the rows are inconsistent with their discretization, the initial state or the time grid "
            f"(by {max(report.kinematic_error, report.time_error):.3g})"
        )
    pushed = push_rows(trajectory)[: len(report.failing)]
    if (report.failing & pushed).any():
        warnings.append(push_warning(report, pushed))
    if (report.failing & ~pushed).any():
        reasons.append(unbalanced_reason(trajectory, report, pushed))
    # the push rows' accelerations hold the impulse: max_acceleration bounds the others (and reach every row)
    unpushed = np.where(pushed[:, None], 0.0, trajectory.com_acceleration[: len(pushed)])
    reasons += bound_reasons(placed.scenario, trajectory.with_(com_acceleration=unpushed))
    stop = capturability_reason(placed.scenario, trajectory, report.tolerance)
    reasons += [] if stop is None else [stop]
    target = final_target(placed.scenario)
    if target is not None:
        miss = float(np.linalg.norm(trajectory.com[-1] - target))
        if miss > tolerance:
            far = f"{miss * 1e3:.3g} mm" if miss < 1 else f"{miss:.3g} m"
            reasons.append(
                f"ends {far} from its target {np.round(target, 3).tolist()} m "
                f"(closed-loop tolerance {tolerance * 1e3:g} mm)"
            )
    return Task(done=not reasons, reasons=tuple(reasons), warnings=tuple(warnings))


def push_warning(report: BalanceReport, pushed: NDArray[np.bool_]) -> str:
    """What the unbalanced push rows are: not counted against the task, their acceleration holds the impulse."""
    rows = report.failing & pushed
    return (
        f"the push rows at {times_text(report.times[rows])} are not balanced (largest residual "
        f"{float(np.max(report.residuals[rows])):.3g} N): their acceleration includes the push's impulse, an "
        f"external force; they do not count against the task"
    )


def unbalanced_reason(trajectory: Trajectory, report: BalanceReport, pushed: NDArray[np.bool_]) -> str:
    """The rows outside the push periods that are not balanced, and what the plant did in those periods."""
    rows = report.failing & ~pushed
    where = "outside the push periods at" if pushed.any() else "at"
    text = (
        f"not balanced {where} {times_text(report.times[rows])} (largest residual "
        f"{float(np.max(report.residuals[rows])):.3g} N, tolerance {report.tolerance:.3g} N)"
    )
    block = trajectory.details.closed_loop
    if block is None:
        return text
    index = np.flatnonzero(rows)
    index = index[index < len(block.shortfall)]
    if not len(index):
        return text
    shortfall = float(np.max(block.shortfall[index]))
    lead = float(np.max(np.linalg.norm(trajectory.com[index] - block.true_com[index], axis=1)))
    if shortfall <= REALISED:
        cause = (
            f"the plant realised every command there (shortfall at most {shortfall:.2g} m/s^2), but the "
            f"period's mean acceleration is outside the cone at the row's position, which leads the plant's "
            f"CoM by up to {lead * 1e3:.3g} mm"
        )
    else:
        unplanned = sum(1 for k in index if block.plan_balanced[k] is False)
        cause = (
            f"the plant fell short of the command by up to {shortfall:.3g} m/s^2 "
            f"({unplanned} of these {len(index)} periods had no balanced window plan)"
        )
    return f"{text}: {cause}; read as a plan, the file is not balanced there"
