"""Chosen contact positions: the positions of region phases as data, and contacts with them substituted.

A planner that chooses where region phases are made (aqp, ``docs/aqp.md``) reports a
:class:`ContactPositions`; :meth:`~baloco.model.Scenario.with_positions` turns the scenario into one
whose region phases are fixed there, so that every consumer of fixed contacts (the balance check, the
methods, the plots, the viewer, the controller's plant) works unchanged on it. The trajectory file
records the same table as ``contact_positions``.
"""

from __future__ import annotations

from collections.abc import Collection, Iterator, Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..exceptions import ScenarioError
from .contacts import Contact
from .regions import Foothold
from .values import IN_MEMORY, shown


@dataclass(frozen=True)
class ContactPositions:
    """The position of every phase of some contacts: ``{name: (phases, 3)}`` [m], world frame, each
    contact's phases in the scenario's phase order (as listed in the file); fixed phases repeat their
    given position.

    Attributes:
        table: The positions of each named contact.
    """

    table: Mapping[str, NDArray[np.float64]]

    def __post_init__(self) -> None:
        if not isinstance(self.table, Mapping):
            raise ScenarioError(IN_MEMORY, "contact_positions", f"expected a mapping, got {shown(self.table)}")
        coerced = {}
        for name, rows in self.table.items():
            array = np.array(rows, dtype=float)
            if array.ndim != 2 or array.shape[1] != 3 or not np.all(np.isfinite(array)):
                raise ScenarioError(
                    IN_MEMORY, f"contact_positions.{name}", f"expected a list of [x, y, z] positions, got {shown(rows)}"
                )
            coerced[str(name)] = array
        object.__setattr__(self, "table", coerced)

    def __getitem__(self, name: str) -> NDArray[np.float64]:
        return self.table[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self.table)

    def __len__(self) -> int:
        return len(self.table)

    def to_dict(self) -> dict[str, list[list[float]]]:
        """The table as plain lists (the trajectory file's ``contact_positions``)."""
        return {name: rows.tolist() for name, rows in self.table.items()}


@dataclass(frozen=True)
class FreePhase:
    """A region phase of a scenario: where its contact may be made, and when.

    Attributes:
        contact: Name of the contact.
        contact_index: Index of the contact in the scenario.
        phase_index: Index of the phase among the contact's phases sorted by start time.
        listed: Index of the phase as listed in the file (its row in :class:`ContactPositions`).
        foothold: The feasible positions p = origin + basis^T w, A w <= b.
        start: Time the contact is made [s].
        end: Time it is broken [s], ``None`` for the horizon's end.
    """

    contact: str
    contact_index: int
    phase_index: int
    listed: int
    foothold: Foothold
    start: float
    end: float | None


def free_phases(contacts: tuple[Contact, ...]) -> tuple[FreePhase, ...]:
    """The region phases of ``contacts``, contact by contact, each one's in time order."""
    return tuple(
        FreePhase(contact.name, j, k, contact.listed[k], hold, phase.start, phase.end)
        for j, contact in enumerate(contacts)
        for k, (phase, hold) in enumerate(zip(contact.phases, contact.footholds, strict=True))
        if hold is not None
    )


def current_positions(contacts: tuple[Contact, ...]) -> ContactPositions:
    """The positions of every phase of the contacts that have a region phase (a region phase's: its
    :attr:`~baloco.model.Phase.position`, the inset region's centre)."""
    table = {}
    for contact in contacts:
        if any(hold is not None for hold in contact.footholds):
            rows = np.zeros((len(contact.phases), 3))
            for k, phase in enumerate(contact.phases):
                rows[contact.listed[k]] = phase.position
            table[contact.name] = rows
    return ContactPositions(table)


def fixed_at(
    contacts: tuple[Contact, ...], positions: ContactPositions, which: Collection[tuple[str, int]] | None = None
) -> tuple[Contact, ...]:
    """``contacts`` with their region phases fixed at ``positions`` (only the phases ``which`` names, as
    ``(contact, listed phase index)``, when given); fixed phases and contacts ``positions`` leaves out are
    kept. The positions need not lie in their regions (the balance check judges that).

    Raises:
        ScenarioError: at ``contact_positions.NAME`` for an unknown contact or a wrong number of positions.
    """
    names = {contact.name for contact in contacts}
    for name in positions:
        if name not in names:
            raise ScenarioError(
                IN_MEMORY,
                f"contact_positions.{name}",
                f"expected a contact of the scenario ({', '.join(sorted(names))})",
            )
    out = []
    for contact in contacts:
        if contact.name not in positions.table:
            out.append(contact)
            continue
        rows = positions[contact.name]
        if len(rows) != len(contact.phases):
            raise ScenarioError(
                IN_MEMORY,
                f"contact_positions.{contact.name}",
                f"expected one position per phase ({len(contact.phases)}), got {len(rows)}",
            )
        listed = list(contact.phases)
        for k, phase in enumerate(contact.phases):
            row = contact.listed[k]
            chosen = phase.region is not None and (which is None or (contact.name, row) in which)
            listed[row] = replace(phase, region=None, position=rows[row]) if chosen else phase
        out.append(replace(contact, phases=tuple(listed)))  # in listed order: the file's order survives
    return tuple(out)


def positions_from(data: Any) -> ContactPositions:
    """A :class:`ContactPositions` from a mapping ``{name: [[x, y, z], ...]}`` (or one already built)."""
    return data if isinstance(data, ContactPositions) else ContactPositions(data)
