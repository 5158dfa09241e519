"""The paper's figures (Figs. 2-4 and 6-8, the convergence of J1, both methods side by side) as PNG files."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ...balance import TOLERANCE_RATIO
from ...model import Scenario
from ...plot.figures import (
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
from ...trajectory import Trajectory
from ..runner.results import mm
from .measures import HEIGHT_BAND, STEP2, j1_ratio, left_foot_inner_edge, max_y_between, reference_rows


def fig2(out: Path, walk2: Trajectory, walk: Scenario, median_ms: float) -> Path:
    with style():
        figure = new_figure(9.0, 4.4)
        ax = figure.add_subplot()
        draw_top_view(ax, walk2, walk, label="CoM after 2 subproblems")
        ax.set_title(f"Fig. 2 — walk, AQP, 2 subproblems ({median_ms:.2f} ms here, 95 ms in the paper)")
        finish_legend(ax, below=True)
        return save_figure(figure, out / "fig2_walk_aqp.png")


def fig3(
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
            f"in the paper)\nlargest distance between the two CoM paths: {mm(gap)}"
        )
        finish_legend(top, below=True, ncol=3)
        shade_intervals(side, [STEP2], "step 2 (right foot swings)", color="tab:orange", alpha=0.15)
        edge = left_foot_inner_edge(walk, 0.5 * (STEP2[0] + STEP2[1]))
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
            f"CoM y(t), 2 subproblems — largest y in step 2: {mm(max_y_between(walk2, STEP2))} without the hand, "
            f"{mm(max_y_between(hand2, STEP2))} with it"
        )
        finish_legend(side, loc="upper left", ncol=1)
        figure.suptitle("Fig. 3 — walk-hand, AQP: the hand contact removes the sway to the left in step 2")
        return save_figure(figure, out / "fig3_walk_hand_aqp.png")


def fig4(out: Path, jump2: Trajectory, jump: Scenario, median_ms: float, reach: Trajectory | None = None) -> Path:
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


def convergence_figure(out: Path, runs: Sequence[tuple[str, Trajectory, Scenario]]) -> Path:
    with style():
        figure = new_figure(12.0, 4.6)
        left = figure.add_subplot(1, 2, 1)
        right = figure.add_subplot(1, 2, 2, sharex=left)
        colors = [COM_COLOR, SECOND_COLOR, "tab:green"]
        for (name, trajectory, _scenario), color in zip(runs, colors, strict=False):
            k = np.arange(1, len(trajectory.solver.iterations) + 1)
            j1 = np.array([i.objective for i in trajectory.solver.iterations])
            worst = np.array([i.max_violation_ratio for i in trajectory.solver.iterations])
            left.semilogy(k, j1, marker="o", color=color, label=name, gid=f"j1:{name}")
            right.semilogy(k, worst, marker="o", color=color, label=name, gid=f"residual:{name}")
        first = runs[0][1]
        start = first.solver.iterations[0].objective
        left.axhline(start / 1000, color="0.4", linestyle="--", linewidth=1.0, label=f"{runs[0][0]}: J1(1) / 1000")
        left.axvline(4, color="0.6", linestyle=":", linewidth=1.0)
        left.annotate(
            f"{runs[0][0]}: ÷{j1_ratio(first):.2g} after 4",
            xy=(4, first.solver.iterations[3].objective),
            xytext=(5.0, first.solver.iterations[3].objective * 3e3),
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
        left.set_xticks(range(1, len(first.solver.iterations) + 1))
        finish_legend(left, fontsize=8)
        finish_legend(right, fontsize=8)
        figure.suptitle("Convergence of the AQP method — J1 against the number of convex subproblems")
        return save_figure(figure, out / "convergence_aqp.png")


def _height_axis(ax: Any, trajectory: Trajectory, scenario: Scenario, label: str, color: str, style_: str) -> None:
    ax.plot(trajectory.t, trajectory.com[:, 2], color=color, linestyle=style_, linewidth=1.8, label=label, gid=label)
    ref = reference_rows(trajectory, scenario)
    if ref is not None:
        ax.plot(trajectory.t, ref[:, 2], color=REFERENCE_COLOR, linestyle="--", linewidth=1.3, label="reference height")


def fig6(out: Path, fpp: Trajectory, scenario: Scenario) -> Path:
    with style():
        figure = new_figure(9.0, 4.4)
        ax = figure.add_subplot()
        draw_top_view(ax, fpp, scenario, label="CoM", reference=True)
        ax.set_title(f"Fig. 6 — fpp-walk, FPP-SCA, {len(fpp.solver.iterations)} subproblems ({fpp.status.value})")
        finish_legend(ax, below=True)
        return save_figure(figure, out / "fig6_fpp_walk.png")


def fig7(out: Path, walk: Trajectory, walk_scenario: Scenario, hand: Trajectory, hand_scenario: Scenario) -> Path:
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


def fig8(out: Path, stairs: Trajectory, scenario: Scenario) -> Path:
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
            "Fig. 8 — stairs (2 steps of 15 cm, hand on the rail), FPP-SCA, "
            f"{len(stairs.solver.iterations)} subproblems"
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


def compare_methods(out: Path, aqp: Trajectory, walk: Scenario, fpp: Trajectory, fpp_scenario: Scenario) -> Path:
    with style():
        figure = new_figure(12.0, 11.0)
        grid = figure.add_gridspec(3, 2, height_ratios=[1.0, 1.0, 1.0])
        left = figure.add_subplot(grid[0, :])
        right = figure.add_subplot(grid[1, :])
        y_ax = figure.add_subplot(grid[2, 0])
        z_ax = figure.add_subplot(grid[2, 1], sharex=y_ax)
        draw_top_view(left, aqp, walk, label="CoM")
        left.set_title(f"AQP (Section 3) on walk, {len(aqp.solver.iterations)} subproblems — as Fig. 2")
        draw_top_view(right, fpp, fpp_scenario, label="CoM", reference=True)
        right.set_title(f"FPP-SCA (Section 4) on fpp-walk, {len(fpp.solver.iterations)} subproblems — as Fig. 6")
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
        y_ax.set_title(f"lateral sway y(t) (largest horizontal distance {mm(gap)})")
        z_ax.set_title("height z(t) (fpp-walk starts at 0.75 m)")
        figure.suptitle("Both methods on the same 3-step walk (the paper: Figs. 2 and 6 are very similar)")
        return save_figure(figure, out / "compare_methods_walk.png")
