"""Scenarios: the robot, the time grid, the CoM boundary conditions and the contacts.

A :class:`Scenario` is the planning problem as written in a scenario file
(``docs/formats.md``, the project's copy of the scenario contract). It is
immutable; :attr:`Scenario.contact_sets` turns its contact timing into one
:class:`~baloco.model.contacts.ContactSet` per sample, once.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..exceptions import ScenarioError
from .contacts import TIME_EPS, Contact, ContactSet, contact_set_at, contact_sets, continued
from .positions import ContactPositions, FreePhase, current_positions, fixed_at, free_phases, positions_from
from .robot_spec import RobotSpec
from .sizes import check_grid, uncovered_phase
from .stacked import StackedContacts, stack
from .values import (
    ACCELERATION,
    DT,
    DURATION,
    GRAVITY,
    IN_MEMORY,
    MASS,
    MAX_ACCELERATION,
    MIN_GRAVITY,
    SLACK,
    TIME,
    VELOCITY,
    WEIGHT,
    number,
    shown,
    text,
    vector,
    within,
)

DEFAULT_GRAVITY = (0.0, 0.0, -9.81)  # [m/s^2]


@dataclass(frozen=True)
class Reference:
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


@dataclass(frozen=True)
class Weights:
    """Weights of the Section 4 objective J2 and of the FPP-SCA slack penalty (validated; keys ``weights.*``)."""

    tracking: float = 1.0  # Q1
    jerk: float = 1.0e-4  # Q2
    slack: float = 1.0e4  # lambda

    def __post_init__(self) -> None:
        object.__setattr__(self, "tracking", number(self.tracking, "weights.tracking", WEIGHT))
        object.__setattr__(self, "jerk", number(self.jerk, "weights.jerk", WEIGHT))
        object.__setattr__(self, "slack", number(self.slack, "weights.slack", SLACK))


@dataclass(frozen=True)
class Scenario:
    """A CoM planning problem: robot, time grid, boundary conditions, contacts.

    Validated on construction by the rules of a scenario file (docs/formats.md),
    array-likes coerced to float arrays; a :class:`~baloco.exceptions.ScenarioError`
    names ``source`` and the format's key path (``robot.mass``,
    ``contacts[1].phases[0].start``). ``duration`` is rounded to K dt.

    Attributes:
        name: Scenario name.
        description: Free text.
        mass: Robot mass M [kg].
        gravity: Gravity vector g [m/s^2].
        dt: Sampling period [s].
        duration: Horizon T = K dt [s].
        initial_position: x(t_0) [m].
        initial_velocity: v(t_0) [m/s].
        initial_acceleration: a(t_0) [m/s^2] (jerk formulation); ``None`` leaves it free, a
            decision of the jerk planner (the controller's windows, see docs/mpc.md; a
            scenario file always fixes it, default zero).
        final_position: x(t_K) [m], ``None`` when not given.
        max_acceleration: Bound on each component of the CoM acceleration [m/s^2].
        reference: Tracking target, ``None`` when not given.
        weights: Section 4 weights.
        contacts: The contacts and their phases.
        source: Where the scenario came from (a path or ``builtin:NAME``).
        robot: The robot model it names (``robot.model`` / ``robot.urdf``), ``None`` for a point mass only.
        final_velocity: v(t_K) [m/s] both methods must reach, ``None`` when not required.
        final_acceleration: a at the end [m/s^2] both methods must reach, ``None`` when not required
            (finite differences: the last acceleration row a_{K-1}; jerk: a_K).
    """

    name: str
    mass: float
    gravity: NDArray[np.float64]
    dt: float
    duration: float
    initial_position: NDArray[np.float64]
    initial_velocity: NDArray[np.float64]
    initial_acceleration: NDArray[np.float64] | None
    final_position: NDArray[np.float64] | None
    max_acceleration: float
    contacts: tuple[Contact, ...]
    reference: Reference | None = None
    weights: Weights = field(default_factory=Weights)
    description: str = ""
    source: str = "<memory>"
    robot: RobotSpec | None = None
    final_velocity: NDArray[np.float64] | None = None
    final_acceleration: NDArray[np.float64] | None = None

    def __post_init__(self) -> None:
        try:
            self._validate()
        except ScenarioError as error:
            if self.source == IN_MEMORY:
                raise
            raise within(error, self.source, "") from None

    def _validate(self) -> None:
        put = object.__setattr__
        text(self.source, "source", non_empty=True)
        put(self, "name", text(self.name, "name", non_empty=True))
        put(self, "description", text(self.description, "description", non_empty=False))
        put(self, "mass", number(self.mass, "robot.mass", MASS))
        gravity = vector(self.gravity, "robot.gravity", GRAVITY)
        if float(np.linalg.norm(gravity)) < MIN_GRAVITY:
            raise ScenarioError(
                IN_MEMORY,
                "robot.gravity",
                f"expected a gravity of at least {MIN_GRAVITY:g} m/s^2 (without it nothing can be balanced), "
                f"got {gravity.tolist()}",
            )
        put(self, "gravity", gravity)
        contacts = self.contacts
        if not isinstance(contacts, list | tuple):
            raise ScenarioError(IN_MEMORY, "contacts", f"expected a list of contacts, got {shown(contacts)}")
        for j, contact in enumerate(contacts):
            if not isinstance(contact, Contact):
                raise ScenarioError(IN_MEMORY, f"contacts[{j}]", f"expected a Contact, got {shown(contact)}")
        put(self, "contacts", tuple(contacts))
        points = sum(contact.shape.num_points for contact in self.contacts)
        put(self, "dt", number(self.dt, "timing.dt", DT))
        put(self, "duration", check_grid(self.dt, number(self.duration, "timing.duration", DURATION), points))
        put(self, "initial_position", vector(self.initial_position, "com.initial_position"))
        put(self, "initial_velocity", vector(self.initial_velocity, "com.initial_velocity", VELOCITY))
        if self.initial_acceleration is not None:
            put(
                self,
                "initial_acceleration",
                vector(self.initial_acceleration, "com.initial_acceleration", ACCELERATION),
            )
        if self.final_position is not None:
            put(self, "final_position", vector(self.final_position, "com.final_position"))
        if self.final_velocity is not None:
            put(self, "final_velocity", vector(self.final_velocity, "com.final_velocity", VELOCITY))
        if self.final_acceleration is not None:
            put(self, "final_acceleration", vector(self.final_acceleration, "com.final_acceleration", ACCELERATION))
        put(self, "max_acceleration", number(self.max_acceleration, "com.max_acceleration", MAX_ACCELERATION))
        if self.reference is not None and not isinstance(self.reference, Reference):
            raise ScenarioError(IN_MEMORY, "reference", f"expected a Reference, got {shown(self.reference)}")
        if not isinstance(self.weights, Weights):
            raise ScenarioError(IN_MEMORY, "weights", f"expected Weights, got {shown(self.weights)}")
        self._validate_contacts()
        self._validate_flight()

    def _validate_flight(self) -> None:
        """In flight a = g exactly: a max_acceleration below g's largest component makes the task infeasible."""
        needed = float(np.max(np.abs(self.gravity)))
        if needed <= self.max_acceleration:
            return
        flight = [
            float(t) for t, contacts in zip(self.times[1:], self.contact_sets[1:], strict=True) if contacts.is_flight
        ]
        if flight:
            raise ScenarioError(
                IN_MEMORY,
                "com.max_acceleration",
                f"expected at least {needed:g} m/s^2: in flight (first at t = {flight[0]:g} s) the CoM falls with "
                f"a = g, so max_acceleration {self.max_acceleration:g} m/s^2 makes the task infeasible",
            )

    def _validate_contacts(self) -> None:
        names: set[str] = set()
        for j, contact in enumerate(self.contacts):
            if contact.name in names:
                raise ScenarioError(
                    IN_MEMORY, f"contacts[{j}].name", f"expected a unique contact name, {contact.name!r} is used twice"
                )
            names.add(contact.name)
            for k, phase in enumerate(contact.phases):
                key = f"contacts[{j}].phases[{contact.listed[k]}].start"
                if phase.start > self.duration + TIME_EPS:
                    raise ScenarioError(
                        IN_MEMORY, key, f"expected a start within the horizon [0, {self.duration}], got {phase.start}"
                    )
                reason = uncovered_phase(phase, self.dt, round(self.duration / self.dt))
                if reason:
                    raise ScenarioError(IN_MEMORY, key, reason)

    @classmethod
    def build(
        cls,
        *,
        mass: float,
        dt: float,
        duration: float,
        com: Any,
        contacts: Sequence[Contact],
        final_com: Any = None,
        com_velocity: Any = (0.0, 0.0, 0.0),
        com_acceleration: Any = (0.0, 0.0, 0.0),
        max_acceleration: float = 5.0,
        gravity: Any = DEFAULT_GRAVITY,
        reference: Reference | tuple[Any, Any] | None = None,
        weights: Weights | None = None,
        name: str = "scenario",
        description: str = "",
    ) -> Scenario:
        """A scenario from keyword arguments, validated as a scenario file (errors name the file's keys).

        Args:
            mass: Robot mass M [kg] (``robot.mass``).
            dt: Sampling period [s] (``timing.dt``).
            duration: Horizon [s], a whole multiple of ``dt`` (``timing.duration``).
            com: Initial CoM position ``(3,)`` [m], world frame (``com.initial_position``).
            contacts: The contacts, e.g. ``[baloco.foot(...).phase(...), baloco.hand(...)]``.
            final_com: Final CoM position ``(3,)`` [m] (``com.final_position``; aqp needs it).
            com_velocity: Initial CoM velocity ``(3,)`` [m/s].
            com_acceleration: Initial CoM acceleration ``(3,)`` [m/s^2] (jerk formulation).
            max_acceleration: Bound on each CoM acceleration component [m/s^2] (the file requires it;
                here the built-in scenarios' 5.0 is the default).
            gravity: Gravity ``(3,)`` [m/s^2].
            reference: Tracking target of fppsca: a :class:`Reference` or ``(times (m,) [s], positions (m, 3) [m])``.
            weights: Section 4 weights (default the paper's).
            name: Scenario name.
            description: Free text.

        Raises:
            ScenarioError: at the scenario-format key of the first bad value.
        """
        if reference is not None and not isinstance(reference, Reference):
            reference = Reference(*reference)
        return cls(
            name=name,
            description=description,
            mass=mass,
            gravity=gravity,
            dt=dt,
            duration=duration,
            initial_position=com,
            initial_velocity=com_velocity,
            initial_acceleration=com_acceleration,
            final_position=final_com,
            max_acceleration=max_acceleration,
            contacts=tuple(contacts),
            reference=reference,
            weights=Weights() if weights is None else weights,
        )

    def with_mass(self, mass: float) -> Scenario:
        """This scenario with robot mass ``mass`` [kg] (validated as ``robot.mass``)."""
        return replace(self, mass=mass)

    def with_contact(self, contact: Contact) -> Scenario:
        """This scenario with ``contact`` added, or replacing the contact of the same name (validated)."""
        names = [c.name for c in self.contacts]
        if contact.name in names:
            j = names.index(contact.name)
            return replace(self, contacts=(*self.contacts[:j], contact, *self.contacts[j + 1 :]))
        return replace(self, contacts=(*self.contacts, contact))

    def contact(self, name: str) -> Contact:
        """The contact called ``name``.

        Raises:
            KeyError: when there is none.
        """
        for contact in self.contacts:
            if contact.name == name:
                return contact
        raise KeyError(f"no contact {name!r}; contacts: {', '.join(c.name for c in self.contacts)}")

    def move_phase(
        self,
        name: str,
        index: int,
        position: Any = None,
        start: float | None = None,
        end: float | str | None = "keep",
        yaw: float | None = None,
    ) -> Scenario:
        """This scenario with phase ``index`` (in time order) of contact ``name`` changed: its ``position``
        ``(3,)`` [m], ``start`` [s], ``end`` [s] (``None``: the horizon's end) or ``yaw`` [rad]; what is not
        given is kept. Validated as the file would be (an overlap names ``contacts[j].phases[k].start``).

        Raises:
            KeyError: when there is no such contact.
            IndexError: when the contact has no phase ``index``.
        """
        contact = self.contact(name)
        if not -len(contact.phases) <= index < len(contact.phases):
            raise IndexError(f"contact {name!r} has {len(contact.phases)} phase(s), no phase {index}")
        phase = contact.phases[index]
        changes: dict[str, Any] = {}
        if position is not None:
            changes["position"] = position
        if start is not None:
            changes["start"] = start
        if end != "keep":
            changes["end"] = end
        if yaw is not None:
            changes["yaw"] = yaw
        j = self.contacts.index(contact)
        prefix = f"contacts[{j}].phases[{contact.listed[index]}]"
        try:
            moved = replace(phase, **changes)
        except ScenarioError as error:
            raise within(error, self.source, prefix) from None
        phases = [moved if p is phase else p for p in contact.phases]
        try:
            changed = contact.with_phases(phases)
        except ScenarioError as error:
            raise within(error, self.source, f"contacts[{j}]") from None
        return self.with_contact(changed)

    @cached_property
    def free_phases(self) -> tuple[FreePhase, ...]:
        """The phases whose position a planner chooses inside a region (``phases[k].region``)."""
        return free_phases(self.contacts)

    @property
    def has_regions(self) -> bool:
        """Whether some phase gives a region instead of a fixed position."""
        return bool(self.free_phases)

    @property
    def positions(self) -> ContactPositions:
        """The position of every phase of the contacts with a region phase, a region phase at its
        default: the centre of its region inset by the margin and the shape (empty without regions)."""
        return current_positions(self.contacts)

    def with_positions(
        self, positions: ContactPositions | Any, which: Collection[tuple[str, int]] | None = None
    ) -> Scenario:
        """This scenario with its region phases fixed at ``positions`` (a :class:`ContactPositions` or
        ``{name: [[x, y, z], ...]}``, each contact's phases in the file's order): a scenario of fixed
        contacts there, for every consumer of fixed contacts. With ``which`` (``(contact, listed phase
        index)`` pairs) only those phases are fixed and the others keep their regions, e.g. the phases a
        closed loop has already started. The positions need not lie in their regions: the balance check
        judges that (:func:`baloco.balance.placement`).

        Raises:
            ScenarioError: at ``contact_positions.NAME`` for an unknown contact or a wrong number of positions.
        """
        return replace(self, contacts=fixed_at(self.contacts, positions_from(positions), which))

    @property
    def num_intervals(self) -> int:
        """Number K of sampling intervals."""
        return round(self.duration / self.dt)

    @property
    def times(self) -> NDArray[np.float64]:
        """Sample times t_i = i dt, i = 0..K."""
        return np.arange(self.num_intervals + 1, dtype=np.float64) * self.dt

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

    @cached_property
    def contact_sets(self) -> tuple[ContactSet, ...]:
        """Active contact points at each sample t_0..t_K."""
        return contact_sets(self.contacts, self.times)

    @cached_property
    def stacked_contacts(self) -> StackedContacts:
        """The contact sets of all samples t_0..t_K, padded into arrays."""
        return stack(self.contact_sets)

    def contact_points_at(self, t: float) -> ContactSet:
        """Active contact points at any time ``t`` (not only at samples)."""
        return contact_set_at(self.contacts, t)

    @cached_property
    def continued_contacts(self) -> tuple[Contact, ...]:
        """The contacts continued past t_K: every phase active at the last sample lasts forever
        (:func:`~baloco.model.contacts.continued`); how a closed-loop run sees the scenario after its end."""
        return continued(self.contacts, self.duration)

    def continued_contact_points_at(self, t: float) -> ContactSet:
        """Active contact points at any time ``t >= 0``, past t_K those of the last sample."""
        return contact_set_at(self.continued_contacts, t)
