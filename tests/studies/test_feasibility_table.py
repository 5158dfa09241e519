"""The feasibility study's table is machine-readable (typed ``done`` and ``reasons``), its map says "ok" only
where the task is done, and ``--resume`` recovers an empty table and reads the tables of baloco 0.2."""

from __future__ import annotations

import csv
import functools
import json
import shutil
from pathlib import Path
from typing import Any

import pytest
import yaml

from baloco.methods import solve
from baloco.model import builtin_text, parse_scenario
from baloco.studies.feasibility import keys, maps
from baloco.studies.feasibility import study as feasibility
from baloco.studies.runner import cells as runner
from baloco.trajectory.verdict import Task

AXES = [maps.Axis("com.max_acceleration", (0.05, 5.0))]  # 0.05 m/s^2: its solve fails at once (a 0.1 one takes 0.8 s)


def walk() -> dict[str, Any]:
    data: dict[str, Any] = yaml.safe_load(builtin_text("walk"))
    return data


def run(folder: Path, resume: bool = False, edit: Any = keys.apply_keys) -> maps.FeasibilityMap:
    options = runner.RunnerOptions(workers=1)
    return feasibility.feasibility_study(
        walk(), "builtin:walk", "walk", AXES, "aqp", options, folder, resume=resume, edit=edit
    )


def _counting_edit(marks: list[str], data: Any, params: Any) -> None:
    marks.append(repr(params))
    keys.apply_keys(data, params)


@pytest.fixture(scope="module")
def fresh(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, maps.FeasibilityMap]:
    """One study run from nothing (every cell run once), shared by the tests: its folder and its map."""
    folder = tmp_path_factory.mktemp("fresh")
    marks: list[str] = []
    result = run(folder, edit=functools.partial(_counting_edit, marks))
    assert len(marks) == 2
    return folder, result


def copied(fresh: tuple[Path, maps.FeasibilityMap], tmp_path: Path) -> Path:
    """A copy of the fresh run's folder in ``tmp_path``, for a test to change and resume."""
    return Path(shutil.copytree(fresh[0], tmp_path / "study"))


def test_done_and_reasons_are_the_task_verdict(fresh: tuple[Path, maps.FeasibilityMap]) -> None:
    """Each row's ``done`` is ``true``/``false`` and ``reasons`` a JSON list, equal to the task verdict of the
    same scenario solved directly; no column holds Python text."""
    folder, result = fresh
    header = next(csv.reader((folder / "feasibility.csv").open()))
    assert "task" not in header and {"done", "reasons"} <= set(header)
    for row in result.rows:
        data = walk()
        keys.apply_keys(data, {"com.max_acceleration": float(row["com.max_acceleration"])})
        task = solve(parse_scenario(data), method="aqp").task
        assert task is not None
        assert row["done"] == ("true" if task.done else "false")
        assert json.loads(row["reasons"]) == list(task.reasons)
    assert {row["done"] for row in result.rows} == {"true", "false"}  # a_max 0.05 cannot do the walk


def test_the_map_says_ok_only_where_the_task_is_done() -> None:
    """A balanced cell whose task is not done is "bal", not "ok"; "ok" needs status balanced and done true."""
    axes = (maps.Axis("a", (1.0,)), maps.Axis("b", (1.0, 2.0, 3.0)))
    rows = [
        {"a": "1.0", "b": "1.0", "status": "balanced", "done": "true", "max_residual": "0.0"},
        {"a": "1.0", "b": "2.0", "status": "balanced", "done": "false", "max_residual": "0.0"},
        {"a": "1.0", "b": "3.0", "status": "not_balanced", "done": "false", "max_residual": "5.0"},
    ]
    text = maps.FeasibilityMap("s", "aqp", axes, rows, Path("t.csv")).markdown()
    assert "| 1 | ok | bal | no |" in text


def test_resume_recovers_an_empty_table(fresh: tuple[Path, maps.FeasibilityMap], tmp_path: Path) -> None:
    """A table left empty (0 bytes, as a full disk used to leave it) is started again by resume: every cell
    runs once and the table is whole."""
    marks: list[str] = []
    folder = copied(fresh, tmp_path)
    (folder / "feasibility.csv").write_bytes(b"")
    result = run(folder, resume=True, edit=functools.partial(_counting_edit, marks))
    assert len(marks) == 2 and len(result.rows) == 2


def test_resume_reads_a_table_of_baloco_0_2(fresh: tuple[Path, maps.FeasibilityMap], tmp_path: Path) -> None:
    """A table whose ``task`` column holds ``Task(done=..., reasons=(...), warnings=())`` is rewritten with
    ``done`` and ``reasons`` on resume, with the same verdicts, and no finished cell runs again."""
    marks: list[str] = []
    folder = copied(fresh, tmp_path)
    path = folder / "feasibility.csv"
    header = next(csv.reader(path.open()))
    old_header = [c for c in header if c != "reasons"]
    old_header[old_header.index("done")] = "task"
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(old_header)
        for row in fresh[1].rows:
            task = Task(row["done"] == "true", tuple(json.loads(row["reasons"])))
            writer.writerow([str(task) if c == "task" else row[c] for c in old_header])
    resumed = run(folder, resume=True, edit=functools.partial(_counting_edit, marks))
    assert marks == []
    assert [(r["done"], r["reasons"]) for r in resumed.rows] == [(r["done"], r["reasons"]) for r in fresh[1].rows]
