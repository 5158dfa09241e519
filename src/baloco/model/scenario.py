"""Scenarios: the robot, the time grid, the CoM boundary conditions and the contacts.

A :class:`Scenario` is the planning problem as written in a scenario file
(``docs/formats.md``, the project's copy of the scenario contract). It is
immutable; :attr:`Scenario.contact_sets` turns its contact timing into one
:class:`~baloco.model.contacts.ContactSet` per sample, once.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass, field, fields, replace
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..exceptions import ScenarioError
from .contacts import Contact, Support
from .edit import moved_phase, named, with_contact
from .equality import ValueEquality
from .margin import BalanceMargin
from .positions import ContactPositions, fixed_at, positions_from
from .reference import Reference, Targets, Weights
from .robot_spec import RobotSpec
from .sampled import SetMemo, sampled_sets
from .terrain import Solid
from .validate import checked_cut, checked_fields, flight_infeasibility
from .values import DEFAULT_GRAVITY, IN_MEMORY, within
from .views import ContactViews


@dataclass(frozen=True, eq=False)
class Scenario(ContactViews, Targets, ValueEquality):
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
        balance_margin: ``balance.margin``, ``None`` when not given (:attr:`margin`: the default rule).
        terrain: The solids the contacts rest on (:mod:`~baloco.model.terrain`); empty: the floor z = 0 (0.2).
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
    source: str = field(default="<memory>", compare=False)
    robot: RobotSpec | None = None
    final_velocity: NDArray[np.float64] | None = None
    final_acceleration: NDArray[np.float64] | None = None
    balance_margin: BalanceMargin | None = None
    terrain: tuple[Solid, ...] = ()

    def __post_init__(self) -> None:
        try:
            for name, value in checked_fields(vars(self)).items():
                object.__setattr__(self, name, value)
        except ScenarioError as error:
            if self.source == IN_MEMORY:
                raise
            raise within(error, self.source, "") from None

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

    def with_margin(self, margin: BalanceMargin | None) -> Scenario:
        """This scenario with ``balance.margin`` ``margin`` (``None``: the default rule), validated as the file."""
        return replace(self, balance_margin=margin)

    def with_contact(self, contact: Contact) -> Scenario:
        """This scenario with ``contact`` added, or replacing the contact of the same name (validated)."""
        return replace(self, contacts=with_contact(self.contacts, contact))

    def contact(self, name: str) -> Contact:
        """The contact called ``name``.

        Raises:
            KeyError: when there is none.
        """
        return named(self.contacts, name)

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
            ScenarioError: at ``contacts[j].phases`` when the contact has no phase ``index`` (its data: the
                scenario's source, that key, the valid range).
        """
        changes = {
            key: value for key, value in (("position", position), ("start", start), ("yaw", yaw)) if value is not None
        }
        if end != "keep":
            changes["end"] = end
        return self.with_contact(moved_phase(self.contacts, self.source, name, index, changes))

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

    @cached_property
    def sampled_target(self) -> NDArray[np.float64] | None:
        """:meth:`target` at the samples t_0..t_K ``(K+1, 3)`` [m], computed once (read-only)."""
        target = self.target(self.times)
        if target is not None:
            target.flags.writeable = False
        return target

    @cached_property
    def infeasibility(self) -> str | None:
        """Why no plan can do this scenario's task, ``None`` when nothing in the scenario alone says so: a flight
        sample (t_1..t_K, and t_0 when the initial acceleration is free) with ``max_acceleration`` below g."""
        first = 0 if self.initial_acceleration is None else 1
        return flight_infeasibility(self.gravity, self.max_acceleration, self.times[first:], self.contact_sets[first:])


_FIELDS = tuple(f.name for f in fields(Scenario))
_CUT = frozenset(
    (
        "name",
        "duration",
        "initial_position",
        "initial_velocity",
        "initial_acceleration",
        "final_position",
        "reference",
        "contacts",
    )
)


def cut_scenario(
    scenario: Scenario, supports: tuple[Support, ...] | None = None, memo: SetMemo | None = None, **changes: Any
) -> Scenario:
    """``dataclasses.replace(scenario, **changes)`` for a scenario the library cuts from ``scenario`` (a
    receding-horizon window): another ``name``, ``duration``, CoM state (``initial_*``, ``final_position``) and
    ``reference`` (a :class:`Reference`), and ``contacts`` whose phases are ``scenario``'s own retimed or dropped
    (:func:`~baloco.model.edit.with_retimed_phases`). Checked in what such a cut can break
    (:func:`~baloco.model.validate.checked_cut`), with the errors of a scenario built afresh; ``scenario``
    itself was checked when it was made. ``supports``, when the caller has them, are the cut's
    :attr:`~Scenario.phase_supports` (those of ``scenario``'s phases: a retiming does not move them), and its
    contact sets are then made from them, one object per distinct set of supports in ``memo``
    (:func:`~baloco.model.sampled.sampled_sets`).

    Raises:
        ScenarioError: as :class:`Scenario` would, e.g. at ``com.initial_position`` for a NaN state.
        TypeError: for a change a cut does not make.
    """
    other = changes.keys() - _CUT
    if other:
        raise TypeError(f"a cut does not change {', '.join(sorted(other))}")
    values = {name: getattr(scenario, name) for name in _FIELDS}
    values.update(changes)
    try:
        values.update(checked_cut(values))
    except ScenarioError as error:
        if scenario.source == IN_MEMORY:
            raise
        raise within(error, scenario.source, "") from None
    cut = object.__new__(Scenario)
    vars(cut).update(values)
    if supports is not None:
        vars(cut)["phase_supports"] = supports
        vars(cut)["contact_sets"] = sampled_sets(supports, cut.phase_activity, memo)
    return cut


def weight(scenario: Scenario) -> float:
    """The robot's weight M |g| [N], the unit the paper gives residuals in (as fractions of it)."""
    return scenario.mass * float(np.linalg.norm(scenario.gravity))
