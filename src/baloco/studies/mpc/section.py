"""Receding-horizon control in ``baloco reproduce``: closed-loop benchmarks, a push demonstration, the push map.

Issue 4's "numbers users will ask for", measured in the run: the undisturbed
closed loops of :mod:`.runs`, and the pushes of :mod:`.push_claims`. Every
verdict is computed here; see docs/mpc.md for the controller and plant.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from ...control.mpc import DEFAULT_HORIZON
from ...methods import METHODS
from ..runner.results import Progress, Results, add_figure
from .footholds import adaptation_summary
from .push_bound import bound_lines
from .push_claims import (
    DEMO_DIRECTION,
    FULL_MAP,
    outcome_text,
    push_claim,
    push_figure,
    push_map_summary,
    push_outcomes,
    reproducible_claim,
    run_push_map,
)
from .push_sweep import Cell, SweepOptions
from .runs import runs_table, undisturbed_claims, undisturbed_runs


def map_cell(cell: Cell) -> dict[str, Any]:
    """A push-map cell as results.json lists it: where, when, which way, and the bisection's bracket [N s]."""
    return {
        "scenario": cell.scenario,
        "method": cell.method,
        "phase": cell.phase,
        "time": cell.time,
        "direction": cell.direction,
        "survived": cell.survived,
        "fallen": cell.fallen,
    }


def mpc_section(
    out: Path,
    results: Results,
    progress: Progress,
    control_periods: Sequence[float] = (0.1, 0.05),
    push_map: SweepOptions | None = FULL_MAP,
) -> None:
    """Add the receding-horizon control claims, tables, figures and numbers to ``results``: with ``push_map``, the
    push map of ``walk-hand`` with those options (and, at the full map's resolution, the push bounds)."""
    methods = tuple(METHODS)
    runs = undisturbed_runs(progress, methods, control_periods)
    undisturbed_claims(results, runs)
    scenario, outcomes = push_outcomes(progress, methods)
    push_claim(results, scenario, outcomes)
    figure = push_figure(out, scenario, outcomes[0])
    shown = outcomes[0]
    add_figure(
        results,
        f"push recovery, {scenario.name}, {shown.method}",
        figure,
        scenario,
        [shown.plan, shown.closed.trajectory()],
        ["open-loop plan", "closed loop, pushed"],
    )
    mapped = run_push_map(out, progress, scenario, methods, push_map) if push_map is not None else None
    bound_rows: list[dict[str, Any]] = []
    reproducible_claim(results, progress, scenario, mapped)

    lines = [
        f"H = {DEFAULT_HORIZON:g} s, control period = the scenario's dt (walks resampled with "
        "`dataclasses.replace` for other periods), plant = point mass with contact forces only from usable points, "
        "10 fine steps per period, "
        "feet shrunk by 1 cm in every window and in the full plan (docs/mpc.md). Undisturbed runs; solve time is the "
        "method's wall time per period on this machine (p99: 99th percentile, linear interpolation over the "
        "periods); max CoM distance is between the plant's CoM at the samples and the full-horizon plan of the "
        "same method (`mpc.full_plan`).",
        "",
        *runs_table(runs),
        "",
        f"### Push demonstration ({scenario.name})",
        "",
        "| method | push | closed loop | full plan replayed open loop | same plan replayed, no push |",
        "|---|---|---|---|---|",
    ]
    for o in outcomes:
        lines.append(
            f"| {o.method} | {np.linalg.norm(o.push.impulse):g} N s {DEMO_DIRECTION} at t = {o.push.time:g} s | "
            f"{outcome_text(o.closed)} | {outcome_text(o.open_loop)} | "
            f"{'falls' if o.open_loop_fell_unpushed else 'survives'} |"
        )
    lines += ["", f"![push recovery]({figure.name})", ""]
    if mapped is not None:
        stem = f"push-map-{mapped.scenario}"
        lines += [
            f"### Push recovery map ({mapped.scenario})",
            "",
            f"Largest impulse survived, bisection to {mapped.options.resolution:g} N s up to {mapped.options.upper:g} "
            f"N s, measurement noise {mapped.options.noise:g} m, seed {mapped.options.seed}, simulated "
            f"{mapped.options.settle:g} s past the end. Push times: "
            + ", ".join(f"{p} support t = {t:g} s" for p, t in mapped.times.items())
            + ". Left is +y, right is -y (towards the wall). `open-loop:M` is the full plan of M replayed in the "
            f"same plant. Files: [`{stem}.md`]({stem}.md), [`{stem}.json`]({stem}.json).",
            "",
            mapped.table(),
            "",
            f"![push map]({stem}.png)",
            "",
            *push_map_summary(results, scenario, mapped, methods),
            *adaptation_summary(results, mapped, scenario),
        ]
        if mapped.options.resolution <= FULL_MAP.resolution:
            bounds, bound_rows = bound_lines(progress)
            lines += ["", "### Push bounds", "", *bounds]
        else:
            results.notes.append(
                f"Push map at {mapped.options.resolution:g} N s, without the push bounds; `baloco reproduce --full` "
                f"maps to {FULL_MAP.resolution:g} N s and measures the bounds."
            )
        results.figures.append((f"push recovery map, {mapped.scenario}", f"{stem}.png"))
    else:
        results.notes.append("Push map skipped (`push_map=None`); `baloco push-sweep walk-hand` makes it.")
    results.sections.append(("Receding-horizon control (mpc)", lines))
    results.numbers["mpc"] = {
        "horizon": DEFAULT_HORIZON,
        "runs": [asdict(r) for r in runs],
        "push_demo": [o.to_dict() for o in outcomes],
        "push_map": None if mapped is None else f"push-map-{mapped.scenario}.json",
        "push_map_resolution": None if mapped is None else mapped.options.resolution,
        "push_map_cells": [] if mapped is None else [map_cell(c) for c in mapped.cells],
        "push_bounds": bound_rows,
    }
