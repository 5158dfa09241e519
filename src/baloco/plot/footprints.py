"""Where and when the contacts touched, the projected ZMP and flight phases of a trajectory, and their top view."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from matplotlib.axes import Axes
from matplotlib.patches import Polygon
from numpy.typing import NDArray
from scipy.spatial import ConvexHull, QhullError

from ..balance import GROUND_NORMAL_MIN_Z, ZMP_MAX_TILT, ground_height, projected_zmp
from ..control.records import push_rows
from ..model import Scenario
from ..model.contacts import ContactSet, surface_kind
from ..trajectory import Trajectory
from .style import FOOT_EDGE, FOOT_FILL, HAND_COLOR, short_name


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
                    f"{short_name(fp.name)}{height}\n{_interval_text(fp.intervals)}",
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
                f"{short_name(fp.name)} (z = {centre[2]:.2f} m)\n{_interval_text(fp.intervals)}",
                xy=(centre[0], centre[1]),
                xytext=(10, 8),
                textcoords="offset points",
                fontsize=7.5,
                color="darkgreen",
                zorder=6,
            )


def needs_side_view(trajectory: Trajectory, scenario: Scenario | None = None) -> bool:
    """Whether the contacts are not all at one height, so that a side view shows something the top view hides."""
    heights = [fp.points[:, 2] for fp in footprints(trajectory, scenario)]
    return bool(heights) and float(np.ptp(np.concatenate(heights))) > 1e-6
