"""Tests of studies on Dask: a local cluster of 2 worker processes on 127.0.0.1, faults, resume.

Skipped when dask.distributed (the ``studies`` extra) is not installed.
"""

from __future__ import annotations

import functools
import importlib.util
import json
import logging
import os
import signal
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from dataclasses import asdict
from pathlib import Path
from typing import Any

import pytest
import yaml

from baloco.cli import main
from baloco.model import builtin_text, parse_scenario
from baloco.studies.feasibility import keys, maps
from baloco.studies.feasibility import study as feasibility
from baloco.studies.mpc import push_sweep
from baloco.studies.runner import cells as runner
from baloco.studies.runner import table
from builders import SHORT

if importlib.util.find_spec("distributed") is None:  # found, not imported: the quick loop collects this module too
    pytest.skip("dask.distributed is not installed (the studies extra)", allow_module_level=True)

pytestmark = pytest.mark.slow  # every test starts or uses a cluster of worker processes (seconds)

TIMING_COLUMNS = ("solve_seconds", "seconds", "worker")


@pytest.fixture(scope="module")
def client() -> Iterator[Any]:
    """The runner's own local cluster: 2 worker processes of one thread, on 127.0.0.1."""
    with runner.dask_client(runner.RunnerOptions(workers=2)) as own:
        own.wait_for_workers(2, timeout=60)
        yield own


def on(client: Any) -> runner.RunnerOptions:
    return runner.RunnerOptions(scheduler=client.scheduler.address)


def walk() -> dict[str, Any]:
    data: dict[str, Any] = yaml.safe_load(builtin_text("walk"))
    return data


FRICTION = "contacts.left_foot.friction"
AXES = [maps.Axis("com.max_acceleration", (0.05, 2.525, 5.0)), maps.Axis(FRICTION, (0.4, 0.6, 0.8))]


def study(options: runner.RunnerOptions, folder: Path, **extra: Any) -> maps.FeasibilityMap:
    return feasibility.feasibility_study(walk(), "builtin:walk", "walk", AXES, "aqp", options, folder, **extra)


def without_timing(rows: list[dict[str, str]]) -> list[dict[str, str]]:
    return [{k: v for k, v in row.items() if k not in TIMING_COLUMNS} for row in rows]


def _listening(pid: int) -> set[str]:
    import psutil

    return {c.laddr.ip for c in psutil.Process(pid).net_connections(kind="inet") if c.status == psutil.CONN_LISTEN}


def test_local_cluster_listens_on_localhost_only(client: Any) -> None:
    """The default local cluster: 2 single-thread workers; every socket of it listens on 127.0.0.1; no dashboard."""
    info = client.scheduler_info()
    assert len(info["workers"]) == 2
    assert all(worker["nthreads"] == 1 for worker in info["workers"].values())
    pids = [os.getpid(), *client.run(os.getpid).values()]
    assert set().union(*(_listening(pid) for pid in pids)) == {"127.0.0.1"}
    port = info["services"]["dashboard"]  # the HTTP routes of the scheduler, without the dashboard's pages
    with pytest.raises(urllib.error.HTTPError) as page:
        urllib.request.urlopen(f"http://127.0.0.1:{port}/status", timeout=10)
    assert page.value.code == 404


def test_sequential_and_distributed_maps_are_identical(client: Any, tmp_path: Path) -> None:
    """A feasibility map run in this process and on 2 workers agrees cell by cell (timings aside)."""
    alone = study(runner.RunnerOptions(workers=1), tmp_path / "seq")
    spread = study(on(client), tmp_path / "dask")
    assert without_timing(spread.rows) == without_timing(alone.rows)
    assert {row["status"] for row in alone.rows} == {"balanced", "not_balanced"}
    workers = {row["worker"] for row in spread.rows}
    assert workers <= set(client.scheduler_info()["workers"])


def test_push_sweep_on_the_cluster_is_the_sequential_sweep(client: Any, tmp_path: Path) -> None:
    """`baloco push-sweep --scheduler` gives, cell by cell, the map of the in-process push_sweep.sweep."""
    scenario_file = tmp_path / "short.yaml"
    scenario_file.write_text(yaml.safe_dump(SHORT))
    argv = ["push-sweep", str(scenario_file), "--method", "aqp", "--direction", "left", "--time", "double=0.3"]
    argv += ["--horizon", "0.8", "--upper", "20", "--resolution", "4", "--seed", "5", "--quiet"]
    expected = push_sweep.sweep(
        parse_scenario(SHORT),
        push_sweep.SweepOptions(
            methods=("aqp",),
            directions=("left",),
            horizon=0.8,
            upper=20.0,
            resolution=4.0,
            seed=5,
            times={"double": 0.3},
        ),
    )
    assert main([*argv, "--out", str(tmp_path / "map"), "--scheduler", client.scheduler.address]) == 0
    written = json.loads((tmp_path / "map" / f"push-map-{SHORT['name']}.json").read_text())
    assert written["cells"] == json.loads(json.dumps([asdict(cell) for cell in expected.cells]))


def _kill_once(marker: Path, victim: float, data: Any, params: Any) -> None:
    """Kill this worker process (SIGKILL, as a crash) on the victim cell, the first time only."""
    if params[FRICTION] == victim and not marker.exists():
        marker.write_text(str(os.getpid()))
        os.kill(os.getpid(), signal.SIGKILL)
    keys.apply_keys(data, params)


def test_a_killed_worker_loses_no_cell(client: Any, tmp_path: Path) -> None:
    """A worker killed during a cell: that cell is re-run elsewhere, every cell ends in the table as sequentially."""
    marker = tmp_path / "killed"
    edit = functools.partial(_kill_once, marker, 0.6)
    spread = study(on(client), tmp_path / "dask", edit=edit)
    alone = study(runner.RunnerOptions(workers=1), tmp_path / "seq")
    assert marker.exists()
    assert without_timing(spread.rows) == without_timing(alone.rows)
    rows = table.read_rows(tmp_path / "dask" / "feasibility.csv")
    assert len(rows) == len(alone.rows) == 9


def _count(folder: Path, kill: float | None, data: Any, params: Any) -> None:
    """Leave one file per execution of a cell; kill the worker on every execution with friction ``kill``."""
    name = "_".join(f"{v:g}" for v in params.values())
    (folder / f"{name}@{os.getpid()}@{len(list(folder.iterdir()))}").write_text("")
    if params[FRICTION] == kill:
        os.kill(os.getpid(), signal.SIGKILL)
    keys.apply_keys(data, params)


def executions(folder: Path) -> dict[str, int]:
    out: dict[str, int] = {}
    for mark in folder.iterdir():
        cell = mark.name.split("@")[0]
        out[cell] = out.get(cell, 0) + 1
    return out


def cell_name(row: dict[str, str]) -> str:
    return "_".join(f"{float(row[a.key]):g}" for a in AXES)


def test_a_cell_that_keeps_killing_workers_is_recorded_lost_and_resumed(tmp_path: Path) -> None:
    """A cell whose worker always dies is recorded lost, every cell is in the table; --resume reruns just the lost."""
    import dask

    marks = tmp_path / "marks"
    marks.mkdir()
    with (
        dask.config.set({"distributed.scheduler.allowed-failures": 0}),
        runner.dask_client(runner.RunnerOptions(workers=2)) as own,
    ):
        first = study(on(own), tmp_path / "o", edit=functools.partial(_count, marks, 0.4))
    # a worker's death also counts against the cells queued on it: some innocent ones may be lost too
    lost = [row for row in first.rows if row["status"] == "lost"]
    assert len(first.rows) == 9
    assert all(row["status"] == "lost" for row in first.rows if float(row[FRICTION]) == 0.4)
    assert all("KilledWorker" in row["message"] for row in lost)
    assert all(row["status"] in ("lost", "balanced", "not_balanced") for row in first.rows)
    before = executions(marks)
    again = study(
        runner.RunnerOptions(workers=1), tmp_path / "o", resume=True, edit=functools.partial(_count, marks, None)
    )
    after = executions(marks)
    assert all(row["status"] in ("balanced", "not_balanced") for row in again.rows) and len(again.rows) == 9
    for row in first.rows:
        name = cell_name(row)
        assert after[name] - before.get(name, 0) == (1 if row["status"] == "lost" else 0)


class _Stop:
    """Progress callback that raises KeyboardInterrupt (as Ctrl-C) after ``after`` finished cells."""

    def __init__(self, after: int) -> None:
        self.after = after
        self.seen = 0

    def __call__(self, line: str) -> None:
        if line.startswith("resume"):
            return
        self.seen += 1
        if self.seen == self.after:
            raise KeyboardInterrupt


def test_interrupted_distributed_study_resumes_without_redoing_finished_cells(client: Any, tmp_path: Path) -> None:
    """Ctrl-C on a distributed study leaves its finished cells in the table; --resume runs none of them again."""
    marks = tmp_path / "marks"
    marks.mkdir()
    edit = functools.partial(_count, marks, None)
    with pytest.raises(KeyboardInterrupt):
        study(on(client), tmp_path / "o", edit=edit, progress=_Stop(3))
    finished = table.read_rows(tmp_path / "o" / "feasibility.csv")
    assert len(finished) >= 3
    before = executions(marks)
    result = study(on(client), tmp_path / "o", edit=edit, resume=True)
    after = executions(marks)
    assert len(result.rows) == 9
    for row in finished.values():
        assert after[cell_name(row)] == before[cell_name(row)] == 1


def test_cli_uses_the_scheduler_of_the_environment(
    client: Any, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """With DASK_SCHEDULER_ADDRESS set and no option, `baloco feasibility` runs its cells on that cluster."""
    monkeypatch.setenv(runner.SCHEDULER_ENV, client.scheduler.address)
    argv = ["feasibility", "walk", "--vary", "com.max_acceleration=1:5:4", "--quiet", "--out", str(tmp_path)]
    assert main(argv) == 0
    rows = table.read_rows(tmp_path / "feasibility.csv")
    assert len(rows) == 4
    assert {row["worker"] for row in rows.values()} <= set(client.scheduler_info()["workers"])


def _group_gone(group: int, within: float) -> bool:
    """Whether every process of ``group`` has exited within ``within`` s (helpers such as the resource tracker
    exit just after their parent)."""
    deadline = time.monotonic() + within
    while time.monotonic() < deadline:
        try:
            os.killpg(group, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.1)
    return False


def test_ctrl_c_on_the_command_stops_cleanly(tmp_path: Path) -> None:
    """SIGINT to the command's process group (a terminal's Ctrl-C) mid-study: exit 130, no process left, and a
    table holding whole rows of the cells finished so far."""
    argv = [sys.executable, "-m", "baloco", "feasibility", "walk", "--workers", "2", "--out", str(tmp_path)]
    argv += ["--vary", "com.max_acceleration=0.3:5:6", "--vary", f"{FRICTION}=0.05:0.3:6"]
    process = subprocess.Popen(
        argv,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        start_new_session=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    csv = tmp_path / "feasibility.csv"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and (not csv.exists() or len(csv.read_text().splitlines()) < 2):
        time.sleep(0.2)
    os.killpg(process.pid, signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err.decode()
    assert _group_gone(process.pid, within=10.0)
    rows = table.read_rows(csv)
    assert 1 <= len(rows) < 36
    assert all(row["status"] in ("balanced", "not_balanced") for row in rows.values())
    assert b"Traceback" not in err


def test_the_workers_drop_only_the_heartbeat_failure_of_a_closed_scheduler() -> None:
    """The local workers' log filter drops distributed's "Failed to communicate with scheduler during
    heartbeat." record (what a worker logs, with a traceback, after Ctrl-C closed its scheduler) and keeps
    every other worker record, e.g. its "Unexpected exception during heartbeat. Closing worker."."""
    from baloco.studies.runner.cells import _not_a_heartbeat_failure

    def record(message: str) -> logging.LogRecord:
        return logging.LogRecord("distributed.worker", logging.ERROR, __file__, 1, message, None, None)

    assert not _not_a_heartbeat_failure(record("Failed to communicate with scheduler during heartbeat."))
    assert _not_a_heartbeat_failure(record("Unexpected exception during heartbeat. Closing worker."))
