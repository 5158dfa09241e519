"""The one solve: a registered method's plan, judged once (balance, bounds, boundary conditions, the
capturability certificate and, when given, linear CoM limits)."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from ..balance import judge
from ..exceptions import UnsupportedError
from ..model import ComLimits, Scenario
from ..model.com_limits import check_com_limits
from ..model.timing import free_times, with_phase_times
from ..trajectory import Discretization, SolverHistory, Termination, Trajectory
from ..trajectory.integrator import integrate
from .margin import on_real_contacts
from .registry import DEFAULT_METHOD, Formulation, Method, get, prepare
from .terminal import terminal as certificate
from .timing import choose_times
from .warm import COLD, WarmStart


def solve(
    scenario: Scenario,
    method: str = DEFAULT_METHOD,
    *,
    limits: ComLimits | None = None,
    warm_start: WarmStart | None = None,
    terminal: bool = True,
    **options: Any,
) -> Trajectory:
    """Plan a CoM trajectory for ``scenario`` with ``method`` (see :data:`~baloco.methods.METHODS`).

    The method builds the trajectory; its status and task verdict are then decided once by the
    independent check (:func:`baloco.balance.judge`). ``limits`` are linear limits on the CoM of every
    sample (e.g. a robot's kinematic limits, :func:`baloco.robot.limits.planner_limits`): the method plans
    within them and the verdict judges them. ``warm_start`` starts the method from a previous plan
    (a receding-horizon window's, :class:`~baloco.methods.warm.WarmStart`). With ``terminal`` (the
    default) the file also carries a capturability certificate: a stopping continuation from the final
    state to rest on the last sample's contacts (:mod:`baloco.methods.terminal`); without one the task is
    not done, and the contact warnings are left out (a receding-horizon window skips both,
    ``terminal=False``). A solve whose solver fails still returns its last iterate, with ``termination``
    ``solver_failed`` and the reason in ``message``; so does a scenario whose task cannot be done
    (:attr:`~baloco.model.Scenario.infeasibility`), for which nothing is planned (:func:`unplanned`). On a
    scenario with regions the trajectory records where the method made each region phase
    (``contact_positions``); the certificate and the check use them. With a balance margin
    (:attr:`~baloco.model.Scenario.margin`) the method plans on the margin contacts and its forces are
    written on the real ones (:func:`~baloco.methods.margin.on_real_contacts`), which the check judges.
    The compiled kernels are loaded first (:func:`~baloco.methods.registry.prepare`, once per process),
    outside the method's ``solve_seconds``.

    Raises:
        OptionError: for an unknown method or option, or a bad option value.
        ScenarioError: when the scenario lacks what the method needs.
        UnsupportedError: when the method cannot plan a feature of the scenario.
    """
    chosen = get(method)
    prepare(method)
    check_com_limits(limits)
    if not chosen.force_limits and scenario.stacked_contacts.has_force_bounds:
        raise UnsupportedError(
            chosen.name, "force limits", "its plans do not bound the contact forces (max_force) nor let points pull"
        )
    free = free_times(scenario)
    impossible = None if free else scenario.infeasibility  # a timing may avoid it
    if impossible is not None:
        chosen.parse(options)
        return judge(scenario, unplanned(scenario, chosen.name, impossible), warn=terminal, limits=limits)
    if free:
        planned = timed(scenario, chosen, limits, warm_start or COLD, options)
    else:
        planned = on_real_contacts(scenario, chosen.plan(scenario, limits, warm_start or COLD, **options))
    if terminal:
        placed = scenario if planned.contact_positions is None else scenario.with_positions(planned.contact_positions)
        if planned.contact_times is not None:
            placed = with_phase_times(placed, planned.contact_times)
        planned = planned.with_verdict(replace(planned.verdict, terminal=certificate(placed, planned)))
    return judge(scenario, planned, warn=terminal, limits=limits)


def timed(
    scenario: Scenario, chosen: Method[Any, Any], limits: ComLimits | None, warm: WarmStart, options: dict[str, Any]
) -> Trajectory:
    """The plan of a scenario whose phase times are free (ranges) at the times the outer search chooses
    (:func:`~baloco.methods.timing.choose_times`), with those times as its ``contact_times``; a method of the
    acceleration formulation starts each plan from the best so far (when that one was planned)."""

    def plan(fixed: Scenario, best: Trajectory | None) -> Trajectory:
        impossible = fixed.infeasibility
        if impossible is not None:
            return judge(fixed, unplanned(fixed, chosen.name, impossible), warn=False, limits=limits)
        start = warm
        planned = best is not None and best.solver.termination is not Termination.SOLVER_FAILED  # not unplanned
        if planned and chosen.formulation is Formulation.ACCELERATION:
            assert best is not None
            start = replace(warm, initial_guess=best.com)
        made = on_real_contacts(fixed, chosen.plan(fixed, limits, start, **options))
        return judge(fixed, made, warn=False, limits=limits)

    choice = choose_times(scenario, plan)
    return choice.plan.with_(contact_times=choice.contact_times)


def unplanned(scenario: Scenario, method: str, reason: str) -> Trajectory:
    """The trajectory of a task that cannot be done (``reason``): nothing planned, the zero-jerk motion from the
    initial state, ``solver_failed`` with the reason in its message, so that the verdict says why."""
    start = scenario.initial_acceleration
    if start is None:
        start = scenario.gravity if scenario.contact_sets[0].is_flight else np.zeros(3)
    initial = np.stack([scenario.initial_position, scenario.initial_velocity, start])
    com, velocity, acceleration = integrate(initial, np.zeros((scenario.num_intervals, 3)), scenario.dt)
    return Trajectory.planned(
        scenario,
        method,
        Discretization.JERK,
        com=com,
        com_velocity=velocity,
        com_acceleration=acceleration,
        alpha=[np.zeros(s.size) for s in scenario.contact_sets],
        solver=SolverHistory(
            (), Termination.SOLVER_FAILED, f"not planned: {reason}; the trajectory is the zero-jerk motion", 0.0
        ),
    )
