"""The cost of the torque limits in ``baloco bench``: the default call on walk-romeo with and without them."""

from __future__ import annotations

from functools import partial
from typing import Any

from ...model import load_scenario
from ...model.robot_spec import EXTRA_HINT, example_robot_data_dir
from ..runner.results import Progress
from .timing import Budget, interleaved, summary

SCENARIO = "walk-romeo"
METHODS = ("aqp", "fppsca")


def bench_torque_limits(budget: Budget, progress: Progress) -> dict[str, Any]:
    """Per method, ``baloco.solve(walk-romeo, method)`` (its robot named: kinematic and torque limits) against
    ``torque_limits=False`` (kinematic limits only), taking turns: medians [s], their ratio, the subproblems and
    whether each plan's task is done; ``{"skipped": why}`` without the robot extra."""
    try:
        import pinocchio  # noqa: F401
    except ImportError as exc:
        return {"skipped": f"the robot extra is not installed ({EXTRA_HINT}): {exc}"}
    if example_robot_data_dir() is None:
        return {"skipped": f"example-robot-data is not installed ({EXTRA_HINT})"}
    from ... import solve

    scenario = load_scenario(SCENARIO)
    rows = []
    for method in METHODS:
        progress(f"torque limits: {SCENARIO} [{method}]")
        times, results = interleaved(
            [partial(solve, scenario, method), partial(solve, scenario, method, torque_limits=False)],
            budget.warmup,
            budget.slow_repeats,
        )
        with_limits, without = (summary(t) for t in times)
        rows.append(
            {
                "scenario": SCENARIO,
                "method": method,
                "with": with_limits,
                "without": without,
                "ratio": with_limits["median"] / without["median"],
                "subproblems": [len(r.solver.iterations) for r in results],
                "done": [bool(r.task is not None and r.task.done) for r in results],
            }
        )
    return {"rows": rows}


def torque_markdown(block: dict[str, Any]) -> list[str]:
    """The ``baloco bench`` section of :func:`bench_torque_limits`'s block."""
    lines = ["", "## Cost of the torque limits (ankles, wrists; docs/robot.md)", ""]
    rows = block.get("rows")
    if not isinstance(rows, list):
        return [*lines, f"Skipped: {block.get('skipped', 'not measured')}."]
    lines += [
        "The default call `baloco.solve(scenario, method)` (robot named: kinematic and torque limits) against "
        "`torque_limits=False`, timed in turns, robot loading included.",
        "",
        "| scenario | method | with [ms] | without [ms] | ratio | subproblems with / without | done with / without |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        subs, done = r["subproblems"], ["yes" if d else "no" for d in r["done"]]
        lines.append(
            f"| {r['scenario']} | {r['method']} | {r['with']['median'] * 1e3:.1f} | {r['without']['median'] * 1e3:.1f}"
            f" | {r['ratio']:.2f} | {subs[0]} / {subs[1]} | {done[0]} / {done[1]} |"
        )
    return lines
