"""Side view of a robot at key frames of a whole-body motion, drawn from the model (needs the ``robot`` extra).

Each key frame is a stick figure: a segment from every joint to its parent, in the x-z plane, with the CoM and
the soles of the contacts in contact. Lines carry a ``gid`` (``skeleton``, ``com``, ``contact``, ``com_plan``).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from numpy.typing import NDArray

from ..files import write_file
from ..model import Scenario
from ..robot.execute import WholeBody

DPI = 150


def key_frames(scenario: Scenario, count: int = 6) -> list[int]:
    """Sample indices worth drawing: the first and last, and where a contact is made or broken, thinned to
    ``count`` (evenly spaced when there are fewer events)."""
    times = scenario.times
    events = {0, len(times) - 1}
    for contact in scenario.contacts:
        for phase in contact.phases:
            for t in (phase.start, phase.end):
                if t is not None and 0.0 < t < scenario.duration:
                    events.add(int(np.argmin(np.abs(times - t))))
    ordered = sorted(events)
    if len(ordered) < count:
        ordered = sorted(set(ordered) | {round(float(v)) for v in np.linspace(0, len(times) - 1, count)})
    picks = np.linspace(0, len(ordered) - 1, min(count, len(ordered)))
    return [ordered[round(float(p))] for p in picks]


def _skeleton(whole: WholeBody, q: NDArray[np.float64]) -> tuple[list[NDArray[np.float64]], NDArray[np.float64]]:
    model = whole.robot.model
    data = model.createData()
    com = np.asarray(pin.centerOfMass(model, data, q), dtype=float)
    pin.updateFramePlacements(model, data)
    segments = []
    for joint in range(2, model.njoints):
        parent = model.parents[joint]
        segments.append(np.array([data.oMi[parent].translation, data.oMi[joint].translation]))
    for frame in whole.robot.contact_frames.values():
        start = data.oMi[model.frames[frame.frame_id].parentJoint].translation
        segments.append(np.array([start, frame.placement(data)[0]]))
    return segments, com


def draw_side_view(
    scenario: Scenario,
    whole: WholeBody,
    com_plan: NDArray[np.float64],
    out: str | Path,
    frames: Sequence[int] | None = None,
) -> Path:
    """Draw the robot of ``whole`` at key frames (default :func:`key_frames`) in side view (x-z) and write a PNG."""
    indices = list(frames) if frames is not None else key_frames(scenario)
    figure = Figure(figsize=(2.2 * len(indices), 4.2))
    FigureCanvasAgg(figure)
    grid = figure.subplots(1, len(indices), sharex=True, sharey=True, squeeze=False)[0]
    for axes, index in zip(grid, indices, strict=True):
        axes.plot(com_plan[:, 0], com_plan[:, 2], color="0.5", linewidth=0.8, linestyle="--", gid="com_plan")
        segments, com = _skeleton(whole, whole.q[index])
        for segment in segments:
            axes.plot(segment[:, 0], segment[:, 2], color="tab:blue", linewidth=1.6, gid="skeleton")
        axes.plot([com[0]], [com[2]], marker="o", color="tab:red", markersize=5, gid="com")
        for support in scenario.contact_sets[index].supports:
            axes.plot(support.points[:, 0], support.points[:, 2], color="tab:green", linewidth=4, gid="contact")
        axes.axhline(0.0, color="0.7", linewidth=0.8)
        axes.set_aspect("equal")
        axes.set_title(f"t = {whole.t[index]:.1f} s", fontsize=9)
        axes.set_xlabel("x [m]")
    grid[0].set_ylabel("z [m]")
    verdict = "executable" if whole.executable else "not executable"
    figure.suptitle(f"{scenario.name} with {whole.robot.name}, side view ({verdict}); red: CoM, dashed: planned CoM")
    path = Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_file(path, lambda stream: figure.savefig(stream, dpi=DPI, bbox_inches="tight", format="png"))
