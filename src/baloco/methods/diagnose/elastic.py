"""Where a scenario binds: the elastic plan, each bound relaxed in turn, and the contact phases ranked.

The elastic form of the balance equality is the aqp method's own: the residual eps_i of every sample is the
slack of M (g - a_i) = sum_j alpha_ij (c_ij - x_i), and J1 = sum_i |eps_i|^2 is what aqp minimises with every
other bound hard (docs/diagnose.md). The objective read here is the independent check's: the sum of the
squared distances of M (g - a_i) to the cone of each sample's usable points, for the plan the method made,
which the slack of the method bounds from above.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ...exceptions import BalocoError, OptionError
from ...model import ComLimits, Scenario
from ...model.contacts import TIME_EPS
from ...trajectory import Trajectory
from ..plan import solve
from .report import Binding, Bound, Sensitivity

RELIEF = 0.9  # a bound binds when relaxing it brings the objective below this fraction of the plan's
RELAXED_FORCE = 1e7  # [N] a force limit relaxed (grasps keep their pull: a limit is still required)


@dataclass
class Planner:
    """Plans scenarios with one method and one robot's limits, judged, and counts the plans.

    Attributes:
        method: The registered method's name.
        limits_for: The linear CoM limits of a scenario (a robot's), ``None`` for none.
        options: The method's options.
        solves: How many plans were made.
    """

    method: str
    limits_for: Callable[[Scenario], ComLimits | None]
    options: dict[str, Any] = field(default_factory=dict)
    solves: int = 0

    def __call__(self, scenario: Scenario, limits: bool = True, torques: bool = True) -> Trajectory | None:
        """The judged plan of ``scenario`` (within the robot's limits unless ``limits`` is false, its torque limits
        among them unless ``torques`` is false), ``None`` when the scenario cannot be planned (an amendment the
        method or the robot refuses).

        Raises:
            OptionError: for a bad method option (nothing the amendment did).
        """
        self.solves += 1
        try:
            found = self.limits_for(scenario) if limits else None
            if found is not None and not torques:
                found = found.without_torques()
            return solve(scenario, self.method, limits=found, **self.options)
        except OptionError:
            raise
        except BalocoError:
            return None


def objective(plan: Trajectory | None) -> float:
    """The elastic objective sum |eps_i|^2 [N^2] of ``plan`` by the independent check, ``inf`` for none."""
    if plan is None or plan.verdict.residuals is None:
        return float("inf")
    return float(np.sum(np.square(np.nan_to_num(plan.verdict.residuals, nan=np.inf))))


def is_done(plan: Trajectory | None) -> bool:
    """Whether ``plan`` does its task by the independent check's verdict."""
    return plan is not None and plan.task is not None and plan.task.done


def relaxations(scenario: Scenario, robot: bool) -> Iterator[tuple[Bound, Scenario, bool, bool]]:
    """Each bound ``scenario`` has, with the scenario it is relaxed in, whether the robot's limits stay and
    whether its torque limits stay."""
    if np.isfinite(scenario.max_acceleration):
        yield Bound.ACCELERATION, replace(scenario, max_acceleration=10 * scenario.max_acceleration), True, True
    if any(c.reach is not None for c in scenario.contacts):
        unreached = tuple(replace(c, reach=None) for c in scenario.contacts)
        yield Bound.REACH, replace(scenario, contacts=unreached), True, True
    if robot:
        yield Bound.COM_LIMITS, scenario, False, False
        yield Bound.TORQUE_LIMITS, scenario, True, False
    if any(c.max_force is not None for c in scenario.contacts):
        contacts = tuple(c if c.max_force is None else replace(c, max_force=RELAXED_FORCE) for c in scenario.contacts)
        yield Bound.FORCE_LIMIT, replace(scenario, contacts=contacts), True, True
    if scenario.final_velocity is not None or scenario.final_acceleration is not None:
        yield Bound.FINAL_CONDITIONS, replace(scenario, final_velocity=None, final_acceleration=None), True, True


def bindings(planner: Planner, scenario: Scenario, base: float, robot: bool) -> tuple[Binding, ...]:
    """Each bound of ``scenario`` relaxed in turn, with the objective then and whether it binds (``base``:
    the objective of the plan as given)."""
    out = []
    for bound, relaxed, limits, torques in relaxations(scenario, robot):
        value = objective(planner(relaxed, limits=limits, torques=torques))
        out.append(Binding(bound, value, value < RELIEF * base))
    return tuple(out)


def relevant_phases(scenario: Scenario, times: tuple[float, ...]) -> list[tuple[str, int]]:
    """The contact phases (name, index in time order) active at one of ``times`` [s] or within one period
    of one, in the scenario's contact order."""
    out = []
    for contact in scenario.contacts:
        for k, phase in enumerate(contact.phases):
            end = scenario.duration + scenario.dt if phase.end is None else phase.end
            if any(phase.start - scenario.dt - TIME_EPS <= t < end + scenario.dt - TIME_EPS for t in times):
                out.append((contact.name, k))
    return out


def move_directions(
    scenario: Scenario, plan: Trajectory | None, name: str, k: int, times: tuple[float, ...]
) -> list[Any]:
    """The unit directions a foothold move of phase ``k`` of contact ``name`` tries: toward the contact's
    position in its phase before (after, for its first phase), and in the contact's plane toward the plan's
    mean CoM over ``times`` (the straight line's without a plan)."""
    contact = scenario.contact(name)
    here = contact.phases[k].position
    out = []
    if len(contact.phases) > 1:
        out.append(contact.phases[k - 1 if k > 0 else 1].position - here)
    t = np.asarray(times, dtype=float)
    if plan is not None:
        rows = np.clip(np.rint(t / scenario.dt).astype(int), 0, len(plan.com) - 1)
        centre = np.mean(plan.com[rows], axis=0)
    else:
        line = scenario.straight_line(t)
        centre = np.mean(line, axis=0) if line is not None else scenario.initial_position
    given = contact.phases[k].normal
    normal = contact.normal if given is None else given
    offset = centre - here
    out.append(offset - float(offset @ normal) * normal)
    units = [d / np.linalg.norm(d) for d in out if float(np.linalg.norm(d)) > 1e-9]
    return [d for j, d in enumerate(units) if all(float(d @ e) < 1 - 1e-6 for e in units[:j])]


def ranking(
    planner: Planner, scenario: Scenario, changes: dict[tuple[str, int], dict[str, Scenario | None]]
) -> tuple[Sensitivity, ...]:
    """The small ``changes`` of each phase planned, by the objective they give, lowest first."""
    found = []
    for (name, k), tried in changes.items():
        for change, amended in tried.items():
            value = objective(planner(amended)) if amended is not None else None
            found.append(Sensitivity(name, k, change, value))
    return tuple(sorted(found, key=lambda s: np.inf if s.objective is None else s.objective))
