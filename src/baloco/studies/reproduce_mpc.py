"""Receding-horizon control in ``baloco reproduce``: closed-loop benchmarks, a push demonstration, the push map.

Issue 4's "numbers users will ask for", measured in the run: per-period solve
time and subproblems of :func:`baloco.mpc.run` on the walks (warm- and
cold-started, at each control period asked for), whether the robot fell, the
independent check of the closed-loop file, the distance to the full-horizon
plan; one push that the closed loop survives and the full plan replayed open
loop does not; and the push map of :mod:`baloco.pushsweep` on ``walk-hand``.
Every verdict is computed here; see docs/mpc.md for the controller and plant.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..balance import check_balance
from ..control import mpc
from ..control.mpc import ClosedLoop, MpcOptions
from ..control.plant import Disturbances, Push
from ..methods import METHODS
from ..model import Scenario, load_scenario
from ..plot.figures import finish_legend, plot_trajectory, save_figure, style
from ..trajectory import Trajectory
from .pushsweep import DIRECTIONS, Cell, PushMap, SweepOptions, push_times, sweep, without_extra_contacts
from .reproduce import Claim, Progress, Results

HORIZON = 1.6  # [s] window length H of issue 4
SCENARIOS = ("walk", "walk-hand")
# [m] "close to the full plan": the CoM stays within half a foot's width (0.1045 m) of it
CLOSE_TO_PLAN = 0.05
DEMO_SCENARIO = "walk-hand"
DEMO_DIRECTION = "right"  # towards the wall the hand is on
DEMO_IMPULSE = 20.0  # [N s]: a 0.55 m/s lateral CoM velocity jump on 36.66 kg
REPLAY_COLOR = "tab:brown"
SETTLE = 1.0  # [s] the pushed closed loop runs past the end, so that a fall the end would hide is seen
# the map's cells re-run with the same seed to show it is reproducible
RERUN_METHOD = "aqp"
RERUN_DIRECTION = "right"
RERUN_PHASE = "single"


@dataclass(frozen=True)
class ClosedLoopRun:
    """One undisturbed closed-loop run, measured.

    Attributes:
        dt: Control period [s] (the scenario resampled to it).
        scenario: Scenario name.
        method: Planning method of the windows.
        warm_start: Whether windows started from the previous plan shifted.
        solve_seconds: Wall time of each period's solve [s].
        subproblems: Convex subproblems of each period.
        fell: Whether the fall criterion was met.
        fall_time: When [s], ``None`` if never.
        balanced: Verdict of ``check_balance`` on the closed-loop trajectory.
        max_residual_over_mg: Its largest residual / (M|g|).
        plans_balanced: Window plans that passed the check.
        closeness: Largest distance of the plant's CoM to the full-horizon plan [m].
        open_loop_fell: Whether the full plan replayed open loop (no push) fell.
    """

    dt: float
    scenario: str
    method: str
    warm_start: bool
    solve_seconds: list[float]
    subproblems: list[int]
    fell: bool
    fall_time: float | None
    balanced: bool
    max_residual_over_mg: float
    plans_balanced: int
    closeness: float
    open_loop_fell: bool

    @property
    def periods(self) -> int:
        """Control periods run."""
        return len(self.solve_seconds)

    @property
    def solve_ms(self) -> tuple[float, float, float]:
        """Median, 99th percentile (linear interpolation) and largest solve time per period [ms]."""
        ms = 1e3 * np.array(self.solve_seconds)
        return float(np.median(ms)), float(np.percentile(ms, 99)), float(np.max(ms))

    @property
    def over_period(self) -> int:
        """Periods whose solve took longer than the control period."""
        return int(np.sum(np.array(self.solve_seconds) > self.dt))

    @property
    def median_subproblems(self) -> float:
        """Median subproblems per period."""
        return float(np.median(self.subproblems))

    @property
    def label(self) -> str:
        """``walk aqp dt 0.1 warm``."""
        return f"{self.scenario} {self.method} dt {self.dt:g} {'warm' if self.warm_start else 'cold'}"


def resampled(scenario: Scenario, dt: float) -> Scenario:
    """``scenario`` with control period ``dt`` (docs/mpc.md: ``dataclasses.replace``)."""
    return scenario if math.isclose(scenario.dt, dt) else replace(scenario, dt=dt)


def _mg(scenario: Scenario) -> float:
    return scenario.mass * float(np.linalg.norm(scenario.gravity))


def measure_run(
    scenario: Scenario, method: str, warm_start: bool, plan: Trajectory, open_loop_fell: bool
) -> ClosedLoopRun:
    """Run ``scenario`` undisturbed in closed loop at H = :data:`HORIZON` and measure it."""
    closed = mpc.run(scenario, MpcOptions(method=method, horizon=HORIZON, warm_start=warm_start))
    report = check_balance(scenario, closed.trajectory())
    return ClosedLoopRun(
        dt=scenario.dt,
        scenario=scenario.name,
        method=method,
        warm_start=warm_start,
        solve_seconds=closed.solve_seconds.tolist(),
        subproblems=closed.subproblems.tolist(),
        fell=closed.fell,
        fall_time=closed.fall_time,
        balanced=report.balanced,
        max_residual_over_mg=report.max_residual / _mg(scenario),
        plans_balanced=sum(1 for p in closed.periods if p.plan is not None and p.plan.balanced),
        closeness=mpc.closeness(closed, plan),
        open_loop_fell=open_loop_fell,
    )


def undisturbed_runs(
    progress: Progress, methods: Sequence[str], control_periods: Sequence[float]
) -> list[ClosedLoopRun]:
    """Every scenario of :data:`SCENARIOS` x method x control period, warm- and cold-started."""
    runs: list[ClosedLoopRun] = []
    for dt in control_periods:
        for name in SCENARIOS:
            scenario = resampled(load_scenario(name), dt)
            for method in methods:
                plan = mpc.full_plan(scenario, method)
                open_loop_fell = mpc.replay(scenario, plan).fell
                for warm in (True, False):
                    run = measure_run(scenario, method, warm, plan, open_loop_fell)
                    runs.append(run)
                    median, p99, largest = run.solve_ms
                    progress(
                        f"mpc {run.label}: {'fell' if run.fell else 'no fall'}, "
                        f"{'balanced' if run.balanced else 'not balanced'}, solve {median:.1f}/{p99:.1f}/{largest:.1f} "
                        f"ms, {run.median_subproblems:g} subproblems median, {run.closeness * 1e3:.1f} mm from the plan"
                    )
    return runs


# ----------------------------------------------------------------------------- claims and tables


def _pairs(runs: Sequence[ClosedLoopRun]) -> list[tuple[ClosedLoopRun, ClosedLoopRun]]:
    """(warm, cold) runs of the same dt, scenario and method."""
    cold = {(r.dt, r.scenario, r.method): r for r in runs if not r.warm_start}
    return [
        (r, cold[(r.dt, r.scenario, r.method)]) for r in runs if r.warm_start and (r.dt, r.scenario, r.method) in cold
    ]


def _undisturbed_claims(results: Results, runs: Sequence[ClosedLoopRun]) -> None:
    for dt in dict.fromkeys(r.dt for r in runs):
        at = [r for r in runs if r.dt == dt]
        warm = [r for r in at if r.warm_start]
        expected = {r.scenario: round(load_scenario(r.scenario).duration / dt) for r in at}
        results.claims.append(
            Claim(
                f"MPC-undisturbed:dt={dt:g}",
                "issue 4: with no disturbance the closed loop walks the built-in scenarios to the end without "
                "falling, balanced at every period",
                f"H = {HORIZON:g} s, control period {dt:g} s: "
                + "; ".join(
                    f"{r.label}: {r.periods}/{expected[r.scenario]} periods, "
                    f"{'**fell** at ' + format(r.fall_time, '.2f') + ' s' if r.fell else 'no fall'}, closed-loop file "
                    f"{'balanced' if r.balanced else 'not balanced'} (check_balance, max residual "
                    f"{r.max_residual_over_mg:.2g} M|g|)"
                    for r in at
                ),
                all(not r.fell and r.balanced and r.periods == expected[r.scenario] for r in at),
            )
        )
        results.claims.append(
            Claim(
                f"MPC-close:dt={dt:g}",
                "issue 4: the undisturbed closed loop stays close to the full-horizon plan (say how close)",
                "largest distance between the plant's CoM at the samples and the full-horizon plan of the same "
                "method on the same 1 cm-shrunk feet (mpc.full_plan): "
                + ", ".join(f"{r.label} {r.closeness * 1e3:.1f} mm" for r in at)
                + f" (criterion: warm-started runs, the controller's default, within {CLOSE_TO_PLAN * 1e3:.0f} mm, "
                "half a foot's width)",
                all(r.closeness < CLOSE_TO_PLAN for r in warm),
            )
        )
        pairs = _pairs(at)
        results.claims.append(
            Claim(
                f"MPC-warm-start:dt={dt:g}",
                "issue 4: warm-started from the previous plan shifted by one period, few subproblems per period "
                "suffice (measure how few)",
                "subproblems per period, median (mean, max), warm vs cold start: "
                + "; ".join(
                    f"{w.scenario} {w.method} {w.median_subproblems:g} ({np.mean(w.subproblems):.1f}, "
                    f"{max(w.subproblems)}) vs {c.median_subproblems:g} ({np.mean(c.subproblems):.1f}, "
                    f"{max(c.subproblems)})"
                    for w, c in pairs
                )
                + " (criterion: fewer with warm start, median, in every pair)",
                bool(pairs) and all(w.median_subproblems < c.median_subproblems for w, c in pairs),
            )
        )
        results.claims.append(
            Claim(
                f"MPC-solve-time:dt={dt:g}",
                "issue 4: per-period solve time (median, p99, max) against the control period",
                "warm-started, median / p99 / max [ms]: "
                + "; ".join(
                    "{} {} {:.1f} / {:.1f} / {:.1f}, {} of {} periods over {:g} ms".format(
                        r.scenario, r.method, *r.solve_ms, r.over_period, r.periods, dt * 1e3
                    )
                    for r in warm
                )
                + " (criterion: median below the control period; benchmark on this machine, not a test)",
                all(r.solve_ms[0] < 1e3 * dt for r in warm),
            )
        )


def _fmt_subproblems(run: ClosedLoopRun) -> str:
    return f"{run.median_subproblems:g} ({np.mean(run.subproblems):.1f}, {max(run.subproblems)})"


def _runs_table(runs: Sequence[ClosedLoopRun]) -> list[str]:
    lines = [
        "| dt [s] | scenario | method | warm start | solve per period median / p99 / max [ms] | periods over dt | "
        "subproblems per period median (mean, max) | fell | closed-loop file (check_balance) | window plans balanced | "
        "max CoM distance to full plan [mm] | full plan replayed open loop, no push |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in runs:
        median, p99, largest = r.solve_ms
        check = f"{'balanced' if r.balanced else 'not balanced'} ({r.max_residual_over_mg:.2g} M\\|g\\|)"
        cells = [
            f"{r.dt:g}",
            r.scenario,
            r.method,
            "yes" if r.warm_start else "no",
            f"{median:.1f} / {p99:.1f} / {largest:.1f}",
            f"{r.over_period}/{r.periods}",
            _fmt_subproblems(r),
            f"**yes** ({r.fall_time:.2f} s)" if r.fell else "no",
            check,
            f"{r.plans_balanced}/{r.periods}",
            f"{r.closeness * 1e3:.1f}",
            "falls" if r.open_loop_fell else "survives",
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


# ----------------------------------------------------------------------------- push demonstration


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


def _outcome(result: ClosedLoop) -> str:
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
        closed = mpc.run(scenario, MpcOptions(method=method, horizon=HORIZON, settle=SETTLE), disturbances)
        opened = mpc.replay(scenario, plan, disturbances)
        unpushed = mpc.replay(scenario, plan).fell
        outcomes.append(PushOutcome(method, push, closed, opened, unpushed, plan))
        progress(f"push demo {scenario.name} {method}: closed loop {_outcome(closed)}, open loop {_outcome(opened)}")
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
        unbalanced = closed.unbalanced_times
        push_period = round(math.floor(push.time / scenario.dt + 1e-9) * scenario.dt, 9)
        figure.suptitle(
            f"{scenario.name}, {outcome.method}, H = {HORIZON:g} s: pushed {np.linalg.norm(push.impulse):g} N·s "
            f"{DEMO_DIRECTION} (towards the wall) at t = {push.time:g} s in single support — closed loop "
            f"{_outcome(outcome.closed)}, full plan replayed open loop {_outcome(replayed)}"
            + (
                f"\n(closed loop unbalanced at t = {', '.join(f'{u:g}' for u in unbalanced)} s"
                + (": the push period, an external impulse acted)" if unbalanced == [push_period] else ")")
                if unbalanced
                else ""
            ),
            fontsize=10,
        )
        return save_figure(figure, out / f"mpc_push_{scenario.name.replace('-', '_')}.png")


def _push_claim(results: Results, scenario: Scenario, outcomes: Sequence[PushOutcome]) -> None:
    push = outcomes[0].push
    parts = []
    for o in outcomes:
        deviation = float(np.max(np.linalg.norm(o.closed.true_com[: len(o.plan.com)] - o.plan.com, axis=1)))
        parts.append(
            f"{o.method}: closed loop {_outcome(o.closed)} (up to {deviation * 1e3:.0f} mm from the plan); its full "
            f"plan replayed open loop {_outcome(o.open_loop)} (unpushed it "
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


# ----------------------------------------------------------------------------- push map


def _key(cell: Cell) -> tuple[str, str, str, str]:
    return cell.scenario, cell.method, cell.phase, cell.direction


def rerun_options(options: SweepOptions, times: dict[str, float]) -> SweepOptions:
    """One method, one direction, one phase of ``options``: the cells re-run to show the map reproducible."""
    return replace(
        options, methods=(RERUN_METHOD,), directions=(RERUN_DIRECTION,), times={RERUN_PHASE: times[RERUN_PHASE]}
    )


def _shown(cell: Cell) -> str:
    """A cell's largest survived push as the map's table shows it [N s]."""
    if cell.fallen is None:
        return f">= {cell.survived:.1f}"
    return f"< {cell.fallen:.1f}" if cell.survived == 0 else f"{cell.survived:.1f}"


def _reproducible_claim(results: Results, progress: Progress, scenario: Scenario, full: PushMap | None) -> None:
    """Re-run part of the map with the same seed and compare every probe.

    Without a map, a coarse sweep of ``walk`` (one method, one direction, one
    phase) is run twice instead.
    """
    if full is not None:
        options = rerun_options(full.options, full.times)
        methods = (RERUN_METHOD, f"open-loop:{RERUN_METHOD}")
        first = [
            c for c in full.cells if c.method in methods and c.direction == RERUN_DIRECTION and c.phase == RERUN_PHASE
        ]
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
            + ", ".join(f"{c.scenario} {c.method} {_shown(c)} N s" for c in second)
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


def _push_map_summary(results: Results, scenario: Scenario, push_map: PushMap, methods: Sequence[str]) -> list[str]:
    """Claims on the map and the lines under its table."""
    cells = push_map.cells
    closed = [c for c in cells if not c.method.startswith("open-loop:")]
    opened = [c for c in cells if c.method.startswith("open-loop:")]
    better = [(c, _survived(cells, c.scenario, f"open-loop:{c.method}", c.phase, c.direction)) for c in closed]
    wins = sum(1 for c, o in better if o is not None and c.survived > o)
    open_text = ", ".join(sorted({_shown(c) for c in opened}))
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
            shown = []
            for method in methods:
                with_hand = _survived(cells, scenario.name, method, phase, direction)
                without = _survived(cells, bare.name, method, phase, direction)
                if with_hand is None or without is None:
                    shown.append("")
                    continue
                shown.append(f"{with_hand:.1f} / {without:.1f}")
                if towards:
                    towards_gains.append(with_hand > without)
                    claim_parts.append(f"{phase} support {direction} {method} {with_hand:.1f} vs {without:.1f}")
            rows.append(f"| {phase} | {t:g} | {direction} | {'yes' if towards else 'no'} | " + " | ".join(shown) + " |")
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


def run_push_map(out: Path, progress: Progress, scenario: Scenario, methods: Sequence[str]) -> PushMap:
    """The push map of ``scenario`` (default options), its files written into ``out``."""
    progress(f"push map of {scenario.name} (bisection per cell, about 2 minutes)")
    push_map = sweep(scenario, SweepOptions(methods=tuple(methods)), progress=progress)
    push_map.write(out)
    return push_map


# ----------------------------------------------------------------------------- the section


def mpc_section(
    out: Path,
    results: Results,
    progress: Progress,
    control_periods: Sequence[float] = (0.1, 0.05),
    push_map: bool = True,
) -> None:
    """Add the receding-horizon control claims, tables, figures and numbers to ``results``."""
    methods = tuple(METHODS)
    if "fppsca" not in methods:
        results.notes.append("Receding-horizon control: fppsca is not available, only aqp was run.")
    runs = undisturbed_runs(progress, methods, control_periods)
    _undisturbed_claims(results, runs)
    scenario, outcomes = push_outcomes(progress, methods)
    _push_claim(results, scenario, outcomes)
    figure = push_figure(out, scenario, outcomes[0])
    results.figures.append((f"push recovery, {scenario.name}, {outcomes[0].method}", figure.name))
    mapped = run_push_map(out, progress, scenario, methods) if push_map else None
    _reproducible_claim(results, progress, scenario, mapped)

    lines = [
        f"H = {HORIZON:g} s, control period = the scenario's dt (walks resampled with `dataclasses.replace` for other "
        "periods), plant = point mass with contact forces only from usable points, 10 fine steps per period, "
        "feet shrunk by 1 cm in every window and in the full plan (docs/mpc.md). Undisturbed runs; solve time is the "
        "method's wall time per period on this machine (p99: 99th percentile, linear interpolation over the "
        "periods); max CoM distance is between the plant's CoM at the samples and the full-horizon plan of the "
        "same method (`mpc.full_plan`).",
        "",
        *_runs_table(runs),
        "",
        f"### Push demonstration ({scenario.name})",
        "",
        "| method | push | closed loop | full plan replayed open loop | same plan replayed, no push |",
        "|---|---|---|---|---|",
    ]
    for o in outcomes:
        lines.append(
            f"| {o.method} | {np.linalg.norm(o.push.impulse):g} N s {DEMO_DIRECTION} at t = {o.push.time:g} s | "
            f"{_outcome(o.closed)} | {_outcome(o.open_loop)} | {'falls' if o.open_loop_fell_unpushed else 'survives'} |"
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
            *_push_map_summary(results, scenario, mapped, methods),
        ]
        results.figures.append((f"push recovery map, {mapped.scenario}", f"{stem}.png"))
    else:
        results.notes.append("Push map skipped (`push_map=False`); `baloco push-sweep walk-hand` makes it.")
    results.sections.append(("Receding-horizon control (mpc)", lines))
    results.numbers["mpc"] = {
        "horizon": HORIZON,
        "runs": [asdict(r) for r in runs],
        "push_demo": [o.to_dict() for o in outcomes],
        "push_map": None if mapped is None else f"push-map-{mapped.scenario}.json",
    }
