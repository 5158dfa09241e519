"""The decision costs of ``baloco bench``: ``diagnose`` on one infeasible scenario, and free contact timing
against fixed timing on one walk (medians of one run, and their ratio)."""

from __future__ import annotations

import statistics
from collections.abc import Callable
from functools import partial
from typing import Any

from ... import diagnose, solve
from ...methods.diagnose import RepairBounds
from ...model import Scenario, load_scenario
from ...model.ranges import TimeRange
from ...model.timing import with_time_range
from .timing import Budget, interleaved, timed

FAR_STEP = 2.0  # [m] x of walk's middle left step in the infeasible scenario (1.5 m beyond the built-in's)


def far_step() -> Scenario:
    """walk with the left foot's middle step at x = :data:`FAR_STEP` m: not balanced at 1.9-2.5 s."""
    return load_scenario("walk").move_phase("left_foot", 1, position=[FAR_STEP, 0.1, 0.0])


def free_landing(scenario: Scenario, low: float, high: float) -> Scenario:
    """``scenario`` with the right foot's landing (its second phase's start) free in [``low``, ``high``] s."""
    return with_time_range(scenario, "right_foot", 1, TimeRange(low, high))


def bench_decisions(budget: Budget, progress: Callable[[str], None], quick: bool) -> dict[str, Any]:
    """``{"diagnose": {...}, "timing": [...]}``: the diagnosis's median wall time, plans and repairs, and per
    walk the median solve with its landing fixed and free, their ratio and the chosen landing."""
    progress("diagnose on walk with a far step")
    repeats = 1 if quick else 3
    times, results = timed(lambda: diagnose(far_step(), bounds=RepairBounds(radius=0.4)), 0, repeats)
    found = results[-1]
    out: dict[str, Any] = {
        "diagnose": {
            "scenario": f"walk, left foot's middle step at x = {FAR_STEP} m",
            "median": statistics.median(times),
            "repeats": repeats,
            "solves": found.solves,
            "per_solve": statistics.median(times) / found.solves,
            "repairs": [r.words for r in found.repairs],
            "status": found.status.value,
        }
    }
    rows = []
    cases = (
        ("walk, landing free in [2.3, 2.9] s (nominal 2.6 s done)", load_scenario("walk"), 2.3, 2.9),
        ("walk with a far step, landing free in [2.6, 3.1] s (2.6 s not done)", far_step(), 2.6, 3.1),
    )
    for label, scenario, low, high in cases:
        progress(f"free timing: {label}")
        fixed = scenario.move_phase("right_foot", 1, start=low if "far" in label else 2.6)
        free = free_landing(scenario, low, high)
        n = max(2, budget.slow_repeats if not quick else 2)
        (fixed_times, free_times_), (fixed_plan, free_plan) = interleaved(
            [partial(solve, fixed), partial(solve, free)], 1, n
        )
        fixed_median, free_median = statistics.median(fixed_times), statistics.median(free_times_)
        times_ = free_plan.contact_times or {}
        rows.append(
            {
                "scenario": label,
                "fixed_median": fixed_median,
                "free_median": free_median,
                "ratio": free_median / fixed_median,
                "repeats": n,
                "fixed_done": bool(fixed_plan.task.done),
                "free_done": bool(free_plan.task.done),
                "landing": times_.get("right_foot", ((0.0, None), (None, None)))[1][0],
            }
        )
    out["timing"] = rows
    return out


def decisions_markdown(block: dict[str, Any]) -> list[str]:
    """The ``baloco bench`` section of :func:`bench_decisions`'s block."""
    if not block:
        return []
    d = block["diagnose"]
    lines = [
        "",
        "## Decisions: diagnose and free contact timing",
        "",
        f"`baloco.diagnose` on {d['scenario']} (radius 0.4 m, the other bounds at their defaults): median "
        f"{d['median']:.2f} s over {d['repeats']} run(s), {d['solves']} plans ({d['per_solve'] * 1e3:.0f} ms each), "
        f"status {d['status']}; repairs: {'; '.join(d['repairs']) or 'none'}.",
        "",
        "Free timing (aqp, the default solve) against the same walk with its landing fixed, interleaved:",
        "",
        "| scenario | fixed: median [ms] | done | free: median [ms] | done | landing chosen [s] | free / fixed |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in block["timing"]:
        lines.append(
            f"| {r['scenario']} | {r['fixed_median'] * 1e3:.1f} | {'yes' if r['fixed_done'] else 'no'} | "
            f"{r['free_median'] * 1e3:.1f} | {'yes' if r['free_done'] else 'no'} | {r['landing']:g} | "
            f"{r['ratio']:.2f} |"
        )
    return lines
