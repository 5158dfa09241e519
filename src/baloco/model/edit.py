"""Changing one contact of a scenario: finding it by name, replacing it, moving one of its phases; and
retiming the phases of a contact the library derives from a valid one (a window's, :func:`retimed`).

The first work on a scenario's contact tuple; :class:`~baloco.model.Scenario`'s
``contact``, ``with_contact`` and ``move_phase`` apply them, so that the
result is validated as a file would be.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from ..exceptions import ScenarioError
from .contacts import Contact, Phase, Shape
from .values import within


def named(contacts: tuple[Contact, ...], name: str) -> Contact:
    """The contact called ``name``.

    Raises:
        KeyError: when there is none.
    """
    for contact in contacts:
        if contact.name == name:
            return contact
    raise KeyError(f"no contact {name!r}; contacts: {', '.join(c.name for c in contacts)}")


def with_contact(contacts: tuple[Contact, ...], contact: Contact) -> tuple[Contact, ...]:
    """``contacts`` with ``contact`` added, or replacing the contact of the same name (in its place)."""
    names = [c.name for c in contacts]
    if contact.name in names:
        j = names.index(contact.name)
        return (*contacts[:j], contact, *contacts[j + 1 :])
    return (*contacts, contact)


def moved_phase(
    contacts: tuple[Contact, ...], source: str, name: str, index: int, changes: Mapping[str, Any]
) -> Contact:
    """Contact ``name`` with its phase ``index`` (in time order) changed by ``changes`` (``position``,
    ``start``, ``end``, ``yaw``), validated; errors name ``contacts[j].phases[k]`` of ``source``.

    Raises:
        KeyError: when there is no such contact.
        ScenarioError: at ``contacts[j].phases`` when the contact has no phase ``index``; when a changed
            value or the phases it makes break the format's rules.
    """
    contact = named(contacts, name)
    j = contacts.index(contact)
    count = len(contact.phases)
    if isinstance(index, bool) or not isinstance(index, int | np.integer) or not -count <= index < count:
        raise ScenarioError(
            source,
            f"contacts[{j}].phases",
            f"expected a phase index in [{-count}, {count}) (contact {name!r} has {count} phase(s)), got {index!r}",
        )
    phase = contact.phases[index]
    try:
        moved = replace(phase, **changes)
    except ScenarioError as error:
        raise within(error, source, f"contacts[{j}].phases[{contact.listed[index]}]") from None
    try:
        return contact.with_phases([moved if p is phase else p for p in contact.phases])
    except ScenarioError as error:
        raise within(error, source, f"contacts[{j}]") from None


def retimed(phase: Phase, start: float, end: float | None) -> Phase:
    """``phase`` made from ``start`` to ``end`` [s] (``None``: the horizon's end) instead, for times the library
    derives from a valid phase's (a window's shift and clip, 0 <= ``start`` < ``end``): not validated again."""
    out = object.__new__(Phase)
    vars(out).update(vars(phase), start=start, end=end)
    return out


def with_retimed_phases(contact: Contact, shape: Shape, phases: Sequence[Phase]) -> Contact:
    """``contact`` with ``shape`` (valid, of its shape's kind) and ``phases`` (its own in time order, some
    dropped, the others :func:`retimed`): validated as any contact when a phase has a region (its foothold
    depends on the shape and the region's margin), else not again (nothing the change can break)."""
    if any(phase.region is not None for phase in phases):
        return replace(contact, shape=shape, phases=tuple(phases))
    out = object.__new__(Contact)
    count = len(phases)
    vars(out).update(
        vars(contact), shape=shape, phases=tuple(phases), listed=tuple(range(count)), footholds=(None,) * count
    )
    return out
