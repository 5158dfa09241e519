"""Long walks: the gait of the built-in ``walk`` scenario repeated for any number of steps.

``walk`` (paper Section 3.3, scenario 1) is 0.6 s of double support, then
three steps of 0.7 s of single support followed by 0.6 s of double support,
feet 0.2 m apart, a half step (0.355 m) of the left foot, a full step of the
right foot and a half step of the left foot. :func:`long_walk` keeps that
timing and those strides for ``steps`` steps: a first half step, full steps,
a last half step that brings the feet side by side (a single step is one half
step). K = 6 + 13 steps samples at dt = 0.1 s, so 3 steps give walk's K = 45
and 153 steps K = 1995. The scenario has both a final CoM position (for
``aqp``) and a straight-line reference at 0.6 m (for ``fppsca``).
"""

from __future__ import annotations

from typing import Any

from ...exceptions import OptionError
from ..parse import parse_scenario
from ..scenario import Scenario

DT = 0.1  # [s]
FIRST_DOUBLE_SUPPORT = 0.6  # [s]
SWING = 0.7  # [s] single support while a foot moves
DOUBLE_SUPPORT = 0.6  # [s] after each step
HALF_STRIDE = 0.355  # [m] walk's half step
START_X = 0.14  # [m]
FOOT_Y = 0.1  # [m] each foot's distance from the walking line
HEIGHT = 0.6  # [m] CoM height of walk
FOOT = [0.283, 0.1045]  # [m] Romeo's sole, length and width
MASS = 36.66  # [kg] Romeo


def samples(steps: int) -> int:
    """Number K of sampling intervals of a walk of ``steps`` steps."""
    return round((FIRST_DOUBLE_SUPPORT + steps * (SWING + DOUBLE_SUPPORT)) / DT)


def long_walk_data(steps: int, initial_height: float = HEIGHT, max_acceleration: float = 5.0) -> dict[str, Any]:
    """A walk of ``steps`` steps as a scenario mapping (the scenario file format).

    Args:
        steps: Number of steps, at least 1; the left foot moves first.
        initial_height: Initial CoM height [m]; walk starts at 0.6 m, fpp-walk at 0.75 m.
        max_acceleration: Bound on each CoM acceleration component [m/s^2].

    Raises:
        OptionError: when ``steps`` is not a positive integer.
    """
    if not isinstance(steps, int) or isinstance(steps, bool) or steps < 1:
        raise OptionError("steps", f"expected a positive integer, got {steps!r}")
    x = {"left_foot": START_X, "right_foot": START_X}
    side = {"left_foot": FOOT_Y, "right_foot": -FOOT_Y}
    phases: dict[str, list[dict[str, Any]]] = {name: [] for name in x}
    contact_start = {name: 0.0 for name in x}
    t = FIRST_DOUBLE_SUPPORT
    for k in range(steps):
        foot = "left_foot" if k % 2 == 0 else "right_foot"
        stride = HALF_STRIDE if k in (0, steps - 1) else 2 * HALF_STRIDE
        phases[foot].append(_phase(contact_start[foot], t, x[foot], side[foot]))
        x[foot] += stride
        t = round(t + SWING, 9)
        contact_start[foot] = t
        t = round(t + DOUBLE_SUPPORT, 9)
    for foot in x:
        phases[foot].append(_phase(contact_start[foot], None, x[foot], side[foot]))
    duration = round(samples(steps) * DT, 9)
    end_x = (x["left_foot"] + x["right_foot"]) / 2
    return {
        "name": f"long-walk-{steps}",
        "description": f"The gait of walk repeated for {steps} steps (K = {samples(steps)}); baloco.model.long_walk.",
        "robot": {"mass": MASS},
        "timing": {"dt": DT, "duration": duration},
        "com": {
            "initial_position": [START_X, 0.0, initial_height],
            "final_position": [end_x, 0.0, HEIGHT],
            "max_acceleration": max_acceleration,
        },
        "reference": {
            "waypoints": [
                {"t": 0.0, "position": [START_X, 0.0, HEIGHT]},
                {"t": duration, "position": [end_x, 0.0, HEIGHT]},
            ]
        },
        "contacts": [
            {"name": name, "shape": {"rectangle": list(FOOT)}, "friction": 0.8, "phases": phases[name]} for name in x
        ],
    }


def long_walk(steps: int, initial_height: float = HEIGHT, max_acceleration: float = 5.0) -> Scenario:
    """A walk of ``steps`` steps as a :class:`~baloco.model.Scenario`; see :func:`long_walk_data`."""
    data = long_walk_data(steps, initial_height, max_acceleration)
    return parse_scenario(data, source=f"baloco.model.long_walk:{steps}", default_name=str(data["name"]))


def _phase(start: float, end: float | None, x: float, y: float) -> dict[str, Any]:
    phase: dict[str, Any] = {"start": round(start, 9), "position": [round(x, 9), y, 0.0]}
    if end is not None:
        phase["end"] = round(end, 9)
    return phase
