"""Tests of the study machinery that need no Dask: key paths, the cell table, the sequential runner, resume."""

from __future__ import annotations

import copy
import functools
import json
import math
import operator
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from baloco.cli import main
from baloco.exceptions import OptionError, ScenarioError
from baloco.model import builtin_text, parse_scenario
from baloco.studies.feasibility import keys, maps, stairs
from baloco.studies.feasibility import study as feasibility
from baloco.studies.runner import cells as runner
from baloco.studies.runner import table
from builders import examples


def mapping(name: str) -> dict[str, Any]:
    data: dict[str, Any] = yaml.safe_load(builtin_text(name))
    return data


# -- key paths --------------------------------------------------------------------------------------------------


def test_axis_values_are_the_linspace() -> None:
    """KEY=START:STOP:N gives numpy's N evenly spaced values, both ends included; N=1 gives START."""
    axis = feasibility.parse_axis("robot.mass=30:45:4")
    assert axis.key == "robot.mass"
    np.testing.assert_allclose(axis.values, np.linspace(30, 45, 4), rtol=0, atol=1e-12)
    assert feasibility.parse_axis("com.max_acceleration=2:9:1").values == (2.0,)


@pytest.mark.parametrize("text", ["robot.mass", "robot.mass=1:2", "robot.mass=a:2:3", "=1:2:3", "robot.mass=1:2:0"])
def test_axis_rejects_bad_text(text: str) -> None:
    """A --vary that is not KEY=START:STOP:N with N >= 1 is an OptionError naming the option."""
    with pytest.raises(OptionError, match="vary"):
        feasibility.parse_axis(text)


def test_contact_phase_coordinate_reaches_the_scenario() -> None:
    """contacts.right_foot.phases.1.position.z sets exactly that phase's z in the parsed scenario (stairs without
    its terrain, which would refuse a foot lifted off stair 2: such a cell is invalid)."""
    data = mapping("stairs")
    data.pop("terrain")
    keys.set_key(data, "contacts.right_foot.phases.1.position.z", 0.42)
    keys.set_key(data, "contacts.left_foot.phases.0.end", 0.7)
    keys.set_key(data, "contacts.right_hand.friction", 0.3)
    scenario = parse_scenario(data)
    before = parse_scenario(mapping("stairs"))
    by_name = {c.name: c for c in scenario.contacts}
    assert by_name["right_foot"].phases[1].position[2] == 0.42
    np.testing.assert_array_equal(by_name["right_foot"].phases[1].position[:2], [0.85, -0.1])
    assert by_name["left_foot"].phases[0].end == 0.7
    assert by_name["right_hand"].friction == 0.3
    assert by_name["left_foot"].phases[1].position[2] == before.contacts[0].phases[1].position[2]


def test_new_key_is_added_and_validated() -> None:
    """A friction on a contact without one is added; a mistyped key is rejected by the format, naming it."""
    data = mapping("walk")
    del data["contacts"][0]["friction"]
    keys.set_key(data, "contacts.left_foot.friction", 0.5)
    assert parse_scenario(data).contacts[0].friction == 0.5
    keys.set_key(data, "robot.mas", 30.0)
    with pytest.raises(ScenarioError, match="mas"):
        parse_scenario(data)


def test_reference_height_shifts_reference_and_ends() -> None:
    """reference.height = h moves the reference (at every t), the initial and the final CoM up by h - z_r(0)."""
    data = mapping("stairs")
    before = parse_scenario(copy.deepcopy(data))
    keys.set_key(data, keys.REFERENCE_HEIGHT, 0.75)
    after = parse_scenario(data)
    assert before.reference is not None and after.reference is not None
    shift = np.array([0.0, 0.0, 0.75 - before.reference.at(0.0)[2]])
    for t in np.linspace(0.0, before.duration, 17):
        np.testing.assert_allclose(after.reference.at(t), before.reference.at(t) + shift, atol=1e-12)
    np.testing.assert_allclose(after.initial_position, before.initial_position + shift, atol=1e-12)
    assert before.final_position is not None and after.final_position is not None
    np.testing.assert_allclose(after.final_position, before.final_position + shift, atol=1e-12)


@pytest.mark.parametrize(
    ("key", "named"),
    [
        ("contacts.nohand.friction", "left_foot"),
        ("contacts.left_foot.phases.7.start", "no index 7"),
        ("robot.mass.x", "is a value"),
        ("rob.mass", "has no 'rob'"),
        ("reference.height", "no reference"),
    ],
)
def test_bad_key_names_what_is_there(key: str, named: str) -> None:
    """A key leading nowhere is an OptionError that says what the scenario has instead."""
    with pytest.raises(OptionError, match=named):
        feasibility.check_axes(mapping("walk"), "builtin:walk", [maps.Axis(key, (0.5,))])


def test_cli_bad_vary_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`baloco feasibility` with a key that leads nowhere exits 2 with the key in the message, writing nothing."""
    code = main(["feasibility", "walk", "--vary", "robot.weight=1:2:2", "--workers", "1", "--out", str(tmp_path / "o")])
    assert code == 2
    assert "robot.weight" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


# -- the cell table ---------------------------------------------------------------------------------------------


@settings(max_examples=examples(25))
@given(st.lists(st.floats(allow_nan=False), min_size=1, max_size=5))
def test_table_floats_read_back_exactly(values: list[float]) -> None:
    """Every float written to the table reads back bit for bit."""
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "t.csv"
        cells = table.CellTable(path, ("cell", "x"))
        for k, v in enumerate(values):
            cells.append({"cell": str(k), "x": v})
        rows = table.read_rows(path)
        assert [float(rows[str(k)]["x"]) for k in range(len(values))] == values


def test_torn_row_is_dropped_on_resume(tmp_path: Path) -> None:
    """A row cut short by a kill (no final newline) is dropped when the table is reopened; whole rows stay."""
    path = tmp_path / "t.csv"
    cells = table.CellTable(path, ("cell", "x"))
    cells.append({"cell": "a", "x": 1.5})
    with path.open("a") as handle:
        handle.write('b,"2.')
    reopened = table.CellTable(path, ("cell", "x"), resume=True)
    assert list(reopened.rows()) == ["a"]
    reopened.append({"cell": "b", "x": 2.0})
    assert table.read_rows(path)["b"]["x"] == "2.0"


def test_resume_of_another_table_is_refused(tmp_path: Path) -> None:
    """Resuming a table with other columns is an OptionError; without resume the table starts afresh."""
    path = tmp_path / "t.csv"
    table.CellTable(path, ("cell", "x")).append({"cell": "a", "x": 1})
    with pytest.raises(OptionError, match="resume"):
        table.CellTable(path, ("cell", "y"), resume=True)
    assert table.CellTable(path, ("cell", "y")).rows() == {}


# -- runner options and the sequential path ---------------------------------------------------------------------


def test_scheduler_from_the_environment() -> None:
    """DASK_SCHEDULER_ADDRESS is used when neither option is given; --workers N runs locally despite it."""
    env = {runner.SCHEDULER_ENV: "tcp://10.0.0.5:8786"}
    assert runner.runner_options(environ=env).scheduler == "tcp://10.0.0.5:8786"
    assert runner.runner_options(workers=2, environ=env) == runner.RunnerOptions(workers=2)
    assert runner.runner_options(environ={}).scheduler is None
    assert runner.runner_options(workers=1, environ={}).sequential


@pytest.mark.parametrize(("workers", "scheduler"), [(0, None), (None, "10.0.0.5"), (None, "tcp://host")])
def test_bad_runner_options(workers: int | None, scheduler: str | None) -> None:
    """A worker count below 1 or an address without PROTOCOL://HOST:PORT is an OptionError."""
    with pytest.raises(OptionError):
        runner.runner_options(workers=workers, scheduler=scheduler, environ={})


def _reciprocal(x: float) -> float:
    return 1.0 / x


def test_a_raising_cell_is_recorded_and_the_rest_go_on() -> None:
    """Sequentially, a cell that raises gives its exception's message and every other cell its value."""
    outcomes: list[runner.Outcome[float]] = []
    runner.run_cells(_reciprocal, [2.0, 0.0, 4.0], runner.RunnerOptions(workers=1), outcomes.append)
    assert [o.value for o in outcomes] == [0.5, None, 0.25]
    assert outcomes[1].error.startswith("ZeroDivisionError")
    assert not any(o.lost for o in outcomes)


@pytest.mark.slow
def test_without_dask_only_the_sequential_path_runs(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """With distributed not importable, --workers 1 works and --workers 2 exits 2 saying to install the extra."""
    monkeypatch.setitem(sys.modules, "distributed", None)
    monkeypatch.delenv(runner.SCHEDULER_ENV, raising=False)
    args = ["feasibility", "walk", "--vary", "robot.mass=30:40:2", "--quiet", "--out"]
    assert main([*args, str(tmp_path / "a"), "--workers", "1"]) == 0
    assert len(table.read_rows(tmp_path / "a" / "feasibility.csv")) == 2
    assert main([*args, str(tmp_path / "b"), "--workers", "2"]) == 2
    assert main([*args, str(tmp_path / "c"), "--scheduler", "tcp://127.0.0.1:1"]) == 2


def test_without_dask_the_default_runs_in_this_process(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    """With distributed not importable and no --workers, a study runs in this process and says so in one line."""
    monkeypatch.setitem(sys.modules, "distributed", None)
    monkeypatch.delenv(runner.SCHEDULER_ENV, raising=False)
    assert runner.runner_options(environ={}) == runner.RunnerOptions(workers=1, without_dask=True)
    assert main(["feasibility", "walk", "--vary", "robot.mass=30:40:2", "--out", str(tmp_path / "a")]) == 0
    assert len(table.read_rows(tmp_path / "a" / "feasibility.csv")) == 2
    notes = [line for line in capsys.readouterr().err.splitlines() if "Dask is not installed" in line]
    assert len(notes) == 1 and "--workers N > 1" in notes[0]


def test_without_dask_the_main_job_sections_use_a_pool_of_local_processes(monkeypatch: pytest.MonkeyPatch) -> None:
    """With distributed not importable, reproduce's runner for a study of many cells is the standard library's
    pool (one process per core, no Dask needed); for a few cells it is this process."""
    monkeypatch.setattr(runner, "dask_installed", lambda: False)
    many = runner.default_runner(runner.SEQUENTIAL_BELOW)
    assert many == runner.RunnerOptions(pool=True) and "without Dask" in many.describe()
    assert runner.default_runner(runner.SEQUENTIAL_BELOW - 1) == runner.RunnerOptions(workers=1)


@pytest.mark.slow
def test_the_pool_gives_the_sequential_outcomes() -> None:
    """On a pool of two local processes each task's outcome (value, or the message of what it raised) is the
    one the sequential runner gives, every task exactly once."""
    reciprocal = functools.partial(operator.truediv, 1.0)  # picklable by reference, for the spawned processes
    tasks = [2.0, 0.0, 4.0, 5.0, -8.0]
    alone: list[runner.Outcome[float]] = []
    pooled: list[runner.Outcome[float]] = []
    runner.run_cells(reciprocal, tasks, runner.RunnerOptions(workers=1), alone.append)
    runner.run_cells(reciprocal, tasks, runner.RunnerOptions(workers=2, pool=True), pooled.append)
    assert sorted(o.index for o in pooled) == list(range(len(tasks)))
    key = sorted((o.index, o.value, o.error, o.lost) for o in pooled)
    assert key == [(o.index, o.value, o.error, o.lost) for o in alone]


# -- feasibility cells ------------------------------------------------------------------------------------------


def test_invalid_cell_is_recorded_with_the_parser_message(tmp_path: Path) -> None:
    """A cell with mass <= 0 is recorded invalid with the message parse_scenario gives for that mapping."""
    axes = [maps.Axis("robot.mass", (-5.0, 36.66))]
    result = feasibility.feasibility_study(
        mapping("walk"), "builtin:walk", "walk", axes, "aqp", runner.RunnerOptions(workers=1), tmp_path
    )
    bad, good = result.rows
    data = mapping("walk")
    data["robot"]["mass"] = -5.0
    with pytest.raises(ScenarioError) as parsed:
        parse_scenario(data, source="builtin:walk [robot.mass=-5]")
    assert bad["status"] == "invalid" and bad["message"] == str(parsed.value)
    assert good["status"] == "balanced" and float(good["max_residual"]) < 1e-3 * 36.66 * 9.81
    assert (tmp_path / "feasibility.png").stat().st_size > 0


@pytest.mark.slow
def test_a_cell_is_reproduced_from_its_row(tmp_path: Path) -> None:
    """Re-running a cell from the study file and its row's parameters gives the row's verdict and residual."""
    axes = [
        maps.Axis("com.max_acceleration", (0.3, 1.0)),
        maps.Axis("contacts.left_foot.friction", (0.3, 0.8)),
    ]
    result = feasibility.feasibility_study(
        mapping("fpp-walk"), "builtin:fpp-walk", "fpp-walk", axes, "fppsca", runner.RunnerOptions(workers=1), tmp_path
    )
    study = json.loads((tmp_path / "feasibility.study.json").read_text())
    for row in result.rows:
        params = tuple((a["key"], float(row[a["key"]])) for a in study["axes"])
        task = feasibility.FeasibilityTask(
            study["mapping"], study["source"], study["scenario"], params, study["method"], int(row["seed"])
        )
        again = feasibility.run_cell(task)
        assert again.status.value == row["status"]
        assert again.max_residual == float(row["max_residual"])
    assert len(result.rows) == 4


def _counting_edit(folder: Path, stop_after: int, data: Any, params: Any) -> None:
    """Edit that leaves one file per execution and raises KeyboardInterrupt once ``stop_after`` cells ran."""
    name = "_".join(f"{v:g}" for v in params.values())
    runs = len(list(folder.glob("*.run")))
    (folder / f"{name}.{runs}.run").write_text("")
    if runs == stop_after:
        raise KeyboardInterrupt
    keys.apply_keys(data, params)


def test_interrupt_leaves_a_partial_table_and_resume_does_no_cell_twice(tmp_path: Path) -> None:
    """Ctrl-C after 3 cells leaves those 3 in the table; --resume runs every other cell once and no cell twice."""
    marks = tmp_path / "marks"
    marks.mkdir()
    axes = [maps.Axis("robot.mass", (30.0, 33.0, 36.0)), maps.Axis("com.max_acceleration", (4.0, 6.0))]
    args = (mapping("walk"), "builtin:walk", "walk", axes, "aqp", runner.RunnerOptions(workers=1), tmp_path / "o")
    with pytest.raises(KeyboardInterrupt):
        feasibility.feasibility_study(*args, edit=functools.partial(_counting_edit, marks, 3))
    partial = table.read_rows(tmp_path / "o" / "feasibility.csv")
    assert len(partial) == 3
    result = feasibility.feasibility_study(*args, resume=True, edit=functools.partial(_counting_edit, marks, -1))
    assert len(result.rows) == 6 and all(row["status"] == "balanced" for row in result.rows)
    executions: dict[str, int] = {}
    for mark in marks.glob("*.run"):
        cell = mark.name.split(".")[0]
        executions[cell] = executions.get(cell, 0) + 1
    interrupted = [cell for cell, n in executions.items() if n == 2]
    assert len(executions) == 6 and len(interrupted) == 1  # only the cell interrupted mid-way ran again
    assert math.isfinite(float(partial[next(iter(partial))]["max_residual"]))


# -- the stairs example -----------------------------------------------------------------------------------------


def test_stairs_edit_at_the_base_geometry_is_the_identity() -> None:
    """Tread 0.355 m, rise 0.15 m and the hand rebuild stairs as shipped (to rounding)."""
    data = mapping("stairs")
    stairs.stairs_edit(data, {"step_length": 0.355, "step_height": 0.15, "hand": 1.0})
    edited, shipped = parse_scenario(data), parse_scenario(mapping("stairs"))
    for a, b in zip(edited.contact_sets, shipped.contact_sets, strict=True):
        assert a.names == b.names
        np.testing.assert_allclose(a.points, b.points, atol=1e-12)
    assert edited.reference is not None and shipped.reference is not None
    np.testing.assert_allclose(edited.reference.positions, shipped.reference.positions, atol=1e-12)


def test_stairs_edit_puts_stair_k_at_k_treads_and_k_rises() -> None:
    """Each foot stands at x0 + k L, height k h on stair k; the final CoM is 2 rises above the start; no hand."""
    data = mapping("stairs")
    stairs.stairs_edit(data, {"step_length": 0.5, "step_height": 0.25, "hand": 0.0})
    scenario = parse_scenario(data)
    assert [c.name for c in scenario.contacts] == ["left_foot", "right_foot"]
    heights = {
        round(float(p.position[0]), 9): round(float(p.position[2]), 12) for c in scenario.contacts for p in c.phases
    }
    assert heights == {0.14: 0.0, 0.64: 0.25, 1.14: 0.5}
    assert scenario.final_position is not None
    np.testing.assert_allclose(scenario.final_position, [1.14, 0.0, 0.6 + 0.5], atol=1e-12)


def test_largest_height_is_the_top_of_the_balanced_run_from_the_bottom() -> None:
    """Balanced at 0.1 and 0.2, not at 0.3, balanced at 0.4: the largest height is 0.2; failing at 0.1: nan."""
    axes = (
        maps.Axis("hand", (1.0,)),
        maps.Axis("step_length", (0.3, 0.4)),
        maps.Axis("step_height", (0.1, 0.2, 0.3, 0.4)),
    )
    verdicts = {0.3: ["balanced", "balanced", "not_balanced", "balanced"], 0.4: ["not_balanced"] * 4}
    rows = [
        {"hand": "1.0", "step_length": str(length), "step_height": str(h), "status": status}
        for length, statuses in verdicts.items()
        for h, status in zip(axes[2].values, statuses, strict=True)
    ]
    result = maps.FeasibilityMap("stairs", "aqp", axes, rows, Path("unused.csv"))
    best = stairs.largest_heights(result)
    assert best[(0.3, True)] == 0.2
    assert math.isnan(best[(0.4, True)])
