"""A solve too large for the memory it may use is refused up front with its estimate (exit 2), never an abort
in the conic solver or numpy's MemoryError."""

from __future__ import annotations

import os
import resource
import subprocess
import sys
from pathlib import Path

import pytest

import baloco
from baloco.model import builtin_text


@pytest.mark.slow
def test_fppsca_under_an_address_space_limit_is_refused_with_its_estimate(tmp_path: Path) -> None:
    """`ulimit -v 2.5 GiB; baloco solve walk (dt = 1e-4, K = 45,000) --method fppsca` used to abort (SIGABRT,
    "memory allocation ... failed") or raise MemoryError; it exits 2 at once naming timing.dt and the estimate."""
    scenario = tmp_path / "fine.yaml"
    scenario.write_text(builtin_text("walk").replace("dt: 0.1", "dt: 0.0001", 1))
    cap = int(2.5 * 2**30)
    environment = {k: v for k, v in os.environ.items() if k != "BALOCO_MEMORY_LIMIT"}
    environment["PYTHONPATH"] = str(Path(baloco.__file__).resolve().parents[1])  # this tree's baloco
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "baloco",
            "solve",
            str(scenario),
            "--method",
            "fppsca",
            "--out",
            str(tmp_path / "t.json"),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        env=environment,
        preexec_fn=lambda: resource.setrlimit(resource.RLIMIT_AS, (cap, cap)),
    )
    assert done.returncode == 2, done.stderr
    assert "timing.dt" in done.stderr and "K = 45,000" in done.stderr and "would need about" in done.stderr
    assert "Traceback" not in done.stderr and not (tmp_path / "t.json").exists()
