"""Contact timing: a scenario's phase times, its free times (ranges), its next steps, and the scenario with
some of them moved.

A phase's ``start`` or ``end`` given as a range (:class:`~baloco.model.ranges.TimeRange`) is a *free time*
(:func:`free_times`): a planner that chooses the timing (:mod:`baloco.methods.timing`) tries the grid's
times inside each range (:func:`with_free_times`).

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
from .ranges import TIME_DIGITS, TimeRange
from .scenario import Scenario
from .values import within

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


def advance_range(step: Step, now: float, min_swing: float, dt: float) -> TimeRange | None:
    """The touch-down times [s] a step can be advanced to from ``now`` [s]: after ``now`` by at least one
    period ``dt`` [s], at least one period before its touch-down, and a swing of at least ``min_swing`` [s]
    after a lift-off that has already happened; ``None`` when there is none."""
    earliest = now + dt
    if step.lift_off is not None and step.lift_off <= now + TIME_EPS:
        earliest = max(earliest, step.lift_off + min_swing)
    latest = step.touch_down - dt
    if latest < earliest - TIME_EPS:
        return None
    return TimeRange(max(0.0, min(earliest, latest)), latest)


def earlier_touch_downs(step: Step, now: float, min_swing: float, dt: float) -> Iterator[float]:
    """The touch-down times a step can be advanced to from ``now`` [s] (:func:`advance_range`), the grid's
    times (one period ``dt`` [s] apart, as a free time's, :meth:`TimeRange.samples`), latest first."""
    span = advance_range(step, now, min_swing, dt)
    yield from () if span is None else reversed(span.samples(dt))


def earlier_step(scenario: Scenario, step: Step, touch_down: float, min_swing: float, now: float) -> Scenario | None:
    """``scenario`` with ``step`` made at ``touch_down`` [s], its lift-off moved earlier when the swing would
    be shorter than ``min_swing`` [s], never before ``now`` [s] nor before its phase's start; ``None`` when
    the swing cannot be that short, or when the earlier lift-off would leave the robot in the air. The
    moved times are free times made at their new values (:func:`with_free_times`), as a plan's are."""
    contact = scenario.contact(step.contact)
    free = [FreeTime(step.contact, step.index, False, TimeRange(touch_down, step.touch_down))]
    times = [touch_down]
    if step.lift_off is not None:
        before = contact.phases[step.index - 1]
        lift_off = min(step.lift_off, round(touch_down - min_swing, TIME_DIGITS))
        if lift_off < step.lift_off - TIME_EPS:
            if lift_off < now - TIME_EPS or lift_off <= before.start + TIME_EPS:
                return None
            others = [c for c in scenario.contacts if c.name != step.contact]
            if not _supported(others, lift_off, step.lift_off):
                return None
            free.append(FreeTime(step.contact, step.index - 1, True, TimeRange(lift_off, step.lift_off)))
            times.append(lift_off)
    return with_free_times(scenario, tuple(free), tuple(times))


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


@dataclass(frozen=True)
class FreeTime:
    """A phase's start or end that the planner chooses.

    Attributes:
        contact: The contact's name.
        index: The phase's index in time order.
        end: Whether it is the phase's end (else its start).
        range: The times it may take [s].
    """

    contact: str
    index: int
    end: bool
    range: TimeRange


def free_times(scenario: Scenario) -> tuple[FreeTime, ...]:
    """Every phase start and end of ``scenario`` given as a range, contact by contact, in time order."""
    out = []
    for contact in scenario.contacts:
        for k, phase in enumerate(contact.phases):
            if phase.start_range is not None:
                out.append(FreeTime(contact.name, k, False, phase.start_range))
            if phase.end_range is not None:
                out.append(FreeTime(contact.name, k, True, phase.end_range))
    return tuple(out)


def with_free_times(scenario: Scenario, free: tuple[FreeTime, ...], times: tuple[float, ...]) -> Scenario:
    """``scenario`` with each of ``free`` made at the matching one of ``times`` [s] (the ranges kept).

    Raises:
        ScenarioError: when those times break the format's rules (an end before its start, overlapping
            phases of one contact).
    """
    contacts = {c.name: list(c.phases) for c in scenario.contacts}
    for chosen, t in zip(free, times, strict=True):
        phases = contacts[chosen.contact]
        phase, t = phases[chosen.index], round(t, TIME_DIGITS)
        phases[chosen.index] = replace(phase, end=t) if chosen.end else replace(phase, start=t)
    out = scenario
    for name in dict.fromkeys(f.contact for f in free):
        out = out.with_contact(scenario.contact(name).with_phases(contacts[name]))
    return out


def at_nominal_times(scenario: Scenario) -> Scenario:
    """``scenario`` with every free time fixed at its nominal time (its ranges dropped)."""
    out = scenario
    for name in dict.fromkeys(f.contact for f in free_times(scenario)):
        contact = scenario.contact(name)
        out = out.with_contact(
            contact.with_phases([replace(p, start_range=None, end_range=None) for p in contact.phases])
        )
    return out


def chosen_times(scenario: Scenario, free: tuple[FreeTime, ...]) -> PhaseTimes:
    """The phase times of the contacts with a free time (a trajectory's ``contact_times``)."""
    names = {f.contact for f in free}
    return {name: rows for name, rows in phase_times(scenario).items() if name in names}


def range_of(scenario: Scenario, name: str, listed: int, end: bool) -> TimeRange | None:
    """The range of the start (or ``end``) of the phase listed ``listed``-th of contact ``name``, ``None``
    for a fixed time or an unknown phase."""
    try:
        contact = scenario.contact(name)
    except KeyError:
        return None
    if listed not in contact.listed:
        return None
    phase = contact.phases[contact.listed.index(listed)]
    return phase.end_range if end else phase.start_range


def with_time_range(scenario: Scenario, name: str, index: int, span: TimeRange, end: bool = False) -> Scenario:
    """``scenario`` with the start (or ``end``) of phase ``index`` (time order) of contact ``name`` free in
    ``span``, made at its nominal time (as a file's ``start: {min, max}`` reads).

    Raises:
        KeyError: when there is no such contact.
        ScenarioError: when the nominal time breaks the format's rules (an overlap, an end before its start).
    """
    contact = scenario.contact(name)
    phases = list(contact.phases)
    phase = phases[index]
    if end:
        phases[index] = replace(phase, end=span.nominal, end_range=span)
    else:
        phases[index] = replace(phase, start=span.nominal, start_range=span)
    return scenario.with_contact(contact.with_phases(phases))
