"""The window of one control period: the scenario cut to the preview and its target.

:func:`cut_window` cuts the scenario to [t_k, t_k + H] from the measured
state, with the window end defined from the scenario (:func:`target`). How a
window's solve starts from the previous window's plan is the method's
(:attr:`baloco.methods.Method.warm_start`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from ..exceptions import OptionError
from ..model import TIME_EPS, Contact, Phase, Reference, Scenario, Shape
from ..model.contacts import Frames, Support, make_support
from ..model.edit import retimed, with_retimed_phases
from ..model.kept import per_scenario
from ..model.positions import ContactPositions, FreePhase
from ..model.regions import ContactRegion
from ..model.sampled import SetMemo
from ..model.scenario import cut_scenario
from ..trajectory import Trajectory
from .plant import State


def target(scenario: Scenario, t: float | NDArray[np.float64]) -> NDArray[np.float64]:
    """Where the scenario wants the CoM at time ``t`` [m], ``(3,)``, or at each of the times ``t`` ``(n, 3)``.

    The reference x_r(t) when the scenario has one (held after its last
    waypoint); otherwise the straight line from the initial to the final
    position, travelled at constant speed over the scenario's duration and
    held after it (the paper's initial guess for ``aqp``); otherwise the
    initial position.
    """
    if np.ndim(t) == 0:
        position = scenario.target(float(t))
        return scenario.initial_position.copy() if position is None else position
    times = np.asarray(t, dtype=float)
    positions = scenario.target(times)
    return np.repeat(scenario.initial_position[None, :], len(times), axis=0) if positions is None else positions


def _breakpoints(scenario: Scenario) -> NDArray[np.float64]:
    """Times where :func:`target` changes slope."""
    if scenario.reference is not None:
        return scenario.reference.times
    return np.array([0.0, scenario.duration])


def _first_sample(t: float, dt: float) -> int:
    """Index of the first sample of a dt grid at or after ``t``."""
    return math.ceil((t - TIME_EPS) / dt)


def cut_window(
    scenario: Scenario,
    start: float,
    horizon: float,
    state: State,
    support_margin: float = 0.0,
    free_start: bool = False,
    touch_down_delay: float = 0.0,
) -> Scenario:
    """The scenario seen from ``start`` over the next ``horizon`` seconds, starting from ``state``.

    The window has the scenario's ``dt`` and round(horizon / dt) intervals
    (at least 2). Phases are shifted by ``-start``; those over before the
    window or starting after it are dropped, a phase under way starts at 0,
    and the contacts continue past the scenario's end
    (:attr:`~baloco.model.Scenario.continued_contacts`). The window's
    reference is :func:`target` over the window (exact, breakpoints kept)
    and its final position :func:`target` at the window's end: the
    terminal constraint of ``aqp``. With ``support_margin`` [m] every
    rectangle is shrunk by that much on each side, so that plans keep their
    contact forces that far inside the real feet. With ``free_start`` the
    window's initial acceleration is ``None`` (a decision of the jerk plan,
    docs/mpc.md), else ``state.acceleration``. A contact made after the
    window's start at a sample where no contact is broken is made
    ``touch_down_delay`` [s] later in the window (dropped if it then no
    longer starts before its end): with one period, a jerk plan, whose
    acceleration is continuous, is balanced at the touch-down sample
    without the new contact, as the plant is just before it (docs/mpc.md).

    A phase with a region (``phases[k].region``) keeps it, so that the
    window's plan chooses its position; its ``region_margin`` grows by what
    the shrink gives back (:func:`_regions_for_real_shape`), so that the
    position chosen under the shrunk rectangle keeps the real one inside the
    region. Fix the region phases under way before cutting
    (:meth:`~baloco.model.Scenario.with_positions`, as the controller does):
    a foot cannot move once down.

    Raises:
        OptionError: when ``horizon`` is not positive.
    """
    if not horizon > 0:
        raise OptionError("horizon", f"expected a positive number of seconds, got {horizon!r}")
    intervals = max(2, round(horizon / scenario.dt))
    length = intervals * scenario.dt
    dt = scenario.dt
    ends = [phase.end for contact in scenario.continued_contacts for phase in contact.phases if phase.end is not None]
    breaks = {_first_sample(end - start, dt) for end in ends}  # samples where a contact is no longer active
    parts = _window_parts(scenario, support_margin)
    contacts: list[Contact] = []
    supports: list[Support | None] = []
    for j, (contact, shape) in enumerate(zip(scenario.continued_contacts, parts.shapes, strict=True)):
        phases = []
        for k, phase in enumerate(contact.phases):
            end = None if phase.end is None else phase.end - start
            if end is not None and end <= TIME_EPS:
                continue
            shifted_start = phase.start - start
            if shifted_start > TIME_EPS and _first_sample(shifted_start, dt) not in breaks:
                shifted_start += touch_down_delay
            if shifted_start > length + TIME_EPS or (end is not None and end <= shifted_start + TIME_EPS):
                continue
            phases.append(retimed(phase, max(shifted_start, 0.0), end))
            supports.append(parts.support(j, k, phase))
        if shape is not contact.shape and any(phase.region is not None for phase in phases):
            phases = _regions_for_real_shape(contact, shape, phases)
        contacts.append(with_retimed_phases(contact, shape, phases))
    inner = [b - start for b in _breakpoints(scenario) if TIME_EPS < b - start < length - TIME_EPS]
    times = np.array([0.0, *inner, length])
    reference = Reference(times, target(scenario, start + times))
    known = [support for support in supports if support is not None]
    return cut_scenario(
        scenario,
        tuple(known) if len(known) == len(supports) else None,
        parts.sets,
        name=f"{scenario.name}@{start:.3f}",
        duration=length,
        initial_position=np.array(state.position, dtype=float),
        initial_velocity=np.array(state.velocity, dtype=float),
        initial_acceleration=None if free_start else np.array(state.acceleration, dtype=float),
        final_position=reference.positions[-1].copy(),
        reference=reference,
        contacts=tuple(contacts),
    )


@dataclass(frozen=True)
class _WindowParts:
    """What the windows of a scenario take from it, made once per scenario and support margin."""

    shapes: tuple[Shape, ...]  # of each continued contact, its rectangle shrunk by the margin
    contacts: tuple[Contact, ...]  # each continued contact in that shape, with its phases without a region
    sets: SetMemo = field(default_factory=dict)  # the windows' contact sets by their supports
    supports: dict[tuple[int, int], Support] = field(default_factory=dict)
    frames: Frames = field(default_factory=dict)

    def support(self, j: int, k: int, phase: Phase) -> Support | None:
        """The support of ``phase`` (phase ``k`` of continued contact ``j``) in the shrunk shape, made once;
        ``None`` for a region phase (its foothold moves with the shrink)."""
        if phase.region is not None:
            return None
        made = self.supports.get((j, k))
        if made is None:
            made = self.supports[j, k] = make_support(self.contacts[j], phase, self.frames)
        return made


def _window_parts(scenario: Scenario, support_margin: float) -> _WindowParts:
    """The shape of each of ``scenario``'s continued contacts in its windows (each rectangle shrunk by
    ``support_margin`` [m] on each side, to no less than zero), with the supports of their phases in it and the
    memo of the windows' contact sets, made once per scenario and margin (a scenario does not change)."""

    def made() -> _WindowParts:
        shapes, contacts = [], []
        for contact in scenario.continued_contacts:
            shape = contact.shape
            if support_margin > 0 and shape.kind == "rectangle" and shape.size is not None:
                size = (max(shape.size[0] - 2 * support_margin, 0.0), max(shape.size[1] - 2 * support_margin, 0.0))
                shape = replace(shape, size=size)
            shapes.append(shape)
            contacts.append(with_retimed_phases(contact, shape, [p for p in contact.phases if p.region is None]))
        return _WindowParts(tuple(shapes), tuple(contacts))

    return per_scenario(scenario, ("window parts", support_margin), made)


def guide_window(guide: Trajectory, start: float, intervals: int, state: State | None = None) -> Trajectory:
    """``guide`` seen as the plan of the window before the one starting at ``start`` [s] (``intervals`` long):
    its samples from one period before ``start`` on, held at rest after its end, so that a method's warm start
    from it (:attr:`~baloco.methods.Method.warm_start`, which shifts a plan by one period) is ``guide`` over the
    window. With ``state``, the guide's error at ``start`` (``state``'s position and velocity less the guide's)
    is added, going to zero by the window's end (:func:`rejoining_error`): a first iterate that starts at
    ``state`` and rejoins the guide."""
    first = round(start / guide.dt) - 1
    indices = np.arange(first, first + intervals + 1)
    samples = np.clip(indices, 0, len(guide.t) - 1)
    velocity = guide.com_velocity[samples].copy()
    velocity[indices >= len(guide.t)] = 0.0
    extra = len(guide.com_acceleration) - (len(guide.t) - 1)  # a jerk plan has a row at its last sample too
    rows = np.arange(first, first + intervals + extra)
    acceleration = guide.com_acceleration[np.clip(rows, 0, len(guide.com_acceleration) - 1)].copy()
    acceleration[(rows < 0) | (rows >= len(guide.com_acceleration))] = 0.0
    com = guide.com[samples].copy()
    if state is not None:
        error, rate = state.position - com[1], state.velocity - velocity[1]
        horizon = intervals * guide.dt
        at_samples = rejoining_error(error, rate, np.asarray((indices - first - 1) * guide.dt, float), horizon)
        com += at_samples[0]
        velocity += at_samples[1]
        acceleration += rejoining_error(error, rate, np.asarray((rows - first - 1) * guide.dt, float), horizon)[2]
    return guide.with_(
        t=np.arange(intervals + 1) * guide.dt,
        com=com,
        com_velocity=velocity,
        com_acceleration=acceleration,
        details=replace(guide.details, jerk_plan=None),
    )


def rejoining_error(
    error: NDArray[np.float64], rate: NDArray[np.float64], tau: NDArray[np.float64], horizon: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The cubic Hermite curve from ``error`` [m] with slope ``rate`` [m/s] at time 0 to zero with zero slope at
    ``horizon`` [s]: its values, first and second derivatives at the times ``tau`` (clamped to [0, horizon]),
    ``(len(tau), 3)`` each."""
    s = np.clip(tau / horizon, 0.0, 1.0)[:, None]
    p = error * (1 - 3 * s**2 + 2 * s**3) + rate * horizon * (s - 2 * s**2 + s**3)
    v = error * (-6 * s + 6 * s**2) / horizon + rate * (1 - 4 * s + 3 * s**2)
    a = error * (-6 + 12 * s) / horizon**2 + rate * (-4 + 6 * s) / horizon
    return p, v, a


def _regions_for_real_shape(contact: Contact, shrunk: Shape, phases: list[Phase]) -> list[Phase]:
    """``phases`` (sorted by start) with each region's margin raised so that a position feasible for the
    ``shrunk`` shape is feasible for ``contact``'s own: by the largest loosening of an inset edge that the
    shrink gives (the shrink itself for edges along the shape's sides, up to sqrt 2 times it diagonally)."""
    real = replace(contact, phases=tuple(phases))
    small = replace(contact, shape=shrunk, phases=tuple(phases))
    out = list(phases)
    for k, (hold, loose) in enumerate(zip(real.footholds, small.footholds, strict=True)):
        region = phases[k].region
        if hold is None or loose is None or region is None:
            continue
        extra = max(0.0, float(np.max(loose.b - hold.b)))
        out[k] = replace(phases[k], region=ContactRegion(region.vertices, region.margin + extra))
    return out


def matched_phases(scenario: Scenario, start: float, window: Scenario) -> list[tuple[FreePhase, int]]:
    """The region phases of ``window`` (cut from ``scenario`` at ``start``), each with the listed index of
    the same phase in ``scenario`` (same contact, start shifted by ``start``)."""
    listed = {(free.contact, free.start): free.listed for free in scenario.free_phases}
    return [
        (free, row)
        for free in window.free_phases
        for (name, begins), row in listed.items()
        if name == free.contact and abs(begins - (free.start + start)) <= TIME_EPS
    ]


def chosen_positions(
    scenario: Scenario, start: float, window: Scenario, plan: Trajectory
) -> dict[tuple[str, int], NDArray[np.float64]]:
    """Where ``plan`` (of the window of ``scenario`` cut at ``start``) made the region phases it saw, as
    ``{(contact, listed phase index in scenario): position [m]}``; empty when the plan records none."""
    table = {} if plan.contact_positions is None else plan.contact_positions.table
    return {
        (free.contact, row): np.array(table[free.contact][free.listed], dtype=float)
        for free, row in matched_phases(scenario, start, window)
        if free.contact in table
    }


def preferred_in(
    scenario: Scenario, start: float, window: Scenario, positions: ContactPositions
) -> dict[tuple[str, int], NDArray[np.float64]]:
    """The positions (of ``scenario``'s phases, ``positions``) of the region phases of ``window`` (cut from
    ``scenario`` at ``start``), keyed by the window's own ``(contact, listed phase index)``: the inverse
    of :func:`chosen_positions`."""
    return {
        (free.contact, free.listed): np.array(positions[free.contact][row], dtype=float)
        for free, row in matched_phases(scenario, start, window)
    }


def positions_with(scenario: Scenario, chosen: dict[tuple[str, int], NDArray[np.float64]]) -> ContactPositions:
    """The positions of every phase of ``scenario``'s contacts with a region phase (its default,
    :attr:`~baloco.model.Scenario.positions`) with those ``chosen`` (``{(contact, listed index): position}``)
    substituted."""
    table = {name: rows.copy() for name, rows in scenario.positions.table.items()}
    for (name, listed), position in chosen.items():
        table[name][listed] = position
    return ContactPositions(table)


def initial_height(scenario: Scenario) -> float:
    """The CoM's initial height above its lowest contact point at t = 0 [m] (0 with none)."""
    points = scenario.contact_points_at(0.0).points  # not contact_sets[0]: a closed loop's first period would build all
    if len(points) == 0:
        return 0.0
    up = -scenario.gravity / float(np.linalg.norm(scenario.gravity))
    return float(scenario.initial_position @ up - np.min(points @ up))
