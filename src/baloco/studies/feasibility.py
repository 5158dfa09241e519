"""Feasibility maps: one planning solve per cell of a grid of scenario parameters.

Each cell sets its parameters in a copy of the scenario *mapping* (see
:mod:`.keys`), validates it with :func:`baloco.model.parse_scenario` exactly as
a file is validated, and plans it with one method. A cell whose scenario is
invalid is recorded ``invalid`` with the parser's message; one that raises,
``failed`` with its message. A solve whose solver fails (an infeasible
subproblem) is ``not_balanced``, with ``termination`` ``solver_failed``.
Cells run on a :mod:`.runner` and are appended to ``DIR/NAME.csv`` as they
arrive; ``DIR/NAME.study.json`` holds the study
(the base scenario mapping, the axes, the method, the seed), so that every
cell can be recomputed from its row with :func:`run_cell`.

The planners draw no random numbers: the seed is recorded with every cell so
that a study stays reproducible when a stochastic option is used.
"""

from __future__ import annotations

import copy
import itertools
import math
from collections.abc import Callable, Mapping, MutableMapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ..exceptions import OptionError, ScenarioError
from ..methods import solve
from ..model import builtin_names, builtin_text, load_scenario, parse_scenario
from .feasibility_map import Axis, CellStatus, FeasibilityMap
from .keys import apply_keys
from .runner import Outcome, RunnerOptions, run_cells
from .table import CellTable, check_study

Edit = Callable[[MutableMapping[str, Any], Mapping[str, float]], None]
RESULT_COLUMNS = (
    "method",
    "seed",
    "status",
    "task",
    "max_residual",
    "subproblems",
    "solve_seconds",
    "termination",
    "worker",
    "message",
)


def parse_axis(text: str) -> Axis:
    """``KEY=START:STOP:N`` of ``--vary``: N values from START to STOP, both included.

    Raises:
        OptionError: when the text is not of that form.
    """
    key, sep, spec = text.partition("=")
    parts = spec.split(":")
    expected = f"expected KEY=START:STOP:N, e.g. robot.mass=30:45:4; got {text!r}"
    if not sep or not key.strip() or len(parts) != 3:
        raise OptionError("vary", expected)
    try:
        start, stop, count = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise OptionError("vary", expected) from None
    if count < 1 or not (math.isfinite(start) and math.isfinite(stop)):
        raise OptionError("vary", f"{expected} (N >= 1, finite START and STOP)")
    values = np.linspace(start, stop, count) if count > 1 else np.array([start])
    return Axis(key.strip(), tuple(round(float(v), 12) for v in values))


@dataclass(frozen=True)
class FeasibilityTask:
    """One cell: the base scenario mapping, the cell's parameters, the method and the seed."""

    base: Mapping[str, Any]
    source: str
    name: str
    params: tuple[tuple[str, float], ...]
    method: str
    seed: int
    edit: Edit = apply_keys

    @property
    def key(self) -> str:
        """Identifier of the cell, unique within a study."""
        return f"{self.method}|" + ";".join(f"{k}={v!r}" for k, v in self.params)


@dataclass(frozen=True)
class CellResult:
    """What one cell found.

    Attributes:
        status: Verdict of the independent check, or why there is none.
        task: The trajectory's task verdict, empty when it has none.
        max_residual: Largest balance residual [N].
        subproblems: Convex subproblems solved.
        solve_seconds: Wall time of the solve [s].
        termination: Why the method stopped.
        message: The method's or the parser's message.
    """

    status: CellStatus
    task: str = ""
    max_residual: float = math.nan
    subproblems: int = 0
    solve_seconds: float = math.nan
    termination: str = ""
    message: str = ""


def cell_scenario(task: FeasibilityTask) -> Any:
    """The cell's scenario mapping: a copy of the base with the cell's parameters set."""
    data = copy.deepcopy(dict(task.base))
    task.edit(data, dict(task.params))
    return data


def run_cell(task: FeasibilityTask) -> CellResult:
    """Validate and plan one cell's scenario."""
    label = ", ".join(f"{k}={v:g}" for k, v in task.params)
    try:
        scenario = parse_scenario(cell_scenario(task), source=f"{task.source} [{label}]", default_name=task.name)
    except (ScenarioError, OptionError) as exc:
        return CellResult(CellStatus.INVALID, message=str(exc))
    trajectory = solve(scenario, method=task.method)
    verdict = getattr(trajectory, "task", None)
    return CellResult(
        status=CellStatus(trajectory.status.value),
        task="" if verdict is None else str(getattr(verdict, "value", verdict)),
        max_residual=float(trajectory.max_residual),
        subproblems=len(trajectory.solver.iterations),
        solve_seconds=float(trajectory.solver.seconds),
        termination=trajectory.solver.termination.value,
        message=trajectory.solver.message,
    )


def load_mapping(path_or_name: str) -> tuple[dict[str, Any], str, str]:
    """The scenario mapping of a file or built-in name, its source and its name, validated once.

    Raises:
        ScenarioError: as :func:`baloco.model.load_scenario`.
    """
    scenario = load_scenario(path_or_name)
    builtin = path_or_name in builtin_names() and not Path(path_or_name).exists()
    text = builtin_text(path_or_name) if builtin else Path(path_or_name).read_text(encoding="utf-8")
    data: dict[str, Any] = yaml.safe_load(text)
    return data, scenario.source, scenario.name


def check_axes(base: Mapping[str, Any], source: str, axes: Sequence[Axis]) -> None:
    """Require every key to lead into ``base`` and some value of its grid to give a valid scenario.

    Raises:
        OptionError: naming the key.
    """
    if not axes:
        raise OptionError("vary", "expected at least one --vary KEY=START:STOP:N")
    keys = [axis.key for axis in axes]
    if len(set(keys)) != len(keys):
        raise OptionError("vary", f"each key may be varied once, got {', '.join(keys)}")
    for axis in axes:
        error = ""
        for value in axis.values:
            data = copy.deepcopy(dict(base))
            apply_keys(data, {axis.key: value})
            try:
                parse_scenario(data, source=source)
                break
            except ScenarioError as exc:
                error = str(exc)
        else:
            raise OptionError("vary", f"{axis.key}: no value of its grid gives a valid scenario ({error})")


def _row(task: FeasibilityTask, outcome: Outcome[CellResult]) -> dict[str, object]:
    result = outcome.value
    if result is None:
        status = CellStatus.LOST if outcome.lost else CellStatus.FAILED
        result = CellResult(status, message=outcome.error)
    row: dict[str, object] = {"cell": task.key, **dict(task.params)}
    row.update(
        method=task.method,
        seed=task.seed,
        status=result.status.value,
        task=result.task,
        max_residual=result.max_residual,
        subproblems=result.subproblems,
        solve_seconds=result.solve_seconds,
        termination=result.termination,
        worker=outcome.worker,
        message=result.message,
    )
    return row


def _name(edit: Edit) -> str:
    inner = getattr(edit, "func", edit)  # a functools.partial names its function
    return f"{inner.__module__}.{inner.__qualname__}"


def feasibility_study(
    base: Mapping[str, Any],
    source: str,
    name: str,
    axes: Sequence[Axis],
    method: str,
    runner: RunnerOptions,
    folder: Path,
    seed: int = 0,
    resume: bool = False,
    progress: Callable[[str], None] | None = None,
    edit: Edit = apply_keys,
    stem: str = "feasibility",
) -> FeasibilityMap:
    """Map ``base`` over the grid of ``axes``: ``folder/STEM.csv`` (as cells arrive), ``.md`` and ``.png``.

    Raises:
        OptionError: for a key that leads nowhere, resuming a different study, or Dask needed but missing.
    """
    if edit is apply_keys:
        check_axes(base, source, axes)
    definition = {
        "study": "feasibility",
        "scenario": name,
        "source": source,
        "mapping": base,
        "method": method,
        "seed": seed,
        "edit": _name(edit),
        "axes": [{"key": a.key, "values": list(a.values)} for a in axes],
    }
    check_study(folder / f"{stem}.study.json", definition, resume)
    columns = ("cell", *(a.key for a in axes), *RESULT_COLUMNS)
    table = CellTable(folder / f"{stem}.csv", columns, resume)
    tasks = [
        FeasibilityTask(base, source, name, tuple(zip((a.key for a in axes), values, strict=True)), method, seed, edit)
        for values in itertools.product(*(a.values for a in axes))
    ]
    skip = {key for key, row in table.rows().items() if row["status"] != CellStatus.LOST.value}
    todo = [task for task in tasks if task.key not in skip]
    if progress is not None and resume:
        progress(f"resume: {len(tasks) - len(todo)} of {len(tasks)} cells already in {table.path}")

    def record(outcome: Outcome[CellResult]) -> None:
        row = _row(todo[outcome.index], outcome)
        table.append(row)
        if progress is not None:
            progress(f"{todo[outcome.index].key}: {row['status']} (max residual {row['max_residual']:.3g} N)")

    run_cells(run_cell, todo, runner, record)
    rows = table.rows()
    result = FeasibilityMap(name, method, tuple(axes), [rows[t.key] for t in tasks if t.key in rows], table.path)
    (folder / f"{stem}.md").write_text(result.markdown() + "\n", encoding="utf-8")
    result.figure(folder / f"{stem}.png")
    return result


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
