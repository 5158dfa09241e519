"""Optimised contact positions (issue 15): aqp choosing footholds inside regions against fixed footholds.

The ``stepping-stones`` built-in is a walk over 20 x 20 cm stones with legs of limited reach: four steps
(right, left, right, then left beside it), stones ``spacing`` apart along the walk, 0.2 m apart across it.
:func:`stepping_stones` builds it for any spacing, with regions on the stones or with the feet fixed at
the stones' centres; :func:`sweep` finds the largest spacing each variant plans (task done, check
passed); :func:`compare` measures J1, the subproblem count and the cost per subproblem against fixed
contacts; :func:`stepping_section` adds the section to ``baloco reproduce``'s results.md.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..methods.plan import solve
from ..model import Scenario, load_scenario, parse_scenario
from ..model.contacts import make_support
from ..model.regions import ContactRegion
from ..trajectory import Trajectory
from .results import Results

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
SWEEP = (0.6, 0.7, 0.75, 0.8, 0.85, 0.9)  # [m] spacings of the sweep
TITLE = "Optimised contact positions (issue 15)"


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


@dataclass(frozen=True)
class Comparison:
    """One scenario planned by aqp with regions and with its footholds fixed at the regions' centres.

    Attributes:
        scenario: Its name.
        done: Task done, with regions and fixed.
        j1: Final J1 [N^2], with regions and fixed.
        subproblems: Subproblems solved, with regions and fixed.
        com_ms: Median wall time of a CoM step [ms], with regions and fixed.
        alpha_ms: Median wall time of an alpha step [ms], with regions and fixed.
    """

    scenario: str
    done: tuple[bool, bool]
    j1: tuple[float, float]
    subproblems: tuple[int, int]
    com_ms: tuple[float, float]
    alpha_ms: tuple[float, float]

    @property
    def ratio(self) -> float:
        """Median cost of a CoM step with regions over fixed."""
        return self.com_ms[0] / self.com_ms[1]


def _median_ms(plan: Trajectory, kind: str) -> float:
    times = [i.seconds for i in plan.solver.iterations if i.kind == kind]
    return 1e3 * statistics.median(times) if times else float("nan")


def compare(scenario: Scenario) -> Comparison:
    """aqp on ``scenario`` (with regions) and on its fixed-centre variant."""
    plans = [solve(s, "aqp") for s in (scenario, fixed_centres(scenario))]
    done = tuple(bool(p.task is not None and p.task.done) for p in plans)
    return Comparison(
        scenario.name,
        (done[0], done[1]),
        (plans[0].solver.iterations[-1].objective, plans[1].solver.iterations[-1].objective),
        (len(plans[0].solver.iterations), len(plans[1].solver.iterations)),
        (_median_ms(plans[0], "com"), _median_ms(plans[1], "com")),
        (_median_ms(plans[0], "alpha"), _median_ms(plans[1], "alpha")),
    )


def planned(scenario: Scenario) -> bool:
    """Whether aqp plans ``scenario`` (task done: balanced, capturable, within bounds and regions)."""
    plan = solve(scenario, "aqp")
    return bool(plan.task is not None and plan.task.done)


def sweep(spacings: Sequence[float] = SWEEP) -> list[tuple[float, bool, bool]]:
    """For each stone spacing [m]: whether aqp plans the walk with the feet at the stones' centres, and
    with regions."""
    return [(s, planned(stepping_stones(s, regions=False)), planned(stepping_stones(s))) for s in spacings]


def largest(rows: Sequence[tuple[float, bool, bool]], column: int) -> float | None:
    """The largest spacing planned in ``column`` (1: fixed centres, 2: regions), ``None`` when none is."""
    done = [row[0] for row in rows if row[column]]
    return max(done) if done else None


def stepping_section(results: Results, progress: Callable[[str], None]) -> None:
    """Measure the comparisons and the spacing sweep and add the section to ``results``."""
    start = time.perf_counter()
    progress("optimised contact positions: stepping-stones and walk with regions")
    comparisons = [compare(load_scenario("stepping-stones")), compare(with_regions(load_scenario("walk")))]
    progress("optimised contact positions: stone spacing sweep")
    rows = sweep()
    lines = [
        "aqp with contact regions chooses the footholds in its CoM step (a joint SOCP in the CoM and the "
        "positions, docs/aqp.md); *fixed* plans the same scenario with every region phase fixed at its "
        "inset region's centre. `walk` is given a region 5 cm larger than the foot on every side around "
        "every foothold but the first.",
        "",
        "| scenario | task done (regions / fixed) | J1 [N^2] (regions / fixed) | subproblems (regions / fixed) "
        "| CoM step median [ms] (regions / fixed) | ratio |",
        "|---|---|---|---|---|---|",
    ]
    for c in comparisons:
        lines.append(
            f"| {c.scenario} | {'yes' if c.done[0] else 'no'} / {'yes' if c.done[1] else 'no'} "
            f"| {c.j1[0]:.3g} / {c.j1[1]:.3g} | {c.subproblems[0]} / {c.subproblems[1]} "
            f"| {c.com_ms[0]:.3g} / {c.com_ms[1]:.3g} | {c.ratio:.3g} |"
        )
    lines += [
        "",
        "Stone spacing sweep (stepping-stones, aqp, task done):",
        "",
        "| spacing [m] | fixed centres | regions |",
        "|---|---|---|",
    ]
    lines += [f"| {s:g} | {'done' if f else 'not done'} | {'done' if r else 'not done'} |" for s, f, r in rows]
    fixed, free = largest(rows, 1), largest(rows, 2)
    lines += [
        "",
        f"Largest spacing planned: {fixed} m with fixed centres, {free} m with regions "
        f"({time.perf_counter() - start:.1f} s for this section).",
    ]
    results.sections.append((TITLE, lines))
    results.numbers["stepping"] = {
        "comparisons": [c.__dict__ for c in comparisons],
        "sweep": [{"spacing": s, "fixed": f, "regions": r} for s, f, r in rows],
        "largest_fixed": fixed,
        "largest_regions": free,
    }
