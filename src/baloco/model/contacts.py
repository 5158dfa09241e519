"""Per-sample contact sets: the one place where contact timing becomes geometry.

Every solver, the balance checker and the plots read the contact points of a
sample from :attr:`baloco.model.Scenario.contact_sets`; nothing else looks
at phase times.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Any, Literal, get_args

import numpy as np
from numpy.typing import NDArray

from ..exceptions import ScenarioError
from .equality import ValueEquality
from .geometry import rectangle_axes
from .ranges import TimeRange
from .regions import ContactRegion, Foothold, foothold
from .values import (
    FORCE,
    FRICTION,
    IN_MEMORY,
    LENGTHS,
    TIME,
    YAW,
    number,
    numbers,
    optional_number,
    shown,
    text,
    unit_normal,
    vector,
    vectors,
    within,
)

TIME_EPS = 1e-9  # [s] tolerance of the phase activity rule and of duration / dt
SURFACE_WORDS = ("rail", "wall", "bar", "handle", "table", "ledge", "step", "stair")

ShapeKind = Literal["rectangle", "point", "points"]
Frames = dict[tuple[object, ...], tuple[NDArray[np.float64], NDArray[np.float64]]]
"""A rectangle's axes and corner offsets by shape size, normal and yaw (:func:`make_support`)."""


def _set(obj: object, name: str, value: Any) -> None:
    """Store a coerced value on a frozen dataclass during its validation."""
    object.__setattr__(obj, name, value)


@dataclass(frozen=True, eq=False)
class Shape(ValueEquality):
    """Contact points of a contact, relative to a phase's position.

    Validated on construction; errors name the format's keys below the shape
    (``rectangle[1]``, ``points[0][2]``).

    Attributes:
        kind: ``rectangle``, ``point`` or ``points``.
        size: Length and width of a rectangle [m], else ``None``.
        offsets: Explicit world-frame offsets [m] of a ``points`` shape, ``(n, 3)``.
    """

    kind: ShapeKind
    size: tuple[float, float] | None = None
    offsets: NDArray[np.float64] | None = None

    def __post_init__(self) -> None:
        kinds = get_args(ShapeKind)
        if self.kind not in kinds:
            raise ScenarioError(IN_MEMORY, "", f"expected exactly one of: {' | '.join(sorted(kinds))}")
        if self.kind == "rectangle":
            length, width = numbers(self.size, "rectangle", LENGTHS, 2, "a list of 2 numbers > 0 (length, width)")
            _set(self, "size", (float(length), float(width)))
        elif self.size is not None:
            raise ScenarioError(IN_MEMORY, "rectangle", f"expected no size for a {self.kind!r} shape")
        if self.kind == "points":
            _set(self, "offsets", vectors(self.offsets, "points", "a list of at least 1 offset [dx, dy, dz]"))
        elif self.offsets is not None:
            raise ScenarioError(IN_MEMORY, "points", f"expected no offsets for a {self.kind!r} shape")

    @property
    def num_points(self) -> int:
        """Number of contact points of one phase."""
        if self.kind == "rectangle":
            return 4
        return 1 if self.offsets is None else len(self.offsets)


@dataclass(frozen=True, eq=False)
class Phase(ValueEquality):
    """One interval during which a contact is made at a fixed place.

    Validated on construction (array-likes are coerced); errors name the
    format's keys of a phase (``end``, ``position[1]``).

    Attributes:
        start: Time the contact is made [s], >= 0.
        end: Time it is broken [s], after ``start``; ``None`` means the horizon's end.
        position: Contact position [m]. For a region phase it is derived: the centre of the region inset by
            the margin and the shape (:attr:`~baloco.model.regions.Foothold.centre`, set by the phase's
            :class:`Contact`), the position every consumer uses until a planner chooses one
            (:meth:`~baloco.model.Scenario.with_positions`); a position given with a region is replaced.
        yaw: Rotation of a rectangle about the normal [rad].
        normal: Surface normal override (normalised), ``None`` to use the contact's.
        friction: Friction coefficient override, ``None`` to use the contact's.
        region: Where a planner may choose the position (``region`` and ``region_margin`` of the format),
            ``None`` for a fixed position.
        start_range: When a planner may choose ``start`` (a range of the format), ``None`` for a fixed time;
            ``start`` is then the nominal time (:attr:`~baloco.model.ranges.TimeRange.nominal`).
        end_range: Likewise for ``end``.
    """

    start: float
    end: float | None
    position: NDArray[np.float64]
    yaw: float = 0.0
    normal: NDArray[np.float64] | None = None
    friction: float | None = None
    region: ContactRegion | None = None
    start_range: TimeRange | None = None
    end_range: TimeRange | None = None

    def __post_init__(self) -> None:
        for key in ("start_range", "end_range"):
            if getattr(self, key) is not None and not isinstance(getattr(self, key), TimeRange):
                raise ScenarioError(
                    IN_MEMORY, key[: -len("_range")], f"expected a TimeRange, got {shown(getattr(self, key))}"
                )
        start = number(self.start, "start", TIME)
        if start < 0:
            raise ScenarioError(
                IN_MEMORY, "start", f"expected a start >= 0 (the samples begin at t = 0), got {start:g}"
            )
        end = optional_number(self.end, "end", TIME)
        if end is not None and end <= start:
            raise ScenarioError(IN_MEMORY, "end", f"expected an end after start = {start}, got {end}")
        _set(self, "start", start)
        _set(self, "end", end)
        if self.region is not None and not isinstance(self.region, ContactRegion):
            raise ScenarioError(IN_MEMORY, "region", f"expected a ContactRegion, got {shown(self.region)}")
        if self.region is not None and self.position is None:
            _set(self, "position", self.region.origin)
        else:
            _set(self, "position", vector(self.position, "position"))
        _set(self, "yaw", number(self.yaw, "yaw", YAW))
        _set(self, "normal", None if self.normal is None else unit_normal(self.normal, "normal"))
        _set(self, "friction", optional_number(self.friction, "friction", FRICTION))

    def is_active(self, t: float) -> bool:
        """Whether the phase is active at time ``t`` (format rule: from start - eps to end - eps, exclusive)."""
        return bool(self._active(t))

    def active_at(self, times: NDArray[np.float64]) -> NDArray[np.bool_]:
        """:meth:`is_active` at each of ``times`` ``(n,)`` [s]."""
        return np.asarray(self._active(times), dtype=bool)

    def _active(self, t: Any) -> Any:
        """The rule on a time or an array of times (one expression for both)."""
        started = t >= self.start - TIME_EPS
        return started if self.end is None else started & (t < self.end - TIME_EPS)

    def lasts_past(self, t: float) -> bool:
        """Whether the phase is active at some time >= ``t`` or has not ended by ``t``."""
        return self.end is None or t < self.end - TIME_EPS


@dataclass(frozen=True, eq=False)
class Contact(ValueEquality):
    """A robot body (foot, hand) that touches the environment in phases.

    Validated on construction; errors name the format's keys of a contact
    (``normal``, ``phases[1].start``, with the phases' indices as given).
    A contact built in Python may have no phase (it is never made); a file's
    contact lists at least one.

    Attributes:
        name: Unique name, e.g. ``left_foot``.
        shape: Where its contact points are relative to a phase's position.
        normal: Unit surface normal, from the environment into the robot (normalised).
        friction: Coulomb coefficient, ``None`` for no friction limit.
        phases: Non-overlapping phases, sorted by start time.
        reach: Largest distance from the CoM to a phase's position while the
            contact is active [m] (a leg or arm length), ``None`` for no limit.
        max_force: Largest norm of the contact's force [N], ``None`` for no limit. Shared evenly by its
            points: each of its n points carries at most ``max_force / n`` (so the total stays within it).
        grasp: Whether the contact grips (a hand on a rail or handle): its points may pull as well as push
            along the line through the CoM (negative multipliers), with no friction cone; only for ``point``
            and ``points`` shapes, and ``max_force`` is required.
        listed: Index of each sorted phase in the order the phases were given.
        footholds: For each sorted phase, where its position may be (its region placed under the shape),
            ``None`` for a fixed phase.
    """

    name: str
    shape: Shape
    normal: NDArray[np.float64]
    friction: float | None
    phases: tuple[Phase, ...]
    reach: float | None = None
    max_force: float | None = None
    grasp: bool = False
    listed: tuple[int, ...] = field(init=False, repr=False, compare=False)
    footholds: tuple[Foothold | None, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        text(self.name, "name", non_empty=True, printable=True)
        if not isinstance(self.shape, Shape):
            raise ScenarioError(IN_MEMORY, "shape", f"expected a Shape, got {type(self.shape).__name__}")
        _set(self, "normal", unit_normal(self.normal, "normal"))
        _set(self, "friction", optional_number(self.friction, "friction", FRICTION))
        _set(self, "reach", optional_number(self.reach, "reach", LENGTHS))
        _set(self, "max_force", optional_number(self.max_force, "max_force", FORCE))
        if not isinstance(self.grasp, bool | np.bool_):
            raise ScenarioError(IN_MEMORY, "grasp", f"expected true or false, got {shown(self.grasp)}")
        _set(self, "grasp", bool(self.grasp))
        if self.grasp and self.shape.kind == "rectangle":
            raise ScenarioError(IN_MEMORY, "grasp", "expected a point or points shape for a grasp, got a rectangle")
        if self.grasp and self.max_force is None:
            raise ScenarioError(IN_MEMORY, "max_force", "required with grasp: true; expected a number > 0 [N]")
        if not isinstance(self.phases, list | tuple):
            raise ScenarioError(IN_MEMORY, "phases", f"expected a list of phases, got {type(self.phases).__name__}")
        for k, phase in enumerate(self.phases):
            if not isinstance(phase, Phase):
                raise ScenarioError(IN_MEMORY, f"phases[{k}]", f"expected a Phase, got {type(phase).__name__}")
        order = sorted(range(len(self.phases)), key=lambda k: self.phases[k].start)
        for a, b in itertools.pairwise(order):
            first, second = self.phases[a], self.phases[b]
            if first.end is None or second.start < first.end - TIME_EPS:
                raise ScenarioError(
                    IN_MEMORY,
                    f"phases[{b}].start",
                    f"expected phases of one contact not to overlap; it overlaps phases[{a}]",
                )
        phases = [self.phases[k] for k in order]
        footholds: list[Foothold | None] = [None] * len(phases)
        for k, phase in enumerate(phases):
            if phase.region is None:
                continue
            normal = self.normal if phase.normal is None else phase.normal
            try:
                footholds[k] = foothold(phase.region, normal, shape_points(self.shape, normal, phase.yaw))
            except ScenarioError as error:
                raise within(error, error.source, f"phases[{order[k]}]") from None
            phases[k] = replace(phase, position=footholds[k].centre)  # type: ignore[union-attr]
        _set(self, "phases", tuple(phases))
        _set(self, "listed", tuple(order))
        _set(self, "footholds", tuple(footholds))

    def with_phases(self, phases: Sequence[Phase]) -> Contact:
        """This contact with its phases replaced by ``phases``, given in time order like :attr:`phases`; they
        are listed in the file's order again, so that listed indices keep naming the same phases."""
        listed: list[Phase] = list(phases)
        for k, phase in enumerate(phases):
            listed[self.listed[k]] = phase
        return replace(self, phases=tuple(listed))

    def phase(
        self,
        start: float,
        end: float | None = None,
        *,
        position: Any = None,
        yaw: float = 0.0,
        normal: Any = None,
        friction: float | None = None,
        region: Any = None,
        region_margin: float = 0.0,
    ) -> Contact:
        """This contact with one more phase: made from ``start`` to ``end`` [s] (``None``: the horizon's
        end) at ``position`` ``(3,)`` [m], world frame, or anywhere a planner chooses inside ``region`` (a
        convex polygon ``(m, 3)`` [m] on the contact's plane) with the shape ``region_margin`` [m] inside
        its edges; ``yaw`` [rad] turns a rectangle about the normal; ``normal`` and ``friction`` override
        the contact's for this phase.

        Raises:
            ScenarioError: at ``phases[k]...`` for a bad value, an overlap with another phase, or not
                exactly one of ``position`` and ``region``.
        """
        k = len(self.phases)
        try:
            if (position is None) == (region is None):
                raise ScenarioError(IN_MEMORY, "position", "expected exactly one of position and region")
            area = None if region is None else ContactRegion(region, region_margin)
            added = Phase(start, end, position, yaw, normal, friction, area)
        except ScenarioError as error:
            raise within(error, error.source, f"phases[{k}]") from None
        return replace(self, phases=(*self.phases, added))


@dataclass(frozen=True)
class Support:
    """One contact in one of its phases: a foot on the ground, a hand on a wall.

    Attributes:
        name: Name of the contact.
        kind: Shape kind of the contact.
        position: The phase's position [m].
        normal: Unit surface normal, from the environment into the robot.
        friction: Coulomb coefficient, ``None`` for no friction limit.
        points: Contact points [m], ``(k, 3)``; for a rectangle the corners in
            counter-clockwise order about the normal, starting at (+u, +v).
        axes: For a rectangle, its length and width axes (u, v), ``(2, 3)``.
        size: For a rectangle, its length and width [m].
        reach: Largest CoM distance from ``position`` [m], ``None`` for no limit.
        max_force: Largest norm of the support's force [N], ``None`` for no limit.
        grasp: Whether its points may pull (see :class:`Contact`).
    """

    name: str
    kind: ShapeKind
    position: NDArray[np.float64]
    normal: NDArray[np.float64]
    friction: float | None
    points: NDArray[np.float64]
    axes: NDArray[np.float64] | None = None
    size: tuple[float, float] | None = None
    reach: float | None = None
    max_force: float | None = None
    grasp: bool = False

    @property
    def point_force_limit(self) -> float:
        """Largest force norm of each of its points [N]: ``max_force`` shared evenly, ``inf`` for no limit."""
        return math.inf if self.max_force is None else self.max_force / len(self.points)


@dataclass(frozen=True)
class ContactSet:
    """The contact points active at one sample.

    Attributes:
        supports: Active supports, in the scenario's contact order.
        points: All their contact points stacked [m], ``(n, 3)``.
        normals: Unit normal of each point, ``(n, 3)``.
        friction: Friction coefficient of each point, ``inf`` for no limit, ``(n,)``.
        names: Contact name of each point.
        support_index: Index into ``supports`` of each point, ``(n,)``.
        force_limits: Largest force norm of each point [N], ``inf`` for no limit, ``(n,)``
            (:attr:`Support.point_force_limit`).
        grasp: Which points may pull, ``(n,)``.
    """

    supports: tuple[Support, ...]
    points: NDArray[np.float64]
    normals: NDArray[np.float64]
    friction: NDArray[np.float64]
    names: tuple[str, ...]
    support_index: NDArray[np.int64]
    force_limits: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    grasp: NDArray[np.bool_] = field(default_factory=lambda: np.zeros(0, dtype=bool))

    def __post_init__(self) -> None:
        n = len(self.names)
        if len(self.force_limits) != n:
            _set(self, "force_limits", np.full(n, np.inf))
        if len(self.grasp) != n:
            _set(self, "grasp", np.zeros(n, dtype=bool))

    @cached_property
    def has_force_bounds(self) -> bool:
        """Whether some point has a force limit or may pull (the multipliers are then boxed, not only >= 0)."""
        return bool(np.isfinite(self.force_limits).any() or self.grasp.any())

    @property
    def size(self) -> int:
        """Number of active contact points."""
        return len(self.names)

    @property
    def is_flight(self) -> bool:
        """Whether no contact is active."""
        return self.size == 0

    @classmethod
    def from_supports(cls, supports: tuple[Support, ...]) -> ContactSet:
        """Stack the points of ``supports`` into one contact set."""
        if not supports:
            empty = np.zeros((0, 3))
            return cls((), empty, empty.copy(), np.zeros(0), (), np.zeros(0, dtype=np.int64))
        counts = [len(s.points) for s in supports]
        owner = [k for k, n in enumerate(counts) for _ in range(n)]  # the support of each point
        return cls(
            supports=supports,
            points=np.concatenate([s.points for s in supports]),
            normals=np.array([s.normal for s in supports], dtype=float)[owner],
            friction=np.array([np.inf if supports[k].friction is None else supports[k].friction for k in owner]),
            names=tuple(supports[k].name for k in owner),
            support_index=np.array(owner, dtype=np.int64),
            force_limits=np.array([supports[k].point_force_limit for k in owner], dtype=float),
            grasp=np.array([supports[k].grasp for k in owner], dtype=bool),
        )


def surface_kind(name: str, normal: NDArray[np.float64]) -> str:
    """What a contact rests on, for labels: a word of its name that names a surface (``rail``, ``wall``...),
    else the surface's orientation from its normal (``ground``, ``vertical surface``, ``inclined surface``)."""
    for word in name.lower().replace("-", "_").split("_"):
        if word in SURFACE_WORDS:
            return word
    if normal[2] >= 0.9:
        return "ground"
    if abs(normal[2]) <= 0.1:
        return "vertical surface"
    return "inclined surface"


def shape_points(shape: Shape, normal: NDArray[np.float64], yaw: float) -> NDArray[np.float64]:
    """The offsets of ``shape``'s points from a phase's position on a surface of unit ``normal`` at ``yaw``
    [m], ``(k, 3)``; a rectangle's corners counter-clockwise about the normal, starting at (+u, +v)."""
    if shape.kind == "rectangle":
        return _corners(shape, rectangle_axes(normal, yaw))
    if shape.kind == "points":
        assert shape.offsets is not None
        return np.array(shape.offsets)
    return np.zeros((1, 3))


def _corners(shape: Shape, axes: NDArray[np.float64]) -> NDArray[np.float64]:
    """A rectangle's corner offsets along its ``axes`` (u, v) (:func:`shape_points`)."""
    assert shape.size is not None
    length, width = shape.size
    signs = ((1, 1), (-1, 1), (-1, -1), (1, -1))
    return np.array([su * length / 2 * axes[0] + sv * width / 2 * axes[1] for su, sv in signs])


def make_support(contact: Contact, phase: Phase, frames: Frames | None = None) -> Support:
    """Geometry of ``contact`` during ``phase``; ``frames`` keeps the rectangle axes and corner offsets
    computed for each shape size, normal and yaw, for the supports of one scenario to share."""
    normal = contact.normal if phase.normal is None else phase.normal
    friction = contact.friction if phase.friction is None else phase.friction
    shape = contact.shape
    if shape.kind == "rectangle":
        key = (shape.size, normal.tobytes(), float(phase.yaw).hex())  # hex: a yaw of -0.0 is not 0.0's
        frame = None if frames is None else frames.get(key)
        if frame is None:
            axes = rectangle_axes(normal, phase.yaw)  # once: the corners' and the support's
            frame = (axes, _corners(shape, axes))
            if frames is not None:
                frames[key] = frame
        axes, corners = frame
        return Support(
            contact.name,
            "rectangle",
            phase.position,
            normal,
            friction,
            phase.position + corners,
            axes,
            shape.size,
            contact.reach,
            contact.max_force,
        )
    points = phase.position + shape_points(shape, normal, phase.yaw)
    return Support(
        contact.name,
        shape.kind,
        phase.position,
        normal,
        friction,
        points,
        reach=contact.reach,
        max_force=contact.max_force,
        grasp=contact.grasp,
    )


def contact_set_at(contacts: tuple[Contact, ...], t: float) -> ContactSet:
    """Contact points of ``contacts`` active at time ``t``."""
    supports = tuple(
        make_support(contact, phase) for contact in contacts for phase in contact.phases if phase.is_active(t)
    )
    return ContactSet.from_supports(supports)


def continued(contacts: tuple[Contact, ...], end: float) -> tuple[Contact, ...]:
    """``contacts`` continued past ``end`` (a scenario's last sample), the rule of closed-loop runs.

    A phase active at ``end`` never ends and a phase starting after ``end`` is
    dropped, so at every time t >= ``end`` the active contacts are those of
    ``end``, and before it they are unchanged.
    """
    out = []
    for contact in contacts:
        phases = tuple(
            replace(phase, end=None) if phase.is_active(end) else phase
            for phase in contact.phases
            if phase.start <= end + TIME_EPS
        )
        out.append(replace(contact, phases=phases))
    return tuple(out)
