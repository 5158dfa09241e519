"""Pushes in ``baloco reproduce``: one push the closed loop survives and its full plan replayed open loop does not,
the push map of :mod:`.push_sweep` and what the hand buys in it, and the map's reproducibility."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from ...control import mpc
from ...control.mpc import DEFAULT_HORIZON, ClosedLoop, MpcOptions
from ...control.plant import Disturbances, Push
from ...model import Scenario, load_scenario
from ...plot.figures import finish_legend, plot_trajectory, save_figure, style
from ...trajectory import Trajectory
from ..runner.results import Claim, Progress, Results
from .push_sweep import (
    ADAPTED,
    DIRECTIONS,
    Cell,
    PushMap,
    SweepOptions,
    push_times,
    shown,
    sweep,
    without_extra_contacts,
)

DEMO_SCENARIO = "walk-hand"

DEMO_DIRECTION = "right"  # towards the wall the hand is on

DEMO_IMPULSE = 20.0  # [N s]: a 0.55 m/s lateral CoM velocity jump on 36.66 kg

REPLAY_COLOR = "tab:brown"

SETTLE = 1.0  # [s] the pushed closed loop runs past the end, so that a fall the end would hide is seen

# the map's cells re-run with the same seed to show it is reproducible
# The push map of ``baloco reproduce --full`` (bisection to 2 N s, with aqp's foothold-adaptation column, whose
# cells take 20 times longer), and the coarse one of the default run (docs/studies.md, "How long the main job takes").
FULL_MAP = SweepOptions(footholds=("aqp",))
COARSE_MAP = replace(FULL_MAP, resolution=4.0, footholds=())
RERUN_METHOD = "aqp"

RERUN_DIRECTION = "right"

RERUN_PHASE = "single"


@dataclass(frozen=True)
class PushOutcome:
    """One method pushed once, in closed loop and as its full plan replayed open loop."""

    method: str
    push: Push
    closed: ClosedLoop
    open_loop: ClosedLoop
    open_loop_fell_unpushed: bool
    plan: Trajectory

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {
            "method": self.method,
            "push": self.push.to_dict(),
            "closed_loop_fell": self.closed.fell,
            "closed_loop_fall_time": self.closed.fall_time,
            "open_loop_fell": self.open_loop.fell,
            "open_loop_fall_time": self.open_loop.fall_time,
            "open_loop_fall_reason": self.open_loop.fall_reason,
            "open_loop_fell_unpushed": self.open_loop_fell_unpushed,
        }


def outcome_text(result: ClosedLoop) -> str:
    if not result.fell:
        return "survives"
    assert result.fall_time is not None
    return f"falls at {result.fall_time:.2f} s ({result.fall_reason.split(':')[0]})"


def push_outcomes(progress: Progress, methods: Sequence[str]) -> tuple[Scenario, list[PushOutcome]]:
    """:data:`DEMO_SCENARIO` pushed by :data:`DEMO_IMPULSE` mid single support, each method in and out of the loop."""
    scenario = load_scenario(DEMO_SCENARIO)
    push = Push(push_times(scenario)["single"], DEMO_IMPULSE * np.array(DIRECTIONS[DEMO_DIRECTION]))
    disturbances = Disturbances(pushes=(push,))
    outcomes = []
    for method in methods:
        plan = mpc.full_plan(scenario, method)
        closed = mpc.run(scenario, MpcOptions(method=method, horizon=DEFAULT_HORIZON, settle=SETTLE), disturbances)
        opened = mpc.replay(scenario, plan, disturbances)
        unpushed = mpc.replay(scenario, plan).fell
        outcomes.append(PushOutcome(method, push, closed, opened, unpushed, plan))
        progress(
            f"push demo {scenario.name} {method}: closed loop {outcome_text(closed)}, open loop {outcome_text(opened)}"
        )
    return scenario, outcomes


def push_figure(out: Path, scenario: Scenario, outcome: PushOutcome) -> Path:
    """The pushed closed loop beside its open-loop plan, with the replayed plan's path up to its fall."""
    closed = outcome.closed.trajectory()
    figure = plot_trajectory(closed, scenario, None, closed_loop_of=outcome.plan)
    top, *coords = figure.axes[:4]
    replayed = outcome.open_loop
    last = len(replayed.periods) if replayed.fall_time is None else round(replayed.fall_time / scenario.dt)
    com = replayed.true_com[: last + 1]
    t = scenario.dt * np.arange(len(com))
    label = "open loop, pushed" + (f" (fell {replayed.fall_time:.2f} s)" if replayed.fell else "")
    with style():
        top.plot(com[:, 0], com[:, 1], color=REPLAY_COLOR, linewidth=1.6, label=label, zorder=4, gid="open_loop_replay")
        for d, ax in enumerate(coords):
            ax.plot(t, com[:, d], color=REPLAY_COLOR, linewidth=1.4, label=label, gid=f"open_loop_replay_{'xyz'[d]}")
        if replayed.fell:
            top.plot(*com[-1, :2], marker="v", markersize=9, color="k", linestyle="none", label="open loop: fall")
            for d, ax in enumerate(coords):
                ax.plot(t[-1], com[-1, d], marker="v", markersize=7, color="k", linestyle="none")
        finish_legend(top, below=True, fontsize=7.5)
        legend = coords[0].get_legend()
        if legend is not None:
            legend.remove()
        finish_legend(coords[1], fontsize=7, loc="lower left")
        push = outcome.push
        unbalanced = closed.verdict.unbalanced_times
        push_period = round(math.floor(push.time / scenario.dt + 1e-9) * scenario.dt, 9)
        figure.suptitle(
            f"{scenario.name}, {outcome.method}, H = {DEFAULT_HORIZON:g} s: "
            f"pushed {np.linalg.norm(push.impulse):g} N·s "
            f"{DEMO_DIRECTION} (towards the wall) at t = {push.time:g} s in single support — closed loop "
            f"{outcome_text(outcome.closed)}, full plan replayed open loop {outcome_text(replayed)}"
            + (
                f"\n(closed loop unbalanced at t = {', '.join(f'{u:g}' for u in unbalanced)} s"
                + (": the push period, an external impulse acted)" if unbalanced == (push_period,) else ")")
                if unbalanced
                else ""
            ),
            fontsize=10,
        )
        return save_figure(figure, out / f"mpc_push_{scenario.name.replace('-', '_')}.png")


def push_claim(results: Results, scenario: Scenario, outcomes: Sequence[PushOutcome]) -> None:
    push = outcomes[0].push
    parts = []
    for o in outcomes:
        deviation = float(np.max(np.linalg.norm(o.closed.true_com[: len(o.plan.com)] - o.plan.com, axis=1)))
        parts.append(
            f"{o.method}: closed loop {outcome_text(o.closed)} (up to {deviation * 1e3:.0f} mm from the plan); "
            f"its full plan replayed open loop {outcome_text(o.open_loop)} (unpushed it "
            f"{'also falls' if o.open_loop_fell_unpushed else 'survives'})"
        )
    results.claims.append(
        Claim(
            "MPC-push",
            "issue 4: pushed, it recovers from pushes that the full-horizon open-loop plan does not survive",
            f"{scenario.name} pushed {np.linalg.norm(push.impulse):g} N s {DEMO_DIRECTION} (towards the wall, "
            f"{np.linalg.norm(push.impulse) / scenario.mass:.2f} m/s) at t = {push.time:g} s, single support on the "
            f"left foot with the hand on the wall; the closed loop simulated to {SETTLE:g} s past the end, the open "
            "loop to the end (past it the plan has no command): " + "; ".join(parts),
            all(not o.closed.fell and o.open_loop.fell for o in outcomes),
        )
    )


def _key(cell: Cell) -> tuple[str, str, str, str]:
    return cell.scenario, cell.method, cell.phase, cell.direction


def rerun_options(options: SweepOptions, times: dict[str, float]) -> SweepOptions:
    """One method, one direction, one phase of ``options``: the cells re-run to show the map reproducible."""
    return replace(
        options, methods=(RERUN_METHOD,), directions=(RERUN_DIRECTION,), times={RERUN_PHASE: times[RERUN_PHASE]}
    )


def reproducible_claim(results: Results, progress: Progress, scenario: Scenario, full: PushMap | None) -> None:
    """Re-run part of the map with the same seed and compare every probe.

    Without a map, a coarse sweep of ``walk`` (one method, one direction, one
    phase) is run twice instead.
    """
    if full is not None:
        options = rerun_options(full.options, full.times)
        first = [c for c in full.cells if c.direction == RERUN_DIRECTION and c.phase == RERUN_PHASE]
        first = [c for c in first if c.method.removesuffix(ADAPTED).removeprefix("open-loop:") == RERUN_METHOD]
        what = f"cells of the push map above ({scenario.name} and its no-hand variant)"
    else:
        scenario = load_scenario("walk")
        options = rerun_options(SweepOptions(upper=20.0, resolution=10.0, settle=0.5), push_times(scenario))
        first = sweep(scenario, options).cells
        what = (
            f"cells of a coarse sweep of {scenario.name} (bisection to {options.resolution:g} N s up to "
            f"{options.upper:g} N s), run once"
        )
    second = sweep(scenario, options).cells
    same = sorted(first, key=_key) == sorted(second, key=_key)
    progress(f"push sweep re-run with seed {options.seed}: {'identical' if same else 'different'}")
    t = (options.times or {}).get(RERUN_PHASE, math.nan)
    results.claims.append(
        Claim(
            "MPC-sweep-seed",
            "issue 4: the sweep's numbers are reproducible with the same seed",
            f"{len(second)} {what}: {RERUN_METHOD} and its full plan replayed open loop, {RERUN_PHASE} support "
            f"(t = {t:g} s), push {RERUN_DIRECTION}; re-run with measurement noise {options.noise:g} m and seed "
            f"{options.seed}: every probe {'identical' if same else '**different**'} (largest survived push: "
            + ", ".join(f"{c.scenario} {c.method} {shown(c)} N s" for c in second)
            + ")",
            same,
        )
    )


def _survived(cells: Sequence[Cell], scenario: str, method: str, phase: str, direction: str) -> float | None:
    for c in cells:
        if (c.scenario, c.method, c.phase, c.direction) == (scenario, method, phase, direction):
            return c.survived
    return None


def _extra_contacts(scenario: Scenario) -> list[tuple[str, np.ndarray]]:
    """Name and position of every phase of the contacts that are not feet (the hand)."""
    return [
        (c.name, np.asarray(p.position, dtype=float))
        for c in scenario.contacts
        if c.shape.kind != "rectangle"
        for p in c.phases
    ]


def _towards(scenario: Scenario, t: float, position: np.ndarray, direction: str) -> bool:
    """Whether a push in ``direction`` at ``t`` points at ``position`` (within 45 degrees, top view)."""
    delta = (position - mpc.target(scenario, t))[:2]
    unit = np.array(DIRECTIONS[direction])[:2]
    return bool(np.dot(unit, delta) > math.cos(math.pi / 4) * np.linalg.norm(delta) * np.linalg.norm(unit))


def push_map_summary(results: Results, scenario: Scenario, push_map: PushMap, methods: Sequence[str]) -> list[str]:
    """Claims on the map and the lines under its table."""
    cells = [c for c in push_map.cells if not c.method.endswith(ADAPTED)]  # the adapted column: .mpc_footholds
    closed = [c for c in cells if not c.method.startswith("open-loop:")]
    opened = [c for c in cells if c.method.startswith("open-loop:")]
    better = [(c, _survived(cells, c.scenario, f"open-loop:{c.method}", c.phase, c.direction)) for c in closed]
    wins = sum(1 for c, o in better if o is not None and c.survived > o)
    open_text = ", ".join(sorted({shown(c) for c in opened}))
    closed_range = f"{min(c.survived for c in closed):.1f}-{max(c.survived for c in closed):.1f} N s"
    results.claims.append(
        Claim(
            "MPC-push-map",
            "issue 4: the closed loop recovers from pushes the full-horizon open-loop plan does not survive",
            f"push map of {scenario.name} (and without its hand): the closed loop survives a larger push than its "
            f"full plan replayed open loop in {wins} of {len(better)} cells; closed loop {closed_range}, open loop "
            f"{open_text} N s",
            wins == len(better),
        )
    )
    lines = [
        f"- Closed loop survives {closed_range}; the full plans replayed open loop survive {open_text} N s. "
        f"Closed loop better in {wins}/{len(better)} cells.",
    ]
    bare = without_extra_contacts(scenario)
    hands = _extra_contacts(scenario)
    if bare is None or not hands:
        return lines
    rows = [
        "",
        "What the hand buys, largest survived push [N s] with / without it:",
        "",
        "| phase | t [s] | direction | towards the hand | " + " | ".join(f"{m} with / without" for m in methods) + " |",
        "|---|---|---|---|" + "---|" * len(methods),
    ]
    towards_gains: list[bool] = []
    claim_parts: list[str] = []
    for phase, t in push_map.times.items():
        for direction in push_map.options.directions:
            towards = any(_towards(scenario, t, position, direction) for _, position in hands)
            entries: list[str] = []
            for method in methods:
                with_hand = _survived(cells, scenario.name, method, phase, direction)
                without = _survived(cells, bare.name, method, phase, direction)
                if with_hand is None or without is None:
                    entries.append("")
                    continue
                entries.append(f"{with_hand:.1f} / {without:.1f}")
                if towards:
                    towards_gains.append(with_hand > without)
                    claim_parts.append(f"{phase} support {direction} {method} {with_hand:.1f} vs {without:.1f}")
            head = f"| {phase} | {t:g} | {direction} | {'yes' if towards else 'no'} | "
            rows.append(head + " | ".join(entries) + " |")
    where = ", ".join(f"{name} at ({p[0]:.2f}, {p[1]:.2f}) m" for name, p in hands)
    lines += rows
    lines += [
        "",
        f"The hand ({where}) can only push: *towards the hand* marks pushes within 45° of the direction from the "
        "CoM's target at the push time to the hand.",
    ]
    results.claims.append(
        Claim(
            "MPC-hand",
            "issue 4: where a hand contact is available, the push map shows what it buys",
            f"largest survived push with vs without the hand ({where}), pushes towards it: "
            + "; ".join(claim_parts)
            + " N s (all cells in the push-map table; criterion: larger with the hand for every push towards it)",
            bool(towards_gains) and all(towards_gains),
        )
    )
    return lines


def run_push_map(
    out: Path, progress: Progress, scenario: Scenario, methods: Sequence[str], options: SweepOptions
) -> PushMap:
    """The push map of ``scenario`` with ``options`` for ``methods`` (the foothold-adaptation column of aqp where
    ``options`` asks for it), its files written into ``out``."""
    progress(f"push map of {scenario.name}: bisection to {options.resolution:g} N s per cell")
    methods = tuple(m for m in options.methods if m in methods)
    footholds = tuple(m for m in options.footholds if m in methods)
    push_map = sweep(scenario, replace(options, methods=methods, footholds=footholds), progress=progress)
    push_map.write(out)
    return push_map
