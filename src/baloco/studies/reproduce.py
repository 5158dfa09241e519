"""The paper's experiments: its figures as PNG files and ``results.md``, its claims beside this run's numbers.

:func:`reproduce` runs the Section 3.3 scenarios with ``aqp`` (Figs. 2-4 and
the convergence of J1) and, when the ``fppsca`` method and its scenarios are
installed, the Section 4.3 ones (Figs. 6-8 and both methods side by side).
Every "holds?" verdict in ``results.md`` is computed from this run; nothing
is copied from the paper except the paper's own numbers.
"""

from __future__ import annotations

import json
import math
import platform
import statistics
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import __version__
from ..balance import TOLERANCE_RATIO
from ..exceptions import BalocoError
from ..methods import solve
from ..model import Scenario, load_scenario
from ..plot.figures import (
    COM_COLOR,
    REFERENCE_COLOR,
    SECOND_COLOR,
    draw_coordinates,
    draw_foot_heights,
    draw_top_view,
    finish_legend,
    new_figure,
    save_figure,
    shade_intervals,
    style,
    top_view_and_coordinates,
)
from ..trajectory import Trajectory

Progress = Callable[[str], None]

STEP2 = (1.9, 2.5)  # [s] step 2 of the walks (right foot swings), paper Section 3.3
LEFT_FOOT_Y = 0.1  # [m] lateral position of the left foot in the shipped walks (docs/scenarios.md)
SAME_CURVE = 5e-3  # [m] two CoM paths closer than this look the same at the figures' scale
SWAY_RATIO = 0.1  # the hand "removes" the sway when it leaves less than this fraction of it
MIN_SWAY = 0.01  # [m] ... of a sway of at least this much without the hand
# fppsca slacks are in units of |g| (a facet violated by s |g|): a largest slack within the check's
# tolerance counts as vanished. A quadratic penalty leaves s = dJ2/ds / (2 lambda) > 0 on active facets,
# so an absolute 1e-6 is never reached.
SLACK_ZERO = TOLERANCE_RATIO
J2_SETTLED = 1e-3  # relative change of J2 below which it has settled
HEIGHT_BAND = 0.01  # [m] "reached the reference height": within 1 cm and staying there
STAIRS_RMS = 0.03  # [m] "stairs tracked": RMS height error below a fifth of the 15 cm step
METHODS_SIMILAR = 0.02  # [m] both methods' walks "very similar": top-view paths within 2 cm (Hausdorff)
PAPER_MACHINE = "a 2.40 GHz Intel Core i7-4700MQ with RobOptim/IPOPT"


@dataclass(frozen=True)
class Claim:
    """One paper claim beside this run's measurement.

    Attributes:
        key: Short identifier, e.g. ``S3-J1-ratio``.
        paper: What the paper says.
        measured: What this run measured.
        holds: Whether the measurement supports the claim, ``None`` when not measured.
    """

    key: str
    paper: str
    measured: str
    holds: bool | None


@dataclass(frozen=True)
class Timing:
    """Wall times of repeated solves of one configuration.

    Attributes:
        label: What was solved, e.g. ``walk, 2 subproblems``.
        paper_ms: The paper's time [ms], ``None`` when it gives none.
        solver: The methods' own solve times (``solve_seconds``) [s].
        call: The whole ``baloco.solve`` call incl. building the problem and the independent check [s].
    """

    label: str
    paper_ms: float | None
    solver: list[float]
    call: list[float]

    @property
    def median_ms(self) -> float:
        """Median solver time [ms]."""
        return 1e3 * statistics.median(self.solver)


@dataclass
class Results:
    """Everything :func:`reproduce` measured, for ``results.md`` and ``results.json``."""

    claims: list[Claim] = field(default_factory=list)
    timings: list[Timing] = field(default_factory=list)
    runs: list[tuple[str, Trajectory, Scenario]] = field(default_factory=list)
    figures: list[tuple[str, str]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    observations: list[str] = field(default_factory=list)
    numbers: dict[str, Any] = field(default_factory=dict)
    sections: list[tuple[str, list[str]]] = field(default_factory=list)


def _mg(scenario: Scenario) -> float:
    return scenario.mass * float(np.linalg.norm(scenario.gravity))


def _run(
    results: Results, progress: Progress, scenario: Scenario, label: str, method: str = "aqp", **options: Any
) -> Trajectory:
    trajectory = solve(scenario, method=method, **options)
    results.runs.append((label, trajectory, scenario))
    progress(
        f"{label}: {trajectory.status.value}, {len(trajectory.iterations)} subproblems, "
        f"max residual {trajectory.max_residual / _mg(scenario):.4g} M|g|, {trajectory.solve_seconds * 1e3:.1f} ms"
    )
    return trajectory


def j1_ratio(trajectory: Trajectory, after: int = 4) -> float:
    """J1 after the first subproblem divided by J1 after ``after`` subproblems.

    The first subproblem is the alpha step on the straight-line guess, so its J1
    is the smallest J1 the initial guess admits: the conservative "initial value".
    """
    return trajectory.iterations[0].objective / trajectory.iterations[after - 1].objective


def path_distance(first: NDArray[np.float64], second: NDArray[np.float64], subdivisions: int = 20) -> float:
    """Hausdorff distance [m] between two polylines (rows are vertices).

    Points finely spaced along each polyline are measured exactly against the
    other polyline's segments.
    """

    def dense(path: NDArray[np.float64]) -> NDArray[np.float64]:
        s = np.linspace(0.0, 1.0, subdivisions, endpoint=False)[None, :, None]
        pieces = path[:-1, None, :] + s * np.diff(path, axis=0)[:, None, :]
        return np.vstack([pieces.reshape(-1, path.shape[1]), path[-1:]])

    def to_polyline(points: NDArray[np.float64], path: NDArray[np.float64]) -> NDArray[np.float64]:
        start, step = path[:-1], np.diff(path, axis=0)
        length2 = np.maximum(np.einsum("sd,sd->s", step, step), 1e-300)
        rel = points[:, None, :] - start[None, :, :]
        u = np.clip(np.einsum("psd,sd->ps", rel, step) / length2, 0.0, 1.0)
        nearest = start[None, :, :] + u[..., None] * step[None, :, :]
        return np.asarray(np.linalg.norm(points[:, None, :] - nearest, axis=2).min(axis=1))

    return float(max(to_polyline(dense(first), second).max(), to_polyline(dense(second), first).max()))


def max_y_between(trajectory: Trajectory, window: tuple[float, float]) -> float:
    """Largest CoM y [m] over the samples in the time ``window`` [s]."""
    inside = (trajectory.t >= window[0] - 1e-9) & (trajectory.t <= window[1] + 1e-9)
    return float(np.max(trajectory.com[inside, 1]))


def reference_rows(trajectory: Trajectory, scenario: Scenario) -> NDArray[np.float64] | None:
    """The reference position of every sample, from the trajectory or else the scenario, ``(K+1, 3)``."""
    if trajectory.jerk_plan is not None:
        return trajectory.jerk_plan.reference
    if scenario.reference is not None:
        return scenario.reference.at(trajectory.t)
    return None


def settling_time(t: NDArray[np.float64], error: NDArray[np.float64], band: float) -> float | None:
    """First time [s] after which ``|error|`` stays within ``band``; ``None`` if it ends outside."""
    outside = np.flatnonzero(np.abs(error) > band)
    if outside.size == 0:
        return float(t[0])
    last = int(outside[-1])
    return None if last + 1 >= len(t) else float(t[last + 1])


def converged_at(trajectory: Trajectory) -> int | None:
    """First subproblem (1-based) from which the largest slack has vanished and J2 no longer changes."""
    history = trajectory.iterations
    if not history:
        return None
    final = history[-1].objective
    for k in range(len(history)):
        later = history[k:]
        if all(h.max_violation_ratio <= SLACK_ZERO for h in later) and all(
            abs(h.objective - final) <= J2_SETTLED * abs(final) + 1e-12 for h in later
        ):
            return k + 1
    return None


def _timing(scenario: Scenario, label: str, paper_ms: float | None, repeats: int, **options: Any) -> Timing:
    solve(scenario, **options)  # warm-up: imports, caches
    solver, call = [], []
    for _ in range(repeats):
        tick = time.perf_counter()
        trajectory = solve(scenario, **options)
        call.append(time.perf_counter() - tick)
        solver.append(trajectory.solve_seconds)
    return Timing(label, paper_ms, solver, call)


def _range_ms(seconds: Sequence[float]) -> str:
    return f"{1e3 * min(seconds):.2f}\u2013{1e3 * max(seconds):.2f}"


def _yes(value: bool | None) -> str:
    return "n/a" if value is None else ("yes" if value else "**no**")


def _mm(value: float) -> str:
    return f"{value * 1e3:.1f} mm"


def _status(trajectory: Trajectory, scenario: Scenario) -> str:
    text = f"{trajectory.status.value} (max residual {trajectory.max_residual / _mg(scenario):.4g} M|g|"
    if trajectory.unbalanced_times:
        text += ", failing at t = " + ", ".join(f"{t:g}" for t in trajectory.unbalanced_times[:6])
        text += " s" if len(trajectory.unbalanced_times) <= 6 else " ... s"
    return text + ")"


# ----------------------------------------------------------------------------- figures


def _fig2(out: Path, walk2: Trajectory, walk: Scenario, median_ms: float) -> Path:
    with style():
        figure = new_figure(9.0, 4.4)
        ax = figure.add_subplot()
        draw_top_view(ax, walk2, walk, label="CoM after 2 subproblems")
        ax.set_title(f"Fig. 2 — walk, AQP, 2 subproblems ({median_ms:.2f} ms here, 95 ms in the paper)")
        finish_legend(ax, below=True)
        return save_figure(figure, out / "fig2_walk_aqp.png")


def _left_foot_inner_edge(scenario: Scenario, t: float) -> float | None:
    """Smallest y [m] of the left foot's points at time ``t``, ``None`` when it is not in contact."""
    for support in scenario.contact_points_at(t).supports:
        if support.name == "left_foot":
            return float(np.min(support.points[:, 1]))
    return None


def _fig3(
    out: Path,
    hand2: Trajectory,
    hand6: Trajectory,
    hand: Scenario,
    walk2: Trajectory,
    walk: Scenario,
    medians_ms: tuple[float, float],
) -> Path:
    with style():
        figure = new_figure(10.0, 10.5)
        grid = figure.add_gridspec(2, 1, height_ratios=[1.45, 1.0])
        top = figure.add_subplot(grid[0, 0])
        side = figure.add_subplot(grid[1, 0])
        draw_top_view(
            top, hand6, hand, label="CoM after 6 subproblems", color=SECOND_COLOR, zmp=False, linewidth=5.0, gid="com6"
        )
        draw_top_view(top, hand2, hand, label="CoM after 2 subproblems", supports=False, gid="com")
        gap = float(np.max(np.linalg.norm(hand2.com - hand6.com, axis=1)))
        top.set_title(
            f"walk-hand, top view: 2 vs 6 subproblems ({medians_ms[0]:.2f} / {medians_ms[1]:.2f} ms here, 96 / 412 ms "
            f"in the paper)\nlargest distance between the two CoM paths: {_mm(gap)}"
        )
        finish_legend(top, below=True, ncol=3)
        shade_intervals(side, [STEP2], "step 2 (right foot swings)", color="tab:orange", alpha=0.15)
        edge = _left_foot_inner_edge(walk, 0.5 * (STEP2[0] + STEP2[1]))
        if edge is not None:
            side.axhline(
                edge, color="0.45", linewidth=1.2, linestyle=":", label=f"left foot inner edge (y = {edge:+.3f} m)"
            )
        side.axhline(0.0, color="0.6", linewidth=0.8)
        side.plot(walk2.t, walk2.com[:, 1], color=COM_COLOR, linewidth=1.8, label="walk (no hand)", gid="y_walk")
        side.plot(
            hand2.t,
            hand2.com[:, 1],
            color=SECOND_COLOR,
            linewidth=1.8,
            label="walk-hand (right hand on the wall)",
            gid="y_walk_hand",
        )
        side.set_xlabel("t [s]")
        side.set_ylabel("CoM y [m]")
        side.set_title(
            f"CoM y(t), 2 subproblems — largest y in step 2: {_mm(max_y_between(walk2, STEP2))} without the hand, "
            f"{_mm(max_y_between(hand2, STEP2))} with it"
        )
        finish_legend(side, loc="upper left", ncol=1)
        figure.suptitle("Fig. 3 — walk-hand, AQP: the hand contact removes the sway to the left in step 2")
        return save_figure(figure, out / "fig3_walk_hand_aqp.png")


def _fig4(out: Path, jump2: Trajectory, jump: Scenario, median_ms: float, reach: Trajectory | None = None) -> Path:
    with style():
        figure = new_figure(13.0, 5.4)
        top, coords = top_view_and_coordinates(figure, 1.4)
        draw_top_view(top, jump2, jump, label="CoM after 2 subproblems")
        draw_coordinates(coords, jump2, label="CoM")
        if reach is not None:
            draw_coordinates(
                coords,
                reach,
                label="CoM, leg reach 0.75 m (jump-reach)",
                color="tab:green",
                linestyle="--",
                flights=False,
                gid="reach",
            )
        top.set_title("top view")
        coords[0].set_title("CoM coordinates (flight phase shaded)")
        finish_legend(top, below=True)
        finish_legend(coords[2], loc="upper left", fontsize=7.5)
        figure.suptitle(f"Fig. 4 — jump, AQP, 2 subproblems ({median_ms:.2f} ms here, 176 ms in the paper)")
        return save_figure(figure, out / "fig4_jump_aqp.png")


def _convergence(out: Path, runs: Sequence[tuple[str, Trajectory, Scenario]]) -> Path:
    with style():
        figure = new_figure(12.0, 4.6)
        left = figure.add_subplot(1, 2, 1)
        right = figure.add_subplot(1, 2, 2, sharex=left)
        colors = [COM_COLOR, SECOND_COLOR, "tab:green"]
        for (name, trajectory, _scenario), color in zip(runs, colors, strict=False):
            k = np.arange(1, len(trajectory.iterations) + 1)
            j1 = np.array([i.objective for i in trajectory.iterations])
            worst = np.array([i.max_violation_ratio for i in trajectory.iterations])
            left.semilogy(k, j1, marker="o", color=color, label=name, gid=f"j1:{name}")
            right.semilogy(k, worst, marker="o", color=color, label=name, gid=f"residual:{name}")
        first = runs[0][1]
        start = first.iterations[0].objective
        left.axhline(start / 1000, color="0.4", linestyle="--", linewidth=1.0, label=f"{runs[0][0]}: J1(1) / 1000")
        left.axvline(4, color="0.6", linestyle=":", linewidth=1.0)
        left.annotate(
            f"{runs[0][0]}: ÷{j1_ratio(first):.2g} after 4",
            xy=(4, first.iterations[3].objective),
            xytext=(5.0, first.iterations[3].objective * 3e3),
            fontsize=8,
            arrowprops={"arrowstyle": "->", "color": "0.3"},
        )
        right.axhline(TOLERANCE_RATIO, color=REFERENCE_COLOR, linestyle="--", linewidth=1.0, label="check tolerance")
        left.set_xlabel("subproblem (odd: alpha step, even: CoM step)")
        right.set_xlabel("subproblem (odd: alpha step, even: CoM step)")
        left.set_ylabel("J1 [N²]")
        right.set_ylabel("largest residual ||ε_i|| / (M|g|)")
        left.set_title("objective J1")
        right.set_title("largest balance residual")
        left.set_xticks(range(1, len(first.iterations) + 1))
        finish_legend(left, fontsize=8)
        finish_legend(right, fontsize=8)
        figure.suptitle("Convergence of the AQP method — J1 against the number of convex subproblems")
        return save_figure(figure, out / "convergence_aqp.png")


def _height_axis(ax: Any, trajectory: Trajectory, scenario: Scenario, label: str, color: str, style_: str) -> None:
    ax.plot(trajectory.t, trajectory.com[:, 2], color=color, linestyle=style_, linewidth=1.8, label=label, gid=label)
    ref = reference_rows(trajectory, scenario)
    if ref is not None:
        ax.plot(trajectory.t, ref[:, 2], color=REFERENCE_COLOR, linestyle="--", linewidth=1.3, label="reference height")


def _fig6(out: Path, fpp: Trajectory, scenario: Scenario) -> Path:
    with style():
        figure = new_figure(9.0, 4.4)
        ax = figure.add_subplot()
        draw_top_view(ax, fpp, scenario, label="CoM", reference=True)
        ax.set_title(f"Fig. 6 — fpp-walk, FPP-SCA, {len(fpp.iterations)} subproblems ({fpp.status.value})")
        finish_legend(ax, below=True)
        return save_figure(figure, out / "fig6_fpp_walk.png")


def _fig7(out: Path, walk: Trajectory, walk_scenario: Scenario, hand: Trajectory, hand_scenario: Scenario) -> Path:
    with style():
        figure = new_figure(13.0, 5.4)
        grid = figure.add_gridspec(1, 2, width_ratios=[1.25, 1.0])
        top = figure.add_subplot(grid[0, 0])
        side = figure.add_subplot(grid[0, 1])
        draw_top_view(top, hand, hand_scenario, label="CoM", reference=True)
        top.set_title(f"fpp-walk-hand, top view ({hand.status.value})")
        finish_legend(top, below=True)
        _height_axis(side, walk, walk_scenario, "CoM z, fpp-walk", "k", "-")
        _height_axis(side, hand, hand_scenario, "CoM z, fpp-walk-hand", SECOND_COLOR, "--")
        side.axhspan(0.6 - HEIGHT_BAND, 0.6 + HEIGHT_BAND, color="tab:red", alpha=0.08, label="±1 cm band")
        side.set_xlabel("t [s]")
        side.set_ylabel("CoM z [m]")
        side.set_title("CoM height: from 0.75 m down to the 0.6 m reference")
        finish_legend(side, below=True, ncol=2)
        figure.suptitle("Fig. 7 — FPP-SCA: walk with the hand (left) and the CoM height of both walks (right)")
        return save_figure(figure, out / "fig7_fpp_walk_hand.png")


def _fig8(out: Path, stairs: Trajectory, scenario: Scenario) -> Path:
    with style():
        figure = new_figure(13.0, 5.4)
        grid = figure.add_gridspec(1, 2, width_ratios=[1.25, 1.0])
        top = figure.add_subplot(grid[0, 0])
        side = figure.add_subplot(grid[0, 1])
        draw_top_view(top, stairs, scenario, label="CoM", zmp=False, reference=True)
        top.set_title(f"stairs, top view ({stairs.status.value})")
        finish_legend(top, below=True)
        draw_foot_heights(side, scenario)
        _height_axis(side, stairs, scenario, "CoM z", "k", "-")
        side.set_xlabel("t [s]")
        side.set_ylabel("z [m]")
        side.set_title("CoM height, reference and foot heights (dotted: swing)")
        finish_legend(side, below=True, ncol=2)
        figure.suptitle(
            f"Fig. 8 — stairs (2 steps of 15 cm, hand on the rail), FPP-SCA, {len(stairs.iterations)} subproblems"
        )
        return save_figure(figure, out / "fig8_stairs.png")


def _same_limits(*axes: Any) -> None:
    """Give top views the same data limits, keeping equal aspect by shrinking the boxes instead."""
    for ax in axes:
        ax.autoscale_view()
    for index in (0, 1):
        get = "get_xlim" if index == 0 else "get_ylim"
        set_ = "set_xlim" if index == 0 else "set_ylim"
        low = min(getattr(ax, get)()[0] for ax in axes)
        high = max(getattr(ax, get)()[1] for ax in axes)
        for ax in axes:
            getattr(ax, set_)(low, high)
    for ax in axes:
        ax.set_aspect("equal", adjustable="box")


def _compare(out: Path, aqp: Trajectory, walk: Scenario, fpp: Trajectory, fpp_scenario: Scenario) -> Path:
    with style():
        figure = new_figure(12.0, 11.0)
        grid = figure.add_gridspec(3, 2, height_ratios=[1.0, 1.0, 1.0])
        left = figure.add_subplot(grid[0, :])
        right = figure.add_subplot(grid[1, :])
        y_ax = figure.add_subplot(grid[2, 0])
        z_ax = figure.add_subplot(grid[2, 1], sharex=y_ax)
        draw_top_view(left, aqp, walk, label="CoM")
        left.set_title(f"AQP (Section 3) on walk, {len(aqp.iterations)} subproblems — as Fig. 2")
        draw_top_view(right, fpp, fpp_scenario, label="CoM", reference=True)
        right.set_title(f"FPP-SCA (Section 4) on fpp-walk, {len(fpp.iterations)} subproblems — as Fig. 6")
        _same_limits(left, right)
        finish_legend(left, right=True)
        finish_legend(right, right=True)
        for ax, d in ((y_ax, 1), (z_ax, 2)):
            ax.plot(aqp.t, aqp.com[:, d], color=COM_COLOR, linewidth=1.8, label="AQP, walk")
            ax.plot(fpp.t, fpp.com[:, d], color="k", linewidth=1.6, linestyle="--", label="FPP-SCA, fpp-walk")
            ax.set_xlabel("t [s]")
            ax.set_ylabel(f"CoM {'xyz'[d]} [m]")
            finish_legend(ax, fontsize=8)
        gap = float(np.max(np.linalg.norm(fpp.com[:, :2] - aqp.com[:, :2], axis=1)))
        y_ax.set_title(f"lateral sway y(t) (largest horizontal distance {_mm(gap)})")
        z_ax.set_title("height z(t) (fpp-walk starts at 0.75 m)")
        figure.suptitle("Both methods on the same 3-step walk (the paper: Figs. 2 and 6 are very similar)")
        return save_figure(figure, out / "compare_methods_walk.png")


# ----------------------------------------------------------------------------- experiments


def _section3(out: Path, results: Results, progress: Progress, repeats: int) -> tuple[Trajectory, Scenario]:
    """Section 3.3: Figs. 2-4, the convergence of J1, the timings; returns the Fig. 2 walk and its scenario."""
    walk, hand, jump = (load_scenario(n) for n in ("walk", "walk-hand", "jump"))
    walk2 = _run(results, progress, walk, "walk, aqp, 2 subproblems (Fig. 2)", subproblems=2)
    walk4 = _run(results, progress, walk, "walk, aqp, 4 subproblems", subproblems=4)
    walk6 = _run(results, progress, walk, "walk, aqp, 6 subproblems", subproblems=6)
    walk10 = _run(results, progress, walk, "walk, aqp, 10 subproblems", subproblems=10)
    _run(results, progress, walk, "walk, aqp, to tolerance (default)")
    hand2 = _run(results, progress, hand, "walk-hand, aqp, 2 subproblems (Fig. 3 blue)", subproblems=2)
    hand6 = _run(results, progress, hand, "walk-hand, aqp, 6 subproblems (Fig. 3 purple)", subproblems=6)
    hand10 = _run(results, progress, hand, "walk-hand, aqp, 10 subproblems", subproblems=10)
    _run(results, progress, hand, "walk-hand, aqp, to tolerance (default)")
    jump2 = _run(results, progress, jump, "jump, aqp, 2 subproblems (Fig. 4)", subproblems=2)
    jump10 = _run(results, progress, jump, "jump, aqp, 10 subproblems", subproblems=10)
    jump_done = _run(results, progress, jump, "jump, aqp, to tolerance (default)")

    ratios = {name: j1_ratio(t) for name, t in (("walk", walk4), ("walk-hand", hand10), ("jump", jump10))}
    results.numbers["j1_ratio_after_4"] = ratios
    results.numbers["j1_walk"] = [i.objective for i in walk10.iterations]
    results.claims.append(
        Claim(
            "S3-J1-ratio",
            "J1 more than 1000 times smaller than its initial value after 4 optimizations (walk)",
            f"walk: J1 {walk4.iterations[0].objective:.4g} N² after the first subproblem → "
            f"{walk4.iterations[3].objective:.4g} N² after 4, ratio {ratios['walk']:.3g} "
            f"(walk-hand {ratios['walk-hand']:.3g}, jump {ratios['jump']:.3g})",
            ratios["walk"] > 1000,
        )
    )
    for name, two, six, scenario in (("walk", walk2, walk6, walk), ("walk-hand", hand2, hand6, hand)):
        gap = float(np.max(np.linalg.norm(two.com - six.com, axis=1)))
        results.numbers[f"gap_2_vs_6_m:{name}"] = gap
        results.claims.append(
            Claim(
                f"S3-converged-2:{name}",
                "almost converged after the first 2 optimizations; Fig. 3: 2- and 6-step trajectories almost exactly "
                "the same",
                f"{name}: max CoM distance between the 2- and 6-subproblem trajectories {_mm(gap)} "
                f"(criterion < {_mm(SAME_CURVE)}); J1 {two.iterations[-1].objective:.3g} N² after 2 vs "
                f"{six.iterations[-1].objective:.3g} N² after 6; after 2: {_status(two, scenario)}",
                gap < SAME_CURVE,
            )
        )
    sway_walk, sway_hand = max_y_between(walk2, STEP2), max_y_between(hand2, STEP2)
    results.numbers["max_y_step2_m"] = {"walk": sway_walk, "walk-hand": sway_hand}
    results.claims.append(
        Claim(
            "S3-hand-sway",
            "the additional hand contact lets the robot avoid the sway motion to the left (step 2)",
            f"max CoM y during step 2 (t in [{STEP2[0]}, {STEP2[1]}] s, 2 subproblems): {_mm(sway_walk)} without hand, "
            f"{_mm(sway_hand)} with (criterion: sway ≥ {_mm(MIN_SWAY)} without, < {SWAY_RATIO:.0%} of it with)",
            sway_walk >= MIN_SWAY and sway_hand < SWAY_RATIO * sway_walk,
        )
    )
    g = jump.gravity
    for label, trajectory in (("2 subproblems (Fig. 4)", jump2), ("to tolerance", jump_done)):
        rows = trajectory.flight_rows
        error = float(np.max(np.linalg.norm(trajectory.com_acceleration[rows] - g, axis=1))) if rows.any() else math.nan
        results.claims.append(
            Claim(
                f"S3-jump:{label}",
                "jump-step with a 0.4 s flight phase: CoM acceleration = g in flight, dynamically balanced",
                f"jump, {label}: {int(rows.sum())} flight samples, max |a - g| = {error:.2g} m/s²; "
                f"{_status(trajectory, jump)}",
                bool(rows.any()) and error <= TOLERANCE_RATIO * float(np.linalg.norm(g)) and trajectory.is_balanced,
            )
        )
    _jump_observations(results, jump2, jump)

    progress(f"timing: {repeats} repeats per configuration after a warm-up")
    configs: list[tuple[Scenario, str, float | None, int]] = [
        (walk, "walk, 2 subproblems (Fig. 2 caption)", 95.0, 2),
        (walk, "walk, 4 subproblems (Fig. 2 text: 2 alternations = 4 QPs)", 95.0, 4),
        (hand, "walk-hand, 2 subproblems (Fig. 3 blue)", 96.0, 2),
        (hand, "walk-hand, 6 subproblems (Fig. 3 purple)", 412.0, 6),
        (jump, "jump, 2 subproblems (Fig. 4)", 176.0, 2),
    ]
    for scenario, label, paper_ms, n in configs:
        timing = _timing(scenario, label, paper_ms, repeats, subproblems=n)
        results.timings.append(timing)
        progress(f"timing {label}: median {timing.median_ms:.2f} ms")
    for timing in results.timings:
        assert timing.paper_ms is not None
        results.claims.append(
            Claim(
                f"S3-time:{timing.label}",
                f"{timing.label.split(' (')[0]}: computed in {timing.paper_ms:g} ms (on {PAPER_MACHINE})",
                f"median {timing.median_ms:.2f} ms [{_range_ms(timing.solver)}] "
                f"over N = {len(timing.solver)} on this machine (solver time; whole call incl. build and check "
                f"{1e3 * statistics.median(timing.call):.2f} ms)",
                timing.median_ms <= timing.paper_ms,
            )
        )

    progress("figures 2, 3, 4 and the convergence of J1")
    medians = {t.label.split(" (")[0]: t.median_ms for t in results.timings}
    results.figures.append(("Fig. 2", str(_fig2(out, walk2, walk, medians["walk, 2 subproblems"]).name)))
    results.figures.append(
        (
            "Fig. 3",
            str(
                _fig3(
                    out,
                    hand2,
                    hand6,
                    hand,
                    walk2,
                    walk,
                    (medians["walk-hand, 2 subproblems"], medians["walk-hand, 6 subproblems"]),
                ).name
            ),
        )
    )
    jump_reach = _run(results, progress, load_scenario("jump-reach"), "jump-reach, aqp, to tolerance (default)")
    _reach_observation(results, jump_reach, load_scenario("jump-reach"))
    figure4 = _fig4(out, jump2, jump, medians["jump, 2 subproblems"], jump_reach)
    results.figures.append(("Fig. 4", str(figure4.name)))
    convergence = [("walk", walk10, walk), ("walk-hand", hand10, hand), ("jump", jump10, jump)]
    results.figures.append(("J1 convergence", str(_convergence(out, convergence).name)))
    return walk2, walk


def _reach_observation(results: Results, trajectory: Trajectory, scenario: Scenario) -> None:
    """What the optional leg-reach limit changes in the jump, measured."""
    farthest = max(
        (
            float(np.linalg.norm(trajectory.com[i] - s.position))
            for i in range(len(trajectory.t))
            for s in scenario.contact_sets[i].supports
        ),
        default=math.nan,
    )
    z = trajectory.com[:, 2]
    results.observations.append(
        f"jump-reach (the jump with the optional contact key `reach: 0.75` on both feet): {trajectory.status.value} "
        f"after {len(trajectory.iterations)} subproblems in {trajectory.solve_seconds * 1e3:.0f} ms; the CoM crouches "
        f"to {z.min():.2f} m before the push-off and peaks at {z.max():.2f} m; the farthest CoM-to-foot-centre "
        f"distance in contact is {farthest:.3f} m."
    )


def _jump_observations(results: Results, jump2: Trajectory, jump: Scenario) -> None:
    """Physically questionable features of the jump, measured."""
    z = jump2.com[:, 2]
    apex = int(np.argmax(z))
    rows = jump2.flight_rows
    first_flight = int(np.flatnonzero(rows)[0]) if rows.any() else apex
    takeoff = first_flight - 1
    stance = jump.contact_sets[takeoff]
    above = float(z[takeoff] - np.min(stance.points[:, 2])) if stance.size else math.nan
    horizontal = float(np.min(np.linalg.norm(stance.points[:, :2] - jump2.com[takeoff, :2], axis=1)))
    results.observations.append(
        f"jump (2 subproblems): the CoM rises from {z[0]:.2f} m to {z[apex]:.2f} m at t = {jump2.t[apex]:.1f} s; "
        f"at t = {jump2.t[takeoff]:.1f} s, the last sample before the flight, it is {above:.2f} m above the stance "
        f"foot ({horizontal:.2f} m horizontally from its nearest corner). A Romeo leg is about 0.6 m long, so this "
        "take-off is out of reach: problem (8) has no kinematic (leg-length) limit, only balance, a_max and the "
        "boundary positions, and J1 alone is indifferent to how high the CoM goes. The flight itself (a = g) is exact."
    )


def _section4(
    out: Path, results: Results, progress: Progress, repeats: int, aqp_walk: Trajectory, walk: Scenario
) -> None:
    """Section 4.3 with fppsca: Figs. 6-8 and both methods on the same walk."""
    runs: dict[str, tuple[Trajectory, Scenario]] = {}
    for name in ("fpp-walk", "fpp-walk-hand", "stairs"):
        try:
            scenario = load_scenario(name)
            runs[name] = (_run(results, progress, scenario, f"{name}, fppsca (default)", method="fppsca"), scenario)
        except ImportError as exc:
            results.notes.append(f"{name}: fppsca not available ({exc}); its figures are skipped.")
        except BalocoError as exc:
            results.notes.append(f"{name}: could not be solved with fppsca ({exc}); its figures are skipped.")
    for name, (trajectory, scenario) in runs.items():
        results.claims.append(
            Claim(
                f"S4-balanced:{name}",
                "the balance constraints (12) are satisfied (projected ZMP inside the supports)",
                f"{name}: {_status(trajectory, scenario)}",
                trajectory.is_balanced,
            )
        )
        at = converged_at(trajectory)
        slacks = ", ".join(f"{i.max_violation_ratio:.2g}" for i in trajectory.iterations)
        objectives = ", ".join(f"{i.objective:.5g}" for i in trajectory.iterations)
        results.numbers[f"fppsca_converged_at:{name}"] = at
        results.claims.append(
            Claim(
                f"S4-converged:{name}",
                "5 successive QCQPs; convergence typically in fewer than 3 successions",
                f"{name}: converged at succession {at if at is not None else 'none'} of {len(trajectory.iterations)} "
                f"(largest slack ≤ {SLACK_ZERO:g}, i.e. within the check's tolerance, and J2 within {J2_SETTLED:g} "
                f"of its final value from then on); largest slack per succession: {slacks}; J2 per succession: "
                f"{objectives}; the method's own stop: {trajectory.termination.value}",
                at is not None and at < 3,
            )
        )
    for name in ("fpp-walk", "fpp-walk-hand"):
        if name not in runs:
            continue
        trajectory, scenario = runs[name]
        ref = reference_rows(trajectory, scenario)
        if ref is None:
            continue
        error = trajectory.com[:, 2] - ref[:, 2]
        settle = settling_time(trajectory.t, error, HEIGHT_BAND)
        results.numbers[f"height_final_error_m:{name}"] = float(error[-1])
        results.claims.append(
            Claim(
                f"S4-height:{name}",
                "the CoM lowers from the initial 0.75 m to the 0.6 m reference height quickly",
                f"{name}: z from {trajectory.com[0, 2]:.3f} m to {trajectory.com[-1, 2]:.3f} m (reference "
                f"{ref[-1, 2]:.3f} m), final error {_mm(abs(float(error[-1])))}; within {_mm(HEIGHT_BAND)} of the "
                f"reference from t = {'never' if settle is None else f'{settle:.1f} s'} on",
                settle is not None and abs(float(error[-1])) < HEIGHT_BAND,
            )
        )
    if "stairs" in runs:
        trajectory, scenario = runs["stairs"]
        ref = reference_rows(trajectory, scenario)
        if ref is not None:
            error = trajectory.com[:, 2] - ref[:, 2]
            rms = float(np.sqrt(np.mean(error**2)))
            results.numbers["stairs_rms_m"] = rms
            results.claims.append(
                Claim(
                    "S4-stairs",
                    "the desired height 0.6 m above the stair surfaces is tracked (Fig. 8)",
                    f"stairs: RMS height error {_mm(rms)}, max {_mm(float(np.max(np.abs(error))))}, final "
                    f"{_mm(abs(float(error[-1])))} (criterion: RMS < {_mm(STAIRS_RMS)})",
                    rms < STAIRS_RMS,
                )
            )
    if "fpp-walk" in runs:
        fpp, fpp_scenario = runs["fpp-walk"]
        gap = float(np.max(np.linalg.norm(fpp.com[:, :2] - aqp_walk.com[:, :2], axis=1)))
        shape_gap = path_distance(fpp.com[:, :2], aqp_walk.com[:, :2])
        delta = fpp.com[:, :2] - aqp_walk.com[:, :2]
        results.numbers["methods_path_distance_m"] = shape_gap
        results.claims.append(
            Claim(
                "S4-similar-to-S3",
                "the FPP-SCA walk (Fig. 6) is very similar to the AQP walk (Fig. 2)",
                f"top-view CoM paths of the AQP walk (2 subproblems) and the FPP-SCA fpp-walk: Hausdorff distance "
                f"{_mm(shape_gap)} (criterion < {_mm(METHODS_SIMILAR)}); at equal times they are up to {_mm(gap)} "
                f"apart (largest |Δx| {_mm(float(np.max(np.abs(delta[:, 0]))))}, "
                f"|Δy| {_mm(float(np.max(np.abs(delta[:, 1]))))})",
                shape_gap < METHODS_SIMILAR,
            )
        )
        timing = _timing(fpp_scenario, "fpp-walk, fppsca (default)", None, max(3, repeats // 4), method="fppsca")
        results.timings.append(timing)
        progress("figures 6 and the method comparison")
        results.figures.append(("Fig. 6", str(_fig6(out, fpp, fpp_scenario).name)))
        results.figures.append(
            ("Figs. 2 and 6 side by side", str(_compare(out, aqp_walk, walk, fpp, fpp_scenario).name))
        )
    if "fpp-walk" in runs and "fpp-walk-hand" in runs:
        progress("figure 7")
        results.figures.append(("Fig. 7", str(_fig7(out, *runs["fpp-walk"], *runs["fpp-walk-hand"]).name)))
    if "stairs" in runs:
        progress("figure 8")
        results.figures.append(("Fig. 8", str(_fig8(out, *runs["stairs"]).name)))
    for name, (trajectory, _) in runs.items():
        z = trajectory.com[:, 2]
        if np.ptp(z) > 0.5:
            results.observations.append(f"{name}: the CoM height spans {np.ptp(z):.2f} m, more than a leg allows.")


# ----------------------------------------------------------------------------- report


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _markdown(results: Results, repeats: int) -> str:
    lines = [
        "# Reproduction of Perrin, Lau, Padois (ISRR 2015) with baloco",
        "",
        f"Generated by `baloco reproduce` (baloco {__version__}) on "
        f"{datetime.now(timezone.utc).strftime('%Y-%m-%d %H:%M UTC')}, Python {platform.python_version()}, "
        f"CPU: {_cpu()}. Every *holds?* verdict is computed from this run.",
        "",
        "## Claims",
        "",
        "| id | paper says | this run measured | holds? |",
        "|---|---|---|---|",
    ]
    lines += [f"| {c.key} | {_cell(c.paper)} | {_cell(c.measured)} | {_yes(c.holds)} |" for c in results.claims]
    lines += [
        "",
        "## Timings",
        "",
        f"The paper's times were measured on {PAPER_MACHINE}. Ours are medians over N repeats on this machine after "
        f"one warm-up solve (N = {repeats} for aqp), with the range [min\u2013max]. *Solver* is the method's own time "
        "(`solve_seconds`: the convex subproblems); *call* adds building the problem and the independent balance "
        "check.",
        "",
        "| configuration | paper [ms] | solver median [ms] | solver range [ms] | call median [ms] | N |",
        "|---|---|---|---|---|---|",
    ]
    for t in results.timings:
        paper = "—" if t.paper_ms is None else f"{t.paper_ms:g}"
        lines.append(
            f"| {t.label} | {paper} | {t.median_ms:.2f} | {_range_ms(t.solver)} | "
            f"{1e3 * statistics.median(t.call):.2f} | {len(t.solver)} |"
        )
    for title, body in results.sections:
        lines += ["", f"## {title}", "", *body]
    lines += [
        "",
        "## Independent balance check of every run",
        "",
        f"Status from `baloco.check_balance` (tolerance {TOLERANCE_RATIO:g} M|g| per sample, trajectory contract).",
        "",
        "| run | status | subproblems | max residual / (M|g|) | unbalanced samples |",
        "|---|---|---|---|---|",
    ]
    for label, trajectory, scenario in results.runs:
        failing = ", ".join(f"{t:g}" for t in trajectory.unbalanced_times[:8]) or "—"
        lines.append(
            f"| {label} | {trajectory.status.value} | {len(trajectory.iterations)} | "
            f"{trajectory.max_residual / _mg(scenario):.4g} | {failing} |"
        )
    lines += ["", "## Figures", ""]
    lines += [f"- {what}: [`{name}`]({name})" for what, name in results.figures]
    if results.observations:
        lines += ["", "## Physical plausibility", ""]
        lines += [f"- {text}" for text in results.observations]
    lines += [
        "",
        "## Notes",
        "",
        "- J1's initial value is taken after the first subproblem (the alpha step on the straight-line guess): "
        "the straight line with alpha = 0 would give a larger J1 and a larger ratio.",
    ]
    lines += [f"- {text}" for text in _paper_setting_notes(results)]
    lines += [f"- {text}" for text in results.notes]
    return "\n".join(lines) + "\n"


def _paper_setting_notes(results: Results) -> list[str]:
    """What the check says of the runs at the paper's 2-subproblem setting that it does not call balanced."""
    failing = [
        (label, t, sc)
        for label, t, sc in results.runs
        if t.method == "aqp" and "2 subproblems" in label and not t.is_balanced
    ]
    if not failing:
        return []
    parts = "; ".join(
        f"{label.split(',')[0]} {t.max_residual / _mg(sc):.4g} M|g| at t = "
        + ", ".join(f"{x:g}" for x in t.unbalanced_times)
        + " s"
        for label, t, sc in failing
    )
    return [
        f"At the paper's setting of 2 subproblems the independent check finds {len(failing)} AQP run(s) not balanced, "
        f"above its {TOLERANCE_RATIO:g} M|g| tolerance: {parts}. The runs with more subproblems are in the check "
        "table; the figures show the 2-subproblem trajectories, as the paper's do."
    ]


def _json(results: Results) -> dict[str, Any]:
    return {
        "claims": [{"key": c.key, "paper": c.paper, "measured": c.measured, "holds": c.holds} for c in results.claims],
        "timings": [
            {"label": t.label, "paper_ms": t.paper_ms, "solver_seconds": t.solver, "call_seconds": t.call}
            for t in results.timings
        ],
        "runs": [
            {
                "label": label,
                "scenario": trajectory.scenario,
                "method": trajectory.method,
                "status": trajectory.status.value,
                "subproblems": len(trajectory.iterations),
                "max_residual_over_mg": trajectory.max_residual / _mg(scenario),
                "objectives": [i.objective for i in trajectory.iterations],
            }
            for label, trajectory, scenario in results.runs
        ],
        "figures": [name for _, name in results.figures],
        "numbers": results.numbers,
        "notes": results.notes,
    }


def reproduce(
    out_dir: str | Path,
    progress: Progress | None = None,
    repeats: int = 25,
    mpc: bool = True,
    push_map: bool = True,
    control_periods: Sequence[float] = (0.1, 0.05),
) -> Path:
    """Run the paper's experiments; write their figures (PNG), ``results.md`` and ``results.json`` to ``out_dir``.

    Args:
        out_dir: Folder for the outputs (created when missing).
        progress: Called with a short line per step.
        repeats: Timed solves per configuration after a warm-up (the paper's
            times are compared with their median); tests pass a small number.
        mpc: Also measure receding-horizon control (:mod:`baloco.reproduce_mpc`):
            closed-loop solve times and subproblems, a push demonstration.
        push_map: With ``mpc``, also run the push map of ``walk-hand`` (about 2 minutes).
        control_periods: With ``mpc``, the control periods [s] the walks are run at.

    Returns:
        The path of ``results.md``.
    """
    if repeats < 1:
        raise ValueError(f"repeats must be at least 1, got {repeats}")
    report: Progress = progress if progress is not None else (lambda _line: None)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    results = Results()
    start = time.perf_counter()
    aqp_walk, walk = _section3(out, results, report, repeats)
    _section4(out, results, report, repeats, aqp_walk, walk)
    if mpc:
        from .reproduce_mpc import mpc_section  # it builds on this module's Claim and Results

        mpc_section(out, results, report, control_periods, push_map)
    path = out / "results.md"
    path.write_text(_markdown(results, repeats), encoding="utf-8")
    (out / "results.json").write_text(json.dumps(_json(results), indent=1) + "\n", encoding="utf-8")
    report(f"results written to {path} ({time.perf_counter() - start:.1f} s)")
    return path
