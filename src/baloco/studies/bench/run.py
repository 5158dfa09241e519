"""Benchmarks: speed and scaling of both methods, against the paper and against IPOPT head-on.

:func:`run_bench` (``baloco bench [--out DIR] [--quick]``) writes into DIR:

- ``bench.md``: the targets, met or not, with numbers, the headline (the default ``baloco.solve`` call,
  certificate included, and the method alone beside it, against IPOPT head-on; closed loops; start-up;
  :mod:`.headline`) and the tables (:mod:`.report`);
- ``bench.json`` (``baloco-bench/1``, keys in docs/benchmarks.md);
- ``scaling.png``: time per subproblem and per solve against K, log-log, fitted slopes;
- ``comparison.png``: each method against IPOPT head-on, to balanced and to convergence.

It also times the study runner on Dask (:mod:`.dask_scaling`, skipped without the ``studies`` extra).

The measurements are in :mod:`.timing`.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ...exceptions import BalocoError
from ...files import write_file
from ...trajectory.details import jsonable
from .dask_scaling import bench_dask_scaling
from .decisions import bench_decisions
from .fppsca import bench_fppsca
from .headline import bench_headline
from .report import figures, markdown, targets
from .simulation import bench_simulation
from .timing import (
    FULL,
    PAPER_HARDWARE,
    QUICK,
    bench_baselines,
    bench_memory,
    bench_scaling,
    bench_scenarios,
    machine,
)
from .torque_limits import bench_torque_limits
from .whole_body_ik import bench_whole_body_ik

FORMAT = "baloco-bench/1"


def run_bench(out: str | Path = "bench", quick: bool = False, progress: Callable[[str], None] | None = None) -> Path:
    """Run the benchmarks and write bench.md, bench.json and the figures into ``out``; returns bench.md's path.

    Raises:
        BalocoError: when ``out`` cannot be written.
    """
    folder = Path(out)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise BalocoError(f"cannot create the output folder {folder}: {exc}") from None
    say = progress or (lambda _text: None)
    budget = QUICK if quick else FULL
    data: dict[str, Any] = {
        "format": FORMAT,
        "date": time.strftime("%Y-%m-%d %H:%M:%S"),
        "quick": quick,
        "machine": machine(),
        "paper_hardware": PAPER_HARDWARE,
        "budget": {
            "warmup": budget.warmup,
            "repeats": budget.repeats,
            "slow_repeats": budget.slow_repeats,
            "large_repeats": budget.large_repeats,
        },
    }
    data["headline"] = bench_headline(budget, say, quick)
    data["scenarios"] = bench_scenarios(budget, say)
    data["baselines"] = bench_baselines(budget, say, quick)
    data["scaling"] = bench_scaling(budget, say, quick)
    data["memory"] = bench_memory(say, quick)
    data["whole_body_ik"] = bench_whole_body_ik(say)
    data["torque_limits"] = bench_torque_limits(budget, say)
    data["simulation"] = bench_simulation(say)
    data["fppsca"] = bench_fppsca(say, quick)
    data["dask_scaling"] = bench_dask_scaling(quick, say)
    data["decisions"] = bench_decisions(budget, say, quick)
    data["targets"] = targets(data)
    data["figures"] = figures(data, folder)
    write_file(folder / "bench.json", json.dumps(jsonable(data), indent=1, allow_nan=False) + "\n")
    return write_file(folder / "bench.md", markdown(data))
