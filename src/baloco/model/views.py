"""What a scenario's contacts are over time: per sample, at any time, past the horizon, where the
planner chooses a position (the region phases), and as the planners see them (with the balance margin).

:class:`ContactViews` is a base of :class:`~baloco.model.Scenario`: every
view is derived from the scenario's ``contacts``, ``dt`` and ``duration``
(the planners' also from its ``balance_margin`` and ``robot``) and computed once.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from .contacts import Contact, ContactSet, Support, contact_set_at, continued
from .margin import DEFAULT_MARGIN, NO_MARGIN, BalanceMargin, planning_sets
from .positions import ContactPositions, FreePhase, current_positions, free_phases
from .robot_spec import RobotSpec
from .sampled import phase_activity, phase_supports, sampled_sets
from .stacked import StackedContacts, stack


class ContactViews:
    """The time grid of a scenario and the views of its contacts on it (a base of ``Scenario``)."""

    contacts: tuple[Contact, ...]
    dt: float
    duration: float
    balance_margin: BalanceMargin | None
    robot: RobotSpec | None

    @property
    def num_intervals(self) -> int:
        """Number K of sampling intervals."""
        return round(self.duration / self.dt)

    @cached_property
    def times(self) -> NDArray[np.float64]:
        """Sample times t_i = i dt, i = 0..K, computed once (read-only)."""
        times = np.arange(self.num_intervals + 1, dtype=np.float64) * self.dt
        times.flags.writeable = False
        return times

    @cached_property
    def phase_supports(self) -> tuple[Support, ...]:
        """The support of every phase, contact by contact, phase by phase (:mod:`~baloco.model.sampled`)."""
        return phase_supports(self.contacts)

    @cached_property
    def phase_activity(self) -> NDArray[np.bool_]:
        """Whether each phase (in :attr:`phase_supports`' order) is active at each sample t_0..t_K,
        ``(phases, K+1)``."""
        return phase_activity(self.contacts, self.times)

    @cached_property
    def contact_sets(self) -> tuple[ContactSet, ...]:
        """Active contact points at each sample t_0..t_K."""
        return sampled_sets(self.phase_supports, self.phase_activity)

    @cached_property
    def stacked_contacts(self) -> StackedContacts:
        """The contact sets of all samples t_0..t_K, padded into arrays."""
        return stack(self.contact_sets)

    @property
    def margin(self) -> BalanceMargin:
        """The balance margin the planners keep: ``balance_margin`` when given, else
        :data:`~baloco.model.margin.DEFAULT_MARGIN` when the scenario names a robot, else none."""
        if self.balance_margin is not None:
            return self.balance_margin
        return NO_MARGIN if self.robot is None else DEFAULT_MARGIN

    @cached_property
    def planner_contact_sets(self) -> tuple[ContactSet, ...]:
        """The contact sets the planners use at each sample t_0..t_K: :attr:`contact_sets` inset by
        :attr:`margin` (:mod:`~baloco.model.margin`), the same objects without a margin."""
        return planning_sets(self.contact_sets, self.margin)

    @cached_property
    def planner_stacked_contacts(self) -> StackedContacts:
        """:attr:`planner_contact_sets` padded into arrays (:attr:`stacked_contacts` without a margin)."""
        if self.margin.is_zero:
            return self.stacked_contacts
        return stack(self.planner_contact_sets)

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
