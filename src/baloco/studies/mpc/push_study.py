"""The push-recovery map (:mod:`.push_sweep`) run cell by cell on the study runner, with an incremental table.

The table ``push-map-NAME.csv`` gets one row per finished cell as it
arrives; the map's markdown, JSON and figure are written from it at the end.
``resume`` keeps the rows already there and runs only the missing cells (and
those lost with their worker).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import asdict, dataclass
from enum import Enum
from pathlib import Path

from ...model import Scenario
from ..runner.cells import Outcome, RunnerOptions, run_cells
from ..runner.table import CellTable, check_study
from .push_sweep import Cell, CellTask, PushMap, SweepOptions, cell_tasks, describe, run_cell

COLUMNS = (
    "cell",
    "scenario",
    "method",
    "phase",
    "time",
    "direction",
    "seed",
    "status",
    "survived",
    "fallen",
    "probes",
    "moved",
    "landed",
    "seconds",
    "worker",
    "message",
)


class PushCellStatus(str, Enum):
    """How a cell of the push map ended."""

    DONE = "done"
    FAILED = "failed"  # the cell raised; its message says why
    LOST = "lost"  # its worker died too often; re-run by resume


@dataclass(frozen=True)
class PushStudy:
    """A push map and the cells that gave no result.

    Attributes:
        map: The cells that finished, in the map's order.
        failed: Table rows of the cells that failed or were lost.
        table: The CSV table.
        written: The map's markdown, JSON and figure.
    """

    map: PushMap
    failed: list[dict[str, str]]
    table: Path
    written: list[Path]


def _row(task: CellTask, outcome: Outcome[Cell]) -> dict[str, object]:
    cell = outcome.value
    method = task.label
    row: dict[str, object] = {
        "cell": task.key,
        "scenario": task.scenario.name,
        "method": method,
        "phase": task.phase,
        "time": task.time,
        "direction": task.direction,
        "seed": task.options.seed,
        "seconds": outcome.seconds,
        "worker": outcome.worker,
        "message": outcome.error,
    }
    if cell is None:
        row["status"] = (PushCellStatus.LOST if outcome.lost else PushCellStatus.FAILED).value
        return row
    row.update(
        status=PushCellStatus.DONE.value,
        survived=cell.survived,
        fallen=cell.fallen,
        probes=json.dumps([[size, ok] for size, ok in cell.probes]),
        moved=json.dumps(cell.moved),
        landed=json.dumps(cell.landed),
    )
    return row


def cell_of_row(row: dict[str, str]) -> Cell:
    """The :class:`Cell` a ``done`` row of the table holds (floats read back exactly)."""
    return Cell(
        scenario=row["scenario"],
        method=row["method"],
        phase=row["phase"],
        time=float(row["time"]),
        direction=row["direction"],
        survived=float(row["survived"]),
        fallen=None if row["fallen"] == "" else float(row["fallen"]),
        probes=[(float(size), bool(ok)) for size, ok in json.loads(row["probes"])],
        moved=json.loads(row.get("moved") or "{}"),
        landed=json.loads(row.get("landed") or "{}"),
    )


def costly_first(tasks: list[CellTask]) -> list[CellTask]:
    """The tasks with the closed-loop cells (an MPC run per probe) before the open-loop ones (a replay per probe).

    Started first, the long cells do not leave one worker busy with the last of them while the others idle.
    """
    return sorted(tasks, key=lambda task: task.open_loop)


def push_study(
    scenario: Scenario,
    options: SweepOptions,
    runner: RunnerOptions,
    folder: Path,
    resume: bool = False,
    progress: Callable[[str], None] | None = None,
    started: Callable[[int], None] | None = None,
) -> PushStudy:
    """Run the push map of ``scenario`` on ``runner``, writing ``folder/push-map-NAME.csv`` as cells finish.

    ``progress`` gets the resume line, then one line per finished cell; ``started`` is called with the number of
    cells left to run between the two.

    Raises:
        OptionError: when resuming a folder written by a different sweep, or Dask is needed but missing.
    """
    times, tasks = cell_tasks(scenario, options)
    stem = f"push-map-{scenario.name}"
    definition = {"study": "push-map", "scenario": scenario.name, "source": scenario.source, "options": asdict(options)}
    check_study(folder / f"{stem}.study.json", definition, resume)
    table = CellTable(folder / f"{stem}.csv", COLUMNS, resume)
    skip = {key for key, row in table.rows().items() if row["status"] != PushCellStatus.LOST.value}
    todo = costly_first([task for task in tasks if task.key not in skip])
    if progress is not None and resume:
        progress(f"resume: {len(tasks) - len(todo)} of {len(tasks)} cells already in {table.path}")
    if started is not None:
        started(len(todo))

    def record(outcome: Outcome[Cell]) -> None:
        table.append(_row(todo[outcome.index], outcome))
        if progress is not None:
            done = outcome.value
            progress(describe(done) if done is not None else f"{todo[outcome.index].key}: {outcome.error}")

    run_cells(run_cell, todo, runner, record)
    rows = table.rows()
    cells, failed = [], []
    for task in tasks:
        row = rows.get(task.key)
        if row is None:
            continue
        if row["status"] == PushCellStatus.DONE.value:
            cells.append(cell_of_row(row))
        else:
            failed.append(row)
    result = PushMap(scenario.name, options, times, cells)
    return PushStudy(result, failed, table.path, result.write(folder))
