"""Scaling of the study runner on Dask, for ``baloco bench``: a push sweep on 1 worker (in process) and on a local
cluster of 2, interleaved.

Reported: the wall time of each (the cluster's, with and without its start),
the speed-up, and the runner's overhead per cell, measured two ways: the
worker time not spent inside cells during the sweep (scheduling, transfer and
the idle tail, per cell) and the round trip of an empty cell. The cells of both
runs are compared: the speed-up counts only if they are identical.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, fields
from typing import Any

from ...model import load_scenario
from ..mpc.push_study import costly_first
from ..mpc.push_sweep import Cell, CellTask, SweepOptions, cell_tasks, run_cell
from ..runner.cells import Outcome, RunnerOptions, dask_client, run_cells


@dataclass(frozen=True)
class RunnerBench:
    """What :func:`bench_runner` measured.

    Attributes:
        scenario: Scenario of the sweep.
        cells: Cells of the sweep.
        workers: Local workers of the parallel run.
        sequential_seconds: Wall time in this process [s].
        startup_seconds: Starting the cluster and importing baloco on its workers [s].
        parallel_seconds: Wall time of the cells on the cluster, started [s].
        cell_seconds: Sum of the cells' own wall times on the workers [s].
        sequential_cpu_seconds: CPU time of the cells in this process [s].
        parallel_cpu_seconds: CPU time of the cells' worker processes [s].
        client_cpu_seconds: CPU time of this process (client, scheduler, nannies) during the parallel runs [s].
        empty_cell_seconds: Round trip of one empty cell, pipelined over many [s].
        identical: Whether both runs gave the same cells.
        load: 1-minute load average of the machine before the runs.
    """

    scenario: str
    cells: int
    workers: int
    sequential_seconds: float
    startup_seconds: float
    parallel_seconds: float
    cell_seconds: float
    sequential_cpu_seconds: float
    parallel_cpu_seconds: float
    client_cpu_seconds: float
    empty_cell_seconds: float
    identical: bool
    load: float

    @property
    def speedup(self) -> float:
        """Sequential over parallel wall time, the cluster already started."""
        return self.sequential_seconds / self.parallel_seconds

    @property
    def speedup_with_startup(self) -> float:
        """Sequential over parallel wall time, starting the cluster included."""
        return self.sequential_seconds / (self.parallel_seconds + self.startup_seconds)

    @property
    def overhead_per_cell(self) -> float:
        """Worker time not spent in cells during the parallel run, per cell [s]."""
        return (self.workers * self.parallel_seconds - self.cell_seconds) / self.cells

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping, derived numbers included."""
        return {
            **asdict(self),
            "speedup": self.speedup,
            "speedup_with_startup": self.speedup_with_startup,
            "overhead_per_cell": self.overhead_per_cell,
        }

    def markdown(self) -> str:
        """A markdown table of the measurement."""
        rows = [
            ("cells", f"{self.cells}"),
            ("1 worker (in process)", f"{self.sequential_seconds:.1f} s"),
            (f"{self.workers} workers, cluster started", f"{self.parallel_seconds:.1f} s"),
            ("starting the cluster", f"{self.startup_seconds:.1f} s"),
            ("speed-up", f"{self.speedup:.2f}x ({self.speedup_with_startup:.2f}x with the start)"),
            ("overhead per cell (worker time outside cells)", f"{self.overhead_per_cell * 1e3:.0f} ms"),
            ("round trip of an empty cell", f"{self.empty_cell_seconds * 1e3:.2f} ms"),
            ("CPU of client + scheduler per cell", f"{self.client_cpu_seconds / self.cells * 1e3:.1f} ms"),
            ("cells identical", "yes" if self.identical else "NO"),
            (
                "CPU the cells got (cores)",
                f"{self.sequential_cpu_seconds / self.sequential_seconds:.2f} sequential, "
                f"{self.parallel_cpu_seconds / self.parallel_seconds:.2f} on {self.workers} workers",
            ),
            ("load average before", f"{self.load:.2f}"),
        ]
        lines = [f"Push sweep of `{self.scenario}` on the study runner:", "", "| | |", "|---|---|"]
        return "\n".join([*lines, *(f"| {name} | {value} |" for name, value in rows)])


def _warm() -> None:
    """Import what the cells need, on a worker."""
    import baloco.studies.mpc.push_sweep  # noqa: F401


def _timed_cell(task: CellTask) -> tuple[Cell, float]:
    """The cell and the CPU time of its process while it ran [s]."""
    begin = time.process_time()
    cell = run_cell(task)
    return cell, time.process_time() - begin


def _nothing(index: int) -> int:
    return index


def _collect_into(into: dict[int, Outcome[Any]], indices: list[int]) -> Callable[[Outcome[Any]], None]:
    """Keep each outcome under the index of its task in the whole sweep."""

    def keep(outcome: Outcome[Any]) -> None:
        into[indices[outcome.index]] = outcome

    return keep


def bench_options(quick: bool) -> SweepOptions:
    """The sweep timed: the default map (48 cells on walk-hand), or a coarse one of 8 aqp cells for ``quick``."""
    if quick:
        return SweepOptions(
            methods=("aqp",), horizon=0.8, upper=40.0, resolution=10.0, settle=0.5, directions=("forward",)
        )
    return SweepOptions()


def bench_runner(
    scenario: str = "walk-hand",
    quick: bool = False,
    workers: int = 2,
    blocks: int = 4,
    progress: Callable[[str], None] | None = None,
) -> RunnerBench:
    """Time the push sweep of ``scenario`` sequentially and on ``workers`` local workers, interleaved.

    The cells are dealt into ``blocks`` blocks of the same mix (long closed-loop cells first in each); each
    block runs in this process, then on the cluster, so that both see the same load of a shared machine.
    """
    say = progress or (lambda line: None)
    tasks = costly_first(cell_tasks(load_scenario(scenario), bench_options(quick))[1])
    dealt = [list(range(len(tasks)))[b::blocks] for b in range(blocks)]
    load = os.getloadavg()[0]
    alone: dict[int, Outcome[tuple[Cell, float]]] = {}
    spread: dict[int, Outcome[tuple[Cell, float]]] = {}
    empty: dict[int, Outcome[Any]] = {}
    sequential = parallel = client_cpu = 0.0
    options = RunnerOptions(workers=workers)
    begin = time.perf_counter()
    with dask_client(options) as client:
        client.wait_for_workers(workers)
        client.run(_warm)
        startup = time.perf_counter() - begin
        for b, block in enumerate(dealt):
            say(f"runner bench: block {b + 1} of {blocks}, {len(block)} cells of {scenario}, 1 worker")
            begin = time.perf_counter()
            run_cells(_timed_cell, [tasks[i] for i in block], RunnerOptions(workers=1), _collect_into(alone, block))
            sequential += time.perf_counter() - begin
            say(f"runner bench: block {b + 1} of {blocks}, {workers} workers")
            begin, begin_cpu = time.perf_counter(), time.process_time()
            run_cells(_timed_cell, [tasks[i] for i in block], options, _collect_into(spread, block), client=client)
            parallel += time.perf_counter() - begin
            client_cpu += time.process_time() - begin_cpu
        count = 400
        begin = time.perf_counter()
        run_cells(_nothing, list(range(count)), options, _collect_into(empty, list(range(count))), client=client)
        empty_seconds = (time.perf_counter() - begin) / count
    cells = [(alone[i].value, spread[i].value) for i in range(len(tasks))]
    identical = all(a is not None and b is not None and a[0] == b[0] for a, b in cells)
    return RunnerBench(
        scenario=scenario,
        cells=len(tasks),
        workers=workers,
        sequential_seconds=sequential,
        startup_seconds=startup,
        parallel_seconds=parallel,
        cell_seconds=sum(o.seconds for o in spread.values()),
        sequential_cpu_seconds=sum(o.value[1] for o in alone.values() if o.value is not None),
        parallel_cpu_seconds=sum(o.value[1] for o in spread.values() if o.value is not None),
        client_cpu_seconds=client_cpu,
        empty_cell_seconds=empty_seconds,
        identical=identical,
        load=load,
    )


def bench_dask_scaling(quick: bool, progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """:func:`bench_runner` for ``baloco bench``: :meth:`RunnerBench.to_dict`, or ``{"skipped": why}`` without
    dask.distributed (the ``studies`` extra)."""
    try:
        import distributed  # noqa: F401
    except ImportError as exc:
        return {"skipped": f"dask.distributed is not installed (pip install baloco[studies]): {exc}"}
    return bench_runner(quick=quick, progress=progress).to_dict()


def scaling_markdown(block: dict[str, Any]) -> list[str]:
    """The ``baloco bench`` section of :func:`bench_dask_scaling`'s block."""
    lines = ["", "## Study runner on Dask", ""]
    if "skipped" in block or not block:
        return [*lines, f"Skipped: {block.get('skipped', 'not measured')}."]
    measured = RunnerBench(**{f.name: block[f.name] for f in fields(RunnerBench)})
    return [*lines, measured.markdown()]
