"""Built-in feasibility map: the largest step-up height of ``stairs`` against its step length, with and without
the hand on the rail, per method (docs/studies.md, "Built-in example: step-up height of stairs").

:func:`stairs_step_map` runs one :func:`~.study.feasibility_study` per method on a grid of treads, rises and
hand or not (:func:`stairs_edit` rebuilds ``stairs`` for each cell) and reduces it to the largest height up
to which every height of the grid is balanced (:func:`largest_heights`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, MutableMapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from ...files import write_file
from ...model import builtin_text
from ...trajectory.details import jsonable
from ..runner.cells import RunnerOptions, default_runner
from ..runner.results import Results, add_figure
from .maps import Axis, CellStatus, FeasibilityMap
from .study import feasibility_study

STEP_LENGTH = "step_length"
STEP_HEIGHT = "step_height"
HAND = "hand"
STAIRS_LENGTHS = (0.2, 0.3, 0.355, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9)  # [m]
STAIRS_HEIGHTS = tuple(round(0.1 * k, 3) for k in range(1, 16))  # [m]
TITLE = "Step-up height of stairs (feasibility map)"


@dataclass(frozen=True)
class StairsGrid:
    """The grid of :func:`stairs_section`.

    Attributes:
        lengths: Step lengths (treads) [m].
        heights: Step heights (rises) [m], increasing.
        methods: Methods mapped, one map each.
    """

    lengths: tuple[float, ...] = STAIRS_LENGTHS
    heights: tuple[float, ...] = STAIRS_HEIGHTS
    methods: tuple[str, ...] = ("aqp", "fppsca")

    @classmethod
    def quick(cls) -> StairsGrid:
        """A coarse grid of 2 lengths x 2 heights (8 cells per method, run in this process), for ``baloco
        reproduce --quick``."""
        return cls(lengths=(0.355, 0.9), heights=(0.7, 1.4))

    @property
    def cells(self) -> int:
        """Cells per method: lengths x heights x hand or not."""
        return 2 * len(self.lengths) * len(self.heights)


def stairs_edit(data: MutableMapping[str, Any], params: Mapping[str, float]) -> None:
    """Rebuild the ``stairs`` mapping for a tread ``step_length`` [m], a rise ``step_height`` [m] and ``hand`` (0/1).

    The stairs of the base scenario are two treads of L0 = (final x - initial x) / 2 and two rises of
    h0 = (final z - initial z) / 2 (0.355 m and 0.15 m for ``stairs``). Every x is scaled about the initial
    CoM x by L / L0; every foot z (rectangle contacts) is scaled by h / h0; the CoM reference, the final
    CoM and the hand's z are scaled by h / h0 about the initial CoM z, so the CoM stays as high above the
    stair it stands on and the rail as high above the first stair. ``hand = 0`` removes every contact that
    is not a foot. The terrain is left out: the map's treads go below a sole's length, which no solid stairs
    hold, so it maps the point-mass balance of the footholds alone.
    """
    data.pop("terrain", None)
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


def _listed(values: Sequence[float]) -> str:
    """``values`` in increasing order, the middle elided past three: ``0.1, 0.2, ..., 1.5``."""
    ordered = sorted(values)
    shown = ordered if len(ordered) <= 3 else [*ordered[:2], "...", ordered[-1]]
    return ", ".join(v if isinstance(v, str) else f"{v:g}" for v in shown)


@dataclass(frozen=True)
class StairsStepMap:
    """What :func:`stairs_step_map` found.

    Attributes:
        lengths: Step lengths of the grid [m].
        heights: Step heights of the grid [m].
        best: Per method, per (step length, hand): the largest height up to which every height is balanced
            (``nan`` when the lowest fails; :func:`largest_heights`).
        figure: The figure of ``best`` against the step length.
    """

    lengths: tuple[float, ...]
    heights: tuple[float, ...]
    best: dict[str, dict[tuple[float, bool], float]]
    figure: Path

    def markdown(self) -> str:
        """A markdown table of the largest balanced height per step length, one column per method and hand."""
        top = max(self.heights)
        columns = [(m, hand) for m in self.best for hand in (True, False)]
        lines = [
            "Largest step-up height [m] of `stairs` against the step length (tread) [m]: the highest rise of the "
            f"grid {_listed(self.heights)} m up to which every rise is "
            f"balanced (>= {top:g}: the whole grid; -: not even the lowest). Balance only: the scenario has no leg "
            "kinematics.",
            "",
            "| step length [m] | "
            + " | ".join(f"{m} {'with' if h else 'without'} the hand" for m, h in columns)
            + " |",
            "|---|" + "---|" * len(columns),
        ]
        for length in self.lengths:
            values = [self.best[m].get((length, hand), math.nan) for m, hand in columns]
            shown = ["-" if math.isnan(v) else (f">= {v:g}" if v >= top else f"{v:g}") for v in values]
            lines.append(f"| {length:g} | " + " | ".join(shown) + " |")
        return "\n".join(lines)

    def numbers(self) -> dict[str, Any]:
        """``best`` for JSON: method -> ``hand`` or ``no hand`` -> step length (``%g``) -> height (``None``: none)."""
        found: dict[str, Any] = jsonable(
            {
                method: {
                    "hand" if hand else "no hand": {f"{length:g}": by[(length, hand)] for length in self.lengths}
                    for hand in (True, False)
                }
                for method, by in self.best.items()
            }
        )
        return found


def stairs_step_map(
    folder: Path,
    runner: RunnerOptions,
    methods: Sequence[str] = ("aqp", "fppsca"),
    lengths: Sequence[float] = STAIRS_LENGTHS,
    heights: Sequence[float] = STAIRS_HEIGHTS,
    resume: bool = False,
    progress: Callable[[str], None] | None = None,
) -> StairsStepMap:
    """The largest step-up height against the step length on ``stairs``, with and without the hand, per method.

    Writes ``folder/stairs-steps-METHOD.csv`` (every cell, with ``.md`` and ``.png``) and the figure
    ``folder/stairs-steps.png``.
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
    figure = folder / "stairs-steps.png"
    _plot_largest(lengths, best, figure)
    return StairsStepMap(tuple(lengths), tuple(heights), best, figure)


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
    write_file(path, lambda stream: fig.savefig(stream, dpi=120, format="png"))
    plt.close(fig)


def stairs_section(out: Path, results: Results, progress: Callable[[str], None], grid: StairsGrid) -> None:
    """Map ``grid`` (cells and figure into ``out``) and add the step-up table to ``results``: a section, the
    figure and ``numbers["stairs_steps"]`` (:meth:`StairsStepMap.numbers`)."""
    start = time.perf_counter()
    found = stairs_step_map(
        out, default_runner(grid.cells), grid.methods, grid.lengths, grid.heights, progress=progress
    )
    seconds = time.perf_counter() - start
    lines = [
        *found.markdown().splitlines(),
        "",
        f"{grid.cells} cells per method, every cell in `stairs-steps-METHOD.csv` "
        f"({seconds:.1f} s for this section; docs/studies.md).",
    ]
    results.sections.append((TITLE, lines))
    add_figure(results, "stairs: largest step-up height against the step length", found.figure)
    results.numbers["stairs_steps"] = found.numbers()
    results.numbers["stairs_steps_seconds"] = seconds
