"""``baloco bench --quick`` runs and writes well-formed output (no timing is asserted)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from baloco.cli import main

pytestmark = pytest.mark.slow  # the studies run whole experiments

TOP_KEYS = {
    "format",
    "date",
    "quick",
    "machine",
    "paper_hardware",
    "budget",
    "scenarios",
    "baselines",
    "scaling",
    "memory",
    "fppsca",
    "headline",
    "dask_scaling",
    "targets",
    "figures",
}


@pytest.fixture(scope="module")
def bench_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("bench")
    assert main(["bench", "--quick", "--out", str(folder)]) == 0
    return folder


def test_quick_bench_writes_json_with_the_documented_keys(bench_folder: Path) -> None:
    """bench.json parses, is baloco-bench/1 and has every key docs/benchmarks.md documents."""
    data = json.loads((bench_folder / "bench.json").read_text())
    assert data["format"] == "baloco-bench/1"
    assert set(data) >= TOP_KEYS
    assert data["quick"] is True
    names = {row["scenario"] for row in data["scenarios"]}
    assert {"walk", "walk-hand", "jump"} <= names
    for row in data["scenarios"]:
        assert {"scenario", "method", "setting", "K", "status"} <= set(row)
        if "wall" in row:
            assert {"median", "q1", "q3", "min", "max"} <= set(row["wall"])
            assert row["wall"]["min"] <= row["wall"]["median"] <= row["wall"]["max"]
    for row in data["baselines"]:
        assert {"scenario", "method", "problem", "status"} <= set(row)
    assert "aqp" in data["scaling"] and "points" in data["scaling"]["aqp"]
    assert {t["target"] for t in data["targets"]}
    for target in data["targets"]:
        assert {"target", "value", "threshold", "met", "detail"} <= set(target)
    assert "solver_iterations" in data["fppsca"]
    headline = data["headline"]
    assert {(r["method"], r["K"] > 45) for r in headline["default_calls"]} == {
        (m, large) for m in ("aqp", "fppsca") for large in (False, True)
    }
    for row in headline["default_calls"]:
        assert {"default_seconds", "method_seconds", "first_call_seconds", "status", "task_done"} <= set(row)
    for loop in headline["closed_loops"]:
        assert loop["median_seconds"] <= loop["p99_seconds"] <= loop["max_seconds"]
    assert {loop["method"] for loop in headline["closed_loops"]} == {"aqp", "fppsca"}
    assert {"import_seconds", "help_seconds", "solve_walk_seconds"} <= set(headline["startup"])
    assert headline["startup"]["solve_walk_exit"] == 0


def test_quick_bench_writes_the_report_and_figures(bench_folder: Path) -> None:
    """bench.md has the targets, scenario, IPOPT and scaling sections; the figures are non-empty PNG files."""
    text = (bench_folder / "bench.md").read_text()
    for heading in (
        "## Targets",
        "## Headline: the default call against IPOPT head-on",
        "## Built-in scenarios",
        "against IPOPT head-on (same problem",
        "## Scaling",
        "## Peak memory",
        "## Study runner on Dask",
    ):
        assert heading in text
    assert "other hardware" in text
    data = json.loads((bench_folder / "bench.json").read_text())
    assert data["figures"]
    for name in data["figures"]:
        content = (bench_folder / name).read_bytes()
        assert content.startswith(b"\x89PNG")
