"""House style of the figures: colours, rc settings, figure creation and saving, legends and time-axis helpers."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.container import BarContainer
from matplotlib.figure import Figure

from ..files import write_file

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
    return write_file(path, lambda stream: figure.savefig(stream, dpi=DPI, format="png"))


def short_name(name: str) -> str:
    """A contact name for labels: ``left_foot`` as ``left foot``."""
    return name.replace("_", " ")


def shade_intervals(
    ax: Axes, intervals: Sequence[tuple[float, float]], label: str, color: str = FLIGHT_COLOR, alpha: float = 0.5
) -> None:
    """Shade time intervals on a time axis; one legend entry."""
    for k, (a, b) in enumerate(intervals):
        span = ax.axvspan(a, b, color=color, alpha=alpha, linewidth=0, label=label if k == 0 else None, zorder=0)
        span.set_gid(f"span:{label}")


def steady_limits(ax: Axes) -> None:
    """No offset notation on the y axis, and a coordinate constant up to rounding (all lines within
    :data:`STEADY_RANGE`) drawn on a fixed span about its value instead of auto-scaled noise."""
    ax.ticklabel_format(axis="y", useOffset=False)
    values = [np.asarray(line.get_ydata(), dtype=float) for line in ax.get_lines()]
    finite = np.concatenate([v[np.isfinite(v)] for v in values]) if values else np.zeros(0)
    if finite.size and float(np.ptp(finite)) < STEADY_RANGE:
        centre = float(np.mean(finite))
        ax.set_ylim(centre - STEADY_HALF_SPAN, centre + STEADY_HALF_SPAN)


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
