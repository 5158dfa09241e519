"""Figures of planned CoM trajectories: top view with the projected ZMP and the supports, coordinates over time.

Everything draws on :class:`matplotlib.figure.Figure` objects (Agg canvas, no
pyplot global state), so it runs headless and from several threads. The
building blocks (:func:`draw_top_view`, :func:`draw_coordinates`, ...) are
public so that :mod:`baloco.studies` can compose the paper's figures;
:func:`plot_trajectory` is the one-call figure of ``baloco plot``. They live in
:mod:`~baloco.plot.style`, :mod:`~baloco.plot.footprints` and :mod:`~baloco.plot.views`
and are re-exported here.

Lines carry a ``gid`` naming what they show (``com``, ``zmp``, ``reference``,
``unbalanced``, ``open_loop``, ``com_x`` ...), so that tests and scripts can
find the data behind a figure.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..balance.placement import placement
from ..control.records import before_fall
from ..model import Scenario
from ..trajectory import Trajectory
from .footprints import (
    Footprint,
    draw_footprints,
    flight_intervals,
    footprints,
    needs_side_view,
    support_heights,
    zmp_points,
)
from .style import (
    COM_COLOR,
    DPI,
    FALL_COLOR,
    FLIGHT_COLOR,
    FOOT_EDGE,
    FOOT_FILL,
    HAND_COLOR,
    REFERENCE_COLOR,
    SECOND_COLOR,
    STEADY_HALF_SPAN,
    STEADY_RANGE,
    STYLE,
    UNBALANCED_COLOR,
    ZMP_COLOR,
    finish_legend,
    new_figure,
    save_figure,
    shade_intervals,
    steady_limits,
    style,
)
from .views import (
    draw_coordinates,
    draw_fall,
    draw_foot_heights,
    draw_pushes,
    draw_side_view,
    draw_top_view,
    top_view_and_coordinates,
)

__all__ = [
    "COM_COLOR",
    "DPI",
    "FALL_COLOR",
    "FLIGHT_COLOR",
    "FOOT_EDGE",
    "FOOT_FILL",
    "HAND_COLOR",
    "REFERENCE_COLOR",
    "SECOND_COLOR",
    "STEADY_HALF_SPAN",
    "STEADY_RANGE",
    "STYLE",
    "UNBALANCED_COLOR",
    "ZMP_COLOR",
    "Footprint",
    "describe",
    "draw_coordinates",
    "draw_fall",
    "draw_foot_heights",
    "draw_footprints",
    "draw_pushes",
    "draw_side_view",
    "draw_top_view",
    "finish_legend",
    "flight_intervals",
    "footprints",
    "needs_side_view",
    "new_figure",
    "plot_trajectory",
    "save_figure",
    "shade_intervals",
    "steady_limits",
    "style",
    "support_heights",
    "top_view_and_coordinates",
    "zmp_points",
]


def describe(trajectory: Trajectory) -> str:
    """One-line summary: scenario, method, subproblems (per period for a closed loop) and the verdict."""
    closed = trajectory.details.closed_loop
    if closed is not None and len(closed.subproblems):
        fate = f"fell at {closed.fall_time:g} s" if closed.fell and closed.fall_time is not None else "did not fall"
        return (
            f"{trajectory.scenario} — closed loop, {closed.method}, median {np.median(closed.subproblems):g} "
            f"subproblems per period — {fate}"
        )
    return (
        f"{trajectory.scenario} — {trajectory.method}, {len(trajectory.solver.iterations)} subproblems — "
        f"{trajectory.status.value.replace('_', ' ')}"
    )


def plot_trajectory(
    trajectory: Trajectory,
    scenario: Scenario | None = None,
    out: str | Path | None = None,
    closed_loop_of: Trajectory | None = None,
) -> Figure:
    """Top view of the CoM with the projected ZMP and supports beside x, y, z against time.

    Args:
        trajectory: The trajectory to draw.
        scenario: Its scenario, for exact support shapes, normals and ground heights, where and when the
            trajectory made them (:func:`baloco.balance.placement`); without it they are read from the
            trajectory's contact points.
        out: PNG file to write, if any.
        closed_loop_of: The open-loop plan of a closed-loop ``trajectory``, drawn thin and dashed.
    """
    if scenario is not None:
        scenario = placement(scenario, trajectory).scenario
    side_view = needs_side_view(trajectory, scenario)
    whole = trajectory
    trajectory = before_fall(trajectory)
    with style():
        figure = new_figure(13.0, 8.2 if side_view else 5.6)
        top, coords = top_view_and_coordinates(figure, 1.55, side_view)
        closed = closed_loop_of is not None or trajectory.details.closed_loop is not None
        draw_top_view(top, trajectory, scenario, label="CoM (closed loop)" if closed else "CoM")
        draw_coordinates(coords, trajectory, label="CoM (closed loop)" if closed else "CoM")
        draw_fall(top, coords, whole)
        if closed_loop_of is not None:
            draw_top_view(
                top,
                closed_loop_of,
                scenario,
                label="open-loop plan",
                color="0.2",
                zmp=False,
                supports=False,
                unbalanced=False,
                linewidth=0.9,
                linestyle="--",
                gid="open_loop",
            )
            draw_coordinates(
                coords,
                closed_loop_of,
                label="open-loop plan",
                color="0.2",
                linestyle="--",
                linewidth=0.9,
                reference=False,
                flights=False,
                gid="open_loop",
            )
            draw_pushes(top, trajectory)
            for ax in coords:
                draw_pushes(ax, trajectory, time_axis=True)
        top.set_title("top view")
        coords[0].set_title("CoM coordinates")
        if side_view:
            spec = top.get_subplotspec()
            assert spec is not None
            side = figure.add_subplot(spec.get_gridspec()[3, :])
            draw_side_view(side, trajectory, scenario)
            side.set_title("side view (x-z): contacts at their heights")
            finish_legend(side, fontsize=7.5, loc="best")
        finish_legend(top, below=True)
        finish_legend(coords[0], fontsize=7.5, loc="best")
        figure.suptitle(describe(trajectory) + (" (closed loop)" if closed else ""))
        if out is not None:
            save_figure(figure, out)
    return figure
