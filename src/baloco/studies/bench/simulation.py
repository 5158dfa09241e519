"""The simulation timing of ``baloco bench``: MuJoCo and the whole-body controller on Romeo, as real-time factor."""

from __future__ import annotations

from dataclasses import asdict

from ..runner.results import Progress

SIM_HINT = "pip install 'baloco[sim]'"
REAL_TIME = 1.0  # the target: at least real time on one core


def bench_simulation(progress: Progress) -> dict[str, object]:
    """Real-time factor of the simulated walks (:func:`baloco.robot.sim.bench.bench_simulation`):
    ``{"rows": [...]}``, or ``{"skipped": why}`` without the sim extra."""
    try:
        from ...robot.sim.bench import bench_simulation as run
    except ImportError as exc:
        return {"skipped": f"the sim extra is not installed ({SIM_HINT}): {exc}"}
    progress("MuJoCo simulation of the fitted walks")
    return {"rows": [asdict(row) for row in run()]}


def simulation_markdown(block: dict[str, object]) -> list[str]:
    """The ``baloco bench`` section of :func:`bench_simulation`'s block."""
    lines = ["", "## Physics simulation (Romeo in MuJoCo, whole-body QP at 500 Hz)", ""]
    rows = block.get("rows")
    if not isinstance(rows, list):
        return [*lines, f"Skipped: {block.get('skipped', 'not measured')}."]
    lines += [
        "Simulated time over the processor time of the run (engine at 1 ms, controller every 2 ms); target "
        f"{REAL_TIME:g}x (real time on one core). A run stops at a fall.",
        "",
        "| scenario | method | simulated [s] | real-time factor | survived | fall [s] |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        fall = "-" if r["fall_time"] is None else f"{r['fall_time']:.2f}"
        lines.append(
            f"| {r['scenario']} | {r['method']} | {r['simulated']:.2f} | {r['real_time_factor']:.2f} | "
            f"{'yes' if r['survived'] else 'no'} | {fall} |"
        )
    return lines
