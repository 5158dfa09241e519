"""Stepping stones (issue 15): a walk over 20 x 20 cm stones, with contact regions on the stones or feet fixed at
their centres, and region variants of any scenario.

The ``stepping-stones`` built-in is a walk over 20 x 20 cm stones with legs of limited reach: four steps
(right, left, right, then left beside it), stones ``spacing`` apart along the walk, 0.2 m apart across it.
:func:`stepping_stones` builds it for any spacing, with regions on the stones or with the feet fixed at
the stones' centres; :func:`fixed_centres` fixes any scenario's region phases at their default positions and
:func:`with_regions` gives every foothold but the first a region around it.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from ..contacts import make_support
from ..parse import parse_scenario
from ..regions import ContactRegion
from ..scenario import Scenario

SPACING = 0.8  # [m] the built-in's stone spacing along the walk
STONE = 0.2  # [m] side of a square stone
FOOT = (0.12, 0.08)  # [m] length, width of the small feet
REACH = 0.75  # [m] leg reach: largest CoM distance from a foot's position while it is made
SIDE = 0.1  # [m] each foot's stones' distance from the walking line
HEIGHT = 0.6  # [m] initial and final CoM height
FIRST_DOUBLE_SUPPORT = 0.6  # [s]
SWING = 0.7  # [s]
DOUBLE_SUPPORT = 0.6  # [s]
STEPS = 4


def stepping_stones_data(spacing: float = SPACING, regions: bool = True) -> dict[str, Any]:
    """The stepping-stones walk as a scenario mapping: the feet start side by side on fixed ground at x = 0;
    each step lands on the next stone (x = spacing, 2 spacing, 3 spacing; the last step beside the other
    foot), given as a 20 x 20 cm region (``regions``) or as the stone's centre."""
    side = {"left_foot": SIDE, "right_foot": -SIDE}
    x = {"left_foot": 0.0, "right_foot": 0.0}
    made = {"left_foot": 0.0, "right_foot": 0.0}
    on_stone = {"left_foot": False, "right_foot": False}
    phases: dict[str, list[dict[str, Any]]] = {"left_foot": [], "right_foot": []}

    def phase(name: str, end: float | None) -> dict[str, Any]:
        out: dict[str, Any] = {"start": round(made[name], 9)}
        if end is not None:
            out["end"] = round(end, 9)
        centre = [round(x[name], 9), side[name], 0.0]
        if regions and on_stone[name]:
            h = STONE / 2
            out["region"] = [
                [centre[0] + sx * h, centre[1] + sy * h, 0.0] for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))
            ]
        else:
            out["position"] = centre
        return out

    t = FIRST_DOUBLE_SUPPORT
    for k in range(STEPS):
        foot = "right_foot" if k % 2 == 0 else "left_foot"
        phases[foot].append(phase(foot, t))
        x[foot] = (k + 1) * spacing if k < STEPS - 1 else k * spacing
        on_stone[foot] = True
        made[foot] = t + SWING
        t += SWING + DOUBLE_SUPPORT
    for foot in phases:
        phases[foot].append(phase(foot, None))
    final = (STEPS - 1) * spacing
    kind = "regions" if regions else "fixed centres"
    return {
        "name": "stepping-stones" if regions else "stepping-stones-fixed",
        "description": (
            f"A walk over 20 x 20 cm stepping stones {spacing:g} m apart ({kind}): four steps with small "
            f"{FOOT[0]:g} x {FOOT[1]:g} m feet and legs of {REACH:g} m reach. With the feet at the stones' "
            "centres the steps are too long to balance; inside the regions aqp finds footholds that work "
            "(docs/aqp.md, Optimised contact positions)."
        ),
        "robot": {"mass": 36.66},
        "timing": {"dt": 0.1, "duration": round(t, 9)},
        "com": {
            "initial_position": [0.0, 0.0, HEIGHT],
            "final_position": [round(final, 9), 0.0, HEIGHT],
            "max_acceleration": 5.0,
        },
        "contacts": [
            {"name": n, "shape": {"rectangle": list(FOOT)}, "friction": 0.8, "reach": REACH, "phases": phases[n]}
            for n in phases
        ],
    }


def stepping_stones(spacing: float = SPACING, regions: bool = True) -> Scenario:
    """The stepping-stones walk with stones ``spacing`` [m] apart, with regions or at the stones' centres."""
    return parse_scenario(stepping_stones_data(spacing, regions), source=f"stepping-stones({spacing:g})")


def fixed_centres(scenario: Scenario) -> Scenario:
    """``scenario`` with every region phase fixed at its default position, the inset region's centre."""
    return scenario.with_positions(scenario.positions)


def with_regions(scenario: Scenario, half_size: tuple[float, float] = (0.05, 0.05)) -> Scenario:
    """``scenario`` with a region around every fixed foothold but the first of each contact: the rectangle
    ``half_size`` [m] larger than the contact's rectangle on each side (on its plane, at its yaw)."""
    contacts = []
    for contact in scenario.contacts:
        if contact.shape.kind != "rectangle":
            contacts.append(contact)
            continue
        listed = list(contact.phases)
        for k, phase in enumerate(contact.phases):
            if k == 0:
                continue
            support = make_support(contact, phase)
            assert support.axes is not None and support.size is not None
            du, dv = support.size[0] / 2 + half_size[0], support.size[1] / 2 + half_size[1]
            corners = [
                phase.position + su * du * support.axes[0] + sv * dv * support.axes[1]
                for su, sv in ((1, 1), (-1, 1), (-1, -1), (1, -1))
            ]
            listed[contact.listed[k]] = replace(phase, region=ContactRegion(np.array(corners)))
        contacts.append(replace(contact, phases=tuple(listed)))
    return replace(scenario, contacts=tuple(contacts))
