"""Built-in feasibility map: the largest step-up height of ``stairs`` against its step length, with and without
the hand on the rail, per method (docs/studies.md, "Built-in example: step-up height of stairs").

:func:`stairs_step_map` runs one :func:`~.study.feasibility_study` per method on a grid of treads, rises and
hand or not (:func:`stairs_edit` rebuilds ``stairs`` for each cell) and reduces it to the largest height up
to which every height of the grid is balanced (:func:`largest_heights`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, MutableMapping, Sequence
from pathlib import Path
from typing import Any

import yaml

from ...model import builtin_text
from ..runner.cells import RunnerOptions
from .maps import Axis, CellStatus, FeasibilityMap
from .study import feasibility_study

STEP_LENGTH = "step_length"
STEP_HEIGHT = "step_height"
HAND = "hand"
STAIRS_LENGTHS = (0.2, 0.3, 0.355, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9)  # [m]
STAIRS_HEIGHTS = tuple(round(0.1 * k, 3) for k in range(1, 16))  # [m]


def stairs_edit(data: MutableMapping[str, Any], params: Mapping[str, float]) -> None:
    """Rebuild the ``stairs`` mapping for a tread ``step_length`` [m], a rise ``step_height`` [m] and ``hand`` (0/1).

    The stairs of the base scenario are two treads of L0 = (final x - initial x) / 2 and two rises of
    h0 = (final z - initial z) / 2 (0.355 m and 0.15 m for ``stairs``). Every x is scaled about the initial
    CoM x by L / L0; every foot z (rectangle contacts) is scaled by h / h0; the CoM reference, the final
    CoM and the hand's z are scaled by h / h0 about the initial CoM z, so the CoM stays as high above the
    stair it stands on and the rail as high above the first stair. ``hand = 0`` removes every contact that
    is not a foot.
    """
    com = data["com"]
    x0, z0 = float(com["initial_position"][0]), float(com["initial_position"][2])
    scale_x = params[STEP_LENGTH] / ((float(com["final_position"][0]) - x0) / 2)
    scale_z = params[STEP_HEIGHT] / ((float(com["final_position"][2]) - z0) / 2)

    def moved(position: list[float], z_about: float) -> list[float]:
        x, y, z = (float(v) for v in position)
        return [x0 + (x - x0) * scale_x, y, z_about + (z - z_about) * scale_z]

    com["final_position"] = moved(com["final_position"], z0)
    for waypoint in data.get("reference", {}).get("waypoints", []):
        waypoint["position"] = moved(waypoint["position"], z0)
    contacts = []
    for contact in data["contacts"]:
        foot = "rectangle" in contact["shape"]
        if not foot and params[HAND] < 0.5:
            continue
        for phase in contact["phases"]:
            phase["position"] = moved(phase["position"], 0.0 if foot else z0)
        contacts.append(contact)
    data["contacts"] = contacts


def largest_heights(result: FeasibilityMap) -> dict[tuple[float, bool], float]:
    """Per (step length, hand): the largest step height up to which every height of the grid is balanced.

    ``nan`` when the lowest height already fails.
    """
    by_axis = {a.key: a for a in result.axes}
    status = {(float(r[STEP_LENGTH]), float(r[STEP_HEIGHT]), float(r[HAND])): r["status"] for r in result.rows}
    out: dict[tuple[float, bool], float] = {}
    for hand in by_axis[HAND].values:
        for length in by_axis[STEP_LENGTH].values:
            best = math.nan
            for height in sorted(by_axis[STEP_HEIGHT].values):
                if status.get((length, height, hand)) != CellStatus.BALANCED.value:
                    break
                best = height
            out[(length, hand >= 0.5)] = best
    return out


def stairs_step_map(
    folder: Path,
    runner: RunnerOptions,
    methods: Sequence[str] = ("aqp", "fppsca"),
    lengths: Sequence[float] = STAIRS_LENGTHS,
    heights: Sequence[float] = STAIRS_HEIGHTS,
    resume: bool = False,
    progress: Callable[[str], None] | None = None,
) -> tuple[str, Path]:
    """The largest step-up height against the step length on ``stairs``, with and without the hand, per method.

    Writes ``folder/stairs-steps-METHOD.csv`` (every cell, with ``.md`` and ``.png``) and
    ``folder/stairs-steps.png``; returns a markdown table of the largest balanced height per step length and
    that figure.
    """
    base = yaml.safe_load(builtin_text("stairs"))
    axes = (Axis(HAND, (1.0, 0.0)), Axis(STEP_LENGTH, tuple(lengths)), Axis(STEP_HEIGHT, tuple(heights)))
    best: dict[str, dict[tuple[float, bool], float]] = {}
    for method in methods:
        result = feasibility_study(
            base,
            "builtin:stairs",
            "stairs",
            axes,
            method,
            runner,
            folder,
            resume=resume,
            progress=progress,
            edit=stairs_edit,
            stem=f"stairs-steps-{method}",
        )
        best[method] = largest_heights(result)
    top = max(heights)
    columns = [(m, hand) for m in methods for hand in (True, False)]
    lines = [
        "Largest step-up height [m] of `stairs` against the step length (tread) [m]: the highest rise of the grid "
        f"{min(heights):g}, {sorted(heights)[1]:g}, ..., {top:g} m up to which every rise is balanced "
        f"(>= {top:g}: the whole grid; -: not even the lowest). Balance only: the scenario has no leg kinematics.",
        "",
        "| step length [m] | " + " | ".join(f"{m} {'with' if h else 'without'} the hand" for m, h in columns) + " |",
        "|---|" + "---|" * len(columns),
    ]
    for length in lengths:
        values = [best[m].get((length, hand), math.nan) for m, hand in columns]
        shown = ["-" if math.isnan(v) else (f">= {v:g}" if v >= top else f"{v:g}") for v in values]
        lines.append(f"| {length:g} | " + " | ".join(shown) + " |")
    figure = folder / "stairs-steps.png"
    _plot_largest(lengths, best, figure)
    return "\n".join(lines), figure


def _plot_largest(lengths: Sequence[float], best: Mapping[str, Mapping[tuple[float, bool], float]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for k, (method, heights) in enumerate(best.items()):
        for hand, label, style in ((True, "with the hand on the rail", "-o"), (False, "without the hand", "--s")):
            values = [heights.get((length, hand), math.nan) for length in lengths]
            ax.plot(lengths, values, style, color=f"C{k}", label=f"{method}, {label}", alpha=0.85)
    ax.set_xlabel("step length (tread) [m]")
    ax.set_ylabel("largest balanced step height [m]")
    ax.set_title("stairs: largest step-up height (top of the grid = no limit found)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
