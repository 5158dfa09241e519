"""Foothold adaptation in ``baloco reproduce``: the push map's ``aqp (foothold adaptation)`` column (where and when
the next foot lands: region footholds and step timing) against the fixed footholds and timing, cell by cell, and the
issue-15 claim on it (docs/mpc.md, "Foothold adaptation")."""

from __future__ import annotations

from ..control.mpc import MIN_SWING
from .footholds import FOOTHOLD_REGION, landed_text, moved_text
from .pushsweep import ADAPTED, Cell, PushMap, shown
from .results import Claim, Results

HELPED = ("forward", "left", "right")  # the directions where a next step could catch a double-support push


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


def adaptation_summary(results: Results, push_map: PushMap) -> list[str]:
    """The foothold-adaptation table and the issue-15 claim: more survived in double support before a step."""
    pairs = adaptation_rows(push_map)
    if not pairs:
        return []
    helped = [(f, a) for f, a in pairs if f.phase == "double" and f.direction in HELPED]
    gains = [a.survived > f.survived for f, a in helped]
    length, width = FOOTHOLD_REGION
    results.claims.append(
        Claim(
            "MPC-footholds",
            "issue 15: with foothold adaptation the survived push grows where stepping helps (pushes forward and "
            "sideways in double support before a step)",
            "double support, fixed vs adapted footholds: "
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
        f"the next step made earlier, down to a {MIN_SWING:g} s swing; docs/mpc.md, Foothold adaptation):",
        "",
        *adaptation_table(push_map),
    ]
