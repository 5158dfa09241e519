"""The whole-body IK timing of ``baloco bench``: processor time per sample of Romeo's IK over the fitted plans."""

from __future__ import annotations

from dataclasses import asdict

from ...model.robot_spec import EXTRA_HINT, example_robot_data_dir
from ..runner.results import Progress


def bench_whole_body_ik(progress: Progress) -> dict[str, object]:
    """IK time per sample of the fitted plans (:func:`baloco.robot.benchmark.bench_ik`) for ``baloco bench``:
    ``{"rows": [...]}`` in seconds, or ``{"skipped": why}`` without the robot extra."""
    try:
        from ...robot.benchmark import bench_ik
    except ImportError as exc:
        return {"skipped": f"the robot extra is not installed ({EXTRA_HINT}): {exc}"}
    if example_robot_data_dir() is None:
        return {"skipped": f"example-robot-data is not installed ({EXTRA_HINT})"}
    progress("whole-body IK on the fitted scenarios")
    return {"rows": [asdict(row) for row in bench_ik()]}


def ik_markdown(block: dict[str, object]) -> list[str]:
    """The ``baloco bench`` section of :func:`bench_whole_body_ik`'s block."""
    lines = ["", "## Whole-body IK per sample (Romeo, the fitted plans)", ""]
    rows = block.get("rows")
    if not isinstance(rows, list):
        return [*lines, f"Skipped: {block.get('skipped', 'not measured')}."]
    lines += [
        "Processor time per sample after the first (warm-started), planned within Romeo's limits; target 5 ms.",
        "",
        "| scenario | method | executable | median [ms] | p99 [ms] | worst [ms] | IK steps/sample |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['scenario']} | {r['method']} | {'yes' if r['executable'] else 'no'} | {r['median'] * 1e3:.2f} | "
            f"{r['p99'] * 1e3:.2f} | {r['worst'] * 1e3:.2f} | {r['iterations']:.1f} |"
        )
    return lines
