"""Time ranges: a phase's ``start`` or ``end`` given as ``{min: a, max: b}``, a decision of the planner.

The phase keeps a nominal time (the range's middle) so that every consumer of fixed phases reads it as
before; a planner that chooses the times (:mod:`baloco.methods.timing`) tries the times of the grid inside
each range and reports its choice in the trajectory's ``contact_times``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ..exceptions import ScenarioError
from .values import IN_MEMORY, TIME, number, shown

TIME_DIGITS = 9  # decimals [s] of a time chosen on the grid: the grid's times without round-off


@dataclass(frozen=True)
class TimeRange:
    """The times a phase may start or end at [s], ``min <= max``, both >= 0.

    Validated on construction; errors name the format's keys ``min`` and ``max``.
    """

    min: float
    max: float

    def __post_init__(self) -> None:
        low = number(self.min, "min", TIME)
        high = number(self.max, "max", TIME)
        if low < 0:
            raise ScenarioError(IN_MEMORY, "min", f"expected a time >= 0 [s], got {low:g}")
        if high < low:
            raise ScenarioError(IN_MEMORY, "max", f"expected a time >= min = {low:g} [s], got {high:g}")
        object.__setattr__(self, "min", low)
        object.__setattr__(self, "max", high)

    @property
    def nominal(self) -> float:
        """The time a phase is made at until a planner chooses: the range's middle [s]."""
        return round(0.5 * (self.min + self.max), TIME_DIGITS)

    def contains(self, t: float, eps: float = 1e-9) -> bool:
        """Whether ``t`` [s] lies in the range (within ``eps``)."""
        return self.min - eps <= t <= self.max + eps

    def samples(self, dt: float) -> tuple[float, ...]:
        """The sample times i dt that the range :meth:`contains` [s], in order (none when no sample lies in it)."""
        first, last = math.floor(self.min / dt) - 1, math.ceil(self.max / dt) + 1
        return tuple(round(i * dt, TIME_DIGITS) for i in range(max(first, 0), last + 1) if self.contains(i * dt))

    def grid(self, dt: float) -> tuple[float, ...]:
        """The times a planner tries: the :meth:`samples`, the times that give different contact sets [s];
        the range's nominal time alone when no sample lies in it."""
        return self.samples(dt) or (self.nominal,)

    def to_dict(self) -> dict[str, float]:
        """The range as the scenario file writes it."""
        return {"min": self.min, "max": self.max}


def time_range(value: Any) -> TimeRange | None:
    """``value`` read as a time range when it is a mapping (``{min, max}``), ``None`` for a plain time.

    Raises:
        ScenarioError: at ``min``, ``max`` or the unknown key, when the mapping is not a range.
    """
    if not isinstance(value, Mapping):
        return None
    for key in value:
        if key not in ("min", "max"):
            raise ScenarioError(IN_MEMORY, str(key), "unknown key; expected a range {min: a, max: b} [s]")
    for key in ("min", "max"):
        if key not in value:
            raise ScenarioError(IN_MEMORY, key, f"required key is missing; expected a time [s], got {shown(value)}")
    return TimeRange(value["min"], value["max"])
