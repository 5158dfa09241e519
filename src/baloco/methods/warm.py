"""Where a solve starts: state carried over from a previous plan, apart from the method's options.

A receding-horizon controller plans one window per control period; each window starts from the last
window's plan shifted by one period. What it carries is not an option of the method (it changes
every period and says nothing about how to solve): it travels as a :class:`WarmStart`, passed to
:func:`baloco.methods.solve` as ``warm_start``. Each method's registration says how it builds one
from a previous plan (:attr:`~baloco.methods.registry.Method.warm_start`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..exceptions import OptionError
from ..trajectory import RowMultipliers


@dataclass(frozen=True)
class WarmStart:
    """A solve's start from a previous plan (every field optional; the default starts cold).

    Attributes:
        initial_guess: The first iterate, in the method's own variables: for ``aqp`` the CoM positions
            ``(K+1, 3)`` [m] (its ends pinned to the scenario's), for ``fppsca`` the jerks ``(K, 3)``
            [m/s^3]; the method checks the shape.
        previous_acceleration: The acceleration commanded at the end of the previous control period
            [m/s^2], ``(3,)``: a jerk plan whose scenario leaves a_0 free then counts the jerk across the
            period boundary and starts from it.
        dual_start: Multipliers of a previous plan's last subproblem, named by their rows (e.g. the previous
            control period's shifted by one sample): an interior-point method's first point.
        preferred_positions: Each region phase's preferred position [m], ``{(contact, listed phase index):
            (3,)}``, also the position it starts from (when inside its inset region); a phase not in it
            prefers the centre of its inset region. The method's position cost weighs the preference.
    """

    initial_guess: NDArray[np.float64] | None = None
    previous_acceleration: NDArray[np.float64] | None = None
    dual_start: RowMultipliers | None = None
    preferred_positions: Mapping[tuple[str, int], NDArray[np.float64]] | None = None

    def __post_init__(self) -> None:
        if self.initial_guess is not None and not np.all(np.isfinite(np.asarray(self.initial_guess, dtype=float))):
            raise OptionError("initial_guess", "expected a finite array")
        if self.previous_acceleration is not None:
            previous = np.asarray(self.previous_acceleration, dtype=float)
            if previous.shape != (3,) or not np.isfinite(previous).all():
                raise OptionError("previous_acceleration", f"expected 3 finite numbers [m/s^2], got {previous!r}")
        if self.dual_start is not None and not isinstance(self.dual_start, RowMultipliers):
            raise OptionError("dual_start", f"expected RowMultipliers, got {type(self.dual_start).__name__}")
        for key, position in (self.preferred_positions or {}).items():
            if np.shape(position) != (3,) or not np.all(np.isfinite(position)):
                raise OptionError("preferred_positions", f"expected a finite (3,) position [m] at {key!r}")


def shift(rows: NDArray[np.float64], steps: int = 1) -> NDArray[np.float64]:
    """``rows`` advanced by ``steps`` samples, the last row repeated to keep the shape."""
    rows = np.asarray(rows, dtype=float)
    if steps <= 0:
        return rows.copy()
    tail = np.repeat(rows[-1:], min(steps, len(rows)), axis=0)
    return np.vstack([rows[steps:], tail])[: len(rows)]


COLD = WarmStart()
"""No warm start: every method's default first iterate."""
