"""The tracking target x_r(t) of Section 4 and the weights of its objective J2 (keys ``reference`` and
``weights`` of a scenario file)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..exceptions import ScenarioError
from .equality import ValueEquality
from .values import COORDINATES, IN_MEMORY, SLACK, TIME, WEIGHT, all_inside, number, shown, vector


@dataclass(frozen=True, eq=False)
class Reference(ValueEquality):
    """Piecewise-linear reference CoM trajectory x_r(t), held constant outside.

    Validated on construction; errors name ``reference.waypoints[k].t`` and
    ``reference.waypoints[k].position``.

    Attributes:
        times: Strictly increasing waypoint times [s], ``(m,)``, m >= 2.
        positions: Waypoint positions [m], ``(m, 3)``.
    """

    times: NDArray[np.float64]
    positions: NDArray[np.float64]

    def __post_init__(self) -> None:
        where = "reference.waypoints"
        if _valid_arrays(self.times, self.positions):
            object.__setattr__(self, "times", np.array(self.times, dtype=np.float64))
            object.__setattr__(self, "positions", np.array(self.positions, dtype=np.float64))
            return
        if not isinstance(self.times, list | tuple | np.ndarray) or len(self.times) < 2:
            raise ScenarioError(IN_MEMORY, where, f"expected a list with at least 2 waypoints, got {shown(self.times)}")
        times = np.array([number(t, f"{where}[{k}].t", TIME) for k, t in enumerate(self.times)])
        for k in range(1, len(times)):
            if times[k] <= times[k - 1]:
                raise ScenarioError(
                    IN_MEMORY,
                    f"{where}[{k}].t",
                    f"expected strictly increasing times, got {times[k]} after {times[k - 1]}",
                )
        positions = self.positions
        if not isinstance(positions, list | tuple | np.ndarray) or len(positions) != len(times):
            raise ScenarioError(
                IN_MEMORY, where, f"expected one position per time ({len(times)}), got {shown(positions)}"
            )
        rows = [vector(row, f"{where}[{k}].position") for k, row in enumerate(positions)]
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "positions", np.array(rows, dtype=np.float64))

    def at(self, t: NDArray[np.float64] | float) -> NDArray[np.float64]:
        """Reference positions at times ``t``, shape ``(len(t), 3)`` or ``(3,)``."""
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.stack([np.interp(tt, self.times, self.positions[:, k]) for k in range(3)], axis=1)
        return out[0] if np.ndim(t) == 0 else out


def _valid_arrays(times: Any, positions: Any) -> bool:
    """Whether ``times`` and ``positions`` are float arrays the checks of :class:`Reference` accept as they are."""
    return (
        isinstance(times, np.ndarray)
        and isinstance(positions, np.ndarray)
        and times.dtype.kind == "f"
        and positions.dtype.kind == "f"
        and times.ndim == 1
        and len(times) >= 2
        and positions.shape == (len(times), 3)
        and all_inside(times, TIME)
        and bool(np.all(times[1:] > times[:-1]))
        and all_inside(positions, COORDINATES)
    )


@dataclass(frozen=True, eq=False)
class Weights(ValueEquality):
    """Weights of the Section 4 objective J2 and of the FPP-SCA slack penalty (validated; keys ``weights.*``)."""

    tracking: float = 1.0  # Q1
    jerk: float = 1.0e-4  # Q2
    slack: float = 1.0e4  # lambda

    def __post_init__(self) -> None:
        object.__setattr__(self, "tracking", number(self.tracking, "weights.tracking", WEIGHT))
        object.__setattr__(self, "jerk", number(self.jerk, "weights.jerk", WEIGHT))
        object.__setattr__(self, "slack", number(self.slack, "weights.slack", SLACK))


class Targets:
    """Where a scenario wants the CoM over time (a base of ``Scenario``)."""

    initial_position: NDArray[np.float64]
    final_position: NDArray[np.float64] | None
    duration: float
    reference: Reference | None

    def straight_line(self, t: NDArray[np.float64] | float) -> NDArray[np.float64] | None:
        """The line from the initial to the final position at constant speed over the duration, held
        after it, at times ``t`` (``(len(t), 3)`` or ``(3,)``); ``None`` without a final position."""
        if self.final_position is None:
            return None
        s = np.clip(np.asarray(t, dtype=float) / self.duration, 0.0, 1.0)[..., None]
        return np.asarray(self.initial_position + s * (self.final_position - self.initial_position))

    def target(self, t: NDArray[np.float64] | float) -> NDArray[np.float64] | None:
        """Where the scenario wants the CoM at times ``t``: the reference when it has one, else the
        straight line to the final position; ``None`` with neither."""
        if self.reference is not None:
            return self.reference.at(t)
        return self.straight_line(t)
