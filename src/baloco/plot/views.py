"""Axes of a trajectory: top view (x-y), coordinates against time, side view (x-z), pushes, falls, foot heights."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from ..balance import GROUND_NORMAL_MIN_Z
from ..control.records import before_fall, fall, pushes, reference_rows
from ..model import Scenario
from ..trajectory import Trajectory
from .footprints import draw_footprints, flight_intervals, footprints, zmp_points
from .style import (
    COM_COLOR,
    FALL_COLOR,
    FOOT_EDGE,
    FOOT_FILL,
    HAND_COLOR,
    REFERENCE_COLOR,
    UNBALANCED_COLOR,
    ZMP_COLOR,
    shade_intervals,
    short_name,
    steady_limits,
)


def draw_top_view(
    ax: Axes,
    trajectory: Trajectory,
    scenario: Scenario | None = None,
    *,
    label: str = "CoM",
    color: str = COM_COLOR,
    zmp: bool = True,
    supports: bool = True,
    unbalanced: bool = True,
    linewidth: float = 1.8,
    linestyle: str = "-",
    gid: str = "com",
    reference: bool = False,
) -> Line2D:
    """Top view (x-y) of the CoM path, optionally with the projected ZMP, the supports, the unbalanced samples
    and the reference of a jerk plan (``jerk_plan.reference``)."""
    if supports:
        draw_footprints(ax, footprints(trajectory, scenario))
    ref_rows = reference_rows(trajectory) if reference else None
    if ref_rows is not None:
        ax.plot(
            ref_rows[:, 0],
            ref_rows[:, 1],
            color=REFERENCE_COLOR,
            linestyle="--",
            linewidth=0.9,
            alpha=0.7,
            label="reference",
            zorder=3,
            gid="reference",
        )
    (line,) = ax.plot(
        trajectory.com[:, 0],
        trajectory.com[:, 1],
        color=color,
        linewidth=linewidth,
        linestyle=linestyle,
        marker="o",
        markersize=2.2,
        label=label,
        zorder=4,
        gid=gid,
    )
    in_flight = np.zeros(len(trajectory.com), dtype=bool)
    in_flight[: len(trajectory.flight_rows)] = trajectory.flight_rows
    if in_flight.any():
        ax.plot(
            trajectory.com[in_flight, 0],
            trajectory.com[in_flight, 1],
            linestyle="none",
            marker="o",
            markersize=6,
            markerfacecolor="white",
            markeredgecolor=color,
            label="CoM in flight (no contact)",
            zorder=5,
            gid="flight" if gid == "com" else f"flight:{gid}",
        )
    if zmp:
        points = zmp_points(trajectory, scenario)
        ax.plot(
            points[:, 0],
            points[:, 1],
            color=ZMP_COLOR,
            linewidth=1.0,
            marker=".",
            markersize=3.5,
            label="projected ZMP (eq. 10)",
            zorder=3,
            gid="zmp" if gid == "com" else f"zmp:{gid}",
        )
    if unbalanced and trajectory.verdict.unbalanced_times:
        rows = [round(t / trajectory.dt) for t in trajectory.verdict.unbalanced_times]
        ax.plot(
            trajectory.com[rows, 0],
            trajectory.com[rows, 1],
            linestyle="none",
            marker="X",
            markersize=9,
            color=UNBALANCED_COLOR,
            markeredgecolor="k",
            label=f"unbalanced sample ({len(rows)}), residual > 1e-3 M|g|",
            zorder=6,
            gid="unbalanced" if gid == "com" else f"unbalanced:{gid}",
        )
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    return line


def draw_pushes(ax: Axes, trajectory: Trajectory, time_axis: bool = False) -> None:
    """Pushes of a closed-loop run (``closed_loop.pushes``) as arrows at the CoM, or as time marks."""
    marks = pushes(trajectory)
    if not marks:
        return
    impulses = np.array([p.impulse for p in marks], dtype=float).reshape(-1, 3)
    biggest = float(np.max(np.linalg.norm(impulses[:, :2], axis=1))) or 1.0
    for k, push in enumerate(marks):
        t = push.time
        if time_axis:
            ax.axvline(t, color="k", linewidth=0.8, linestyle=":", label="push" if k == 0 else None)
            continue
        at = np.array([np.interp(t, trajectory.t, trajectory.com[:, d]) for d in range(2)])
        arrow = impulses[k, :2] / biggest * 0.1
        ax.annotate(
            "",
            xy=(at[0] + arrow[0], at[1] + arrow[1]),
            xytext=(at[0], at[1]),
            arrowprops={"arrowstyle": "-|>", "color": "k", "linewidth": 1.5},
            zorder=7,
        )
        ax.text(
            at[0] + arrow[0],
            at[1] + arrow[1],
            f" push {np.linalg.norm(impulses[k]):.2g} N·s\n t = {t:.2f} s",
            fontsize=7,
            zorder=7,
            bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "none", "pad": 1.0},
        )


def draw_coordinates(
    axes: Sequence[Axes],
    trajectory: Trajectory,
    *,
    label: str = "CoM",
    color: str = COM_COLOR,
    linestyle: str = "-",
    linewidth: float = 1.6,
    reference: bool = True,
    flights: bool = True,
    gid: str = "com",
) -> None:
    """x, y and z of the CoM against time on three axes, the reference dashed when the trajectory has one."""
    ref_rows = reference_rows(trajectory) if reference else None
    for d, ax in enumerate(axes):
        if flights:
            shade_intervals(ax, flight_intervals(trajectory), "flight")
        ax.plot(
            trajectory.t,
            trajectory.com[:, d],
            color=color,
            linestyle=linestyle,
            linewidth=linewidth,
            label=label,
            gid=f"{gid}_{'xyz'[d]}",
        )
        if ref_rows is not None:
            ax.plot(
                trajectory.t[: len(ref_rows)],
                ref_rows[:, d],
                color=REFERENCE_COLOR,
                linestyle="--",
                linewidth=1.2,
                label="reference",
                gid=f"reference_{'xyz'[d]}",
            )
        ax.set_ylabel(f"{'xyz'[d]} [m]")
        steady_limits(ax)
    axes[-1].set_xlabel("t [s]")


def draw_foot_heights(ax: Axes, scenario: Scenario) -> None:
    """Height of each foot against time from its phases: solid while in contact, dotted while it swings."""
    colors = ["tab:blue", "tab:cyan", "tab:olive", "tab:brown"]
    feet = [c for c in scenario.contacts if c.shape.kind != "point" and c.normal[2] >= GROUND_NORMAL_MIN_Z]
    for k, contact in enumerate(feet):
        color = colors[k % len(colors)]
        width = 4.5 - 2.0 * (k % 2)  # alternate widths so that feet at the same height both show
        previous: tuple[float, float] | None = None
        for phase in contact.phases:
            end = scenario.duration if phase.end is None else phase.end
            z = float(phase.position[2])
            if previous is not None:
                ax.plot([previous[0], phase.start], [previous[1], z], color=color, linestyle=":", linewidth=1.2)
            ax.plot(
                [phase.start, end],
                [z, z],
                color=color,
                linewidth=width,
                solid_capstyle="butt",
                label=f"{short_name(contact.name)} height",
                gid=f"foot_height:{contact.name}",
            )
            previous = (end, z)


def top_view_and_coordinates(figure: Figure, width_ratio: float, side_view: bool = False) -> tuple[Axes, list[Axes]]:
    """A top-view axes on the left and x, y, z axes sharing time on the right (``width_ratio`` : 1); with
    ``side_view``, a fourth grid row across the figure is left free for it (``gridspec[3, :]``)."""
    if side_view:
        grid = figure.add_gridspec(4, 2, width_ratios=[width_ratio, 1.0], height_ratios=[1.0, 1.0, 1.0, 1.5])
    else:
        grid = figure.add_gridspec(3, 2, width_ratios=[width_ratio, 1.0])
    top = figure.add_subplot(grid[:3, 0])
    first = figure.add_subplot(grid[0, 1])
    coords = [first, figure.add_subplot(grid[1, 1], sharex=first), figure.add_subplot(grid[2, 1], sharex=first)]
    for ax in coords[:-1]:
        ax.tick_params(labelbottom=False)
    return top, coords


def draw_fall(top: Axes, coords: Sequence[Axes], trajectory: Trajectory) -> None:
    """Where and when a closed loop fell: a marker at its last drawn CoM on the top view, a line on the time axes."""
    fell = fall(trajectory)
    if fell is None:
        return
    drawn = before_fall(trajectory)
    at = drawn.com[-1]
    label = f"fell at t = {fell.time:.2f} s"
    top.plot(
        [at[0]], [at[1]], marker="X", markersize=12, color=FALL_COLOR, markeredgecolor="k", linestyle="none",
        label=label, zorder=8, gid="fall",
    )  # fmt: skip
    for ax in coords:
        ax.axvline(fell.time, color=FALL_COLOR, linewidth=1.2, label=label, gid="fall_time")


def draw_side_view(ax: Axes, trajectory: Trajectory, scenario: Scenario | None = None) -> None:
    """Side view (x-z) of the CoM path and of the contacts at their heights: feet as steps from z = 0 up to
    their soles, hands and points as markers, each labelled with its height."""
    labelled: set[str] = set()
    for fp in footprints(trajectory, scenario):
        x, z = fp.points[:, 0], fp.points[:, 2]
        text = f"z = {fp.height:.2f} m"
        if fp.is_area:
            left, right, top = float(x.min()), float(x.max()), float(z.max())
            ax.fill_between(
                [left, right], [min(0.0, top)] * 2, [top] * 2, color=FOOT_FILL, edgecolor=FOOT_EDGE, zorder=1,
                label=None if "foot" in labelled else "foot support at its height",
            )  # fmt: skip
            ax.plot([left, right], [top, top], color=FOOT_EDGE, linewidth=2.0, zorder=2, gid=f"side_support:{fp.name}")
            ax.text((left + right) / 2, top + 0.01, text, ha="center", va="bottom", fontsize=7, color="0.3")
            labelled.add("foot")
            continue
        ax.plot(
            x, z, marker="*", markersize=12, color=HAND_COLOR, markeredgecolor="k", linestyle="none", zorder=5,
            gid=f"side_support:{fp.name}", label=None if "hand" in labelled else "hand / point contact",
        )  # fmt: skip
        ax.annotate(
            f"{short_name(fp.name)}, {text}",
            xy=(float(x.mean()), float(z.mean())),
            xytext=(8, 6),
            textcoords="offset points",
            fontsize=7,
            color="darkgreen",
        )
        labelled.add("hand")
    drawn = before_fall(trajectory)
    ax.plot(drawn.com[:, 0], drawn.com[:, 2], color=COM_COLOR, linewidth=1.8, marker="o", markersize=2, label="CoM",
            zorder=4, gid="side_com")  # fmt: skip
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
