"""The optimality study's tables: aqp's completeness, fppsca's gap to IPOPT's best, and how they are written.

:func:`optimality_section` runs :mod:`.optimality` on the study runner and adds its section to ``baloco
reproduce``'s results (or the note that it was skipped without CasADi); :func:`write_optimality` is the standalone
``baloco optimality`` report.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ...files import write_file
from ...trajectory.details import jsonable
from ..runner.cells import Outcome, RunnerOptions, run_cells
from ..runner.results import Progress, Results
from .optimality import RISE, CaseResult, MethodRun, OptimalityOptions, cases, run_case

TITLE = "Optimality and completeness"
WITHIN = 1e-6  # relative gap counted as optimal
EPS = 1e-12  # floor of |J2_best| in the relative gap
EXTRA_HINT = "install the bench extra: `pip install -e .[bench]` (CasADi with IPOPT)"


@dataclass(frozen=True)
class GapStats:
    """The distribution of relative gaps (J - J_best) / max(|J_best|, eps).

    Attributes:
        count: Pairs compared.
        median, lower_quartile, upper_quartile, largest, smallest: Of the relative gaps (NaN when none).
        within: Gaps at most ``within`` (the method at least as good as the best, to that relative tolerance).
        below: Gaps below ``-within`` (the method better than every start of the other solver).
    """

    count: int
    median: float
    lower_quartile: float
    upper_quartile: float
    largest: float
    smallest: float
    within: int
    below: int


def relative_gap(value: float, best: float, eps: float = EPS) -> float:
    """(value - best) / max(|best|, eps)."""
    return (value - best) / max(abs(best), eps)


def gap_statistics(
    values: Sequence[float], best: Sequence[float], within: float = WITHIN, eps: float = EPS
) -> GapStats:
    """The relative gaps of ``values`` to ``best``, pair by pair, summarised."""
    gaps = np.array([relative_gap(v, b, eps) for v, b in zip(values, best, strict=True)], dtype=float)
    if not len(gaps):
        nan = math.nan
        return GapStats(0, nan, nan, nan, nan, nan, 0, 0)
    q1, median, q3 = (float(q) for q in np.quantile(gaps, [0.25, 0.5, 0.75]))
    return GapStats(
        len(gaps),
        median,
        q1,
        q3,
        float(gaps.max()),
        float(gaps.min()),
        int(np.sum(gaps <= within)),
        int(np.sum(gaps < -within)),
    )


GROUPS = ("built-in", "random, not infeasible by construction", "random, infeasible by construction")


def _group(result: CaseResult, method: str) -> int:
    if result.origin == "built-in":
        return 0
    return 2 if method in result.infeasible_for else 1


def _runs(results: Sequence[CaseResult], method: str, group: int | None = None) -> list[tuple[CaseResult, MethodRun]]:
    return [(r, r.runs[method]) for r in results if method in r.runs and (group is None or _group(r, method) == group)]


def completeness_table(results: Sequence[CaseResult], starts: int) -> list[str]:
    """aqp against IPOPT's multi-start on problem (8), per group of scenarios."""
    lines = [
        f"| scenarios | n | aqp balanced | IPOPT balanced (best of {starts}) | IPOPT only | aqp only | "
        "aqp runs with a J1 rise |",
        "|---|---|---|---|---|---|---|",
    ]
    for index, label in enumerate(GROUPS):
        pairs = _runs(results, "aqp", index)
        ipopt = [run.ipopt.balanced_count > 0 for _, run in pairs]
        ours = [run.balanced for _, run in pairs]
        lines.append(
            f"| {label} | {len(pairs)} | {sum(ours)} | {sum(ipopt)} | "
            f"{sum(i and not o for i, o in zip(ipopt, ours, strict=True))} | "
            f"{sum(o and not i for i, o in zip(ipopt, ours, strict=True))} | {sum(run.rises > 0 for _, run in pairs)} |"
        )
    return lines


def fppsca_gaps(results: Sequence[CaseResult]) -> tuple[GapStats, list[tuple[CaseResult, MethodRun]]]:
    """The gap of fppsca's J2 to IPOPT's best balanced J2, on the scenarios where both are balanced."""
    pairs = [(r, run) for r, run in _runs(results, "fppsca") if run.balanced and run.ipopt.balanced_count]
    return gap_statistics([run.objective for _, run in pairs], [run.ipopt.best_balanced for _, run in pairs]), pairs


def _g(value: float) -> str:
    return "—" if not math.isfinite(value) else f"{value:.3g}"


def optimality_table(results: Sequence[CaseResult], starts: int) -> list[str]:
    """fppsca against IPOPT's multi-start on problem (13): the gap distribution and the iterates' feasibility."""
    stats, _ = fppsca_gaps(results)
    runs = _runs(results, "fppsca")
    judged = [run for _, run in runs if run.iterates_balanced]
    reached = [run for run in judged if run.first_balanced_iterate is not None]
    lines = [
        f"| compared | median gap | quartiles | smallest | largest | within {WITHIN:g} | fppsca below IPOPT's best |",
        "|---|---|---|---|---|---|---|",
        f"| {stats.count} of {len(runs)} | {_g(stats.median)} | {_g(stats.lower_quartile)} to "
        f"{_g(stats.upper_quartile)} | {_g(stats.smallest)} | {_g(stats.largest)} | {stats.within} | {stats.below} |",
        "",
        "| fppsca runs | iterates judged | with a balanced iterate | stay balanced after the first | "
        "balanced result, IPOPT none | IPOPT balanced, fppsca not |",
        "|---|---|---|---|---|---|",
        f"| {len(runs)} | {len(judged)} | {len(reached)} | {sum(bool(run.stays_balanced) for run in reached)} | "
        f"{sum(run.balanced and not run.ipopt.balanced_count for _, run in runs)} | "
        f"{sum(run.ipopt.balanced_count > 0 and not run.balanced for _, run in runs)} |",
    ]
    return lines


def scenario_table(results: Sequence[CaseResult], starts: int) -> list[str]:
    """One row per scenario: both methods beside IPOPT's best."""
    lines = [
        f"| scenario | kind | aqp | J1 aqp | IPOPT (8) balanced / {starts} | best J1 | fppsca | J2 fppsca | "
        f"IPOPT (13) balanced / {starts} | best J2 | relative gap | iterates balanced |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        a, f = r.runs.get("aqp"), r.runs.get("fppsca")
        cells = [r.name, r.kind + (" (infeasible)" if r.infeasible_for else "")]
        for run in (a, f):
            if run is None:
                cells += ["error", "—", "—", "—"]
                continue
            cells += [
                "yes" if run.balanced else "no",
                _g(run.objective),
                str(run.ipopt.balanced_count),
                _g(run.ipopt.best_balanced),
            ]
        gap = math.nan if f is None or not f.balanced else relative_gap(f.objective, f.ipopt.best_balanced)
        iterates = "—" if f is None or not f.iterates_balanced else "".join(".+"[b] for b in f.iterates_balanced)
        lines.append("| " + " | ".join([*cells, _g(gap), iterates]) + " |")
    return lines


def section_lines(results: Sequence[CaseResult], options: OptimalityOptions, seconds: float, where: str) -> list[str]:
    """The section's text: method, the two summary tables, the built-ins' rows and what failed."""
    failed = [r for r in results if r.error]
    cpu = float(np.nansum([r.cpu_seconds for r in results]))
    lines = [
        f"{len(results)} scenarios: the built-ins {', '.join(options.builtins)} and {options.random_count} random "
        f"ones (`baloco.model.random_scenarios`, seed {options.seed}; one in five infeasible by construction). "
        f"IPOPT solves problems (8) and (13) (`baloco bench`'s head-on formulations) from {options.starts} starts "
        f"each: the first guess and perturbations of every CoM coordinate by N(0, ({options.spread:g} m)^2) "
        f"(seed {options.start_seed}), at most {options.max_iterations} iterations per start. *Balanced* is the "
        "independent check plus the acceleration bound and reach of the task verdict, for every solver alike. "
        f"Run time {seconds:.0f} s ({where}); the cells' processor time {cpu:.0f} s.",
        "",
        "**aqp: completeness on problem (8).** J1 >= 0, and J1 = 0 exactly when balanced: aqp is complete on a "
        "scenario when it balances it whenever some IPOPT start does. A *J1 rise* is an increase of J1 from one "
        f"subproblem to the next by more than {RISE:g} (relative, plus {RISE:g} N^2): block-coordinate descent "
        "allows none (proof in docs/aqp.md).",
        "",
        *completeness_table(results, options.starts),
        "",
        "**fppsca: optimality on problem (13).** Relative gap (J2_fppsca - J2_best) / max(|J2_best|, 1e-12), "
        "J2_best the least J2 of a balanced IPOPT answer, on the scenarios where fppsca and at least one start are "
        "balanced. A negative gap: fppsca found a better point than every start. Problem (13) keeps the used "
        "points, cones and facets of fppsca's first subproblem (at the reference) where fppsca re-reads them at "
        "every iterate, a restriction when other points would do better. And fppsca's answer keeps small facet "
        "slacks (penalised by lambda = 1e4, accepted up to its `slack_tolerance` 1e-4; 5.8e-6 on `walk`), so it "
        "lies marginally "
        "outside the slack-free set IPOPT solves on: gaps of order -1e-4 are that, not better optima. "
        "Iterates are judged by re-running fppsca for exactly k subproblems (the loop is deterministic; "
        "each k-th J2 is checked against the full run's record).",
        "",
        *optimality_table(results, options.starts),
        "",
        "Per built-in scenario (iterates: `+` balanced, `.` not, one per fppsca subproblem):",
        "",
        *scenario_table([r for r in results if r.origin == "built-in"], options.starts),
    ]
    if failed:
        lines += ["", "Cells with an error: " + "; ".join(f"{r.name}: {r.error}" for r in failed) + "."]
    return lines


def casadi_missing() -> str | None:
    """Why the study cannot run (CasADi missing), or ``None``."""
    try:
        import casadi  # noqa: F401
    except ImportError as exc:
        return f"Skipped: CasADi is not installed ({EXTRA_HINT}): {exc}."
    return None


def run_study(options: OptimalityOptions, runner: RunnerOptions, progress: Progress) -> tuple[list[CaseResult], float]:
    """Every case of ``options`` on ``runner``, in the cases' order, and the wall time [s]."""
    todo = cases(options)
    found: dict[int, CaseResult] = {}
    start = time.perf_counter()

    def arrived(outcome: Outcome[CaseResult]) -> None:
        case = todo[outcome.index]
        value = outcome.value
        if value is None:
            value = CaseResult(case.name, case.origin, case.kind, case.infeasible_for, {}, outcome.error or "lost")
        found[outcome.index] = value
        progress(f"optimality: {case.name} ({len(found)}/{len(todo)})")

    run_cells(run_case, todo, runner, arrived)
    return [found[i] for i in sorted(found)], time.perf_counter() - start


def numbers(results: Sequence[CaseResult], options: OptimalityOptions, seconds: float) -> dict[str, Any]:
    """The study's numbers for ``results.json``: options, the gap summary and every scenario's runs."""
    stats, _ = fppsca_gaps(results)
    data: dict[str, Any] = jsonable(
        {
            "options": asdict(options),
            "seconds": seconds,
            "fppsca_gap": asdict(stats),
            "scenarios": [asdict(r) for r in results],
        }
    )
    return data


def optimality_section(results: Results, progress: Progress, options: OptimalityOptions, runner: RunnerOptions) -> None:
    """Run the study and add its section to ``results`` (or the note that it was skipped without CasADi)."""
    missing = casadi_missing()
    if missing is not None:
        results.sections.append((TITLE, [missing]))
        return
    found, seconds = run_study(options, runner, progress)
    results.sections.append((TITLE, section_lines(found, options, seconds, runner.describe())))
    results.numbers["optimality"] = numbers(found, options, seconds)


def write_optimality(out: Path, options: OptimalityOptions, runner: RunnerOptions, progress: Progress) -> Path:
    """The standalone study: ``optimality.md`` (every scenario's row) and ``optimality.json`` in ``out``.

    Raises:
        BaselineUnavailableError: when CasADi is not installed.
    """
    from .baselines import BaselineUnavailableError

    if casadi_missing() is not None:
        raise BaselineUnavailableError()
    found, seconds = run_study(options, runner, progress)
    out.mkdir(parents=True, exist_ok=True)
    lines = [f"# {TITLE}", "", *section_lines(found, options, seconds, runner.describe())]
    lines += ["", "Every scenario:", "", *scenario_table(found, options.starts)]
    write_file(out / "optimality.md", "\n".join(lines) + "\n")
    data = numbers(found, options, seconds)
    write_file(out / "optimality.json", json.dumps(data, indent=1) + "\n")
    return out / "optimality.md"
