"""A trajectory's keys judged against its scenario: what the check reads besides the CoM rows.

Two kinds of disagreement (docs/formats.md, "How the check judges each key"):

- a file that no plan of the scenario could be (another time grid, ``mass``, ``gravity``, contacts the
  scenario does not have at a row, forces of an unknown contact) raises
  :class:`~baloco.exceptions.TrajectoryMismatchError` (bad input), naming the key and what was expected;
- a plan of the scenario that is wrong (contact points moved, multipliers outside their bounds, stored
  forces that are not those of its multipliers, no stored forces where they are required) gets one sentence
  per problem, which makes it not balanced and not done.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..exceptions import TrajectoryMismatchError
from ..model import ContactSet, Scenario
from ..model.stacked import StackedContacts
from ..trajectory import Trajectory
from ..trajectory.forces import per_contact, point_forces
from .certified import laid_out
from .criterion import multiplier_bounds, vector_norm

POINT_TOLERANCE = 1e-6  # [m] how far a file's contact point may lie from the scenario's
SHOWN_TIMES = 8  # times listed in one reason
SOURCE = "<memory>"  # the source of a mismatch found below the CLI, which knows the file


@dataclass(frozen=True)
class FiledRows:
    """A trajectory's contact points and multipliers in the scenario's padded layout (its contact order).

    Attributes:
        points: The file's points ``(R, n, 3)`` [m], matched to the scenario's by contact name (the k-th
            point a row names ``c`` is the k-th point of ``c``), zero where padded or unmatched.
        alpha: The file's multipliers ``(R, n)``, laid out alike.
        matched: Rows that name the contacts the scenario has active there, as many points each ``(R,)``.
        offset: Largest distance of a row's points from the scenario's [m] ``(R,)``, ``inf`` where unmatched.
    """

    points: NDArray[np.float64]
    alpha: NDArray[np.float64]
    matched: NDArray[np.bool_]
    offset: NDArray[np.float64]


def _order(filed: Sequence[str], wanted: tuple[str, ...]) -> list[int] | None:
    """For each of ``wanted``'s names in turn, the index in ``filed`` of its next occurrence; None when the two
    name lists differ as multisets."""
    if Counter(filed) != Counter(wanted):
        return None
    where: dict[str, list[int]] = {}
    for index, name in enumerate(filed):
        where.setdefault(name, []).append(index)
    taken: Counter[str] = Counter()
    order = []
    for name in wanted:
        order.append(where[name][taken[name]])
        taken[name] += 1
    return order


def filed_rows(trajectory: Trajectory, contacts: StackedContacts, sets: Sequence[ContactSet]) -> FiledRows:
    """``trajectory``'s contact rows laid out as ``contacts`` (the scenario's rows, ``sets`` their sets)."""
    rows = contacts.num_rows
    points = np.zeros(contacts.points.shape)
    alpha = np.zeros(contacts.valid.shape)
    names = trajectory.contact_names
    if len(trajectory.contact_points) != rows or len(trajectory.alpha) != rows or len(names) != rows:
        return FiledRows(points, alpha, np.zeros(rows, dtype=bool), np.full(rows, np.inf))
    sizes = contacts.sizes.tolist()
    if (
        list(map(len, trajectory.alpha)) == sizes
        and list(map(len, trajectory.contact_points)) == sizes
        and list(map(tuple, names)) == [contact_set.names for contact_set in sets]
    ):
        flat_points = np.concatenate(trajectory.contact_points, dtype=float).reshape(-1, 3)
        flat_alpha = np.concatenate(trajectory.alpha, dtype=float)
        points, alpha, offset = laid_out(flat_points, flat_alpha, contacts.sizes, contacts.points)
        return FiledRows(points, alpha, np.ones(rows, dtype=bool), offset)
    matched = np.zeros(rows, dtype=bool)
    for i, (row_names, contact_set) in enumerate(zip(names, sets, strict=True)):
        shaped = len(trajectory.alpha[i]) == len(trajectory.contact_points[i]) == len(row_names)
        order = _order(row_names, contact_set.names) if shaped else None
        if order is None:
            continue
        points[i, : len(order)] = trajectory.contact_points[i][order]
        alpha[i, : len(order)] = trajectory.alpha[i][order]
        matched[i] = True
    gap = points - contacts.points
    offset = np.sqrt(np.einsum("rnd,rnd->rn", gap, gap).max(axis=1, initial=0.0))
    return FiledRows(points, alpha, matched, np.where(matched, offset, np.inf))


def _listed(names: Sequence[str]) -> str:
    counts = Counter(names)
    return ", ".join(f"{name} x{count}" for name, count in counts.items()) if counts else "none (flight)"


def _elsewhere(scenario: Scenario, trajectory: Trajectory) -> str:
    if trajectory.scenario == scenario.name:
        return ""
    return f" (the file is a plan of scenario {trajectory.scenario!r}, checked against {scenario.name!r})"


def match_scenario(scenario: Scenario, trajectory: Trajectory) -> None:
    """Raise when ``trajectory``'s time grid, ``mass`` or ``gravity`` is not ``scenario``'s.

    Raises:
        TrajectoryMismatchError: naming the key (``t``, ``dt``, ``mass``, ``gravity``) and what was expected.
    """
    k = scenario.num_intervals
    elsewhere = _elsewhere(scenario, trajectory)
    if not math.isclose(trajectory.dt, scenario.dt, rel_tol=1e-9):
        raise TrajectoryMismatchError(
            SOURCE, "dt", f"expected the scenario's dt = {scenario.dt:g} s, got {trajectory.dt:g} s{elsewhere}"
        )
    if len(trajectory.t) != k + 1:
        raise TrajectoryMismatchError(
            SOURCE,
            "t",
            f"expected the scenario's {k + 1} samples (duration {scenario.duration:g} s at dt = {scenario.dt:g} s), "
            f"got {len(trajectory.t)} (duration {(len(trajectory.t) - 1) * trajectory.dt:g} s){elsewhere}",
        )
    if not math.isclose(trajectory.mass, scenario.mass, rel_tol=1e-9):
        raise TrajectoryMismatchError(
            SOURCE, "mass", f"expected the scenario's mass {scenario.mass:g} kg, got {trajectory.mass:g} kg{elsewhere}"
        )
    gravity = np.asarray(trajectory.gravity, dtype=float)
    if gravity.shape != (3,) or float(np.abs(gravity - scenario.gravity).max()) > 1e-9 * vector_norm(scenario.gravity):
        raise TrajectoryMismatchError(
            SOURCE,
            "gravity",
            f"expected the scenario's gravity {scenario.gravity.tolist()} m/s^2, got {gravity.tolist()}{elsewhere}",
        )


def row_problems(
    scenario: Scenario,
    trajectory: Trajectory,
    contacts: StackedContacts,
    filed: FiledRows,
    tolerance: float,
    *,
    require_forces: bool = False,
    strict_names: bool = True,
) -> tuple[str, ...]:
    """What is wrong with ``trajectory``'s contact rows and stored forces on ``scenario`` (its contacts placed
    and timed as the file says; ``contacts`` its rows, ``filed`` the file's rows laid out alike).

    ``tolerance`` [N] bounds a multiplier's force outside its bounds and a stored force's departure from its
    multipliers'. With ``require_forces`` a trajectory that stores no ``contact_forces`` is a problem (a file:
    the key is the contract's). With ``strict_names`` a row naming other contacts than the scenario's raises;
    else (the file's contact positions or times already broke the scenario) it is a problem.

    Raises:
        TrajectoryMismatchError: at ``contact_names[i]`` or ``contact_forces.NAME``.
    """
    problems: list[str] = []
    sets = scenario.contact_sets[: contacts.num_rows]
    unmatched = np.flatnonzero(~filed.matched)
    if len(unmatched):
        i = int(unmatched[0])
        expected = (
            f"expected the contacts of scenario {scenario.name!r} active at t = {scenario.times[i]:g} s "
            f"({_listed(sets[i].names)}), with as many names, points and multipliers, got "
            f"{_listed(trajectory.contact_names[i]) if i < len(trajectory.contact_names) else 'no row'}"
            f"{_elsewhere(scenario, trajectory)}"
        )
        if strict_names:
            raise TrajectoryMismatchError(SOURCE, f"contact_names[{i}]", expected)
        problems.append(f"contact_names[{i}]: {expected} ({len(unmatched)} such row(s))")
    offset = np.where(filed.matched, filed.offset, 0.0)
    moved = np.flatnonzero(offset > POINT_TOLERANCE)
    if len(moved):
        problems.append(
            f"contact_points depart from the scenario's contact points by up to {offset.max() * 1e3:.3g} mm "
            f"(moved points, or names swapped) at {times_text(scenario.times[moved])} "
            f"(first contact_points[{moved[0]}])"
        )
    com = trajectory.com[: contacts.num_rows]
    if contacts.has_force_bounds or bool(np.any(filed.alpha < 0)):
        low, high = multiplier_bounds(contacts.points, com, contacts.force_limits, contacts.grasp)
        lever = np.linalg.norm(com[:, None, :] - contacts.points, axis=-1)
        with np.errstate(invalid="ignore"):
            outside = np.maximum(np.maximum(low - filed.alpha, filed.alpha - high), 0.0) * lever
        valid = contacts.valid & filed.matched[:, None]
        pull = np.where(valid, np.nan_to_num(outside), 0.0).max(axis=1, initial=0.0)
        bad = np.flatnonzero(pull > tolerance)
        if len(bad):
            problems.append(
                f"alpha leaves its bounds (alpha >= 0, or within a grasp's or max_force's) by a force of up to "
                f"{pull.max():.3g} N at {times_text(scenario.times[bad])} (first alpha[{bad[0]}])"
            )
    stored = trajectory.details.stored_forces
    if stored is None:
        if require_forces:
            problems.append("the file stores no contact_forces (a key of the trajectory contract since 0.2)")
        return tuple(problems)
    known = {contact.name for contact in scenario.contacts}
    for name in stored:
        if name not in known:
            raise TrajectoryMismatchError(
                SOURCE,
                f"contact_forces.{name}",
                f"expected forces of the contacts of scenario {scenario.name!r} ({', '.join(sorted(known))}), "
                f"got {name!r}{_elsewhere(scenario, trajectory)}",
            )
    if filed.matched.all():
        derived = per_contact(
            sorted(known), trajectory.contact_names, point_forces(com, trajectory.contact_points, trajectory.alpha)
        )
        zero = np.zeros((contacts.num_rows, 3))
        gap = np.max(
            [np.linalg.norm(np.asarray(stored.get(name, zero)) - derived[name], axis=1) for name in sorted(known)],
            axis=0,
            initial=0.0,
        )
        apart = np.flatnonzero(gap > tolerance)
        if len(apart):
            problems.append(
                f"contact_forces depart from the forces of the file's multipliers, alpha_j (x - c_j), by up to "
                f"{gap.max():.3g} N at {times_text(scenario.times[apart])}"
            )
    return tuple(problems)


def jerk_problems(scenario: Scenario, trajectory: Trajectory, tolerance: float) -> tuple[str, ...]:
    """What is wrong with a jerk plan's keys (``com_jerk``, ``reference``) on ``scenario``: the jerks must be
    the accelerations' differences over dt (``tolerance`` in [m/s^3]), the reference the scenario's target at
    every sample (``tolerance`` in [m]). None for a trajectory without them."""
    plan = trajectory.details.jerk_plan
    if plan is None:
        return ()
    problems = []
    a = trajectory.com_acceleration
    jerk = (a[1:] - a[:-1]) / trajectory.dt  # np.diff's arithmetic
    if plan.com_jerk.shape != jerk.shape:
        problems.append(f"com_jerk has {len(plan.com_jerk)} rows, expected {len(jerk)} (one per interval)")
    elif (miss := float(np.abs(plan.com_jerk - jerk).max(initial=0.0))) > tolerance:
        problems.append(f"com_jerk departs from the accelerations' differences over dt by {miss:.3g} m/s^3")
    target = scenario.sampled_target
    if target is not None and plan.reference.shape == target.shape:
        miss = float(np.abs(plan.reference - target).max(initial=0.0))
        if miss > tolerance:
            problems.append(f"reference departs from the scenario's target by {miss * 1e3:.3g} mm")
    elif target is not None:
        problems.append(f"reference has {len(plan.reference)} rows, expected {len(target)} (one per sample)")
    return tuple(problems)


def times_text(times: Sequence[float] | NDArray[np.float64]) -> str:
    """``t = 0.1, 0.2 and 3 more s``: the times of a reason, the first :data:`SHOWN_TIMES` of them."""
    shown = ", ".join(f"{t:g}" for t in list(times)[:SHOWN_TIMES])
    more = f" and {len(times) - SHOWN_TIMES} more" if len(times) > SHOWN_TIMES else ""
    return f"t = {shown}{more} s"
