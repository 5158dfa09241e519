"""The viewer's scene: terrain, contacts, CoM paths, forces, ZMP, pushes and falls as plain JSON-ready data.

Everything the page draws is computed here, in Python, from the scenario and
the trajectories; the page's JavaScript only places it. Numbers are rounded to
:data:`DIGITS` decimals (0.1 mm, 0.1 N) to keep the file small.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..balance import ZMP_MAX_TILT, ground_height, projected_zmp
from ..balance.placement import placement
from ..control.records import before_fall, fall, push_rows, pushes
from ..model import Box, Scenario, Support
from ..model.contacts import make_support, surface_kind
from ..trajectory import Trajectory

DIGITS = 4
RAISED = 0.01  # [m] a horizontal surface this far above the ground is a step, not the ground
FORCE_SCALE_WEIGHT = 0.5  # [m] arrow length of a force equal to the robot's weight M |g|
PATH_COLORS = ("#1f77b4", "#9467bd", "#17becf", "#8c564b", "#7f7f7f")
MARKER_COLORS = ("#ff7f0e", "#e377c2", "#bcbd22", "#2ca02c", "#000000")
COLORS = {
    "foot": "#c8a165",
    "hand": "#6fbf73",
    "inactive": "#ece6dc",
    "normal": "#444444",
    "cone": "#4fa3d1",
    "force": "#2ca02c",
    "zmp": "#d62aa0",
    "failing": "#ff0000",
    "push": "#111111",
    "fall": "#b00000",
    "block": "#d9d4cc",
    "rail": "#8c8c8c",
    "background": "#ffffff",
}


@dataclass(frozen=True)
class Overlay:
    """A trajectory to draw and how to name it.

    Attributes:
        trajectory: The trajectory.
        label: Its legend text, e.g. ``open-loop plan`` or ``closed loop``.
    """

    trajectory: Trajectory
    label: str


def _direction(normal: NDArray[np.float64]) -> str:
    axis = int(np.argmax(np.abs(normal)))
    if abs(normal[axis]) > 0.99:
        return f"{'+' if normal[axis] > 0 else '-'}{'xyz'[axis]}"
    return "(" + ", ".join(f"{v:.2f}" for v in normal) + ")"


def ground_level(scenario: Scenario) -> float:
    """Height of the ground [m]: z = 0, or the lowest horizontal support when one is lower (the viewer draws
    raised feet on blocks down to it)."""
    heights = [
        float(support.points[:, 2].min())
        for contact in scenario.contacts
        for phase in contact.phases
        if surface_kind(contact.name, (support := make_support(contact, phase)).normal) == "ground"
    ]
    return min([0.0, *heights])


def support_label(support: Support, ground: float = 0.0) -> str:
    """A support's label: its name, what it rests on (a horizontal surface above the ``ground`` height [m] is a
    step), its height and, unless horizontal, its normal."""
    surface = surface_kind(support.name, support.normal)
    if surface == "ground" and float(support.points[:, 2].min()) > ground + RAISED:
        surface = "step"
    text = f"{support.name.replace('_', ' ')} on {'the ' if surface == 'ground' else 'a '}{surface}"
    text += f", z = {support.position[2]:.2f} m"
    if surface not in ("ground", "step"):
        text += f", normal {_direction(support.normal)}"
    return text


def _r(values: Any) -> Any:
    """Rounded nested lists; NaN becomes ``None``."""
    array = np.asarray(values, dtype=float)
    rounded = np.round(array, DIGITS)
    listed = rounded.tolist()
    if not np.isnan(array).any():
        return listed
    return _nan_to_none(listed)


def _nan_to_none(value: Any) -> Any:
    if isinstance(value, list):
        return [_nan_to_none(v) for v in value]
    return None if isinstance(value, float) and math.isnan(value) else value


def supports(scenario: Scenario) -> list[dict[str, Any]]:
    """One entry per contact phase: geometry, friction, label and when it is active."""
    out = []
    ground = ground_level(scenario)
    for contact in scenario.contacts:
        for phase in contact.phases:
            support = make_support(contact, phase)
            end = scenario.duration if phase.end is None else phase.end
            hand = support.kind == "point" or support.normal[2] < 0.9
            out.append(
                {
                    "name": support.name,
                    "kind": support.kind,
                    "role": "hand" if hand else "foot",
                    "label": support_label(support, ground),
                    "position": _r(support.position),
                    "normal": _r(support.normal),
                    "points": _r(support.points),
                    "friction": support.friction,
                    "start": phase.start,
                    "end": end,
                }
            )
    return out


def terrain(scenario: Scenario) -> list[dict[str, Any]]:
    """One entry per solid of the scenario's terrain, named by its key (``terrain[i]``): a box's centre, size,
    yaw and eight corners (:meth:`~baloco.model.Box.corners`), a cylinder's ends and radius."""
    out: list[dict[str, Any]] = []
    for i, solid in enumerate(scenario.terrain):
        if isinstance(solid, Box):
            entry = {"kind": "box", "center": _r(solid.center), "size": _r(solid.size), "yaw": solid.yaw}
            entry["corners"] = _r(solid.corners())
        else:
            entry = {"kind": "cylinder", "from": _r(solid.start), "to": _r(solid.end), "radius": solid.radius}
        out.append({"name": f"terrain[{i}]", **entry})
    return out


def contact_forces(trajectory: Trajectory) -> list[list[list[float]]]:
    """Per acceleration row, each contact point's force on the robot f_j = alpha_j (x - c_j) [N],
    as ``[cx, cy, cz, fx, fy, fz]``; points with zero force are left out."""
    rows = []
    for i, (points, alpha) in enumerate(zip(trajectory.contact_points, trajectory.alpha, strict=True)):
        force = alpha[:, None] * (trajectory.com[i][None, :] - points)
        keep = alpha > 0
        rows.append(_r(np.hstack([points[keep], force[keep]])))
    return rows


def zmp_rows(scenario: Scenario, trajectory: Trajectory) -> NDArray[np.float64]:
    """Projected ZMP (eq. 10) of each acceleration row on its ground plane, ``(rows, 3)``; NaN where undefined,
    tilted past :data:`~baloco.balance.ZMP_MAX_TILT`, or in a row where a push acted."""
    rows = len(trajectory.com_acceleration)
    out = np.full((rows, 3), np.nan)
    pushed = push_rows(trajectory)
    for i, contacts in enumerate(scenario.contact_sets[:rows]):
        height = ground_height(contacts)
        if height is None or pushed[i]:
            continue
        out[i] = projected_zmp(
            trajectory.com[i], trajectory.com_acceleration[i], trajectory.gravity, height, max_tilt=ZMP_MAX_TILT
        )[0]
    return out


def _at(trajectory: Trajectory, t: float) -> NDArray[np.float64]:
    return np.array([np.interp(t, trajectory.t, trajectory.com[:, d]) for d in range(3)])


def overlay(scenario: Scenario, item: Overlay, index: int) -> dict[str, Any]:
    """The drawing data of one trajectory (up to its fall)."""
    tr = before_fall(item.trajectory)
    fell = fall(tr)
    return {
        "label": item.label,
        "method": tr.method,
        "status": tr.status.value,
        "task": None if tr.task is None else tr.task.to_dict(),
        "color": PATH_COLORS[index % len(PATH_COLORS)],
        "marker": MARKER_COLORS[index % len(MARKER_COLORS)],
        "dt": tr.dt,
        "t": _r(tr.t),
        "com": _r(tr.com),
        "forces": contact_forces(tr),
        "zmp": _r(zmp_rows(placement(scenario, tr).scenario, tr)),
        "failing": [[float(t), *_r(_at(tr, t))] for t in tr.verdict.unbalanced_times],
        "pushes": [{"time": p.time, "impulse": _r(p.impulse), "at": _r(_at(tr, p.time))} for p in pushes(tr)],
        "fall": None if fell is None else {"time": fell.time, "reason": fell.reason, "at": _r(_at(tr, fell.time))},
    }


def scene(scenario: Scenario, overlays: Sequence[Overlay], title: str = "") -> dict[str, Any]:
    """The whole scene of the page, as JSON-ready data; the supports are where and when the first
    trajectory made them (its ``contact_positions`` and ``contact_times``, :func:`baloco.balance.placement`)."""
    made = placement(scenario, overlays[0].trajectory).scenario if overlays else scenario
    weight = scenario.mass * float(np.linalg.norm(scenario.gravity))
    return {
        "format": "baloco-view/1",
        "title": title or f"baloco — {scenario.name}",
        "scenario": scenario.name,
        "duration": max([scenario.duration, *(float(o.trajectory.t[-1]) for o in overlays)]),
        "dt": scenario.dt,
        "weight": weight,
        "force_scale": FORCE_SCALE_WEIGHT / weight,
        "colors": COLORS,
        "terrain": terrain(scenario),
        "supports": supports(made),
        "trajectories": [overlay(scenario, item, k) for k, item in enumerate(overlays)],
        "robot": None,
    }
