"""The smallest repairs: each change of a scenario, searched for its smallest amount that plans done.

An :class:`Amendment` is one change with an amount (a foothold moved by a distance along a direction, a
phase's end made later by a time, ...). :func:`search` plans it at its bound, and when that is done
bisects the amount (on the time grid for times) for the smallest amount still done; every amount's
verdict is the one solve's (:func:`baloco.methods.solve`), judged by the independent check.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ...exceptions import OptionError, ScenarioError
from ...model import Scenario
from ...trajectory import Trajectory
from .elastic import Planner, is_done
from .report import Repair

AXES = "xyz"
SNAP = 0.9  # a direction this close to an axis is named after it


@dataclass(frozen=True)
class RepairBounds:
    """How far the repairs may go (the search's bounds), checked on construction (``OptionError``).

    Attributes:
        radius: Largest foothold move [m].
        max_shift: Largest change of a phase's start or end [s].
        max_extension: Largest lengthening of the duration [s].
        max_lowering: Largest lowering of the CoM heights (with a robot) [m].
        steps: Bisection steps on a continuous amount.
        phases: How many of the ranked contact phases are repaired.
    """

    radius: float = 0.3
    max_shift: float = 0.5
    max_extension: float = 1.0
    max_lowering: float = 0.1
    steps: int = 5
    phases: int = 3

    def __post_init__(self) -> None:
        for key in ("radius", "max_shift", "max_extension", "max_lowering"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, int | float) or not 0 <= value < np.inf:
                raise OptionError(key, f"expected a finite number >= 0, got {value!r}")
        for key in ("steps", "phases"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise OptionError(key, f"expected a whole number >= 0, got {value!r}")


@dataclass(frozen=True)
class Amendment:
    """One change of a scenario, by an amount.

    Attributes:
        kind: What it changes (:attr:`Repair.kind`).
        target: What it changes it on.
        unit: The amount's unit.
        bound: The largest amount.
        apply: The scenario with the change by an amount (raises ``ScenarioError`` when that is no scenario).
        words: The change by an amount, in words.
        grid: The amount's step (a period for times), ``None`` for a continuous amount.
        direction: The unit direction of a move.
    """

    kind: str
    target: str
    unit: str
    bound: float
    apply: Callable[[float], Scenario]
    words: Callable[[float], str]
    grid: float | None = None
    direction: tuple[float, float, float] | None = None


def axis_name(direction: Any) -> str:
    """``x``, ``-z``, ... for a direction within :data:`SNAP` of an axis, else its rounded components."""
    d = np.asarray(direction, dtype=float)
    j = int(np.argmax(np.abs(d)))
    if abs(d[j]) >= SNAP:
        return ("" if d[j] > 0 else "-") + AXES[j]
    return "(" + ", ".join(f"{v:.2f}" for v in d) + ")"


def snapped(direction: Any) -> tuple[float, float, float]:
    """The axis direction nearest ``direction``."""
    d = np.asarray(direction, dtype=float)
    j = int(np.argmax(np.abs(d)))
    out = np.zeros(3)
    out[j] = np.sign(d[j])
    return (float(out[0]), float(out[1]), float(out[2]))


def move(scenario: Scenario, name: str, k: int, direction: tuple[float, float, float], bound: float) -> Amendment:
    """Phase ``k`` of contact ``name`` moved along ``direction`` (its region with it)."""
    phase = scenario.contact(name).phases[k]
    d = np.asarray(direction)

    def apply(amount: float) -> Scenario:
        if phase.region is None:
            return scenario.move_phase(name, k, position=phase.position + amount * d)
        contact = scenario.contact(name)
        region = replace(phase.region, vertices=phase.region.vertices + amount * d)
        phases = list(contact.phases)
        phases[k] = replace(phase, region=region)
        return scenario.with_contact(contact.with_phases(phases))

    return Amendment(
        "move_foothold",
        f"{name} phase {k}",
        "m",
        bound,
        apply,
        lambda a: f"move {name} phase {k} by {100 * a:.1f} cm toward {axis_name(d)}",
        direction=direction,
    )


def retimed(scenario: Scenario, name: str, k: int, bound: float) -> list[Amendment]:
    """Phase ``k`` of contact ``name`` lengthened (its end later, its start earlier) and shifted either way."""
    phase = scenario.contact(name).phases[k]
    hand = scenario.contact(name).shape.kind != "rectangle"
    target = f"{name} phase {k}"
    out = []
    if phase.end is not None:
        end = phase.end
        verb, how = ("keep", "longer") if hand else ("end", "later")

        def words(a: float) -> str:
            return f"{verb} {name} phase {k} {how} by {a:.2g} s"

        out.append(
            Amendment(
                "keep_longer" if hand else "extend_phase",
                target,
                "s",
                bound,
                lambda a: scenario.move_phase(name, k, end=round(end + a, 9)),
                words,
                scenario.dt,
            )
        )
    if phase.start > 0:
        start = phase.start
        out.append(
            Amendment(
                "earlier_phase",
                target,
                "s",
                min(bound, start),
                lambda a: scenario.move_phase(name, k, start=round(start - a, 9)),
                lambda a: f"start {name} phase {k} earlier by {a:.2g} s",
                scenario.dt,
            )
        )
        for sign, way in ((-1.0, "earlier"), (1.0, "later")):
            out.append(
                Amendment(
                    "shift_phase",
                    target,
                    "s",
                    min(bound, start) if sign < 0 else bound,
                    shifted(scenario, name, k, sign),
                    lambda a, way=way: f"shift {name} phase {k} {way} by {a:.2g} s",  # type: ignore[misc]
                    scenario.dt,
                )
            )
    return out


def shifted(scenario: Scenario, name: str, k: int, sign: float) -> Callable[[float], Scenario]:
    """The scenario with phase ``k`` of ``name`` shifted in time by ``sign`` times an amount [s]."""
    phase = scenario.contact(name).phases[k]

    def apply(amount: float) -> Scenario:
        end = None if phase.end is None else round(phase.end + sign * amount, 9)
        return scenario.move_phase(name, k, start=round(phase.start + sign * amount, 9), end=end)

    return apply


def global_amendments(scenario: Scenario, bounds: RepairBounds, robot: bool) -> list[Amendment]:
    """The changes of the whole task: a lower final velocity, a longer duration, lower CoM heights (with a
    robot: its height band)."""
    out = []
    final = scenario.final_velocity
    if final is not None and float(np.linalg.norm(final)) > 0:
        out.append(
            Amendment(
                "lower_final_velocity",
                "com.final_velocity",
                "fraction",
                1.0,
                lambda s: replace(scenario, final_velocity=final * (1.0 - s)),
                lambda s: f"lower com.final_velocity by {100 * s:.0f} %",
            )
        )
    duration = scenario.duration
    out.append(
        Amendment(
            "longer_duration",
            "timing.duration",
            "s",
            bounds.max_extension,
            lambda a: replace(scenario, duration=round(duration + a, 9)),
            lambda a: f"lengthen timing.duration by {a:.2g} s",
            scenario.dt,
        )
    )
    if robot:
        out.append(
            Amendment(
                "lower_com",
                "com heights",
                "m",
                bounds.max_lowering,
                lambda h: lowered(scenario, h),
                lambda h: f"lower the CoM heights (the robot's height band) by {100 * h:.1f} cm",
            )
        )
    return out


def lowered(scenario: Scenario, height: float) -> Scenario:
    """``scenario`` with its CoM boundary positions and reference lowered by ``height`` [m]."""
    down = np.array([0.0, 0.0, height])
    final = None if scenario.final_position is None else scenario.final_position - down
    reference = scenario.reference
    if reference is not None:
        reference = replace(reference, positions=reference.positions - down)
    return replace(
        scenario, initial_position=scenario.initial_position - down, final_position=final, reference=reference
    )


def attempt(planner: Planner, amendment: Amendment, amount: float) -> Trajectory | None:
    """The judged plan of ``amendment`` by ``amount``, ``None`` when that is no scenario."""
    try:
        scenario = amendment.apply(amount)
    except ScenarioError:
        return None
    return planner(scenario)


def search(planner: Planner, amendment: Amendment, steps: int) -> Repair | None:
    """The smallest amount of ``amendment`` (within its bound) whose plan is done, verified; ``None`` when
    even its bound is not done. Bisection: ``steps`` halvings of a continuous amount, down to one period on
    the time grid."""
    if amendment.bound <= 0:
        return None
    if amendment.grid is not None:
        high = int(np.floor(amendment.bound / amendment.grid + 1e-9))
        if high < 1:
            return None
        plan = attempt(planner, amendment, high * amendment.grid)
        if not is_done(plan):
            return None
        low = 0
        while high - low > 1:
            mid = (low + high) // 2
            found = attempt(planner, amendment, mid * amendment.grid)
            if is_done(found):
                high, plan = mid, found
            else:
                low = mid
        amount = float(round(high * amendment.grid, 9))
    else:
        upper, lower = amendment.bound, 0.0
        plan = attempt(planner, amendment, upper)
        if not is_done(plan):
            return None
        for _ in range(steps):
            half = 0.5 * (lower + upper)
            found = attempt(planner, amendment, half)
            if is_done(found):
                upper, plan = half, found
            else:
                lower = half
        amount = upper
    assert plan is not None
    return Repair(
        amendment.kind,
        amendment.target,
        amount,
        amendment.unit,
        amendment.bound,
        amendment.direction,
        amendment.words(amount),
        True,
        plan.max_residual,
        scenario=amendment.apply(amount),
    )
