"""Where and when a trajectory's contacts were made: a scenario's region phases fixed at the file's
``contact_positions`` and its phases at the file's ``contact_times``, every way those positions break the
scenario (outside a region, off a fixed phase, missing) or those times break the format, and which phases
were made at other times than the scenario's (a closed loop's step timing adaptation)."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, replace

import numpy as np

from ..exceptions import ScenarioError
from ..model import TIME_EPS, Scenario
from ..model.positions import ContactPositions
from ..model.regions import INSIDE_TOLERANCE
from ..model.timing import PhaseTimes, phase_times, range_of, with_phase_times
from ..trajectory import Trajectory


@dataclass(frozen=True)
class Placement:
    """A trajectory's contact positions judged against its scenario.

    Attributes:
        scenario: The scenario with its region phases fixed where the file says (those it cannot place
            stay at their regions' centres), made at the file's times.
        problems: One sentence per position or time that breaks the scenario; none when every one is valid.
        retimed: One sentence per phase made or broken at another time than the scenario's.
    """

    scenario: Scenario
    problems: tuple[str, ...] = ()
    retimed: tuple[str, ...] = ()


def placement(scenario: Scenario, trajectory: Trajectory, tolerance: float = INSIDE_TOLERANCE) -> Placement:
    """``scenario`` with ``trajectory``'s ``contact_positions`` and ``contact_times`` substituted, what is
    wrong with them (:func:`positioned`; times: the format's rules for phases), and which phases moved in time.
    """
    placed = positioned(scenario, trajectory, tolerance)
    times = trajectory.contact_times
    if times is None:
        return placed
    try:
        made = with_phase_times(placed.scenario, times)
    except ScenarioError as error:
        return replace(placed, problems=(*placed.problems, f"{error.key}: {error.expected}"))
    outside = tuple(outside_ranges(scenario, times))
    return replace(
        placed, scenario=made, problems=(*placed.problems, *outside), retimed=tuple(retimed_phases(scenario, times))
    )


def retimed_phases(scenario: Scenario, times: PhaseTimes) -> Iterator[str]:
    """A sentence for each phase of ``scenario`` whose start or end ``times`` change, a time the scenario
    gives as a range (the planner's choice) excepted."""
    given = phase_times(scenario)
    for name, rows in times.items():
        for k, (old, new) in enumerate(zip(given.get(name, ()), rows, strict=False)):
            where = f"{name}'s phase {k} (contact_times.{name}[{k}])"
            if abs(old[0] - new[0]) > TIME_EPS and range_of(scenario, name, k, end=False) is None:
                yield f"{where} was made at {new[0]:g} s instead of {old[0]:g} s"
            if (
                (old[1] is None) != (new[1] is None)
                or (old[1] is not None and new[1] is not None and abs(old[1] - new[1]) > TIME_EPS)
            ) and range_of(scenario, name, k, end=True) is None:
                yield f"{where} was broken at {_end(new[1])} instead of {_end(old[1])}"


def outside_ranges(scenario: Scenario, times: PhaseTimes) -> Iterator[str]:
    """A sentence for each time of ``times`` outside the range the scenario gives it."""
    for name, rows in times.items():
        for k, (start, end) in enumerate(rows):
            for t, is_end in ((start, False), (end, True)):
                allowed = range_of(scenario, name, k, end=is_end)
                if allowed is not None and (t is None or not allowed.contains(t)):
                    which = "end" if is_end else "start"
                    yield (
                        f"contact_times.{name}[{k}]: the {which} {_end(t)} lies outside the scenario's range "
                        f"[{allowed.min:g}, {allowed.max:g}] s"
                    )


def _end(end: float | None) -> str:
    return "the horizon's end" if end is None else f"{end:g} s"


def positioned(scenario: Scenario, trajectory: Trajectory, tolerance: float = INSIDE_TOLERANCE) -> Placement:
    """``scenario`` with ``trajectory``'s ``contact_positions`` substituted, and what is wrong with them.

    A region phase's position must lie on its region's plane, with every point of the contact's shape (at
    the phase's yaw) at least ``region_margin`` inside every edge, within ``tolerance`` [m]; a fixed phase's
    must repeat its given position within ``tolerance``. A scenario with regions needs the positions.
    """
    positions = trajectory.contact_positions
    regional = sorted({free.contact for free in scenario.free_phases})
    if positions is None:
        if not regional:
            return Placement(scenario)
        return Placement(
            scenario,
            (
                f"the scenario leaves the positions of {', '.join(regional)} to the planner (regions) but the "
                "file records no contact_positions",
            ),
        )
    problems: list[str] = []
    names = {contact.name for contact in scenario.contacts}
    problems += [
        f"contact_positions names {name!r}, which is not a contact of the scenario"
        for name in positions
        if name not in names
    ]
    problems += [
        f"contact_positions has no positions for {name}, whose phases have regions"
        for name in regional
        if name not in positions
    ]
    kept = {}
    for contact in scenario.contacts:
        if contact.name not in positions.table:
            continue
        rows = positions[contact.name]
        if len(rows) != len(contact.phases):
            problems.append(
                f"contact_positions.{contact.name} has {len(rows)} position(s) for {len(contact.phases)} phase(s)"
            )
            continue
        kept[contact.name] = rows
        for k, (phase, hold) in enumerate(zip(contact.phases, contact.footholds, strict=True)):
            row = rows[contact.listed[k]]
            key = f"contact_positions.{contact.name}[{contact.listed[k]}]"
            where = f"{contact.name}'s phase from t = {phase.start:g} s ({key})"
            if hold is None:
                miss = float(np.linalg.norm(row - phase.position))
                if miss > tolerance:
                    problems.append(f"{where} is {miss * 1e3:.3g} mm from the phase's fixed position")
            else:
                excess = hold.excess(row)
                if excess > tolerance:
                    assert phase.region is not None
                    problems.append(
                        f"{where} is outside its region by {excess * 1e3:.3g} mm (the contact's shape must stay "
                        f"{phase.region.margin:g} m inside the region's edges, on its plane)"
                    )
    return Placement(scenario.with_positions(ContactPositions(kept)), tuple(problems))
