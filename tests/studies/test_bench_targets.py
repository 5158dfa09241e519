"""The bench's headline targets read from given rows (no bench is run, no timing asserted)."""

from __future__ import annotations

from typing import Any

from baloco.studies.bench.report import headline_markdown, targets


def default_row(status: str, converged: bool) -> dict[str, Any]:
    """A default-call row of aqp at K = 1995 with IPOPT's status as given."""
    return {
        "method": "aqp",
        "scenario": "long walk 153",
        "K": 1995,
        "repeats": 3,
        "default_seconds": 0.05,
        "default_min_seconds": 0.04,
        "default_cpu_seconds": 0.03,
        "method_seconds": 0.04,
        "method_cpu_seconds": 0.03,
        "certificate_seconds": 0.001,
        "certificate_min_seconds": 0.001,
        "certificate_share": 0.02,
        "status": "balanced",
        "task_done": True,
        "ipopt_repeats": 1,
        "ipopt_seconds": 300.0,
        "ipopt_min_seconds": 300.0,
        "ipopt_cpu_seconds": 290.0,
        "ipopt_iterations": 3000,
        "ipopt_status": status,
        "ipopt_converged": converged,
        "ratio_default": 6000.0,
        "ratio_default_cpu": 9666.7,
        "ratio_method": 7500.0,
        "ratio_method_cpu": 9666.7,
        "ratio_default_minima": 7500.0,
    }


def loop_row() -> dict[str, Any]:
    """A closed-loop row whose whole period's p99 (12 ms) is above its solve's (4 ms)."""
    parts = {"first": 0.003, "median": 0.002, "max": 0.013}
    row: dict[str, Any] = {
        "method": "aqp",
        "scenario": "walk",
        "horizon": 1.6,
        "control_period": 0.1,
        "periods": 45,
        "load_seconds": 1.0,
        "subproblems_median": 2.0,
        "subproblems_max": 9,
    }
    for prefix, p99 in (("", 0.004), ("period_", 0.012), ("period_cpu_", 0.011)):
        row.update({f"{prefix}{part}_seconds": value for part, value in parts.items()})
        row[f"{prefix}p99_seconds"] = p99
    return row


def data_of(rows: list[dict[str, Any]], loops: list[dict[str, Any]]) -> dict[str, Any]:
    """bench.json data with these headline rows only."""
    return {"headline": {"default_calls": rows, "closed_loops": loops}, "scaling": {}, "memory": []}


def test_a_capped_ipopt_run_gives_a_lower_bound_and_a_converged_one_does_not() -> None:
    """The speed-up target of a row whose IPOPT stopped at its cap says its ratio is a lower bound; that of a
    converged IPOPT does not; both give the wall and the CPU ratio."""
    capped = targets(data_of([default_row("Maximum_Iterations_Exceeded", False)], []))[0]
    converged = targets(data_of([default_row("Solve_Succeeded", True)], []))[0]
    assert "lower bound" in capped["detail"] and "lower bound" not in converged["detail"]
    for target in (capped, converged):
        assert target["value"] == 6000.0 and target["met"] is True
        assert "6000.0x wall" in target["detail"] and "9666.7x CPU" in target["detail"]


def test_the_closed_loop_target_is_the_whole_periods_p99() -> None:
    """The closed loop's target is the p99 of the whole period's planning (12 ms, not met), not the solve's
    (4 ms); the markdown table shows all three per-period times."""
    target = next(t for t in targets(data_of([], [loop_row()])) if "closed loop" in t["target"])
    assert abs(target["value"] - 12.0) < 1e-9 and target["met"] is False
    table = "\n".join(headline_markdown(data_of([], [loop_row()])["headline"]))
    assert "p99 12.0" in table and "p99 11.0" in table and "p99 4.0" in table
