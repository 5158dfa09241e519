"""The task verdict: is the plan balanced, within its bounds, at its boundary conditions and capturable?

A plan is *done* (trajectory contract, ``task.done``) only when

- every acceleration row passes the balance check and the rows are
  consistent (:func:`~baloco.balance.check.check_balance`);
- every row respects ``|a|_inf <= max_acceleration`` and every contact's ``reach``;
- it starts at the scenario's initial state and ends within
  ``FINAL_POSITION_TOLERANCE`` of its final position (the reference's end when the
  scenario gives no final position);
- the method did not fail;
- its contact rows and stored forces are the scenario's and valid (:mod:`.keys`, :mod:`.forces`);
- its final state is *capturable*: the file carries a stopping continuation
  (``terminal.stop``) that :func:`check_stop` accepts on the contacts active
  at the last sample;
- when the plan was made within linear CoM limits (e.g. a robot's kinematic
  limits, :class:`~baloco.model.ComLimits`), its CoM stays inside them
  (:mod:`.limits`).

Each failing condition becomes one sentence of ``task.reasons``, with its times.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..model import ComLimits, Scenario
from ..trajectory import REST_SPEED, Status, StopRows, Task, Termination, Trajectory, Verdict
from .check import KINEMATIC_TOLERANCE, BalanceReport, check_balance
from .criterion import TOLERANCE_RATIO, contact_set_residuals, vector_norm
from .keys import times_text
from .lawson import consistency
from .limits import check_limits, placed_limits
from .placement import placement
from .torques import torque_reasons
from .usage import contact_warnings

ACCELERATION_SLACK = 1e-6  # relative excess of |a|_inf over max_acceleration still within the bound
REACH_SLACK = 1e-6  # [m] excess over a contact's reach still within it
STOP_POSITION_CONSISTENCY = 2e-3  # [m] x_{i+1} - x_i against the trapezoidal rule (trajectory contract)
STOP_VELOCITY_CONSISTENCY = 1e-3  # [m/s] v_{i+1} - v_i against dt times an acceleration between a_i and a_{i+1}
STOP_START_TOLERANCE = 1e-6  # [s], [m], [m/s]: the continuation starts at the plan's last state
FINAL_POSITION_TOLERANCE = 0.01  # [m] how close to its final position a plan must end
FINAL_VELOCITY_TOLERANCE = 1e-3  # [m/s] how close to com.final_velocity, when required
FINAL_ACCELERATION_TOLERANCE = 1e-2  # [m/s^2] how close to com.final_acceleration, when required


@dataclass(frozen=True)
class StopReport:
    """The independent check of a stopping continuation.

    Attributes:
        residuals: Balance residual of each row [N], on the last sample's contacts.
        static_residual: Residual of the last position at rest (a = 0) [N].
        tolerance: Largest residual counted as balanced [N].
        start_error: Largest departure of the first sample from the plan's
            last time, position and velocity [s, m, m/s].
        position_error: Largest departure from the trapezoidal rule [m].
        velocity_error: Largest velocity change not explained by the accelerations [m/s].
        acceleration_excess: Largest |a|_inf above max_acceleration [m/s^2], 0 when within.
        final_speed: |v| of the last sample [m/s].
        times_increasing: Whether the times strictly increase.
    """

    residuals: NDArray[np.float64]
    static_residual: float
    tolerance: float
    start_error: float
    position_error: float
    velocity_error: float
    acceleration_excess: float
    final_speed: float
    times_increasing: bool

    def problems(self) -> list[str]:
        """One sentence per condition the continuation breaks."""
        out = []
        if not self.times_increasing:
            out.append("its times do not increase")
        if self.start_error > STOP_START_TOLERANCE:
            out.append(f"it does not start at the plan's last state (off by {self.start_error:.3g})")
        if self.position_error > STOP_POSITION_CONSISTENCY:
            out.append(f"positions and velocities disagree by {self.position_error * 1e3:.3g} mm")
        if self.velocity_error > STOP_VELOCITY_CONSISTENCY:
            out.append(f"velocities and accelerations disagree by {self.velocity_error:.3g} m/s")
        failing = int(np.count_nonzero(~(self.residuals <= self.tolerance)))
        if failing:
            out.append(f"{failing} of its {len(self.residuals)} samples are not balanced")
        if not self.static_residual <= self.tolerance:
            out.append(f"its last position is not statically balanced (residual {self.static_residual:.3g} N)")
        if self.acceleration_excess > 0:
            out.append(f"it exceeds max_acceleration by {self.acceleration_excess:.3g} m/s^2")
        if not self.final_speed <= REST_SPEED:
            out.append(f"it ends at {self.final_speed:.3g} m/s, not at rest (<= {REST_SPEED:g} m/s)")
        return out

    @property
    def valid(self) -> bool:
        """Whether the continuation proves the final state capturable."""
        return not self.problems()


def check_stop(
    scenario: Scenario, trajectory: Trajectory, stop: StopRows, tolerance: float | None = None
) -> StopReport:
    """Judge a stopping continuation of ``trajectory`` on the contacts active at its last sample.

    Every sample (x_i, a_i) is judged with the balance criterion, the last
    position also at rest (a = 0); the velocity change over each interval must
    be dt times an acceleration between its two samples' (within
    ``STOP_VELOCITY_CONSISTENCY``), and the positions follow the velocities
    by the trapezoidal rule (within ``STOP_POSITION_CONSISTENCY``).
    """
    if tolerance is None:
        tolerance = TOLERANCE_RATIO * scenario.mass * float(np.linalg.norm(scenario.gravity))
    key = (tolerance, float(trajectory.t[-1]), trajectory.com[-1].tobytes(), trajectory.com_velocity[-1].tobytes())
    known = _STOP_REPORTS.get(id(stop))
    if known is not None and known[0]() is stop and known[1]() is scenario and known[2] == key:
        return known[3]
    report = _stop_report(scenario, trajectory, stop, tolerance)
    name = id(stop)

    def forget(_: weakref.ref[StopRows]) -> None:  # the entry goes with the continuation (a finalizer costs more)
        _STOP_REPORTS.pop(name, None)

    _STOP_REPORTS[name] = (weakref.ref(stop, forget), weakref.ref(scenario), key, report)
    return report


# The last report of each continuation (by identity), for the same scenario, plan end and tolerance: the
# certificate's search checks the continuation it keeps, and the verdict checks it again on the same data.
_STOP_REPORTS: dict[int, tuple[weakref.ref[StopRows], weakref.ref[Scenario], tuple[Any, ...], StopReport]] = {}


_AT_REST = np.zeros((1, 3))
_AT_REST.setflags(write=False)


def _stop_report(scenario: Scenario, trajectory: Trajectory, stop: StopRows, tolerance: float) -> StopReport:
    contacts = scenario.contact_sets[-1]
    x, v, a = stop.com, stop.com_velocity, stop.com_acceleration
    positions, accelerations = np.concatenate((x, x[-1:])), np.concatenate((a, _AT_REST))  # the last also at rest
    demand = scenario.mass * (scenario.gravity[None, :] - accelerations)
    residuals = contact_set_residuals(contacts, positions, demand)[0]
    increasing, position_error, velocity_error, peak = consistency(stop.t, x, v, a)
    start_error = max(
        abs(float(stop.t[0] - trajectory.t[-1])),
        float(np.max(np.abs(x[0] - trajectory.com[-1]))),
        float(np.max(np.abs(v[0] - trajectory.com_velocity[-1]))),
    )
    return StopReport(
        residuals=residuals[:-1],
        static_residual=float(residuals[-1]),
        tolerance=tolerance,
        start_error=start_error,
        position_error=position_error,
        velocity_error=velocity_error,
        acceleration_excess=max(0.0, peak - scenario.max_acceleration * (1 + ACCELERATION_SLACK)),
        final_speed=vector_norm(v[-1]),
        times_increasing=increasing,
    )


def bound_reasons(scenario: Scenario, trajectory: Trajectory) -> list[str]:
    """The acceleration-bound and reach-limit violations of ``trajectory``'s rows, one sentence each."""
    reasons = []
    rows = len(trajectory.com_acceleration)
    times = scenario.times[:rows]
    peak = np.abs(trajectory.com_acceleration).max(axis=1)
    over = peak > scenario.max_acceleration * (1 + ACCELERATION_SLACK)
    if over.any():
        reasons.append(
            f"|a| exceeds max_acceleration {scenario.max_acceleration:g} m/s^2 (largest {peak.max():.3g}) "
            f"at {times_text(times[over])}"
        )
    for contact in scenario.contacts:
        if contact.reach is None:
            continue
        late = []
        for i, contacts in enumerate(scenario.contact_sets):
            for support in contacts.supports:
                if support.name == contact.name:
                    distance = float(np.linalg.norm(trajectory.com[i] - support.position))
                    if distance > contact.reach + REACH_SLACK:
                        late.append(float(scenario.times[i]))
        if late:
            reasons.append(f"the CoM is beyond the reach {contact.reach:g} m of {contact.name} at {times_text(late)}")
    return reasons


def limit_reasons(scenario: Scenario, trajectory: Trajectory, limits: ComLimits) -> list[str]:
    """The reason of a plan whose CoM leaves ``limits``, with its times (none when inside); rows anchored to a
    region phase are read where the file made it (:func:`~baloco.balance.limits.check_limits`)."""
    report = check_limits(scenario, trajectory, limits)
    times = report.violating_times
    if not times:
        return []
    excess = float(np.max(report.excess)) * 1e3
    return [f"{_outside(limits)}{times_text(times)} (largest excess {excess:.3g} mm)"]


def limit_reasons_of(task: Task | None, limits: ComLimits) -> list[str]:
    """The reasons of ``task`` that :func:`limit_reasons` gave for ``limits`` (none when they were met)."""
    return [] if task is None else [reason for reason in task.reasons if reason.startswith(_outside(limits))]


def _outside(limits: ComLimits) -> str:
    what = f"the kinematic limits of {limits.source}" if limits.source else "its CoM limits"
    return f"the CoM is outside {what} at "


def capturability_reason(scenario: Scenario, trajectory: Trajectory, tolerance: float | None = None) -> str | None:
    """Why ``trajectory``'s ``terminal`` block does not prove its final state capturable on ``scenario``, or
    None when its stopping continuation passes :func:`check_stop`. ``scenario`` has its contacts placed and
    timed as the file says (:func:`~baloco.balance.placement.placement`)."""
    terminal = trajectory.terminal
    if terminal is None:
        return "capturability not established: the file has no terminal block"
    if not terminal.capturable or terminal.stop is None:
        why = f": {terminal.reason}" if terminal.reason else ""
        return f"the final state is not capturable{why}"
    problems = check_stop(scenario, trajectory, terminal.stop, tolerance).problems()
    if problems:
        return "the stopping continuation fails the check: " + "; ".join(problems)
    return None


def final_target(scenario: Scenario) -> NDArray[np.float64] | None:
    """Where the plan must end: the final position, else the reference's end, else nowhere in particular
    (read-only)."""
    sampled = scenario.sampled_target
    if sampled is not None and scenario.num_intervals * scenario.dt == scenario.duration:
        last: NDArray[np.float64] = sampled[-1]  # the target at the same last time, kept
        return last
    return scenario.target(scenario.duration)


def task_verdict(
    scenario: Scenario,
    trajectory: Trajectory,
    report: BalanceReport,
    limits: ComLimits | None = None,
    warn: bool = True,
) -> Task:
    """Whether ``trajectory`` does ``scenario``'s task, with one reason per failing condition.

    With ``limits`` (the linear CoM limits the plan was made within, e.g. a robot's kinematic limits) a CoM
    outside them is a reason (:func:`limit_reasons`), and then, when they carry torque limits, a contact force
    asking a joint for more than its limit, the last one (:func:`~baloco.balance.torques.torque_reasons`).
    With ``warn`` the contacts no CoM position of the plan (nor the straight-line guess) can use are named.
    On a scenario with regions every condition is judged on the file's ``contact_positions``, and a position outside
    its region (or missing) is a reason; with ``contact_times`` on the contacts made at those times, each
    phase made or broken at another time than the scenario's being a warning (given even without ``warn``).
    """
    original = scenario
    placed = placement(scenario, trajectory)
    scenario = placed.scenario
    reasons: list[str] = [*report.placement_problems, *report.key_problems]
    if not report.forces_valid:
        reasons.append(
            f"the stored contact_forces depart from a valid force distribution by {report.force_error:.3g} N "
            "(their sum, a contact's cone or max_force, or a force of an inactive contact)"
        )
    if trajectory.solver.termination is Termination.SOLVER_FAILED:
        reasons.append(f"the method failed: {trajectory.solver.message}")
    if not report.consistent:
        reasons.append(
            f"the rows are inconsistent with their discretization, the initial state or the time grid "
            f"(by {max(report.kinematic_error, report.time_error):.3g})"
        )
    if report.failing.any():
        reasons.append(
            f"not balanced at {times_text(report.unbalanced_times)} (largest residual {report.max_residual:.3g} N)"
        )
    reasons += bound_reasons(scenario, trajectory)
    target = final_target(scenario)
    if target is not None:
        miss = float(np.linalg.norm(trajectory.com[-1] - target))
        if miss > FINAL_POSITION_TOLERANCE:
            reasons.append(
                f"ends {miss * 1e3:.3g} mm from its final position (tolerance {FINAL_POSITION_TOLERANCE * 1e3:g} mm)"
            )
    for key, wanted, reached, tolerance, unit in (
        ("final_velocity", scenario.final_velocity, trajectory.com_velocity[-1], FINAL_VELOCITY_TOLERANCE, "m/s"),
        (
            "final_acceleration",
            scenario.final_acceleration,
            trajectory.com_acceleration[-1],
            FINAL_ACCELERATION_TOLERANCE,
            "m/s^2",
        ),
    ):
        if wanted is not None:
            miss = float(np.linalg.norm(reached - wanted))
            if miss > tolerance:
                reasons.append(f"ends {miss:.3g} {unit} from its {key} (tolerance {tolerance:g} {unit})")
    capturability = capturability_reason(scenario, trajectory, report.tolerance)
    if capturability is not None:
        reasons.append(capturability)
    if limits is not None:
        reasons += limit_reasons(original, trajectory, limits)
        torques = placed_limits(original, trajectory, limits).torques
        if torques is not None:
            reasons += torque_reasons(scenario, trajectory, torques)
    warnings = (*placed.retimed, *(_warnings(scenario, trajectory) if warn else ()))
    return Task(done=not reasons, reasons=tuple(reasons), warnings=warnings)


def _warnings(scenario: Scenario, trajectory: Trajectory) -> tuple[str, ...]:
    with_line = len(scenario.times) == len(trajectory.com)  # the straight-line guess on the same samples
    return tuple(str(w) for w in contact_warnings(scenario, [trajectory.com], with_line))


def judge(
    scenario: Scenario, trajectory: Trajectory, warn: bool = False, limits: ComLimits | None = None
) -> Trajectory:
    """``trajectory`` judged by the independent check: a new :class:`~baloco.trajectory.Verdict` (status,
    residuals, task verdict; the ``terminal`` certificate the trajectory carries kept) and the check's multipliers.

    The multipliers written are the check's: the method's own where they
    certify a row, the NNLS ones elsewhere. A method may therefore leave its
    multipliers at zero and let the check find them. The task verdict
    (:func:`task_verdict`) judges the trajectory's ``terminal`` certificate
    when it carries one; with ``warn`` it names the contacts no CoM position
    of the plan (nor the straight-line guess) can use (off by default: the
    controller's windows judge every plan, and the warnings, which cost more
    than the check, matter only for a final one); with ``limits`` it judges the
    CoM against them too.
    """
    report = check_balance(scenario, trajectory)
    solver = trajectory.solver
    if not report.forces_valid:
        solver = solver.noted(
            f"stored contact_forces depart from a valid force distribution by {report.force_error:.3g} N"
        )
    if not report.consistent:
        solver = solver.noted(
            f"rows depart from the {trajectory.discretization.value} discretization by {report.kinematic_error:.3g}"
            f" (tolerance {KINEMATIC_TOLERANCE:g}) or their times from i dt by {report.time_error:.3g} s"
        )
    judged = trajectory.with_(
        alpha=report.alpha,
        solver=solver,
        details=replace(trajectory.details, stored_forces=None),  # derived from the check's multipliers from now on
    )
    return judged.with_verdict(
        Verdict(
            status=Status.BALANCED if report.balanced else Status.NOT_BALANCED,
            max_residual=report.max_residual,
            unbalanced_times=tuple(report.unbalanced_times),
            residuals=report.residuals,
            task=task_verdict(scenario, judged, report, limits, warn=warn),
            terminal=trajectory.terminal,
            margins=report.margins,
        )
    )
