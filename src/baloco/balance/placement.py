"""Where a trajectory's contacts were made: a scenario's region phases fixed at the file's ``contact_positions``,
and every way those positions break the scenario (outside a region, off a fixed phase, missing)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import Scenario
from ..model.positions import ContactPositions
from ..model.regions import INSIDE_TOLERANCE
from ..trajectory import Trajectory


@dataclass(frozen=True)
class Placement:
    """A trajectory's contact positions judged against its scenario.

    Attributes:
        scenario: The scenario with its region phases fixed where the file says (those it cannot place
            stay at their regions' centres).
        problems: One sentence per position that breaks the scenario; none when every position is valid.
    """

    scenario: Scenario
    problems: tuple[str, ...] = ()


def placement(scenario: Scenario, trajectory: Trajectory, tolerance: float = INSIDE_TOLERANCE) -> Placement:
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
