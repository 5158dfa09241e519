"""Receding-horizon control: replan every control period over a short preview window.

At each control period t_k = k dt the controller

1. measures the CoM state of the plant (:class:`baloco.control.plant.Plant`),
2. cuts the scenario to the window [t_k, t_k + H] (:func:`cut_window`): the
   contact phases shifted by -t_k and clipped to the window, the measured state
   as initial conditions, and a window end defined from the scenario
   (:func:`target`),
3. plans the window with ``aqp`` or ``fppsca``, warm-started from the previous
   window's plan shifted by one period (:func:`warm_start`),
4. sends the first period of the plan to the plant as the commanded
   acceleration: constant a_0 for the finite-difference plan of ``aqp``,
   a_0 + j_0 tau for the jerk plan of ``fppsca``.

The control period is the scenario's ``dt``; resample a scenario with
``dataclasses.replace(scenario, dt=...)`` for another one. Past the scenario's
end the window keeps the contacts active at its last sample and the final
target, so every window has the same length and the robot keeps standing.

The closed loop is written as a ``baloco-trajectory/1`` file (see
:meth:`ClosedLoop.trajectory`) with ``finite-difference`` rows: acceleration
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
import time
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..balance import judge
from ..exceptions import BalocoError, OptionError
from ..methods import METHODS, solve
from ..model import TIME_EPS, Contact, Reference, Scenario
from ..trajectory import ClosedLoopDetails, Discretization, Iteration, Trajectory
from .estimator import Feedback
from .plant import Command, Disturbances, FallCriterion, PeriodRecord, Plant, State, constant, linear

DEFAULT_HORIZON = 1.6  # [s] preview window H of the controller


def target(scenario: Scenario, t: float) -> NDArray[np.float64]:
    """Where the scenario wants the CoM at time ``t`` [m].

    The reference x_r(t) when the scenario has one (held after its last
    waypoint); otherwise the straight line from the initial to the final
    position, travelled at constant speed over the scenario's duration and
    held after it (the paper's initial guess for ``aqp``); otherwise the
    initial position.
    """
    position = scenario.target(float(t))
    return scenario.initial_position.copy() if position is None else position


def _breakpoints(scenario: Scenario) -> NDArray[np.float64]:
    """Times where :func:`target` changes slope."""
    if scenario.reference is not None:
        return scenario.reference.times
    return np.array([0.0, scenario.duration])


def cut_window(
    scenario: Scenario,
    start: float,
    horizon: float,
    state: State,
    support_margin: float = 0.0,
    free_start: bool = False,
) -> Scenario:
    """The scenario seen from ``start`` over the next ``horizon`` seconds, starting from ``state``.

    The window has the scenario's ``dt`` and round(horizon / dt) intervals
    (at least 2). Phases are shifted by ``-start``; those over before the
    window or starting after it are dropped, a phase under way starts at 0,
    and the contacts continue past the scenario's end
    (:attr:`~baloco.model.Scenario.continued_contacts`). The window's
    reference is :func:`target` over the window (exact, breakpoints kept)
    and its final position :func:`target` at the window's end: the
    terminal constraint of ``aqp``. With ``support_margin`` [m] every
    rectangle is shrunk by that much on each side, so that plans keep their
    contact forces that far inside the real feet. With ``free_start`` the
    window's initial acceleration is ``None`` (a decision of the jerk plan,
    docs/mpc.md), else ``state.acceleration``.

    Raises:
        OptionError: when ``horizon`` is not positive.
    """
    if not horizon > 0:
        raise OptionError("horizon", f"expected a positive number of seconds, got {horizon!r}")
    intervals = max(2, round(horizon / scenario.dt))
    length = intervals * scenario.dt
    contacts: list[Contact] = []
    for contact in scenario.continued_contacts:
        phases = []
        for phase in contact.phases:
            end = None if phase.end is None else phase.end - start
            if end is not None and end <= TIME_EPS:
                continue
            shifted_start = phase.start - start
            if shifted_start > length + TIME_EPS:
                continue
            phases.append(replace(phase, start=max(shifted_start, 0.0), end=end))
        shape = contact.shape
        if support_margin > 0 and shape.kind == "rectangle" and shape.size is not None:
            size = (max(shape.size[0] - 2 * support_margin, 0.0), max(shape.size[1] - 2 * support_margin, 0.0))
            shape = replace(shape, size=size)
        contacts.append(replace(contact, shape=shape, phases=tuple(phases)))
    inner = [b - start for b in _breakpoints(scenario) if TIME_EPS < b - start < length - TIME_EPS]
    times = np.array([0.0, *inner, length])
    reference = Reference(times, np.array([target(scenario, start + tau) for tau in times]))
    return replace(
        scenario,
        name=f"{scenario.name}@{start:.3f}",
        duration=length,
        initial_position=np.array(state.position, dtype=float),
        initial_velocity=np.array(state.velocity, dtype=float),
        initial_acceleration=None if free_start else np.array(state.acceleration, dtype=float),
        final_position=reference.positions[-1].copy(),
        reference=reference,
        contacts=tuple(contacts),
    )


def initial_height(scenario: Scenario) -> float:
    """The CoM's initial height above its lowest contact point at t = 0 [m] (0 with none)."""
    points = scenario.contact_sets[0].points
    if len(points) == 0:
        return 0.0
    up = -scenario.gravity / float(np.linalg.norm(scenario.gravity))
    return float(scenario.initial_position @ up - np.min(points @ up))


def shift(rows: NDArray[np.float64], steps: int = 1) -> NDArray[np.float64]:
    """``rows`` advanced by ``steps`` samples, the last row repeated to keep the shape."""
    rows = np.asarray(rows, dtype=float)
    if steps <= 0:
        return rows.copy()
    tail = np.repeat(rows[-1:], min(steps, len(rows)), axis=0)
    return np.vstack([rows[steps:], tail])[: len(rows)]


def warm_start(method: str, previous: Trajectory) -> dict[str, Any]:
    """Solver options that start ``method`` from ``previous`` (last window's plan) shifted by one period.

    ``aqp`` gets the CoM rows shifted (it pins the first to the measured
    position and the last to the new window end); ``fppsca`` gets the jerks
    j_i = (a_{i+1} - a_i) / dt shifted.
    """
    if method == "aqp":
        return {"initial_guess": shift(previous.com)}
    if method == "fppsca":
        jerk = np.diff(previous.com_acceleration, axis=0) / previous.dt
        return {"initial_guess": shift(jerk), "previous_acceleration": previous.com_acceleration[1].copy()}
    return {}


@dataclass(frozen=True)
class MpcOptions:
    """Options of the receding-horizon controller.

    Attributes:
        method: Planning method of each window, ``aqp`` or ``fppsca``.
        horizon: Window length H [s].
        warm_start: Start each window from the previous plan shifted by one period.
        solver_options: Further options of the method (e.g. ``max_subproblems``).
        substeps: Plant integration steps per control period.
        settle: Time simulated past the scenario's end [s], so that a fall the
            horizon would hide is still seen.
        stop_on_fall: End the run at the fall (no trajectory can then be written).
        support_margin: Shrink of the feet in every window [m] (see :func:`cut_window`).
        free_start: ``fppsca`` windows leave a_0 free (see docs/mpc.md); else
            they start from the plant's last realised acceleration.
        sensor_noise: Position measurement sigma [m] the state filter assumes
            (velocity: sigma / dt): the sensor's, so the CLI and the push sweep
            pass the simulated noise when there is some (:meth:`for_sensor`);
            0 plans from the raw measurements
            (:class:`~baloco.control.estimator.SteadyKalman`).
        process_noise: Acceleration disturbance sigma [m/s^2] the filter assumes.
        innovation_gate: Velocity innovation [sigmas] that resets the filter (a push).
        mass_adaptation: Rate of the mass-ratio estimate per period, 0 for none
            (:class:`~baloco.control.estimator.MassRatio`).
        min_height_ratio: ``fppsca`` windows keep the CoM at least this
            fraction of its initial height above the supports
            (``FppscaOptions.min_height``: the legs' shortest length; the
            plant's collapse criterion is at 0.5); 0 for none.
    """

    method: str = "aqp"
    horizon: float = DEFAULT_HORIZON
    warm_start: bool = True
    solver_options: Mapping[str, Any] = field(default_factory=dict)
    substeps: int = 10
    settle: float = 0.0
    stop_on_fall: bool = False
    support_margin: float = 0.01
    free_start: bool = True
    boundary_jerk: bool = True
    sensor_noise: float = 0.005
    process_noise: float = 0.2
    innovation_gate: float = 3.0
    mass_adaptation: float = 0.1
    min_height_ratio: float = 0.6

    def for_sensor(self, noise: float) -> MpcOptions:
        """These options with the filter set for a sensor of position sigma ``noise`` [m] (unchanged for 0)."""
        return replace(self, sensor_noise=noise) if noise > 0 else self

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise OptionError("method", f"expected one of {', '.join(METHODS)}, got {self.method!r}")
        if not self.horizon > 0:
            raise OptionError("horizon", f"expected a positive number of seconds, got {self.horizon!r}")
        if not self.settle >= 0:
            raise OptionError("settle", f"expected a number of seconds >= 0, got {self.settle!r}")
        bounds = {
            "sensor_noise": (0.0, math.inf, "metres >= 0"),
            "process_noise": (1e-12, math.inf, "a positive acceleration [m/s^2]"),
            "innovation_gate": (1e-12, math.inf, "a positive number of standard deviations"),
            "mass_adaptation": (0.0, 1.0, "a rate in [0, 1]"),
            "min_height_ratio": (0.0, 1.0, "a fraction in [0, 1]"),
        }
        for name, (low, high, expected) in bounds.items():
            if not low <= getattr(self, name) <= high:
                raise OptionError(name, f"expected {expected}, got {getattr(self, name)!r}")


@dataclass(frozen=True)
class WindowPlan:
    """The plan of one control period.

    Attributes:
        window: The window scenario that was planned.
        trajectory: The window's plan, ``None`` when the solver failed.
        command: What was sent to the plant for the period.
        seconds: Wall time of the solve [s].
        subproblems: Convex subproblems solved.
        message: Why the solver failed, else ``""``.
    """

    window: Scenario
    trajectory: Trajectory | None
    command: Command
    seconds: float
    subproblems: int
    message: str = ""

    @property
    def balanced(self) -> bool:
        """Whether the window's plan passed the independent check."""
        return self.trajectory is not None and self.trajectory.is_balanced


def command(plan: Trajectory, row: int = 0) -> Command:
    """The plan's acceleration over [t_row, t_row + dt].

    Jerk plans: a_row + j_row tau, exactly. Finite-difference plans: row
    ``row`` held over the period. Past the plan's last row: zero.
    """
    a = plan.com_acceleration
    if plan.discretization is Discretization.JERK:
        if row + 1 < len(a):
            return linear(a[row], (a[row + 1] - a[row]) / plan.dt)
        return constant(a[-1] if row < len(a) else np.zeros(3))
    return constant(a[row] if row < len(a) else np.zeros(3))


class Controller:
    """The receding-horizon controller: one window plan per control period.

    :meth:`control` estimates the state and the mass ratio (:class:`Feedback`),
    plans the window and corrects the command for the estimated mass;
    :meth:`plan` is the planning step alone.
    """

    def __init__(self, scenario: Scenario, options: MpcOptions | None = None) -> None:
        self.scenario = scenario
        self.options = options or MpcOptions()
        self.previous: Trajectory | None = None
        o = self.options
        self.feedback = Feedback(
            scenario.dt, scenario.gravity, o.sensor_noise, o.process_noise, o.innovation_gate, o.mass_adaptation
        )

    def control(self, measured: State) -> WindowPlan:
        """Estimate the state from ``measured``, plan the window, and return the plan with the command to send."""
        plan = self.plan(self.feedback.estimate(measured))
        return replace(plan, command=self.feedback.send(plan.command))

    def plan(self, state: State) -> WindowPlan:
        """Plan the window starting at ``state.time`` from ``state``."""
        o = self.options
        free = o.free_start and o.method == "fppsca"
        window = cut_window(self.scenario, state.time, o.horizon, state, o.support_margin, free)
        extra: dict[str, Any] = dict(o.solver_options)
        if o.method == "fppsca" and o.min_height_ratio > 0:
            extra.setdefault("min_height", o.min_height_ratio * initial_height(self.scenario))
        if o.warm_start and self.previous is not None and len(self.previous.com) == window.num_intervals + 1:
            extra.update(warm_start(o.method, self.previous))
            if not o.boundary_jerk:
                extra.pop("previous_acceleration", None)
        tick = time.perf_counter()
        try:
            plan = solve(window, method=o.method, terminal=False, **extra)
        except OptionError:
            raise
        except BalocoError as exc:
            seconds = time.perf_counter() - tick
            fallback = command(self.previous, 1) if self.previous is not None else constant(np.zeros(3))
            self.previous = None
            return WindowPlan(window, None, fallback, seconds, 0, str(exc))
        seconds = time.perf_counter() - tick
        self.previous = plan
        return WindowPlan(window, plan, command(plan), seconds, len(plan.iterations))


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
    """

    scenario: Scenario
    method: str
    horizon: float
    disturbances: Disturbances
    periods: tuple[Period, ...]
    fall_time: float | None
    fall_reason: str
    warm_start: bool = True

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
        """The run as a ``baloco-trajectory/1`` trajectory on the scenario's grid, judged by the check.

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
        sets = s.contact_sets[:k]
        alpha = [np.zeros(c.size) for c in sets]  # judge() fills in the check's multipliers
        iterations: list[Iteration] = []
        for p in periods:
            if p.plan is not None and p.plan.trajectory is not None:
                iterations.extend(p.plan.trajectory.iterations)
        true_com = self.true_com
        trajectory = Trajectory.planned(
            s,
            self.method,
            Discretization.FINITE_DIFFERENCE,
            com=position,
            com_velocity=velocity,
            com_acceleration=acceleration,
            alpha=alpha,
            iterations=iterations,
            solve_seconds=float(np.sum(self.solve_seconds)),
            message="fell" if self.fell else "",
            closed_loop=self.block(row_offset=float(np.max(np.abs(position - true_com[: k + 1])))),
        )
        return judge(s, trajectory)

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
        """Measure, plan, and run the plant for one period."""
        measured = self.plant.measure()
        plan = self.controller.control(measured)
        record = self.plant.advance(plan.command, self.scenario.dt)
        period = Period(plan, record)
        self.periods.append(period)
        return period

    def finish(self) -> ClosedLoop:
        """Run to the end (scenario plus settle time, or the fall with ``stop_on_fall``)."""
        total = _periods(self.scenario, self.options.settle)
        while len(self.periods) < total and not (self.options.stop_on_fall and self.plant.fell):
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
        )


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
    (the command a = 0).
    """
    plant = Plant(scenario, disturbances, substeps=substeps, criterion=criterion)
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
    )


def closeness(closed: ClosedLoop, plan: Trajectory) -> float:
    """Largest distance between the plant's CoM at the samples and the plan's CoM rows [m]."""
    n = min(len(plan.com), len(closed.periods) + 1)
    return float(np.max(np.linalg.norm(closed.true_com[:n] - plan.com[:n], axis=1)))


def full_plan(
    scenario: Scenario, method: str = "aqp", support_margin: float = 0.01, **solver_options: Any
) -> Trajectory:
    """The full-horizon plan of ``scenario`` on the same shrunk feet the controller's windows use.

    This is the open-loop baseline of :func:`replay`: one window covering the
    whole scenario from its initial state.
    """
    initial = np.zeros(3) if scenario.initial_acceleration is None else scenario.initial_acceleration
    state = State(0.0, scenario.initial_position, scenario.initial_velocity, initial)
    window = cut_window(scenario, 0.0, scenario.duration, state, support_margin)
    return solve(window, method=method, **solver_options).with_(scenario=scenario.name)
