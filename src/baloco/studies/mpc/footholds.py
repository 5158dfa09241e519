"""Foothold adaptation in ``baloco reproduce``: the push map's ``aqp (foothold adaptation)`` column (where and when
the next foot lands: region footholds and step timing) against the fixed footholds and timing, cell by cell, and the
issue-15 claim on it (docs/mpc.md, "Foothold adaptation")."""

from __future__ import annotations

import numpy as np

from ...control.mpc import DEFAULT_HORIZON, MIN_SWING
from ...model import Scenario
from ...model.generators.footholds import FOOTHOLD_REGION
from ...model.timing import next_steps
from ..runner.results import Claim, Results
from .push_sweep import ADAPTED, DIRECTIONS, Cell, PushMap, shown


def adaptation_rows(push_map: PushMap) -> list[tuple[Cell, Cell]]:
    """Each (fixed, adapted) pair of closed-loop cells of the same variant, phase, time and direction."""
    cells = {(c.scenario, c.method, c.phase, c.time, c.direction): c for c in push_map.cells}
    pairs = []
    for (scenario, method, phase, t, direction), adapted in cells.items():
        if method.endswith(ADAPTED):
            fixed = cells.get((scenario, method.removesuffix(ADAPTED), phase, t, direction))
            if fixed is not None:
                pairs.append((fixed, adapted))
    return pairs


def adaptation_table(push_map: PushMap) -> list[str]:
    """Markdown table: fixed vs adapted largest survived push per cell, and where the footholds were made."""
    lines = [
        "| scenario | phase | t [s] | direction | fixed footholds [N s] | foothold adaptation [N s] | gain [N s] | "
        "footholds made (x / y from the original, cm) | steps made earlier |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for fixed, adapted in adaptation_rows(push_map):
        lines.append(
            f"| {fixed.scenario} | {fixed.phase} | {fixed.time:g} | {fixed.direction} | {shown(fixed)} | "
            f"{shown(adapted)} | {adapted.survived - fixed.survived:+.1f} | {moved_text(adapted.moved)} | "
            f"{landed_text(adapted.landed)} |"
        )
    return lines


def step_helps(scenario: Scenario, t: float, direction: str, horizon: float = DEFAULT_HORIZON) -> bool:
    """Whether a foot step the controller sees at ``t`` [s] (a rectangle contact's next phase within the
    horizon [s]) lands on the side of the CoM that a push along ``direction`` drives it to: only such a step
    can catch it (a push to the left while the right foot steps next is not one)."""
    centre = scenario.target(t)
    where = scenario.initial_position if centre is None else centre
    unit = np.array(DIRECTIONS[direction])
    feet = {contact.name: contact for contact in scenario.contacts if contact.shape.kind == "rectangle"}
    return any(
        float((feet[step.contact].phases[step.index].position - where) @ unit) > 0
        for step in next_steps(scenario, t, t + horizon)
        if step.contact in feet
    )


def adaptation_summary(results: Results, push_map: PushMap, scenario: Scenario) -> list[str]:
    """The foothold-adaptation table and the issue-15 claim: more survived in double support before a step,
    in the cells where the next step can catch the push (:func:`step_helps` on ``scenario``, the map's)."""
    pairs = adaptation_rows(push_map)
    if not pairs:
        return []
    helped = [
        (f, a)
        for f, a in pairs
        if f.phase == "double" and step_helps(scenario, f.time, f.direction, push_map.options.horizon)
    ]
    gains = [a.survived > f.survived for f, a in helped]
    length, width = FOOTHOLD_REGION
    results.claims.append(
        Claim(
            "MPC-footholds",
            "issue 15: with foothold adaptation the survived push grows where stepping helps (pushes in double "
            "support before a step, towards where the next step lands: forward, and sideways to its side)",
            "double support, fixed vs adapted: "
            + "; ".join(f"{f.scenario} {f.direction} {shown(f)} vs {shown(a)}" for f, a in helped)
            + " N s",
            bool(gains) and all(gains),
        )
    )
    return [
        "",
        f"With foothold adaptation (the foot phases that start after the push get {length * 100:g} x "
        f"{width * 100:g} cm regions centred on their positions, region_margin 0; aqp re-chooses them in every "
        "window and fixes each one as its phase starts; a window whose plan is not balanced is planned again with "
        f"a next step made earlier, down to a {MIN_SWING:g} s swing; docs/mpc.md, Foothold adaptation):",
        "",
        *adaptation_table(push_map),
    ]


def moved_text(moved: dict[str, list[float]]) -> str:
    """Where a cell's footholds were made, relative to their original positions, e.g. ``right_foot[1] +0.8 / -4.8``
    (x / y [cm])."""
    return ", ".join(f"{name} {shift[0] * 100:+.1f} / {shift[1] * 100:+.1f}" for name, shift in sorted(moved.items()))


def landed_text(landed: dict[str, float]) -> str:
    """When a cell's steps made earlier touched down, e.g. ``right_foot[1] at 2.3 s``; ``-`` for none."""
    return ", ".join(f"{name} at {t:g} s" for name, t in sorted(landed.items())) or "-"
