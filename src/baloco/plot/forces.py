"""The contact forces of a trajectory against time: each contact's norm and vertical component [N]."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..trajectory import Trajectory
from .style import finish_legend, new_figure, save_figure, short_name, style

WEIGHT_COLOR = "0.35"


def plot_forces(trajectory: Trajectory, out: str | Path | None = None) -> Figure:
    """Each contact's force norm (top) and vertical component (bottom) against time, with the weight M |g|.

    The lines carry the gid ``norm:NAME`` and ``vertical:NAME``; the weight line ``weight``.
    A sample holds the force over the interval that starts there, so the lines are drawn as steps.
    """
    table = trajectory.contact_force_table()
    times = trajectory.t[: len(trajectory.com_acceleration)]  # [s] one per acceleration row
    weight = trajectory.mass * float(np.linalg.norm(trajectory.gravity))  # [N]
    with style():
        figure = new_figure(9.0, 5.6)
        norm_axes, vertical_axes = figure.subplots(2, 1, sharex=True)
        for name, force in table.items():
            (line,) = norm_axes.step(times, np.linalg.norm(force, axis=1), where="post", label=short_name(name))
            line.set_gid(f"norm:{name}")
            (line,) = vertical_axes.step(times, force[:, 2], where="post", label=short_name(name))
            line.set_gid(f"vertical:{name}")
        for axes in (norm_axes, vertical_axes):
            reference = axes.axhline(weight, color=WEIGHT_COLOR, linestyle="--", linewidth=1.0, label="weight M |g|")
            reference.set_gid("weight")
        norm_axes.set_ylabel("|f| [N]")
        vertical_axes.set_ylabel("f_z [N]")
        vertical_axes.set_xlabel("t [s]")
        norm_axes.set_title(f"{trajectory.scenario} — {trajectory.method}: contact forces")
        finish_legend(norm_axes, right=True)
        finish_legend(vertical_axes, right=True)
        if out is not None:
            save_figure(figure, out)
    return figure
