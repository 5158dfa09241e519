"""Step timing: a scenario's next steps, and the scenario with one of them made earlier.

A *step* of a contact is the phase it makes next (its touch-down) together with the phase it breaks
before it (its lift-off), when there is one. A controller that adapts the step timing
(:class:`baloco.control.controller.MpcOptions`, ``step_timing``) makes the next step earlier after a
push: :func:`earlier_step` moves a touch-down, and the lift-off only as far as the swing's shortest
duration needs. Every consumer of the per-sample contact sets follows the new times, since they are
derived from the phases (:attr:`~baloco.model.Scenario.contact_sets`).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, replace

from ..exceptions import ScenarioError
from .contacts import TIME_EPS, Contact
from .scenario import Scenario
from .values import within

TIME_DIGITS = 9  # decimals [s] of the times a step is moved to: the grid's times without round-off

PhaseTimes = Mapping[str, tuple[tuple[float, float | None], ...]]
"""Each contact's phase times ``{name: ((start, end), ...)}`` [s], its phases in the scenario's phase order
(as listed in the file); ``end`` ``None`` for the horizon's end."""


@dataclass(frozen=True)
class Step:
    """The next contact a scenario makes after some time.

    Attributes:
        contact: The contact's name.
        index: Time-order index of the phase made.
        lift_off: End of the contact's phase before it [s], ``None`` when it has none.
        touch_down: Start of the phase made [s].
    """

    contact: str
    index: int
    lift_off: float | None
    touch_down: float


def next_steps(scenario: Scenario, t: float, until: float = math.inf) -> list[Step]:
    """Each contact's first phase that starts after ``t`` [s] and by ``until`` [s], by touch-down time."""
    steps = []
    for contact in scenario.contacts:
        k = next((k for k, phase in enumerate(contact.phases) if phase.start > t + TIME_EPS), None)
        if k is not None and contact.phases[k].start <= until + TIME_EPS:
            steps.append(Step(contact.name, k, contact.phases[k - 1].end if k > 0 else None, contact.phases[k].start))
    return sorted(steps, key=lambda step: step.touch_down)


def earlier_touch_downs(step: Step, now: float, min_swing: float, dt: float) -> Iterator[float]:
    """The touch-down times a step can be advanced to from ``now`` [s], one period ``dt`` [s] apart, latest
    first: after ``now`` by at least one period, and a swing of at least ``min_swing`` [s] after a lift-off
    that has already happened."""
    earliest = now + dt
    if step.lift_off is not None and step.lift_off <= now + TIME_EPS:
        earliest = max(earliest, step.lift_off + min_swing)
    k = 1
    while step.touch_down - k * dt >= earliest - TIME_EPS:
        yield round(step.touch_down - k * dt, TIME_DIGITS)
        k += 1


def earlier_step(scenario: Scenario, step: Step, touch_down: float, min_swing: float, now: float) -> Scenario | None:
    """``scenario`` with ``step`` made at ``touch_down`` [s], its lift-off moved earlier when the swing would
    be shorter than ``min_swing`` [s], never before ``now`` [s] nor before its phase's start; ``None`` when
    the swing cannot be that short, or when the earlier lift-off would leave the robot in the air."""
    contact = scenario.contact(step.contact)
    phases = list(contact.phases)
    phases[step.index] = replace(phases[step.index], start=touch_down)
    if step.lift_off is not None:
        before = phases[step.index - 1]
        lift_off = min(step.lift_off, round(touch_down - min_swing, TIME_DIGITS))
        if lift_off < step.lift_off - TIME_EPS:
            if lift_off < now - TIME_EPS or lift_off <= before.start + TIME_EPS:
                return None
            phases[step.index - 1] = replace(before, end=lift_off)
            others = [c for c in scenario.contacts if c.name != step.contact]
            if not _supported(others, lift_off, step.lift_off):
                return None
    return scenario.with_contact(contact.with_phases(phases))


def phase_times(scenario: Scenario) -> PhaseTimes:
    """Each contact's phase times, in the file's phase order."""
    out = {}
    for contact in scenario.contacts:
        rows: list[tuple[float, float | None]] = [(0.0, None)] * len(contact.phases)
        for k, phase in enumerate(contact.phases):
            rows[contact.listed[k]] = (phase.start, phase.end)
        out[contact.name] = tuple(rows)
    return out


def with_phase_times(scenario: Scenario, times: PhaseTimes) -> Scenario:
    """``scenario`` with the phases of the contacts in ``times`` made at those times.

    Raises:
        ScenarioError: at ``contact_times.NAME`` for an unknown contact, a wrong number of phases, or times
            that break the format's rules (an end before its start, overlapping phases).
    """
    out = scenario
    for name, rows in times.items():
        key = f"contact_times.{name}"
        try:
            contact = scenario.contact(name)
        except KeyError:
            raise ScenarioError(scenario.source, key, "expected the name of a contact of the scenario") from None
        if len(rows) != len(contact.phases):
            raise ScenarioError(
                scenario.source, key, f"expected {len(contact.phases)} [start, end] pairs, got {len(rows)}"
            )
        phases = list(contact.phases)
        try:
            for k in range(len(phases)):
                start, end = rows[contact.listed[k]]
                phases[k] = replace(phases[k], start=start, end=end)
            out = out.with_contact(contact.with_phases(phases))
        except ScenarioError as error:
            raise within(error, scenario.source, key) from None
    return out


def _supported(contacts: list[Contact], start: float, end: float) -> bool:
    """Whether some of ``contacts`` is active over all of [``start``, ``end``) [s] (one phase covering it)."""
    return any(
        phase.start <= start + TIME_EPS and (phase.end is None or phase.end >= end - TIME_EPS)
        for contact in contacts
        for phase in contact.phases
    )
