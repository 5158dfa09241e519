"""Optimised contact positions (issue 15): aqp choosing footholds inside regions against fixed footholds.

On the stepping stones of :func:`baloco.model.stepping_stones` (regions on the stones, or the feet fixed at
their centres), :func:`sweep` finds the largest spacing each variant plans (task done, check passed);
:func:`compare` measures J1, the subproblem count and the cost per subproblem against fixed contacts;
:func:`stepping_section` adds the section to ``baloco reproduce``'s results.md.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from ...methods.plan import solve
from ...model import Scenario, fixed_centres, load_scenario, stepping_stones, with_regions
from ...trajectory import Trajectory
from ..runner.results import Results

SWEEP = (0.6, 0.7, 0.75, 0.8, 0.85, 0.9)  # [m] spacings of the sweep
TITLE = "Optimised contact positions (issue 15)"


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
