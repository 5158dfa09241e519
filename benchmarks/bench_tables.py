"""Write docs/benchmarks.md's "Current figures" from the committed ``baloco bench`` run, docs/bench.json.

Generated blocks (benchmarks/doc_blocks.py), every figure a claim on docs/bench.json (``bench:PATH``):

- ``bench-run``: when, which budget, and the machine's load average before the run;
- ``bench-headline``: the default call and the method alone against IPOPT head-on, the certificate's share,
  the closed loops' periods and start-up (bench.md's headline);
- ``bench-targets``: every target, its measured value, threshold and whether it is met;
- ``bench-decisions``: ``baloco.diagnose`` on the far-step walk and free timing against fixed timing.

Run after ``baloco bench --out bench && cp bench/bench.json docs/`` (benchmarks/README.md):
    python benchmarks/bench_tables.py [--check] [--results PATH]
``--check`` writes nothing and exits 1 when a block is not what the run gives; ``--results`` reads another run.
"""

from __future__ import annotations

import math
import sys
from typing import Any

from doc_blocks import ROOT, Block, MissingDataError, claim, main

DOC = ROOT / "docs" / "benchmarks.md"
BENCH = ROOT / "docs" / "bench.json"
SOURCE = "bench:"


def mark(value: float | int | None, path: str, digits: int = 2, scale: float = 1.0) -> str:
    """A figure of docs/bench.json marked as its claim, or ``-`` when the run has none."""
    return "-" if value is None else claim(value, path, digits, scale, SOURCE)


def significant(value: float | None, digits: int = 3) -> int:
    """The decimals that write ``value`` with ``digits`` significant digits (none at or past ``10**digits``)."""
    if not value:
        return digits - 1
    return max(0, digits - 1 - math.floor(math.log10(abs(value))))


def section(data: dict[str, Any], key: str) -> Any:
    """``data[key]``, or :class:`MissingDataError` when the run has none or skipped it."""
    found = data.get(key)
    if not found or (isinstance(found, dict) and "skipped" in found):
        raise MissingDataError(f"bench.json has no {key}")
    return found


def run(data: dict[str, Any], _current: list[str]) -> list[str]:
    """When the run was made, with which budget, and how loaded the machine was."""
    load = data["machine"].get("load_average") or []
    loads = ", ".join(mark(x, f"machine.load_average[{k}]") for k, x in enumerate(load))
    budget = "`--quick`: K up to 136, fewer repeats" if data["quick"] else "the full run"
    return [
        f"The run of docs/bench.json: {data['date']} ({budget}) on {data['machine']['cpu']}, "
        f"{data['machine']['cpus']} CPUs, load average {loads or '-'} (1, 5, 15 minutes) before it."
    ]


def default_calls(data: dict[str, Any]) -> list[str]:
    """The default call and the method alone against IPOPT head-on, one row per problem."""
    rows = section(data, "headline")["default_calls"]
    out = [
        "| method | scenario | K | default call [ms] | method alone, terminal=False [ms] | IPOPT head-on [ms] "
        "(iterations, status) | default / IPOPT | method alone / IPOPT | default / IPOPT, minima | first call on "
        "a new scenario [ms] | IPOPT setup + solve / first call | status | task done |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        p = f"headline.default_calls[method={r['method']}&K={r['K']}]"
        ratios = [
            f"{mark(r.get(key), f'{p}.{key}', 1)}{'x' if r.get(key) is not None else ''}"
            for key in ("ratio_default", "ratio_method", "ratio_default_minima")
        ]
        ratios.append(mark(r.get("first_call_seconds"), p + ".first_call_seconds", 2, 1e3))
        first = r.get("ratio_first_call")
        ratios.append(f"{mark(first, p + '.ratio_first_call', 1)}{'x' if first is not None else ''}")
        ipopt = (
            f"{mark(r.get('ipopt_seconds'), p + '.ipopt_seconds', 1, 1e3)} "
            f"({mark(r.get('ipopt_iterations'), p + '.ipopt_iterations')}, {r.get('ipopt_status')})"
        )
        out.append(
            f"| {r['method']} | {r['scenario']} | {r['K']} | "
            f"{mark(r['default_seconds'], p + '.default_seconds', 2, 1e3)} | "
            f"{mark(r['method_seconds'], p + '.method_seconds', 2, 1e3)} | {ipopt} | {' | '.join(ratios)} | "
            f"{r['status']} | {r['task_done']} |"
        )
    out.append("")
    for r in rows:
        p = f"headline.default_calls[method={r['method']}&K={r['K']}]"
        out.append(
            f"- {r['method']} on {r['scenario']} (K = {r['K']}): the capturability certificate (its search and its "
            f"check) {mark(r['certificate_min_seconds'], p + '.certificate_min_seconds', 2, 1e3)} ms, "
            f"{mark(r['certificate_share'], p + '.certificate_share', 0, 100)} % of the default call (minima; medians "
            f"{mark(r['certificate_seconds'], p + '.certificate_seconds', 2, 1e3)} and "
            f"{mark(r['default_seconds'], p + '.default_seconds', 2, 1e3)} ms)"
        )
    return out


def closed_loops(data: dict[str, Any]) -> list[str]:
    """The closed loops' periods, each loop in a fresh interpreter."""
    out = [
        "| closed loop, fresh interpreter | periods | kernels loaded and windows warmed up before the first period [s] "
        "| first [ms] | median [ms] | p99, first included [ms] | max [ms] | subproblems (median, max) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in section(data, "headline")["closed_loops"]:
        p = f"headline.closed_loops[method={r['method']}]"
        times = " | ".join(
            mark(r[key], f"{p}.{key}", 1, 1e3)
            for key in ("first_seconds", "median_seconds", "p99_seconds", "max_seconds")
        )
        out.append(
            f"| {r['method']} on {r['scenario']}, H = {r['horizon']} s | {mark(r['periods'], p + '.periods')} | "
            f"{mark(r['load_seconds'], p + '.load_seconds')} | {times} | "
            f"{mark(r['subproblems_median'], p + '.subproblems_median', 0)}, "
            f"{mark(r['subproblems_max'], p + '.subproblems_max')} |"
        )
    return out


def headline(data: dict[str, Any], _current: list[str]) -> list[str]:
    """bench.md's headline: default calls, certificate, closed loops, start-up."""
    s = section(data, "headline")["startup"]
    p = "headline.startup"
    return [
        *default_calls(data),
        "",
        *closed_loops(data),
        "",
        "Start-up, fresh interpreters (medians): `import baloco` "
        f"{mark(s['import_seconds'], p + '.import_seconds', 3)} s (`-X importtime`), `baloco --help` "
        f"{mark(s['help_seconds'], p + '.help_seconds')} s, `baloco solve walk` "
        f"{mark(s['solve_walk_seconds'], p + '.solve_walk_seconds')} s (exit {s['solve_walk_exit']}), whole processes.",
    ]


def targets(data: dict[str, Any], _current: list[str]) -> list[str]:
    """Every target: measured, threshold, met (bench.md's targets, without their details)."""
    out = ["| target | measured | threshold | met |", "|---|---|---|---|"]
    for k, t in enumerate(section(data, "targets")):
        digits = significant(t["value"])
        met = {True: "met", False: "**not met**", None: "n/a"}[t["met"]]
        out.append(
            f"| {t['target']} | {mark(t['value'], f'targets[{k}].value', digits)} | {t['threshold']:g} | {met} |"
        )
    return out


def decisions(data: dict[str, Any], _current: list[str]) -> list[str]:
    """The diagnosis of the far-step walk and free timing against fixed timing."""
    block = section(data, "decisions")
    d, p = block["diagnose"], "decisions.diagnose"
    out = [
        f"- `baloco.diagnose` on {d['scenario']} (radius 0.4 m): median {mark(d['median'], p + '.median', 1)} s over "
        f"{mark(d['repeats'], p + '.repeats')} run(s), {mark(d['solves'], p + '.solves')} plans "
        f"({mark(d['per_solve'], p + '.per_solve', 0, 1e3)} ms each), status {d['status']}: "
        + ("; ".join(f'"{words}"' for words in d["repairs"]) or "no repair")
        + ".",
        "- Free timing against fixed timing (the default aqp solve, medians of interleaved runs):",
        "",
        "| scenario | fixed: median [ms] | done | free: median [ms] | done | landing chosen [s] | free / fixed |",
        "|---|---|---|---|---|---|---|",
    ]
    for k, r in enumerate(block["timing"]):
        q = f"decisions.timing[{k}]"
        out.append(
            f"| {r['scenario']} | {mark(r['fixed_median'], q + '.fixed_median', 1, 1e3)} | "
            f"{'yes' if r['fixed_done'] else 'no'} | {mark(r['free_median'], q + '.free_median', 1, 1e3)} | "
            f"{'yes' if r['free_done'] else 'no'} | {mark(r['landing'], q + '.landing', 1)} | "
            f"{mark(r['ratio'], q + '.ratio')} |"
        )
    return out


BLOCKS: dict[str, Block] = {
    "bench-run": run,
    "bench-headline": headline,
    "bench-targets": targets,
    "bench-decisions": decisions,
}

if __name__ == "__main__":
    sys.exit(main(DOC, BENCH, BLOCKS, sys.argv))
