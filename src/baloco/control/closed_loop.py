"""Closed-loop runs of the controller in the simulated plant, and the open-loop baseline.

:func:`run` drives a :class:`~baloco.control.controller.Controller` and a
:class:`~baloco.control.plant.Plant` period by period (:class:`Run`);
:func:`replay` plays a full-horizon plan (:func:`full_plan`) open loop in
the same plant.

The closed loop is written as a ``baloco-trajectory/1`` file (see
:meth:`ClosedLoop.trajectory`), judged by the closed-loop task verdict
(:func:`baloco.control.verdict.closed_loop_task`), with ``finite-difference`` rows: acceleration
row k is the plant's realized mean acceleration over [t_k, t_k+1] (pushes
included), so velocity row k is the plant's true velocity at t_k, and the
position rows integrate them by the finite-difference rule
x_k+1 = x_k + v_k+1 dt, so the file is exactly consistent. Position row k
then leads the plant's true position by (v_k - v_0) dt / 2 (with v_0 = 0 it is
the true position at mid-period, t_k + dt/2, to O(dt^2)); the largest such
offset is stored as ``row_position_offset`` and the true positions as
``closed_loop.true_com`` (:class:`baloco.trajectory.ClosedLoopDetails`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..balance import judge
from ..balance.placement import placement
from ..exceptions import BalocoError
from ..methods import DEFAULT_METHOD, solve
from ..methods.terminal import terminal
from ..model import Scenario
from ..model.positions import ContactPositions
from ..model.timing import PhaseTimes, phase_times, with_phase_times
from ..trajectory import ClosedLoopDetails, Discretization, Iteration, SolverHistory, Terminal, Trajectory
from .controller import Controller, MpcOptions, WindowPlan, command
from .plant import Disturbances, FallCriterion, PeriodRecord, Plant, State, constant
from .verdict import closed_loop_task
from .window import chosen_positions, cut_window, positions_with


@dataclass(frozen=True)
class Period:
    """One control period of a closed-loop run: the plan and what the plant did."""

    plan: WindowPlan | None
    record: PeriodRecord


@dataclass(frozen=True)
class ClosedLoop:
    """A closed-loop (or open-loop replay) run.

    Attributes:
        scenario: The scenario that was run.
        method: Planning method, or ``open-loop:METHOD`` for a replayed plan.
        horizon: Window length [s] (the scenario's duration for a replay).
        disturbances: What the plant was subjected to.
        periods: One entry per control period simulated.
        fall_time: When the fall criterion was met [s], ``None`` if never.
        fall_reason: Which condition, else ``""``.
        warm_start: Whether windows were warm-started.
        contact_positions: On a scenario with regions, where each region phase was made (the frozen
            footholds; a phase the run did not reach: the latest choice), ``None`` without regions.
        contact_times: The phase times of the contacts whose step timing the controller adapted
            (``step_timing``), ``None`` when every contact kept the scenario's.
    """

    scenario: Scenario
    method: str
    horizon: float
    disturbances: Disturbances
    periods: tuple[Period, ...]
    fall_time: float | None
    fall_reason: str
    warm_start: bool = True
    contact_positions: ContactPositions | None = None
    contact_times: PhaseTimes | None = None

    @property
    def fell(self) -> bool:
        """Whether the robot fell."""
        return self.fall_time is not None

    @property
    def solve_seconds(self) -> NDArray[np.float64]:
        """Wall time of each period's solve [s] (zero for a replay)."""
        return np.array([p.plan.seconds if p.plan else 0.0 for p in self.periods])

    @property
    def subproblems(self) -> NDArray[np.int64]:
        """Convex subproblems solved in each period."""
        return np.array([p.plan.subproblems if p.plan else 0 for p in self.periods], dtype=np.int64)

    @property
    def true_com(self) -> NDArray[np.float64]:
        """The plant's CoM at the control samples [m], ``(periods + 1, 3)``."""
        rows = [self.periods[0].record.start.position] + [p.record.end.position for p in self.periods]
        return np.array(rows)

    @property
    def true_velocity(self) -> NDArray[np.float64]:
        """The plant's CoM velocity at the control samples [m/s]."""
        rows = [self.periods[0].record.start.velocity] + [p.record.end.velocity for p in self.periods]
        return np.array(rows)

    def trajectory(self) -> Trajectory:
        """The run as a ``baloco-trajectory/1`` trajectory on the scenario's grid, judged by the check, with the
        capturability certificate of its final state (``terminal``) and the closed-loop task verdict
        (:func:`~baloco.control.verdict.closed_loop_task`).

        Raises:
            BalocoError: when the run stopped before the scenario's end.
        """
        s = self.scenario
        k = s.num_intervals
        if len(self.periods) < k:
            raise BalocoError(f"the run stopped after {len(self.periods)} of {k} periods (stop_on_fall)")
        periods = self.periods[:k]
        dt = s.dt
        velocity = np.array([s.initial_velocity] + [p.record.end.velocity for p in periods])
        acceleration = np.diff(velocity, axis=0) / dt
        velocity = np.vstack([s.initial_velocity, s.initial_velocity + np.cumsum(acceleration * dt, axis=0)])
        position = np.vstack([s.initial_position, s.initial_position + np.cumsum(velocity[1:] * dt, axis=0)])
        sets = (s if self.contact_times is None else with_phase_times(s, self.contact_times)).contact_sets[:k]
        alpha = [np.zeros(c.size) for c in sets]  # judge() fills in the check's multipliers
        iterations: list[Iteration] = []
        for p in periods:
            if p.plan is not None and p.plan.trajectory is not None:
                iterations.extend(p.plan.trajectory.solver.iterations)
        true_com = self.true_com
        placed: dict[str, Any] = {}
        if self.contact_positions is not None:
            placed["contact_positions"] = self.contact_positions
        if self.contact_times is not None:
            placed["contact_times"] = self.contact_times
        trajectory = Trajectory.planned(
            s,
            self.method,
            Discretization.FINITE_DIFFERENCE,
            com=position,
            com_velocity=velocity,
            com_acceleration=acceleration,
            alpha=alpha,
            solver=SolverHistory(
                tuple(iterations), message="fell" if self.fell else "", seconds=float(np.sum(self.solve_seconds))
            ),
            closed_loop=self.block(row_offset=float(np.max(np.abs(position - true_com[: k + 1])))),
            **placed,
        )
        trajectory = trajectory.with_verdict(replace(trajectory.verdict, terminal=self.certificate(trajectory)))
        judged = judge(s, trajectory)
        return judged.with_verdict(replace(judged.verdict, task=closed_loop_task(s, judged)))

    def certificate(self, trajectory: Trajectory) -> Terminal:
        """The capturability certificate of the closed loop's final state (as for plans,
        :func:`baloco.methods.terminal.terminal`), on the contacts where and when the run made them; none
        searched after a fall."""
        if self.fell:
            return Terminal(False, None, f"the robot fell at t = {self.fall_time:.2f} s")
        return terminal(placement(self.scenario, trajectory).scenario, trajectory)

    def block(self, row_offset: float | None = None) -> ClosedLoopDetails:
        """The ``closed_loop`` block of the trajectory file (one entry per simulated period)."""
        d = self.disturbances
        return ClosedLoopDetails(
            method=self.method,
            horizon=self.horizon,
            control_period=self.scenario.dt,
            periods=len(self.periods),
            warm_start=self.warm_start,
            fell=self.fell,
            fall_time=self.fall_time,
            fall_reason=self.fall_reason,
            solve_seconds=self.solve_seconds,
            subproblems=self.subproblems,
            plan_balanced=tuple(bool(p.plan.balanced) if p.plan else None for p in self.periods),
            commanded_acceleration=np.array([p.record.commanded for p in self.periods]).reshape(-1, 3),
            realized_acceleration=np.array([p.record.realized for p in self.periods]).reshape(-1, 3),
            shortfall=np.array([p.record.shortfall for p in self.periods], dtype=float),
            true_com=self.true_com,
            true_velocity=self.true_velocity,
            pushes=tuple(push for p in self.periods for push in p.record.pushes),
            mass_error=d.mass_error,
            noise=d.noise,
            seed=d.seed,
            row_position_offset=row_offset,
        )


def _periods(scenario: Scenario, settle: float) -> int:
    return scenario.num_intervals + math.ceil(settle / scenario.dt - 1e-9)


@dataclass
class Run:
    """A closed-loop run in progress; copy it (``copy.deepcopy``) to branch from a given instant."""

    scenario: Scenario
    options: MpcOptions
    plant: Plant
    controller: Controller
    periods: list[Period] = field(default_factory=list)

    def step(self) -> Period:
        """Measure, plan, and run the plant for one period.

        The region phases starting within the period are fixed where this period's plan put them
        (:meth:`Controller.start_phases`), and the plant continues on those footholds, and on the step
        timing the controller adapted (``step_timing``).
        """
        measured = self.plant.measure()
        plan = self.controller.control(measured)
        self.controller.start_phases(self.plant.state.time + self.scenario.dt)
        if self.plant.scenario is not self.controller.scenario:
            self.plant.place(self.controller.scenario)
        record = self.plant.advance(plan.command, self.scenario.dt)
        period = Period(plan, record)
        self.periods.append(period)
        return period

    @property
    def total_periods(self) -> int:
        """Periods of a whole run: the scenario plus the settle time."""
        return _periods(self.scenario, self.options.settle)

    @property
    def done(self) -> bool:
        """Whether the run is over: every period run, or the fall with ``stop_on_fall``."""
        return len(self.periods) >= self.total_periods or (self.options.stop_on_fall and self.plant.fell)

    def finish(self) -> ClosedLoop:
        """Run to the end (scenario plus settle time, or the fall with ``stop_on_fall``)."""
        while not self.done:
            self.step()
        return self.result()

    def result(self) -> ClosedLoop:
        """The periods run so far."""
        return ClosedLoop(
            self.scenario,
            self.options.method,
            self.options.horizon,
            self.plant.disturbances,
            tuple(self.periods),
            self.plant.fall_time,
            self.plant.fall_reason,
            self.options.warm_start,
            self.controller.positions if self.scenario.has_regions else None,
            adapted_times(self.scenario, self.controller.scenario),
        )


def adapted_times(given: Scenario, made: Scenario) -> PhaseTimes | None:
    """The phase times in ``made`` of the contacts whose times differ from ``given``'s, ``None`` if none."""
    before, after = phase_times(given), phase_times(made)
    changed = {name: rows for name, rows in after.items() if rows != before[name]}
    return changed or None


def start(
    scenario: Scenario,
    options: MpcOptions | None = None,
    disturbances: Disturbances | None = None,
    criterion: FallCriterion | None = None,
) -> Run:
    """A closed-loop run of ``scenario`` at its first period."""
    options = options or MpcOptions()
    plant = Plant(scenario, disturbances, substeps=options.substeps, criterion=criterion)
    return Run(scenario, options, plant, Controller(scenario, options))


def run(
    scenario: Scenario,
    options: MpcOptions | None = None,
    disturbances: Disturbances | None = None,
    criterion: FallCriterion | None = None,
) -> ClosedLoop:
    """Run ``scenario`` in closed loop: replan every ``dt`` over the horizon, apply the first control."""
    return start(scenario, options, disturbances, criterion).finish()


def replay(
    scenario: Scenario,
    plan: Trajectory,
    disturbances: Disturbances | None = None,
    substeps: int = 10,
    settle: float = 0.0,
    criterion: FallCriterion | None = None,
    stop_on_fall: bool = False,
) -> ClosedLoop:
    """Play a full-horizon ``plan`` open loop in the same plant: its accelerations, no feedback.

    Past the plan's end the last acceleration row of ``plan`` is held at zero
    (the command a = 0). On a scenario with regions the plant's contacts are
    where the plan made them (its ``contact_positions``).
    """
    placed = scenario
    if scenario.has_regions and plan.contact_positions is not None:
        placed = scenario.with_positions(plan.contact_positions)
    plant = Plant(placed, disturbances, substeps=substeps, criterion=criterion)
    periods: list[Period] = []
    rows = len(plan.com_acceleration)
    for k in range(_periods(scenario, settle)):
        played = command(plan, k) if k < rows else constant(np.zeros(3))
        periods.append(Period(None, plant.advance(played, scenario.dt)))
        if stop_on_fall and plant.fell:
            break
    return ClosedLoop(
        scenario,
        f"open-loop:{plan.method}",
        scenario.duration,
        plant.disturbances,
        tuple(periods),
        plant.fall_time,
        plant.fall_reason,
        warm_start=False,
        contact_positions=plan.contact_positions if scenario.has_regions else None,
    )


def closeness(closed: ClosedLoop, plan: Trajectory) -> float:
    """Largest distance between the plant's CoM at the samples and the plan's CoM rows [m]."""
    n = min(len(plan.com), len(closed.periods) + 1)
    return float(np.max(np.linalg.norm(closed.true_com[:n] - plan.com[:n], axis=1)))


def full_plan(
    scenario: Scenario, method: str = DEFAULT_METHOD, support_margin: float = 0.01, **solver_options: Any
) -> Trajectory:
    """The full-horizon plan of ``scenario`` on the same shrunk feet the controller's windows use.

    This is the open-loop baseline of :func:`replay`: one window covering the
    whole scenario from its initial state. On a scenario with regions its
    ``contact_positions`` are in the scenario's phase order.
    """
    initial = np.zeros(3) if scenario.initial_acceleration is None else scenario.initial_acceleration
    state = State(0.0, scenario.initial_position, scenario.initial_velocity, initial)
    window = cut_window(scenario, 0.0, scenario.duration, state, support_margin)
    plan = solve(window, method=method, **solver_options).with_(scenario=scenario.name)
    if not scenario.has_regions or plan.contact_positions is None:
        return plan
    return plan.with_(contact_positions=positions_with(scenario, chosen_positions(scenario, 0.0, window, plan)))
