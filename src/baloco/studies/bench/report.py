"""The benchmark report: the issue's targets, ``bench.md`` and the figures, from the measured data."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ...files import write_file
from .dask_scaling import scaling_markdown
from .decisions import decisions_markdown
from .headline import PROCESS_REPEATS
from .simulation import REAL_TIME, simulation_markdown
from .timing import FPPSCA_SUBPROBLEMS, PAPER_HARDWARE
from .torque_limits import torque_markdown
from .whole_body_ik import ik_markdown


def targets(data: dict[str, Any]) -> list[dict[str, Any]]:
    """The issue's targets, each with its measured value and whether it is met."""
    out: list[dict[str, Any]] = []

    def add(name: str, value: float | None, threshold: float, higher_is_better: bool, detail: str) -> None:
        met = None if value is None else (value >= threshold if higher_is_better else value <= threshold)
        out.append({"target": name, "value": value, "threshold": threshold, "met": met, "detail": detail})

    headline = data.get("headline", {})
    limits = {("aqp", False): 50.0, ("aqp", True): 50.0, ("fppsca", False): 6.0, ("fppsca", True): 20.0}
    for row in headline.get("default_calls", []):
        large = row["K"] > 500
        add(
            f"{row['method']} on {row['scenario']} (K={row['K']}): default baloco.solve call (certificate "
            "included) against IPOPT head-on, speed-up",
            row.get("ratio_default"),
            limits[(row["method"], large)],
            True,
            _speed_up(row) if row.get("ratio_default") is not None else str(row.get("ipopt_status")),
        )
    walk = next((r for r in headline.get("default_calls", []) if r["scenario"] == "walk"), None)
    if walk is not None:
        add(
            "aqp on walk: the certificate's share of the default call [%]",
            100 * walk["certificate_share"],
            15.0,
            False,
            f"from the minima: certificate (search and check) {_ms(walk['certificate_min_seconds'])} ms, default "
            f"call {_ms(walk['default_min_seconds'])} ms (medians {_ms(walk['certificate_seconds'])}, "
            f"{_ms(walk['default_seconds'])} ms; CPU medians {_ms(walk.get('certificate_cpu_seconds'))}, "
            f"{_ms(walk.get('default_cpu_seconds'))} ms: {_fmt(_percent(walk.get('certificate_share_cpu')), '.1f')} %)",
        )
    for loop in headline.get("closed_loops", []):
        add(
            f"{loop['method']} closed loop, H = {loop['horizon']} s, period {loop['control_period']} s "
            f"({loop['scenario']}): p99 wall time of a period's planning (window, solve, verdict), first included "
            "[ms]",
            1e3 * loop.get("period_p99_seconds", loop["p99_seconds"]),
            10.0,
            False,
            f"a fresh interpreter, {loop['periods']} periods: the period's planning {_period(loop, 'period_')}; its "
            f"CPU time {_period(loop, 'period_cpu_')}; the solve alone (solve_seconds) {_period(loop, '')}; "
            f"kernels loaded and windows warmed up before the first period in {loop.get('load_seconds', 0.0):.2f} s; "
            f"subproblems per window: median {loop['subproblems_median']:g}, max {loop['subproblems_max']}",
        )
    startup = headline.get("startup")
    if startup is not None:
        add(
            "import baloco (-X importtime, fresh interpreter) [s]",
            startup["import_seconds"],
            0.3,
            False,
            f"median of fresh interpreters; baloco --help {startup['help_seconds']:.2f} s, baloco solve walk "
            f"{startup['solve_walk_seconds']:.2f} s as whole processes",
        )
    for method, limit in (("aqp", 50.0), ("fppsca", 60.0)):
        scaling = data["scaling"].get(method, {})
        ratio = scaling.get("per_subproblem_ratio")
        k_range = scaling.get("K_range", [None, None])
        add(
            f"{method}: time per subproblem at K={k_range[1]} / at K={k_range[0]}",
            ratio,
            limit,
            False,
            f"fitted slope {scaling['slopes']['per_subproblem_seconds']:.2f}" if "slopes" in scaling else "n/a",
        )
    for row in data["memory"]:
        value = row.get("peak_rss_mb")
        add(
            f"{row['method']}: peak memory of a K={row['K']} solve [MB]",
            value,
            300.0,
            False,
            f"peak RSS (VmHWM) of a fresh interpreter, {row['rss_before_solve_mb']:.0f} MB of it before the solve; "
            f"tracemalloc peak {row['tracemalloc_peak_mb']:.1f} MB"
            if value is not None
            else str(row.get("status")),
        )
    ik = data.get("whole_body_ik", {}).get("rows")
    add(
        "whole-body IK per sample, p99 of the processor time over the fitted plans [ms]",
        max(r["p99"] for r in ik) * 1e3 if ik else None,
        5.0,
        False,
        "Romeo, warm-started, the first sample excluded" if ik else str(data.get("whole_body_ik", {}).get("skipped")),
    )
    sim = data.get("simulation", {}).get("rows")
    add(
        "MuJoCo simulation of Romeo, smallest real-time factor over the fitted walks",
        min(r["real_time_factor"] for r in sim) if sim else None,
        REAL_TIME,
        True,
        "simulated over processor time, engine and controller"
        if sim
        else str(data.get("simulation", {}).get("skipped")),
    )
    return out


def _times(row: dict[str, Any], slow: str, fast: str) -> str:
    if row.get(slow) is None or row.get(fast) is None:
        return str(row.get("status", "n/a"))
    return f"IPOPT {row[slow] * 1e3:.1f} ms vs {row[fast] * 1e3:.2f} ms"


def _ms(value: float | None, digits: int = 2) -> str:
    return "-" if value is None or not np.isfinite(value) else f"{value * 1e3:.{digits}f}"


def _fmt(value: Any, spec: str = ".3g") -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return format(value, spec) if np.isfinite(value) else "-"
    return str(value)


def markdown(data: dict[str, Any]) -> str:
    """bench.md."""
    m = data["machine"]
    lines = [
        "# baloco benchmarks",
        "",
        f"Run {data['date']} ({'quick' if data['quick'] else 'full'}) on {m['cpu']}, {m['cpus']} CPUs "
        f"(shared; load average {', '.join(f'{x:.2f}' for x in m['load_average'] or [])}), Python {m['python']}, "
        f"numpy {m['numpy']}, scipy {m['scipy']}, clarabel {m['clarabel']}, CasADi {m['casadi'] or '-'}.",
        f"Medians after {data['budget']['warmup']} warm-up runs. The headline is the default `baloco.solve` "
        "call (transcription, subproblems, capturability certificate, the independent check and the contact "
        "warnings); 'method alone' is the same call with `terminal=False` (no certificate, no warnings), which "
        "the tables below time. The paper's column is other hardware: "
        f"{PAPER_HARDWARE}.",
        "",
        "## Targets",
        "",
        "| target | measured | threshold | met | detail |",
        "|---|---|---|---|---|",
    ]
    for t in data["targets"]:
        met = {True: "met", False: "**not met**", None: "n/a"}[t["met"]]
        lines.append(f"| {t['target']} | {_fmt(t['value'])} | {t['threshold']:g} | {met} | {t['detail']} |")
    lines += headline_markdown(data.get("headline", {}))
    lines += [
        "",
        "## Built-in scenarios, method alone (`terminal=False`)",
        "",
        "| scenario | K | method | status | repeats | wall median [ms] | IQR [ms] | min-max [ms] | "
        "subproblems | per subproblem [ms] | subproblems to balanced | max residual [N] | "
        "paper, other hardware [ms] |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in data["scenarios"]:
        if "wall" not in r:
            lines.append(f"| {r['scenario']} | {r['K']} | {r['setting']} | {r['status']} |" + " - |" * 9)
            continue
        w = r["wall"]
        lines.append(
            f"| {r['scenario']} | {r['K']} | {r['setting']} | {r['status']} | {r['repeats']} | {_ms(w['median'])} | "
            f"{_ms(w['q1'])}-{_ms(w['q3'])} | {_ms(w['min'])}-{_ms(w['max'])} | {r['subproblems']} | "
            f"{_ms(r['per_subproblem_seconds'], 3)} | {_fmt(r['subproblems_to_balanced'])} | "
            f"{_fmt(r['max_residual'])} | {_ms(r['paper_seconds'], 0)} |"
        )
    lines += [
        "",
        "## Method alone (`terminal=False`) against IPOPT head-on (same problem, same first guess, same run)",
        "",
        "| scenario | method vs problem | method to balanced [ms] | IPOPT to balanced [ms] (iterations) | ratio | "
        "method converged [ms] | IPOPT converged [ms] (iterations, status) | ratio | IPOPT setup [ms] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in data["baselines"]:
        if r.get("status") != "ok":
            lines.append(f"| {r['scenario']} | {r['method']} vs ({r['problem']}) | {r['status']} |" + " - |" * 6)
            continue
        lines.append(
            f"| {r['scenario']} | {r['method']} vs ({r['problem']}) | {_ms(r['method_to_balanced_seconds'])} "
            f"({r['method_subproblems_to_balanced']} subproblems) | {_ms(r['ipopt_to_balanced_seconds'], 1)} "
            f"({_fmt(r['ipopt_to_balanced_iterations'])}) | {_fmt(r['ratio_to_balanced'], '.1f')} | "
            f"{_ms(r['method_converged_seconds'])} ({r['method_converged_setting']}) | "
            f"{_ms(r['ipopt_converged_seconds'], 1)} ({r['ipopt_converged_iterations']}, {r['ipopt_status']}) | "
            f"{_fmt(r['ratio_converged'], '.1f')} | {_ms(r['ipopt_setup_seconds'], 0)} |"
        )
    for r in data["baselines"]:
        if r.get("status") == "ok" and r.get("target_objective") is not None:
            lines += [
                "",
                f"Problem (13) on {r['scenario']}: the first iterate (zero jerk: standing still) is already balanced, "
                f"so 'to balanced' is trivial there. IPOPT reaches a balanced iterate with J2 within 1 % of "
                f"fppsca's ({r['method_objective']:.4g}) after {_fmt(r['ipopt_to_match_iterations'])} iterations, "
                f"{_ms(r['ipopt_to_match_seconds'], 1)} ms: ratio {_fmt(r['ratio_to_match'], '.2f')} against "
                f"fppsca's {FPPSCA_SUBPROBLEMS} subproblems. IPOPT's converged J2: {r['ipopt_objective']:.4g}.",
            ]
    lines += ["", "## Scaling on long walks (`baloco.model.long_walk`)", ""]
    lines += [
        "One warm-up solve per size, then the timed ones. Per subproblem: the median over the timed solves "
        "of each solve's median subproblem time; solve: the median wall time of those solves (`terminal=False`).",
        "",
        "| method | steps | K | subproblems | status | per subproblem [ms] | solve [ms] |",
        "|---|---|---|---|---|---|---|",
    ]
    for method, block in data["scaling"].items():
        for p in block.get("points", []):
            lines.append(
                f"| {method} | {p['steps']} | {p['K']} | {p['subproblems']} | {p['status']} | "
                f"{_ms(p['per_subproblem_seconds'], 3)} | {_ms(p['wall_seconds'], 1)} |"
            )
    lines.append("")
    for method, block in data["scaling"].items():
        if "slopes" in block:
            s = block["slopes"]
            lines.append(
                f"- {method}: fitted log-log slope {_fmt(s['per_subproblem_seconds'], '.2f')} per subproblem, "
                f"{_fmt(s['wall_seconds'], '.2f')} per solve; per-subproblem time grows "
                f"{block['per_subproblem_ratio']:.1f}x from K={block['K_range'][0]} to K={block['K_range'][1]}."
            )
        else:
            lines.append(f"- {method}: {block.get('status')}")
    lines += [
        "",
        "## Peak memory",
        "",
        "| method | K | status | peak RSS [MB] | RSS before the solve [MB] | tracemalloc peak [MB] |",
        "|---|---|---|---|---|---|",
    ]
    for r in data["memory"]:
        lines.append(
            f"| {r['method']} | {r['K']} | {r.get('status')} | {_fmt(r.get('peak_rss_mb'), '.1f')} | "
            f"{_fmt(r.get('rss_before_solve_mb'), '.1f')} | {_fmt(r.get('tracemalloc_peak_mb'), '.1f')} |"
        )
    lines += ik_markdown(data.get("whole_body_ik", {}))
    lines += torque_markdown(data.get("torque_limits", {}))
    lines += simulation_markdown(data.get("simulation", {}))
    lines += scaling_markdown(data.get("dask_scaling", {}))
    lines += decisions_markdown(data.get("decisions", {}))
    counts = data.get("fppsca", {}).get("solver_iterations", [])
    if counts:
        lines += [
            "",
            "## fppsca's SOCP solvers: iterations per subproblem",
            "",
            "The default is `solver='ipm'` (the banded interior-point method, docs/fppsca.md); `clarabel` solves the "
            "same subproblems. Both to Clarabel's default tolerances (1e-8).",
            "",
            "| scenario | K | solver | iterations per subproblem | median |",
            "|---|---|---|---|---|",
        ]
        lines += [
            f"| {r['scenario']} | {r['K']} | {r['solver']} | {', '.join(str(i) for i in r['iterations'])} | "
            f"{_fmt(r['median'], '.1f')} |"
            for r in counts
        ]
    from .baselines import IPOPT_OPTIONS

    lines += [
        "",
        "IPOPT options of every head-on solve (CasADi `nlpsol`): "
        + ", ".join(f"`{k}={v}`" for k, v in IPOPT_OPTIONS.items())
        + "; the rest IPOPT's defaults (tol 1e-8, exact Hessian, MUMPS).",
    ]
    lines += ["", "Figures: " + ", ".join(f"`{f}`" for f in data["figures"]), ""]
    return "\n".join(lines)


def _speed_up(row: dict[str, Any]) -> str:
    """A default-call target's detail: IPOPT against the call, wall and CPU, and whether IPOPT converged."""
    capped = row.get("ipopt_converged") is False
    ipopt = f"IPOPT {_ms(row.get('ipopt_seconds'), 1)} ms ({_ms(row.get('ipopt_cpu_seconds'), 1)} ms CPU"
    ipopt += f", {row.get('ipopt_iterations')} iterations, {row.get('ipopt_status')}"
    ipopt += f", median of {row['ipopt_repeats']})" if "ipopt_repeats" in row else ")"
    text = (
        f"{ipopt} vs default call {_ms(row['default_seconds'])} ms ({_ms(row.get('default_cpu_seconds'))} ms CPU), "
        f"medians of one run: {_fmt(row.get('ratio_default'), '.1f')}x wall, "
        f"{_fmt(row.get('ratio_default_cpu'), '.1f')}x CPU, {_fmt(row.get('ratio_default_minima'), '.1f')}x of the "
        f"minima; method alone {_ms(row['method_seconds'])} ms ({_fmt(row.get('ratio_method'), '.1f')}x wall, "
        f"{_fmt(row.get('ratio_method_cpu'), '.1f')}x CPU)"
    )
    if capped:
        text += "; IPOPT did not converge: its time is to its stop, so the speed-up is a lower bound"
    return text


def _period(loop: dict[str, Any], prefix: str) -> str:
    """First, median, p99 and max of one of a closed loop's per-period times [ms]."""
    if f"{prefix}p99_seconds" not in loop:
        return "n/a"
    return (
        " / ".join(f"{part} {_ms(loop[f'{prefix}{part}_seconds'], 1)}" for part in ("first", "median", "p99", "max"))
        + " ms"
    )


def _percent(share: float | None) -> float | None:
    return None if share is None else 100 * share


def headline_markdown(headline: dict[str, Any]) -> list[str]:
    """bench.md's headline: the default call and the method alone against IPOPT, closed loops, start-up."""
    if not headline:
        return []
    lines = [
        "",
        "## Headline: the default call against IPOPT head-on (same problem, same run, interleaved)",
        "",
        "Medians of one run, wall time and, in brackets, CPU time (`time.process_time`, which a neighbour's "
        "preemption does not count). At a large K IPOPT is solved once, after the method's calls.",
        "",
        "| method | scenario | K | default call [ms] | method alone, terminal=False [ms] | IPOPT head-on [ms] "
        "(iterations, status) | default / IPOPT | method alone / IPOPT | default / IPOPT, minima | first call on "
        "a new scenario [ms] | IPOPT setup + solve / first call | status | task done |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in headline.get("default_calls", []):
        lines.append(
            f"| {r['method']} | {r['scenario']} | {r['K']} | {_ms(r['default_seconds'])} "
            f"({_ms(r.get('default_cpu_seconds'))}) | {_ms(r['method_seconds'])} ({_ms(r.get('method_cpu_seconds'))}) "
            f"| {_ms(r.get('ipopt_seconds'), 1)} ({_ms(r.get('ipopt_cpu_seconds'), 1)}; "
            f"{_fmt(r.get('ipopt_iterations'))}, {r.get('ipopt_status')}) | {_fmt(r.get('ratio_default'), '.1f')}x "
            f"({_fmt(r.get('ratio_default_cpu'), '.1f')}x) | {_fmt(r.get('ratio_method'), '.1f')}x "
            f"({_fmt(r.get('ratio_method_cpu'), '.1f')}x) | {_fmt(r.get('ratio_default_minima'), '.1f')}x | "
            f"{_ms(r.get('first_call_seconds'))} ({_ms(r.get('first_call_cpu_seconds'))}) | "
            f"{_fmt(r.get('ratio_first_call'), '.1f')}x | {r['status']} | {r['task_done']} |"
        )
    lines += [""] + [
        f"- {r['method']} on {r['scenario']} (K = {r['K']}): the capturability certificate (its search and its "
        f"check) {_ms(r['certificate_min_seconds'])} ms, {100 * r['certificate_share']:.0f} % of the default call "
        f"(minima; medians {_ms(r['certificate_seconds'])} and {_ms(r['default_seconds'])} ms; CPU medians "
        f"{_ms(r.get('certificate_cpu_seconds'))} and {_ms(r.get('default_cpu_seconds'))} ms)"
        for r in headline.get("default_calls", [])
        if "certificate_share" in r
    ]
    lines += [
        "",
        "| closed loop, fresh interpreter | periods | kernels loaded and windows warmed up before the first period "
        "[s] | a period's planning, wall: first / median / p99 / max [ms] | its CPU time [ms] | "
        "the solve alone (solve_seconds), wall [ms] | subproblems (median, max) |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in headline.get("closed_loops", []):
        lines.append(
            f"| {r['method']} on {r['scenario']}, H = {r['horizon']} s | {r['periods']} | "
            f"{r.get('load_seconds', 0.0):.2f} | {_period(r, 'period_')} | {_period(r, 'period_cpu_')} | "
            f"{_period(r, '')} | {r['subproblems_median']:g}, {r['subproblems_max']} |"
        )
    s = headline.get("startup")
    if s is not None:
        lines += [
            "",
            f"Start-up, fresh interpreters (median of {PROCESS_REPEATS}): `import baloco` {s['import_seconds']:.3f} s "
            f"(`-X importtime`), `baloco --help` {s['help_seconds']:.2f} s, `baloco solve walk` "
            f"{s['solve_walk_seconds']:.2f} s (exit {s['solve_walk_exit']}), whole processes.",
        ]
    return lines


def figures(data: dict[str, Any], out: Path) -> list[str]:
    """scaling.png and comparison.png."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    names = []
    figure = Figure(figsize=(9, 4), layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots(1, 2)
    for ax, key, title in zip(
        axes, ("per_subproblem_seconds", "wall_seconds"), ("time per subproblem", "time per solve"), strict=True
    ):
        for method, block in data["scaling"].items():
            points = block.get("points", [])
            if not points:
                continue
            k = np.array([p["K"] for p in points], dtype=float)
            y = np.array([p[key] for p in points], dtype=float)
            slope = block["slopes"][key]
            ax.loglog(k, y, "o-", label=f"{method} (slope {slope:.2f})" if slope is not None else method)
            if slope is not None:
                fit = np.polyfit(np.log(k), np.log(y), 1)
                ax.loglog(k, np.exp(np.polyval(fit, np.log(k))), ":", color="grey")
        ax.set_xlabel("K (samples)")
        ax.set_ylabel("seconds")
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    write_file(out / "scaling.png", lambda stream: figure.savefig(stream, dpi=110, format="png"))
    names.append("scaling.png")

    figure = Figure(figsize=(8, 4), layout="constrained")
    FigureCanvasAgg(figure)
    ax = figure.subplots()
    rows = [r for r in data["baselines"] if r.get("status") == "ok"]
    labels = [f"{r['scenario']}\n{r['method']} vs ({r['problem']})" for r in rows]
    x = np.arange(len(rows))
    series = [
        ("method to balanced", "method_to_balanced_seconds"),
        ("IPOPT to balanced", "ipopt_to_balanced_seconds"),
        ("method converged", "method_converged_seconds"),
        ("IPOPT converged", "ipopt_converged_seconds"),
    ]
    for n, (label, key) in enumerate(series):
        values = [r[key] if r.get(key) is not None else np.nan for r in rows]
        ax.bar(x + (n - 1.5) * 0.2, values, 0.2, label=label)
    ax.set_xticks(x, labels)
    ax.set_yscale("log")
    ax.set_ylabel("seconds (median)")
    ax.legend(fontsize="small")
    ax.grid(True, axis="y", which="both", alpha=0.3)
    write_file(out / "comparison.png", lambda stream: figure.savefig(stream, dpi=110, format="png"))
    names.append("comparison.png")
    return names
