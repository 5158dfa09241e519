"""The receding-horizon controller: replan every control period over a short preview window.

At each control period t_k = k dt the controller

1. measures the CoM state of the plant (:class:`baloco.control.plant.Plant`),
2. cuts the scenario to the window [t_k, t_k + H]
   (:func:`~baloco.control.window.cut_window`): the contact phases shifted by
   -t_k and clipped to the window, the measured state as initial conditions,
   and a window end defined from the scenario
   (:func:`~baloco.control.window.target`),
3. plans the window with a registered method (``aqp``, ``fppsca``, ...),
   warm-started from the previous window's plan shifted by one period (the
   method's :attr:`~baloco.methods.Method.warm_start`), with the options the
   method takes for the controller's request
   (:attr:`~baloco.methods.Method.window_options`),
4. sends the first period of the plan to the plant as the commanded
   acceleration: constant a_0 for a finite-difference plan (``aqp``),
   a_0 + j_0 tau for a jerk plan (``fppsca``).

What the controller does differently per method it reads from the method's
registration, never from its name: a method whose plan has a continuous
acceleration (:attr:`~baloco.methods.Formulation.continuous_acceleration`)
gets a free start and the touch-down delay; one that chooses region positions
(:attr:`~baloco.methods.Method.regions`) is first tried with the kept
footholds and then prefers the latest choice.

A contact phase with a region (``phases[k].region``) that has not started
stays free in every window, so each window plan chooses its position again
(``aqp`` optimises it jointly with the CoM); when a period's interval
contains its start, :meth:`Controller.start_phases` fixes it where the
latest plan put it, and every later window and the plant use that foothold.
A window whose solve fails leaves the previous choice (at first, the
region's default: the centre of its inset region).

The control period is the scenario's ``dt``; resample a scenario with
``dataclasses.replace(scenario, dt=...)`` for another one. Past the scenario's
end the window keeps the contacts active at its last sample and the final
target, so every window has the same length and the robot keeps standing.
"""

from __future__ import annotations

import copy
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..exceptions import BalocoError, OptionError, UnsupportedError
from ..methods import COLD, DEFAULT_METHOD, METHODS, Method, WarmStart, WindowRequest, get, prepare, solve
from ..model import TIME_EPS, ComLimits, Scenario
from ..model.positions import ContactPositions
from ..model.timing import at_nominal_times, earlier_step, earlier_touch_downs, next_steps
from ..trajectory import Discretization, Trajectory
from .estimator import Feedback
from .plant import Command, State, constant, linear
from .window import chosen_positions, cut_window, guide_window, initial_height, positions_with, preferred_in

DEFAULT_HORIZON = 1.6  # [s] preview window H of the controller
MIN_SWING = 0.4  # [s] shortest swing of a step the timing adaptation makes earlier (docs/mpc.md, Step timing)
FOOTHOLD_WEIGHT = 1.0  # [N^2/m^2] the position cost towards the latest choice (docs/mpc.md, Foothold adaptation)
WINDOW_TOLERANCE = 5e-4  # a window's stop test: largest residual / (M |g|), half the contract's 1e-3
WINDOW_BUDGET = 200  # subproblems a window may take: a plan's cap, so that a window is balanced whenever a plan is
WINDOW_OBJECTIVE_TOLERANCE = 2e-2  # a window's J2 settle (relative change), 20x a plan's (docs/mpc.md)
WARM_UP_PERIODS = 4  # windows a process's first controller of a method plans before its first period, discarded

WARMED: set[str] = set()
"""The methods whose first controller windows this process has planned (:func:`warm_up`)."""

WindowLimits = Callable[[Scenario], ComLimits | None]
"""The linear CoM limits (and torque limits) a window scenario is planned within, e.g. a robot's
(:func:`baloco.robot.limits.planner_limits` of the window); ``None`` for none."""


@dataclass(frozen=True)
class MpcOptions:
    """Options of the receding-horizon controller.

    Attributes:
        method: Planning method of each window, a registered one (:data:`~baloco.methods.METHODS`).
        horizon: Window length H [s].
        warm_start: Start each window from the previous plan shifted by one period.
        solver_options: Further options of the method (e.g. ``max_subproblems``).
        substeps: Plant integration steps per control period.
        settle: Time simulated past the scenario's end [s], so that a fall the
            horizon would hide is still seen.
        stop_on_fall: End the run at the fall (no trajectory can then be written).
        support_margin: Shrink of the feet in every window [m] (see :func:`cut_window`).
        free_start: Windows of a method with a continuous acceleration (``fppsca``) leave a_0 free (see
            docs/mpc.md); else they start from the plant's last realised acceleration.
        boundary_jerk: Such windows count the jerk across the period boundary (the warm start's
            ``previous_acceleration``).
        touch_down_delay: Such windows make each new contact one period
            after its start (see :func:`cut_window`): the sample at touch-down
            is balanced without it.
        sensor_noise: Position measurement sigma [m] the state filter assumes
            (velocity: sigma / dt): the sensor's, so the CLI and the push sweep
            pass the simulated noise when there is some (:meth:`for_sensor`);
            0 plans from the raw measurements
            (:class:`~baloco.control.estimator.SteadyKalman`).
        process_noise: Acceleration disturbance sigma [m/s^2] the filter assumes.
        innovation_gate: Velocity innovation [sigmas] that resets the filter (a push).
        mass_adaptation: Rate of the mass-ratio estimate per period, 0 for none
            (:class:`~baloco.control.estimator.MassRatio`).
        min_height_ratio: Windows keep the CoM at least this fraction of its initial height above the
            supports (:attr:`~baloco.methods.WindowRequest.min_height`, ``fppsca``'s ``min_height``: the
            legs' shortest length; the plant's collapse criterion is at 0.5); 0 for none.
        keep_footholds: Plan each window with the region phases ahead at their latest chosen positions
            first, and free them only when that plan is not balanced (see :meth:`Controller.plan`); else
            every window chooses them afresh.
        step_timing: When a window's plan is not balanced, plan it again with a next step made earlier,
            one period at a time, and keep the first timing whose plan is balanced (see :meth:`Controller.plan`).
        min_swing: Shortest swing of a step the timing adaptation makes [s]: a step made earlier lifts its
            foot earlier when its swing would be shorter.
    """

    method: str = DEFAULT_METHOD
    horizon: float = DEFAULT_HORIZON
    warm_start: bool = True
    solver_options: Mapping[str, Any] = field(default_factory=dict)
    substeps: int = 10
    settle: float = 0.0
    stop_on_fall: bool = False
    support_margin: float = 0.01
    free_start: bool = True
    boundary_jerk: bool = True
    touch_down_delay: bool = True
    sensor_noise: float = 0.005
    process_noise: float = 0.2
    innovation_gate: float = 3.0
    mass_adaptation: float = 0.1
    min_height_ratio: float = 0.6
    keep_footholds: bool = True
    step_timing: bool = False
    min_swing: float = MIN_SWING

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
            "min_swing": (0.0, math.inf, "a duration >= 0 [s]"),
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
        seconds: Wall time of the window's solves [s]: every solve call of the period, with its limits
            (:attr:`Controller.limits`) built (cutting a window, a median 0.5 ms for the walk's, is not counted).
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


def makes_contact(window: Scenario) -> bool:
    """Whether ``window``'s sample 1 has a contact point its sample 0 lacks (one made during the first period)."""
    before, after = window.contact_sets[0], window.contact_sets[1]
    if after is before:  # the same active phases
        return False
    known = {(name, tuple(point)) for name, point in zip(before.names, before.points, strict=True)}
    return any((name, tuple(point)) not in known for name, point in zip(after.names, after.points, strict=True))


def command(plan: Trajectory, row: int = 0, hold: bool = False) -> Command:
    """The plan's acceleration over [t_row, t_row + dt].

    Jerk plans: a_row + j_row tau, exactly, or a_row held with ``hold``.
    Finite-difference plans: row ``row`` held over the period. Past the
    plan's last row: zero.
    """
    a = plan.com_acceleration
    if plan.discretization is Discretization.JERK and not hold:
        if row + 1 < len(a):
            return linear(a[row], (a[row + 1] - a[row]) / plan.dt)
        return constant(a[-1] if row < len(a) else np.zeros(3))
    return constant(a[row] if row < len(a) else np.zeros(3))


class Controller:
    """The receding-horizon controller: one window plan per control period.

    :meth:`control` estimates the state and the mass ratio (:class:`Feedback`),
    plans the window and corrects the command for the estimated mass;
    :meth:`plan` is the planning step alone; :meth:`start_phases` fixes the
    region phases that start (see the module's docstring).

    Attributes:
        original: The scenario as given (with its regions), with the steps the controller made earlier
            (``step_timing``).
        scenario: The scenario the windows are cut from: ``original`` with the
            region phases that have started fixed at their chosen positions.
        chosen: The latest chosen position of each region phase,
            ``{(contact, listed phase index): position [m]}``.
        started: The region phases fixed so far.
        load_seconds: Wall time spent before the first period loading (or compiling) the method's kernels
            (:func:`~baloco.methods.registry.prepare`) and warming up (:func:`warm_up`) [s], 0 when this process
            had done both; no period includes it.
        limits: The limits each window is planned within (computed from the window, their time counted in the
            period's), ``None``: the point mass alone.
        guide: A plan of the scenario each window's solve starts from (its first iterate: the method's warm
            start from ``guide`` over the window, :func:`~baloco.control.window.guide_window`), in place of the
            previous window's plan, whose other warm-start parts (its boundary acceleration, its multipliers)
            are kept; ``None``: the previous window's plan alone.
    """

    def __init__(
        self,
        scenario: Scenario,
        options: MpcOptions | None = None,
        limits: WindowLimits | None = None,
        guide: Trajectory | None = None,
    ) -> None:
        scenario = at_nominal_times(scenario)  # a window's times are not chosen afresh: the plant's are nominal
        self.original = scenario
        self.scenario = scenario
        self.options = options or MpcOptions()
        self.limits = limits
        self.guide = guide
        self.previous: Trajectory | None = None
        self.chosen: dict[tuple[str, int], NDArray[np.float64]] = {}
        self.started: set[tuple[str, int]] = set()
        self._solve_seconds = 0.0
        self._height: tuple[Scenario, float] | None = None  # the last scenario's initial_height
        o = self.options
        self.load_seconds = prepare(o.method) if o.method in METHODS else 0.0
        self.feedback = Feedback(
            scenario.dt, scenario.gravity, o.sensor_noise, o.process_noise, o.innovation_gate, o.mass_adaptation
        )
        self.load_seconds += warm_up(self)

    def control(self, measured: State) -> WindowPlan:
        """Estimate the state from ``measured``, plan the window, and return the plan with the command to send."""
        plan = self.plan(self.feedback.estimate(measured))
        return replace(plan, command=self.feedback.send(plan.command))

    def plan(self, state: State) -> WindowPlan:
        """Plan the window starting at ``state.time`` from ``state``.

        With region phases ahead and ``keep_footholds``, the window is first planned with them at their
        latest chosen positions; only when that plan is not balanced is it planned again with the regions
        free (the method then chooses new positions). With ``step_timing``, a plan still not balanced is
        followed by plans with one of the next steps in the window (each contact's next phase, the earliest
        first) made one period earlier, then two, down to the shortest swing (``min_swing``), the region phases
        at their latest chosen positions (a free-region plan per timing would cost ten times as much): the first
        balanced one is kept (the least advance: balance is not monotone in it, a lift-off right now can lose
        what a later one wins), with its timing for every later window and the plant (:attr:`scenario`); when
        none is, the timing stays.
        """
        o = self.options
        self._solve_seconds = 0.0
        subproblems = 0
        try:
            window, plan, subproblems = self._planned(self.original, self.scenario, state)
            if o.step_timing and not plan.is_balanced:
                window, plan, subproblems = self._retimed(state, window, plan, subproblems)
        except (OptionError, UnsupportedError):
            raise  # a bad option or a method that refuses the scenario (fppsca and regions): no plan ever
        except BalocoError as exc:
            seconds = self._solve_seconds
            fallback = command(self.previous, 1) if self.previous is not None else constant(np.zeros(3))
            self.previous = None
            failed = cut_window(self.scenario, state.time, o.horizon, state, o.support_margin)
            return WindowPlan(failed, None, fallback, seconds, subproblems, str(exc))
        seconds = self._solve_seconds
        self.previous = plan
        self.chosen.update(chosen_positions(self.scenario, state.time, window, plan))  # none from a kept window
        return WindowPlan(window, plan, command(plan, hold=makes_contact(window)), seconds, subproblems)

    def _planned(
        self, original: Scenario, scenario: Scenario, state: State, free_regions: bool = True
    ) -> tuple[Scenario, Trajectory, int]:
        """The window of ``scenario`` (``original`` with the started region phases fixed) from ``state``, its
        plan, and the subproblems solved for it (see :meth:`plan`); without ``free_regions`` the region
        phases stay at their latest chosen positions."""
        o, method = self.options, self.method
        continuous = method.formulation.continuous_acceleration
        free = o.free_start and continuous
        delay = scenario.dt if continuous and o.touch_down_delay else 0.0
        window = cut_window(scenario, state.time, o.horizon, state, o.support_margin, free, delay)
        extra: dict[str, Any] = dict(o.solver_options)
        height = o.min_height_ratio * self._initial_height(scenario) if o.min_height_ratio > 0 else 0.0
        tolerance = WINDOW_TOLERANCE * window.mass * float(np.linalg.norm(window.gravity))
        request = WindowRequest(
            min_height=height, tolerance=tolerance, budget=WINDOW_BUDGET, objective_tolerance=WINDOW_OBJECTIVE_TOLERANCE
        )
        for name, value in method.window_options(request).items():
            extra.setdefault(name, value)
        warm = COLD
        if o.warm_start and self.previous is not None and len(self.previous.com) == window.num_intervals + 1:
            warm = method.warm_start(self.previous)
            if not o.boundary_jerk:
                warm = replace(warm, previous_acceleration=None)
        if self.guide is not None:
            guided = method.warm_start(guide_window(self.guide, state.time, window.num_intervals, state))
            warm = replace(warm, initial_guess=guided.initial_guess)
        subproblems = 0
        # a method that cannot choose positions refuses regions: its solve of the free window below says so
        if (o.keep_footholds or not free_regions) and window.has_regions and method.regions:
            placed = original.with_positions(self.positions)
            kept = cut_window(placed, state.time, o.horizon, state, o.support_margin, free, delay)
            attempt = self._solve(kept, extra, warm)
            if attempt.is_balanced or not free_regions:
                return kept, attempt, len(attempt.solver.iterations)
            subproblems = len(attempt.solver.iterations)
        if window.has_regions and method.regions:  # prefer (and start from) the latest choice
            preferred = preferred_in(original, state.time, window, self.positions)
            warm = replace(warm, preferred_positions=preferred)
            for name, value in method.window_options(replace(request, foothold_weight=FOOTHOLD_WEIGHT)).items():
                extra.setdefault(name, value)
        plan = self._solve(window, extra, warm)
        return window, plan, subproblems + len(plan.solver.iterations)

    def _initial_height(self, scenario: Scenario) -> float:
        """:func:`~.window.initial_height` of ``scenario``, computed once per scenario (a scenario does not change;
        the controller's changes only with a started region phase or an earlier step)."""
        if self._height is None or self._height[0] is not scenario:
            self._height = (scenario, initial_height(scenario))
        return self._height[1]

    @property
    def method(self) -> Method[Any, Any]:
        """The registered method that plans the windows."""
        return get(self.options.method)

    def _solve(self, window: Scenario, extra: dict[str, Any], warm: WarmStart) -> Trajectory:
        """The method's plan of ``window``, its wall time added to the period's solve time."""
        tick = time.perf_counter()
        try:
            limits = None if self.limits is None else self.limits(window)
            return solve(window, method=self.options.method, limits=limits, warm_start=warm, terminal=False, **extra)
        finally:
            self._solve_seconds += time.perf_counter() - tick

    def _retimed(
        self, state: State, window: Scenario, plan: Trajectory, subproblems: int
    ) -> tuple[Scenario, Trajectory, int]:
        """The first balanced plan with a next step in the window made earlier, its timing kept (see
        :meth:`plan`); else the plan given."""
        o = self.options
        now = state.time
        for step in next_steps(self.scenario, now, now + o.horizon):
            for touch_down in earlier_touch_downs(step, now, o.min_swing, self.scenario.dt):
                scenario = earlier_step(self.scenario, step, touch_down, o.min_swing, now)
                original = earlier_step(self.original, step, touch_down, o.min_swing, now)
                if scenario is None or original is None:
                    break  # an earlier touch-down needs an earlier lift-off still: refused too
                try:
                    earlier, attempt, solved = self._planned(original, scenario, state, free_regions=False)
                except BalocoError:
                    continue
                subproblems += solved
                if attempt.is_balanced:
                    self.original, self.scenario = original, scenario
                    return earlier, attempt, subproblems
        return window, plan, subproblems

    @property
    def positions(self) -> ContactPositions:
        """The position of every phase of the contacts with a region phase: fixed phases where given, region
        phases where chosen last (their default centre before any plan chose one); empty without regions."""
        return positions_with(self.original, self.chosen)

    def start_phases(self, until: float) -> None:
        """Fix the region phases that start before ``until`` [s] (the end of the period being run) at their
        chosen positions (:attr:`scenario` changes when some do)."""
        starting = {(free.contact, free.listed) for free in self.scenario.free_phases if free.start < until - TIME_EPS}
        if starting:
            self.started |= starting
            self.scenario = self.original.with_positions(self.positions, which=self.started)


def warm_up(planner: Controller) -> float:
    """Plan ``planner``'s first :data:`WARM_UP_PERIODS` windows from its scenario's initial state, each from the
    last one's plan, and discard them, the first time this process runs a controller of the method
    (:data:`WARMED`): the wall time it took [s], 0 when done before. The constructor calls it.

    A process's first plans run code and fill caches (the supports' facets, the KKT structures, the
    interpreter's own) for the first time, which would otherwise slow its first periods by about half
    (docs/benchmarks.md, "The closed loop's periods"). The plans are discarded and every cache is keyed by
    value, so no plan changes: the periods then plan exactly what they would have planned. A window the
    method cannot plan ends the warm-up (the first period then meets the same error).
    """
    o, s = planner.options, planner.original
    if o.method not in METHODS or o.method in WARMED:
        return 0.0
    start = time.perf_counter()
    trial = copy.copy(planner)  # its own plans, choices and scenarios; the planner's stay as constructed
    trial.chosen, trial.started = {}, set()
    initial = np.zeros(3) if s.initial_acceleration is None else s.initial_acceleration
    state = State(0.0, s.initial_position, s.initial_velocity, initial)
    try:
        for k in range(WARM_UP_PERIODS):
            plan = trial.plan(state).trajectory
            if plan is None:
                break
            state = State((k + 1) * s.dt, plan.com[1], plan.com_velocity[1], plan.com_acceleration[1])
    except BalocoError:
        return time.perf_counter() - start
    WARMED.add(o.method)
    return time.perf_counter() - start
