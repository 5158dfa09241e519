"""Push-recovery map: the largest push each controller survives, found by bisection.

For each cell (scenario variant, method, support phase, direction) the
closed loop (:func:`baloco.control.mpc.run`) is simulated without a push up to the
push time, copied, and every bisection probe continues that copy with one
impulse of the probed size. A probe is survived when the fall criterion of
:class:`baloco.control.plant.FallCriterion` is not met before the scenario's end plus
a settle time. Bisection assumes that a robot surviving a push survives every
smaller one in the same direction; the probes are all reported so that a
violation would show. The full-horizon plan replayed open loop in the same
plant (:func:`baloco.control.mpc.replay`) gets the same bisection, as the baseline.

Push times are chosen from the scenario: the middle of the single-foot phase
nearest the middle of the scenario, and the middle of the double-foot phase
before it (a *foot* is a rectangle contact). When the scenario has other
contacts (a hand), every cell is also run on the scenario without them, to
show what they buy. With ``SweepOptions.footholds`` every closed-loop cell of
those methods is also run on the scenario whose foot phases starting after
the push time have regions (:func:`~baloco.model.with_foothold_regions`): the
column ``METHOD (foothold adaptation)``, whose cells record where the
footholds were made in the largest survived run.
"""

from __future__ import annotations

import copy
import json
import math
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from ...control.mpc import DEFAULT_HORIZON, MpcOptions, Run, full_plan, replay, start
from ...control.plant import Disturbances, Push
from ...files import write_file
from ...model import TIME_EPS, Scenario
from ...model.generators.footholds import FOOTHOLD_REGION, displacements, with_foothold_regions
from ...model.timing import PhaseTimes, phase_times
from ...plot.figures import finish_legend

ADAPTED = " (foothold adaptation)"  # suffix of a method's column on the foothold-region variant

DIRECTIONS: dict[str, tuple[float, float, float]] = {
    "forward": (1.0, 0.0, 0.0),
    "backward": (-1.0, 0.0, 0.0),
    "left": (0.0, 1.0, 0.0),
    "right": (0.0, -1.0, 0.0),
}


@dataclass(frozen=True)
class SweepOptions:
    """Options of the push sweep.

    Attributes:
        methods: Planning methods to map.
        directions: Names from :data:`DIRECTIONS`.
        horizon: Window length of the controller [s].
        upper: Largest impulse probed [N s].
        resolution: Bisection stops when the bracket is this narrow [N s].
        settle: Time simulated past the scenario's end [s].
        noise: Measurement noise of the plant [m] (see :class:`baloco.control.plant.Disturbances`).
        seed: Seed of the noise; the map is a function of it.
        times: Push times by phase name; default chosen from the scenario.
        footholds: Methods whose closed loop is also mapped with foothold adaptation.
        foothold_region: Length and width [m] of each next foothold region (``with_foothold_regions``).
        foothold_play: ``foothold_region`` is the range of the foot's position, not the polygon it fits in.
    """

    methods: tuple[str, ...] = ("aqp", "fppsca")
    directions: tuple[str, ...] = ("forward", "left", "right")
    horizon: float = DEFAULT_HORIZON
    upper: float = 60.0
    resolution: float = 2.0
    settle: float = 1.0
    noise: float = 0.0005
    seed: int = 0
    times: dict[str, float] | None = None
    footholds: tuple[str, ...] = ()
    foothold_region: tuple[float, float] = FOOTHOLD_REGION
    foothold_play: bool = False


@dataclass(frozen=True)
class Cell:
    """One entry of the push map.

    Attributes:
        scenario: Scenario variant name.
        method: Planning method (``open-loop:METHOD`` for the replayed full plan).
        phase: ``single`` or ``double`` (feet on the ground).
        time: Push time [s].
        direction: Direction name.
        survived: Largest impulse survived [N s] (``upper`` when none fell).
        fallen: Smallest impulse that made it fall [N s], ``None`` if none did.
        probes: Every impulse tried and whether it was survived.
        moved: With foothold adaptation, how far each region phase was made from its original position
            in the run of the largest survived push (else the smallest fallen one),
            ``{"contact[listed index]": [dx, dy, dz]}`` [m]; empty otherwise.
        landed: With foothold adaptation, the touch-down time [s] of each phase the same run made earlier
            than the scenario (step timing), ``{"contact[listed index]": t}``; empty otherwise.
    """

    scenario: str
    method: str
    phase: str
    time: float
    direction: str
    survived: float
    fallen: float | None
    probes: list[tuple[float, bool]] = field(default_factory=list)
    moved: dict[str, list[float]] = field(default_factory=dict)
    landed: dict[str, float] = field(default_factory=dict)


def feet_count(scenario: Scenario, t: float) -> int:
    """How many rectangle contacts (feet) are down at ``t``."""
    return sum(1 for s in scenario.contact_points_at(t).supports if s.kind == "rectangle")


def push_times(scenario: Scenario) -> dict[str, float]:
    """Push times for the map: mid single-foot phase nearest mid-scenario, mid double-foot phase before it."""
    times = scenario.times
    counts = [feet_count(scenario, float(t)) for t in times]
    runs: list[tuple[int, float, float]] = []
    begin = 0
    for i in range(1, len(times) + 1):
        if i == len(times) or counts[i] != counts[begin]:
            runs.append((counts[begin], float(times[begin]), float(times[i - 1] + scenario.dt)))
            begin = i
    middle = scenario.duration / 2
    out: dict[str, float] = {}
    singles = [r for r in runs if r[0] == 1]
    if singles:
        single = min(singles, key=lambda r: abs((r[1] + r[2]) / 2 - middle))
        out["single"] = round((single[1] + single[2]) / 2, 6)
        doubles = [r for r in runs if r[0] >= 2 and r[2] <= single[1] + 1e-9 and r[1] > 0]
        doubles = doubles or [r for r in runs if r[0] >= 2]
        if doubles:
            out["double"] = round((doubles[-1][1] + doubles[-1][2]) / 2, 6)
    return out


def without_extra_contacts(scenario: Scenario) -> Scenario | None:
    """``scenario`` with only its feet, or ``None`` when it has nothing else."""
    feet = tuple(c for c in scenario.contacts if c.shape.kind == "rectangle")
    if len(feet) == len(scenario.contacts):
        return None
    return replace(scenario, name=f"{scenario.name} (no hand)", contacts=feet)


def bisect(survives: Any, upper: float, resolution: float) -> tuple[float, float | None, list[tuple[float, bool]]]:
    """(largest size survived, smallest failed or ``None``, every probe): bisection of [0, ``upper``]."""
    probes: list[tuple[float, bool]] = []

    def probe(size: float) -> bool:
        ok = bool(survives(size))
        probes.append((size, ok))
        return ok

    if probe(upper):
        return upper, None, probes
    low, high = 0.0, upper
    while high - low > resolution:
        mid = (low + high) / 2
        if probe(mid):
            low = mid
        else:
            high = mid
    return low, high, probes


def _closed_loop_cell(
    scenario: Scenario, method: str, phase: str, t: float, direction: str, options: SweepOptions, adapt: bool = False
) -> Cell:
    label, name = method + ADAPTED if adapt else method, scenario.name
    if adapt:
        scenario = with_foothold_regions(scenario, t, options.foothold_region, play=options.foothold_play)
    mpc_options = MpcOptions(
        method=method, horizon=options.horizon, settle=options.settle, stop_on_fall=True, step_timing=adapt
    ).for_sensor(options.noise)
    base: Run = start(scenario, mpc_options, Disturbances(noise=options.noise, seed=options.seed))
    before = min(math.floor(t / scenario.dt + 1e-9), scenario.num_intervals)
    while len(base.periods) < before:
        base.step()
    unit = np.array(DIRECTIONS[direction])
    moved: dict[float, dict[str, list[float]]] = {}
    landed: dict[float, dict[str, float]] = {}

    def survives(size: float) -> bool:
        branch = copy.deepcopy(base)
        branch.plant.add_pushes([Push(t, size * unit)])
        closed = branch.finish()
        if closed.contact_positions is not None:
            shifts = displacements(scenario, closed.contact_positions)
            moved[size] = {f"{c}[{k}]": shift.tolist() for (c, k), shift in shifts.items()}
        landed[size] = earlier_touch_downs_made(scenario, closed.contact_times)
        return not closed.fell

    survived, fallen, probes = bisect(survives, options.upper, options.resolution)
    shown_run = survived if survived in landed else (fallen if fallen is not None else -1.0)  # a run that was made
    where, when = moved.get(shown_run, {}), landed.get(shown_run, {})
    return Cell(name, label, phase, t, direction, survived, fallen, probes, where, when)


def earlier_touch_downs_made(scenario: Scenario, times: PhaseTimes | None) -> dict[str, float]:
    """The touch-down time [s] of each phase ``times`` (a closed loop's ``contact_times``) makes earlier
    than ``scenario``, ``{"contact[listed index]": t}``."""
    given = phase_times(scenario)
    return {
        f"{name}[{k}]": start
        for name, rows in (times or {}).items()
        for k, ((start, _), (planned, _)) in enumerate(zip(rows, given[name], strict=True))
        if start < planned - TIME_EPS
    }


def _open_loop_cell(
    scenario: Scenario, plan_method: str, phase: str, t: float, direction: str, options: SweepOptions
) -> Cell:
    plan = full_plan(scenario, plan_method)
    unit = np.array(DIRECTIONS[direction])

    def survives(size: float) -> bool:
        disturbances = Disturbances(pushes=(Push(t, size * unit),), noise=options.noise, seed=options.seed)
        return not replay(scenario, plan, disturbances, settle=options.settle, stop_on_fall=True).fell

    survived, fallen, probes = bisect(survives, options.upper, options.resolution)
    return Cell(scenario.name, f"open-loop:{plan_method}", phase, t, direction, survived, fallen, probes)


def shown(cell: Cell) -> str:
    """A cell's largest survived push as every push-map table shows it [N s]."""
    if cell.fallen is None:
        return f">= {cell.survived:.1f}"
    if cell.survived == 0:
        return f"< {cell.fallen:.1f}"
    return f"{cell.survived:.1f}"


@dataclass(frozen=True)
class PushMap:
    """The result of a sweep."""

    scenario: str
    options: SweepOptions
    times: dict[str, float]
    cells: list[Cell]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping."""
        return {
            "format": "baloco-push-map/1",
            "scenario": self.scenario,
            "options": asdict(self.options),
            "times": self.times,
            "cells": [asdict(c) for c in self.cells],
        }

    def table(self) -> str:
        """Markdown table: one row per (variant, phase, direction), one column per method."""
        methods = list(dict.fromkeys(c.method for c in self.cells))
        keys = list(dict.fromkeys((c.scenario, c.phase, c.time, c.direction) for c in self.cells))
        lookup = {(c.scenario, c.phase, c.time, c.direction, c.method): c for c in self.cells}
        lines = [
            "| scenario | phase | t [s] | direction | " + " | ".join(f"{m} [N s]" for m in methods) + " |",
            "|---|---|---|---|" + "---|" * len(methods),
        ]
        for key in keys:
            row = []
            for m in methods:
                cell = lookup.get((*key, m))
                row.append("" if cell is None else shown(cell))
            lines.append(f"| {key[0]} | {key[1]} | {key[2]:g} | {key[3]} | " + " | ".join(row) + " |")
        return "\n".join(lines)

    def figure(self, path: Path) -> None:
        """Grouped bars of the largest survived impulse per cell and method."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        methods = list(dict.fromkeys(c.method for c in self.cells))
        keys = list(dict.fromkeys((c.scenario, c.phase, c.direction) for c in self.cells))
        lookup = {(c.scenario, c.phase, c.direction, c.method): c.survived for c in self.cells}
        fig, ax = plt.subplots(figsize=(max(6.0, 0.9 * len(keys)), 5.0))
        width = 0.8 / max(len(methods), 1)
        x = np.arange(len(keys))
        for j, m in enumerate(methods):
            values = [lookup.get((*k, m), math.nan) for k in keys]
            ax.bar(x + (j - (len(methods) - 1) / 2) * width, values, width, label=m)
        ax.set_xticks(x, [f"{k[0]}, {k[1]}, {k[2]}" for k in keys], fontsize=7, rotation=35, ha="right")
        ax.set_ylabel("largest survived push [N s]")
        ax.set_title(f"push recovery map: {self.scenario}")
        finish_legend(ax, fontsize=8)
        fig.tight_layout()
        write_file(path, lambda stream: fig.savefig(stream, dpi=120, format="png"))
        plt.close(fig)

    def write(self, folder: Path) -> list[Path]:
        """Write ``push-map.md``, ``push-map.json`` and ``push-map.png`` into ``folder``."""
        folder.mkdir(parents=True, exist_ok=True)
        stem = f"push-map-{self.scenario}"
        md, js, png = folder / f"{stem}.md", folder / f"{stem}.json", folder / f"{stem}.png"
        header = (
            f"# Push recovery map: {self.scenario}\n\nLargest impulse survived (bisection to "
            f"{self.options.resolution:g} N s, up to {self.options.upper:g} N s; horizon {self.options.horizon:g} s, "
            f"noise {self.options.noise:g} m, seed {self.options.seed}). `open-loop:M` is the full-horizon plan of M "
            "replayed without feedback in the same plant.\n\n"
        )
        write_file(md, header + self.table() + "\n")
        write_file(js, json.dumps(self.to_dict(), indent=1) + "\n")
        self.figure(png)
        return [md, js, png]


@dataclass(frozen=True)
class CellTask:
    """What one cell of the map computes: a picklable argument of :func:`run_cell`.

    Attributes:
        scenario: Scenario variant.
        method: Planning method.
        phase: Name of the push time.
        time: Push time [s].
        direction: Direction name.
        open_loop: Bisect the replayed full plan instead of the closed loop.
        options: Options of the sweep.
        footholds: Run the closed loop with foothold adaptation (see the module's docstring).
    """

    scenario: Scenario
    method: str
    phase: str
    time: float
    direction: str
    open_loop: bool
    options: SweepOptions
    footholds: bool = False

    @property
    def label(self) -> str:
        """The cell's method column: ``METHOD``, ``open-loop:METHOD`` or ``METHOD (foothold adaptation)``."""
        if self.open_loop:
            return f"open-loop:{self.method}"
        return self.method + ADAPTED if self.footholds else self.method

    @property
    def key(self) -> str:
        """Identifier of the cell, unique within a sweep."""
        method = self.label
        return f"{self.scenario.name}|{method}|{self.phase}|{self.time!r}|{self.direction}"


def cell_tasks(scenario: Scenario, options: SweepOptions) -> tuple[dict[str, float], list[CellTask]]:
    """The push times and every cell of the map, in the map's order."""
    times = options.times or push_times(scenario)
    variants: list[Scenario] = [scenario]
    bare = without_extra_contacts(scenario)
    if bare is not None:
        variants.append(bare)
    tasks = [
        CellTask(variant, method, phase, t, direction, open_loop, options)
        for variant in variants
        for phase, t in times.items()
        for direction in options.directions
        for method in options.methods
        for open_loop in (False, True)
    ]
    tasks += [
        CellTask(variant, method, phase, t, direction, False, options, footholds=True)
        for variant in variants
        for phase, t in times.items()
        for direction in options.directions
        for method in options.footholds
    ]
    return times, tasks


def run_cell(task: CellTask) -> Cell:
    """Bisect the largest survivable push of one cell."""
    if task.open_loop:
        return _open_loop_cell(task.scenario, task.method, task.phase, task.time, task.direction, task.options)
    return _closed_loop_cell(
        task.scenario, task.method, task.phase, task.time, task.direction, task.options, task.footholds
    )


def describe(cell: Cell) -> str:
    """One progress line for a finished cell."""
    where = f"{cell.scenario} {cell.method} {cell.phase} t={cell.time:g} {cell.direction}"
    return f"{where}: survives {cell.survived:.1f} N s"


def sweep(scenario: Scenario, options: SweepOptions | None = None, progress: Any = None) -> PushMap:
    """Map the largest survivable push of ``scenario`` for every method, phase and direction, in this process."""
    options = options or SweepOptions()
    times, tasks = cell_tasks(scenario, options)
    cells: list[Cell] = []
    for task in tasks:
        cell = run_cell(task)
        cells.append(cell)
        if progress is not None:
            progress(describe(cell))
    return PushMap(scenario.name, options, times, cells)
