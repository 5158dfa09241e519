"""Figures of planned CoM trajectories: top view with the projected ZMP and the supports, coordinates over time.

Everything draws on :class:`matplotlib.figure.Figure` objects (Agg canvas, no
pyplot global state), so it runs headless and from several threads. The
building blocks (:func:`draw_top_view`, :func:`draw_coordinates`, ...) are
public so that :mod:`baloco.studies` can compose the paper's figures;
:func:`plot_trajectory` is the one-call figure of ``baloco plot``.

Lines carry a ``gid`` naming what they show (``com``, ``zmp``, ``reference``,
``unbalanced``, ``open_loop``, ``com_x`` ...), so that tests and scripts can
find the data behind a figure.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.container import BarContainer
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon
from numpy.typing import NDArray
from scipy.spatial import ConvexHull, QhullError

from ..balance import GROUND_NORMAL_MIN_Z, ZMP_MAX_TILT, ground_height, projected_zmp
from ..control.records import before_fall, fall, push_rows, pushes, reference_rows
from ..model import Scenario
from ..model.contacts import ContactSet, surface_kind
from ..trajectory import Trajectory

DPI = 150
COM_COLOR = "tab:blue"
ZMP_COLOR = "tab:red"
SECOND_COLOR = "tab:purple"
REFERENCE_COLOR = "tab:red"
UNBALANCED_COLOR = "darkorange"
HAND_COLOR = "tab:green"
FOOT_FILL = "0.88"
FOOT_EDGE = "0.45"
FLIGHT_COLOR = "0.80"
FALL_COLOR = "tab:red"
STEADY_RANGE = 1e-6  # [m] a coordinate varying less than this is drawn as constant
STEADY_HALF_SPAN = 0.05  # [m] half height of the axis of a constant coordinate
STYLE: dict[Any, Any] = {
    "font.size": 10,
    "axes.titlesize": 11,
    "axes.labelsize": 10,
    "legend.fontsize": 8.5,
    "xtick.labelsize": 9,
    "ytick.labelsize": 9,
    "figure.titlesize": 12,
    "axes.grid": True,
    "grid.alpha": 0.3,
}


@contextmanager
def style() -> Iterator[None]:
    """The house style (font sizes, grid) for figures built inside the block."""
    with matplotlib.rc_context(STYLE):
        yield


def new_figure(width: float, height: float) -> Figure:
    """A figure of ``width`` x ``height`` inches with constrained layout and an Agg canvas."""
    figure = Figure(figsize=(width, height), dpi=DPI, layout="constrained")
    FigureCanvasAgg(figure)
    return figure


def save_figure(figure: Figure, out: str | Path) -> Path:
    """Write ``figure`` as a PNG at :data:`DPI` and return its path."""
    path = Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=DPI, format="png")
    return path


@dataclass
class Footprint:
    """Where one contact touched the environment at one place, and when.

    Attributes:
        name: Contact name, e.g. ``left_foot``.
        points: Its contact points [m], ``(n, 3)``.
        normal: Unit surface normal, ``None`` when unknown (trajectory file only).
        intervals: Time intervals [s] during which it was active.
    """

    name: str
    points: NDArray[np.float64]
    normal: NDArray[np.float64] | None
    intervals: list[tuple[float, float]] = field(default_factory=list)

    @property
    def is_area(self) -> bool:
        """Whether the points span an area in the top view (a foot), not a point or an edge."""
        return len(self.points) >= 3 and _xy_outline(self.points) is not None

    @property
    def height(self) -> float:
        """Mean height of the points [m]."""
        return float(np.mean(self.points[:, 2]))

    @property
    def is_ground(self) -> bool:
        """Whether it is a support on a horizontal surface, where eq. 10 is meaningful."""
        if self.normal is not None:
            return bool(self.normal[2] >= GROUND_NORMAL_MIN_Z)
        return self.is_area and float(np.ptp(self.points[:, 2])) < 1e-9


def _xy_outline(points: NDArray[np.float64]) -> NDArray[np.float64] | None:
    """Convex outline of the points' top view, counter-clockwise, or ``None`` when degenerate."""
    xy = points[:, :2]
    if len(xy) < 3:
        return None
    try:
        hull = ConvexHull(xy)
    except QhullError:
        return None
    if hull.volume < 1e-10:
        return None
    return np.asarray(xy[hull.vertices])


def _row_groups(points: NDArray[np.float64], names: Sequence[str]) -> dict[str, NDArray[np.float64]]:
    groups: dict[str, list[int]] = {}
    for index, name in enumerate(names):
        groups.setdefault(name, []).append(index)
    return {name: points[idx] for name, idx in groups.items()}


def footprints(trajectory: Trajectory, scenario: Scenario | None = None) -> list[Footprint]:
    """Every contact's places and active intervals, from ``scenario`` when given, else from the trajectory's rows."""
    dt = trajectory.dt
    rows: list[tuple[float, dict[str, tuple[NDArray[np.float64], NDArray[np.float64] | None]]]] = []
    if scenario is not None:
        for t, contact_set in zip(scenario.times, scenario.contact_sets, strict=True):
            rows.append((float(t), {s.name: (s.points, s.normal) for s in contact_set.supports}))
    else:
        for t, pts, names in zip(trajectory.t, trajectory.contact_points, trajectory.contact_names, strict=False):
            rows.append((float(t), {n: (p, None) for n, p in _row_groups(pts, names).items()}))
    horizon = float(trajectory.t[-1])
    found: dict[tuple[str, bytes], Footprint] = {}
    last_seen: dict[tuple[str, bytes], float] = {}
    for t, groups in rows:
        for name, (pts, normal) in groups.items():
            key = (name, np.round(pts, 9).tobytes())
            if key not in found:
                found[key] = Footprint(name, np.array(pts), None if normal is None else np.array(normal))
            footprint = found[key]
            if key in last_seen and math.isclose(last_seen[key] + dt, t, abs_tol=1e-6):
                start, _ = footprint.intervals[-1]
                footprint.intervals[-1] = (start, t)
            else:
                footprint.intervals.append((t, t))
            last_seen[key] = t
    for footprint in found.values():
        footprint.intervals = [
            (a, b if math.isclose(b, horizon, abs_tol=1e-6) else b + dt) for a, b in footprint.intervals
        ]
    return list(found.values())


def _sets(trajectory: Trajectory, scenario: Scenario | None) -> list[ContactSet] | None:
    if scenario is None:
        return None
    return list(scenario.contact_sets[: len(trajectory.com_acceleration)])


def support_heights(trajectory: Trajectory, scenario: Scenario | None = None) -> NDArray[np.float64]:
    """Height [m] of the ground plane of each acceleration row: the lowest ground support's, NaN without one.

    Ground supports are those on horizontal surfaces (normal within about 25
    degrees of z, or without a scenario: areas with all points at one height);
    hands on walls do not count.
    """
    rows = len(trajectory.com_acceleration)
    heights = np.full(rows, np.nan)
    sets = _sets(trajectory, scenario)
    for i in range(rows):
        if sets is not None:
            height = ground_height(sets[i])
            ground = [] if height is None else [height]
        else:
            groups = _row_groups(trajectory.contact_points[i], trajectory.contact_names[i])
            ground = [float(p[:, 2].min()) for p in groups.values() if Footprint("", p, None).is_ground]
        if ground:
            heights[i] = min(ground)
    return heights


def zmp_points(trajectory: Trajectory, scenario: Scenario | None = None) -> NDArray[np.float64]:
    """Projected ZMP of eq. 10 of each acceleration row on its ground plane, ``(rows, 3)``; NaN rows where undefined,
    where g - a is tilted past :data:`~baloco.balance.ZMP_MAX_TILT`, or where a push acted (closed loop)."""
    rows = len(trajectory.com_acceleration)
    heights = support_heights(trajectory, scenario)
    pushed = push_rows(trajectory)
    out = np.full((rows, 3), np.nan)
    for i in range(rows):
        if math.isfinite(heights[i]) and not pushed[i]:
            out[i] = projected_zmp(
                trajectory.com[i],
                trajectory.com_acceleration[i],
                trajectory.gravity,
                float(heights[i]),
                max_tilt=ZMP_MAX_TILT,
            )[0]
    return out


def flight_intervals(trajectory: Trajectory) -> list[tuple[float, float]]:
    """Time intervals [s] with no active contact, from the trajectory's rows."""
    out: list[tuple[float, float]] = []
    dt = trajectory.dt
    for t, flight in zip(trajectory.t, trajectory.flight_rows, strict=False):
        if not flight:
            continue
        if out and math.isclose(out[-1][1], float(t), abs_tol=1e-6):
            out[-1] = (out[-1][0], float(t) + dt)
        else:
            out.append((float(t), float(t) + dt))
    return out


def _interval_text(intervals: Sequence[tuple[float, float]]) -> str:
    return ", ".join(f"{a:.1f}\u2013{b:.1f} s" for a, b in intervals)


def _short(name: str) -> str:
    return name.replace("_", " ")


def draw_footprints(ax: Axes, prints: Sequence[Footprint], annotate: bool = True) -> None:
    """Feet as light grey polygons (one per phase), hands and point contacts as labelled markers."""
    foot_labelled = hand_labelled = False
    for fp in prints:
        outline = _xy_outline(fp.points) if len(fp.points) >= 3 else None
        if outline is not None:
            patch = Polygon(
                outline,
                closed=True,
                facecolor=FOOT_FILL,
                edgecolor=FOOT_EDGE,
                linewidth=1.0,
                zorder=1,
                label=None if foot_labelled else "foot support (one per phase)",
            )
            patch.set_gid(f"support:{fp.name}")
            ax.add_patch(patch)
            foot_labelled = True
            if annotate:
                # inside the rectangle, along its outer edge (away from y = 0), where the CoM and ZMP rarely go
                centre = outline.mean(axis=0)
                side = 1.0 if centre[1] >= 0 else -1.0
                edge = outline[:, 1].max() if side > 0 else outline[:, 1].min()
                height = f", z = {fp.height:.2f} m" if abs(fp.height) > 1e-6 else ""
                ax.text(
                    centre[0],
                    edge - side * 0.008,
                    f"{_short(fp.name)}{height}\n{_interval_text(fp.intervals)}",
                    ha="center",
                    va="top" if side > 0 else "bottom",
                    fontsize=7,
                    color="0.3",
                    zorder=2,
                )
            continue
        centre = fp.points.mean(axis=0)
        ax.plot(
            [centre[0]],
            [centre[1]],
            marker="*",
            markersize=14,
            color=HAND_COLOR,
            markeredgecolor="k",
            linestyle="none",
            zorder=5,
            gid=f"point_contact:{fp.name}",
            label=None if hand_labelled else "hand / point contact",
        )
        hand_labelled = True
        if fp.normal is not None and np.linalg.norm(fp.normal[:2]) > 0.3:
            # trace of the wall the point rests on: a segment across the normal, just behind the contact
            n_xy = fp.normal[:2] / np.linalg.norm(fp.normal[:2])
            along = np.array([-n_xy[1], n_xy[0]])
            behind = centre[:2] - 0.012 * n_xy
            ends = np.array([behind - 0.12 * along, behind + 0.12 * along])
            ends = ends[np.argsort(ends[:, 0])]
            surface = surface_kind(fp.name, fp.normal)
            ax.plot(
                ends[:, 0],
                ends[:, 1],
                color="0.25",
                linewidth=3,
                solid_capstyle="butt",
                zorder=4,
                gid=f"surface:{surface}",
            )
            ax.text(ends[0, 0], ends[0, 1], f"{surface} ", fontsize=7, color="0.25", va="center", ha="right")
        if annotate:
            ax.annotate(
                f"{_short(fp.name)} (z = {centre[2]:.2f} m)\n{_interval_text(fp.intervals)}",
                xy=(centre[0], centre[1]),
                xytext=(10, 8),
                textcoords="offset points",
                fontsize=7.5,
                color="darkgreen",
                zorder=6,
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
    if unbalanced and trajectory.unbalanced_times:
        rows = [round(t / trajectory.dt) for t in trajectory.unbalanced_times]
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


def shade_intervals(
    ax: Axes, intervals: Sequence[tuple[float, float]], label: str, color: str = FLIGHT_COLOR, alpha: float = 0.5
) -> None:
    """Shade time intervals on a time axis; one legend entry."""
    for k, (a, b) in enumerate(intervals):
        span = ax.axvspan(a, b, color=color, alpha=alpha, linewidth=0, label=label if k == 0 else None, zorder=0)
        span.set_gid(f"span:{label}")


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


def steady_limits(ax: Axes) -> None:
    """No offset notation on the y axis, and a coordinate constant up to rounding (all lines within
    :data:`STEADY_RANGE`) drawn on a fixed span about its value instead of auto-scaled noise."""
    ax.ticklabel_format(axis="y", useOffset=False)
    values = [np.asarray(line.get_ydata(), dtype=float) for line in ax.get_lines()]
    finite = np.concatenate([v[np.isfinite(v)] for v in values]) if values else np.zeros(0)
    if finite.size and float(np.ptp(finite)) < STEADY_RANGE:
        centre = float(np.mean(finite))
        ax.set_ylim(centre - STEADY_HALF_SPAN, centre + STEADY_HALF_SPAN)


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
                label=f"{_short(contact.name)} height",
                gid=f"foot_height:{contact.name}",
            )
            previous = (end, z)


def _shows_nothing(handle: Any) -> bool:
    """Whether a legend handle is a bar series whose bars all have zero (or no) height."""
    if not isinstance(handle, BarContainer):
        return False
    heights = np.array([bar.get_height() for bar in handle.patches], dtype=float)
    return bool(np.all(~np.isfinite(heights) | (np.abs(heights) < 1e-12)))


def _dedupe_legend(ax: Axes, **kwargs: Any) -> None:
    handles, labels = ax.get_legend_handles_labels()
    seen: dict[str, Any] = {}
    for handle, text in zip(handles, labels, strict=True):
        if not _shows_nothing(handle):
            seen.setdefault(text, handle)
    if seen:
        ax.legend(list(seen.values()), list(seen.keys()), **kwargs)


def finish_legend(ax: Axes, below: bool = False, ncol: int = 3, right: bool = False, **kwargs: Any) -> None:
    """A legend without duplicate entries nor bar series of zero height; under the axes when ``below``, beside them
    when ``right``."""
    if right:
        _dedupe_legend(ax, loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False, **kwargs)
    elif below:
        _dedupe_legend(ax, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=ncol, frameon=False, **kwargs)
    else:
        _dedupe_legend(ax, **kwargs)


def describe(trajectory: Trajectory) -> str:
    """One-line summary: scenario, method, subproblems and the check's verdict."""
    return (
        f"{trajectory.scenario} — {trajectory.method}, {len(trajectory.iterations)} subproblems — "
        f"{trajectory.status.value.replace('_', ' ')}"
    )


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


def needs_side_view(trajectory: Trajectory, scenario: Scenario | None = None) -> bool:
    """Whether the contacts are not all at one height, so that a side view shows something the top view hides."""
    heights = [fp.points[:, 2] for fp in footprints(trajectory, scenario)]
    return bool(heights) and float(np.ptp(np.concatenate(heights))) > 1e-6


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
            f"{_short(fp.name)}, {text}",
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


def plot_trajectory(
    trajectory: Trajectory,
    scenario: Scenario | None = None,
    out: str | Path | None = None,
    closed_loop_of: Trajectory | None = None,
) -> Figure:
    """Top view of the CoM with the projected ZMP and supports beside x, y, z against time.

    Args:
        trajectory: The trajectory to draw.
        scenario: Its scenario, for exact support shapes, normals and ground heights;
            without it they are read from the trajectory's contact points.
        out: PNG file to write, if any.
        closed_loop_of: The open-loop plan of a closed-loop ``trajectory``, drawn thin and dashed.
    """
    side_view = needs_side_view(trajectory, scenario)
    whole = trajectory
    trajectory = before_fall(trajectory)
    with style():
        figure = new_figure(13.0, 8.2 if side_view else 5.6)
        top, coords = top_view_and_coordinates(figure, 1.55, side_view)
        closed = closed_loop_of is not None or trajectory.closed_loop is not None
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
