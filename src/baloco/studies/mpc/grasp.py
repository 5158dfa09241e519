"""What a grasp buys: the largest push the stairs survive with the hand grasping the rail, pushing on it, or absent."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace

from ...model import Scenario, load_scenario
from .push_sweep import SweepOptions, sweep

PUSH_TIME = 2.2  # [s] single support on stair 1 with the hand on the rail (stairs-grasp: 1.9 to 2.6 s)
HAND = "right_hand"


def pushing_only(scenario: Scenario) -> Scenario:
    """``scenario`` with its grasps turned into pushing contacts (same ``max_force``)."""
    contacts = tuple(replace(c, grasp=False) for c in scenario.contacts)
    return replace(scenario, name=f"{scenario.name} (hand pushes)", contacts=contacts)


def grasp_table(
    methods: Sequence[str] = ("aqp", "fppsca"),
    direction: str = "left",
    progress: Callable[[str], None] | None = None,
) -> str:
    """Markdown table: largest survived push [N s] at t = 2.2 s on ``stairs-grasp`` (push away from the rail,
    ``left`` = +y), closed loop (MPC), with the hand grasping, pushing only, and without the hand."""
    grasping = load_scenario("stairs-grasp")
    options = SweepOptions(methods=tuple(methods), directions=(direction,), times={"hand": PUSH_TIME})
    found: dict[tuple[str, str], float] = {}
    for label, scenario in (("grasp", grasping), ("push", pushing_only(grasping))):
        for cell in sweep(scenario, options).cells:
            if cell.method.startswith("open-loop"):
                continue
            variant = "none" if "(no hand)" in cell.scenario else label
            found[(variant, cell.method)] = cell.survived
            if progress is not None:
                progress(f"{cell.scenario} {cell.method}: {cell.survived:.1f} N s")
    lines = [
        "| method | hand grasps (max 150 N) | hand pushes only (max 150 N) | no hand |",
        "|---|---|---|---|",
    ]
    for method in methods:
        row = [f"{found.get((v, method), float('nan')):.1f}" for v in ("grasp", "push", "none")]
        lines.append(f"| {method} | " + " | ".join(row) + " |")
    return (
        f"Largest push survived [N s] on stairs-grasp at t = {PUSH_TIME:g} s, direction {direction} "
        f"(away from the rail), closed loop, bisection to {options.resolution:g} N s up to {options.upper:g} N s:\n\n"
        + "\n".join(lines)
        + "\n"
    )
