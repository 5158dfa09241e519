"""What a grasp buys: the largest push the stairs survive with the hand grasping the rail, pushing on it, or absent."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import replace

from ...model import Scenario, load_scenario
from ...trajectory.details import jsonable
from ..runner.results import Results
from .push_sweep import SweepOptions, sweep

PUSH_TIME = 2.2  # [s] single support on stair 1 with the hand on the rail (stairs-grasp: 1.9 to 2.6 s)
HAND = "right_hand"
VARIANTS = ("grasp", "push", "none")
TITLE = "What a grasp buys (stairs-grasp, closed loop)"


def pushing_only(scenario: Scenario) -> Scenario:
    """``scenario`` with its grasps turned into pushing contacts (same ``max_force``)."""
    contacts = tuple(replace(c, grasp=False) for c in scenario.contacts)
    return replace(scenario, name=f"{scenario.name} (hand pushes)", contacts=contacts)


def grasp_options(methods: Sequence[str] = ("aqp", "fppsca"), direction: str = "left") -> SweepOptions:
    """The push sweep of the grasp table: one push time (:data:`PUSH_TIME`) in one direction."""
    return SweepOptions(methods=tuple(methods), directions=(direction,), times={"hand": PUSH_TIME})


def grasp_pushes(
    methods: Sequence[str] = ("aqp", "fppsca"),
    direction: str = "left",
    progress: Callable[[str], None] | None = None,
) -> dict[tuple[str, str], float]:
    """Largest survived push [N s] at t = 2.2 s on ``stairs-grasp``, closed loop (MPC), by ``(variant, method)``:
    variant ``grasp`` (the hand grasps), ``push`` (it only pushes) or ``none`` (no hand)."""
    grasping = load_scenario("stairs-grasp")
    options = grasp_options(methods, direction)
    found: dict[tuple[str, str], float] = {}
    for label, scenario in (("grasp", grasping), ("push", pushing_only(grasping))):
        for cell in sweep(scenario, options).cells:
            if cell.method.startswith("open-loop"):
                continue
            variant = "none" if "(no hand)" in cell.scenario else label
            found[(variant, cell.method)] = cell.survived
            if progress is not None:
                progress(f"{cell.scenario} {cell.method}: {cell.survived:.1f} N s")
    return found


def grasp_markdown(
    found: dict[tuple[str, str], float], methods: Sequence[str] = ("aqp", "fppsca"), direction: str = "left"
) -> str:
    """The markdown table of :func:`grasp_pushes`' result, with its caption."""
    options = grasp_options(methods, direction)
    lines = [
        "| method | hand grasps (max 150 N) | hand pushes only (max 150 N) | no hand |",
        "|---|---|---|---|",
    ]
    for method in methods:
        row = [f"{found.get((v, method), math.nan):.1f}" for v in VARIANTS]
        lines.append(f"| {method} | " + " | ".join(row) + " |")
    return (
        f"Largest push survived [N s] on stairs-grasp at t = {PUSH_TIME:g} s, direction {direction} "
        f"(away from the rail), closed loop, bisection to {options.resolution:g} N s up to {options.upper:g} N s:\n\n"
        + "\n".join(lines)
        + "\n"
    )


def grasp_table(
    methods: Sequence[str] = ("aqp", "fppsca"),
    direction: str = "left",
    progress: Callable[[str], None] | None = None,
) -> str:
    """Markdown table: largest survived push [N s] at t = 2.2 s on ``stairs-grasp`` (push away from the rail,
    ``left`` = +y), closed loop (MPC), with the hand grasping, pushing only, and without the hand."""
    return grasp_markdown(grasp_pushes(methods, direction, progress), methods, direction)


def grasp_section(
    results: Results, progress: Callable[[str], None], methods: Sequence[str] = ("aqp", "fppsca")
) -> None:
    """Measure the grasp table and add it to ``results`` (section and ``numbers["grasp"]``)."""
    start = time.perf_counter()
    progress("what a grasp buys: push sweep of stairs-grasp")
    found = grasp_pushes(methods, progress=progress)
    seconds = time.perf_counter() - start
    lines = [
        *grasp_markdown(found, methods).splitlines(),
        "",
        f"({seconds:.1f} s for this section; docs/scenarios.md, stairs-grasp.)",
    ]
    results.sections.append((TITLE, lines))
    results.numbers["grasp"] = jsonable(
        {
            "push_time": PUSH_TIME,
            "survived": {m: {v: found.get((v, m), math.nan) for v in VARIANTS} for m in methods},
            "seconds": seconds,
        }
    )
