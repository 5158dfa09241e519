"""Feasibility maps: one planning solve per cell of a grid of scenario parameters.

Each cell sets its parameters in a copy of the scenario *mapping* (see
:mod:`.keys`), validates it with :func:`baloco.model.parse_scenario` exactly as
a file is validated, and plans it with one method. A cell whose scenario is
invalid is recorded ``invalid`` with the parser's message; one that raises,
``failed`` with its message. A solve whose solver fails (an infeasible
subproblem) is ``not_balanced``, with ``termination`` ``solver_failed``.
Cells run on the study runner (:mod:`baloco.studies.runner.cells`) and are appended to ``DIR/NAME.csv`` as they
arrive; ``DIR/NAME.study.json`` holds the study
(the base scenario mapping, the axes, the method, the seed), so that every
cell can be recomputed from its row with :func:`run_cell`.

The planners draw no random numbers: the seed is recorded with every cell so
that a study stays reproducible when a stochastic option is used.
"""

from __future__ import annotations

import ast
import copy
import itertools
import json
import math
import re
from collections.abc import Callable, Mapping, MutableMapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ...exceptions import OptionError, ScenarioError
from ...files import write_file
from ...methods import solve
from ...model import builtin_names, builtin_text, load_scenario, parse_scenario
from ..runner.cells import Outcome, RunnerOptions, run_cells
from ..runner.table import CellTable, check_study, read_rows, table_header, write_table
from .keys import apply_keys
from .maps import Axis, CellStatus, FeasibilityMap

Edit = Callable[[MutableMapping[str, Any], Mapping[str, float]], None]
RESULT_COLUMNS = (
    "method",
    "seed",
    "status",
    "done",
    "reasons",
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
        done: Whether the plan does the scenario's task (its task verdict), ``None`` without a plan.
        reasons: Why the task is not done, one sentence per failing condition.
        max_residual: Largest balance residual [N].
        subproblems: Convex subproblems solved.
        solve_seconds: Wall time of the solve [s].
        termination: Why the method stopped.
        message: The method's or the parser's message.
    """

    status: CellStatus
    done: bool | None = None
    reasons: tuple[str, ...] = ()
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
    verdict = trajectory.task
    return CellResult(
        status=CellStatus(trajectory.status.value),
        done=None if verdict is None else verdict.done,
        reasons=() if verdict is None else verdict.reasons,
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
        done="" if result.done is None else str(result.done).lower(),
        reasons=json.dumps(list(result.reasons)) if result.done is not None else "",
        max_residual=result.max_residual,
        subproblems=result.subproblems,
        solve_seconds=result.solve_seconds,
        termination=result.termination,
        worker=outcome.worker,
        message=result.message,
    )
    return row


_LEGACY_TASK = re.compile(r"Task\(done=(True|False), reasons=(\(.*\)), warnings=\(.*\)\)", re.DOTALL)


def upgrade_table(path: Path) -> None:
    """Rewrite a table of baloco 0.2, whose ``task`` column holds a Python ``Task(...)`` text, with the
    ``done`` and ``reasons`` columns; a row whose text cannot be read is marked ``lost``, so that resuming
    runs its cell again. Other tables are left as they are."""
    header = table_header(path) if path.is_file() else ()
    if "task" not in header or "done" in header:
        return
    rows = []
    for row in read_rows(path).values():
        found = _LEGACY_TASK.fullmatch(row.pop("task"))
        try:
            reasons = [str(r) for r in ast.literal_eval(found[2])] if found else None
        except (ValueError, SyntaxError):
            reasons = None
        if found is not None and reasons is not None:
            row.update(done=found[1].lower(), reasons=json.dumps(reasons))
        elif row["status"] in (CellStatus.BALANCED.value, CellStatus.NOT_BALANCED.value):
            row.update(status=CellStatus.LOST.value, message="task verdict unreadable in the old table; run again")
        rows.append(row)
    position = header.index("task")
    write_table(path, (*header[:position], "done", "reasons", *header[position + 1 :]), rows)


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
    if resume:
        upgrade_table(folder / f"{stem}.csv")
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
    write_file(folder / f"{stem}.md", result.markdown() + "\n")
    result.figure(folder / f"{stem}.png")
    return result
