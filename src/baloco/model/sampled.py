"""A scenario's contacts on its time grid: the support of every phase, which phases are active at each
sample (the phase rule of :mod:`~baloco.model.contacts`), and each sample's contact set.

Phases are flattened contact by contact, phase by phase (each contact's phases in time order), the order
of a contact set's supports.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .contacts import Contact, ContactSet, Frames, Support, make_support


def phase_supports(contacts: tuple[Contact, ...]) -> tuple[Support, ...]:
    """The support of every phase of ``contacts``, flattened; rectangles of one size, normal and yaw share
    their axes and corner offsets."""
    frames: Frames = {}
    return tuple(make_support(contact, phase, frames) for contact in contacts for phase in contact.phases)


def phase_activity(contacts: tuple[Contact, ...], times: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Whether each phase of ``contacts`` (flattened) is active at each of ``times``, ``(phases, len(times))``."""
    rows = [phase.active_at(times) for contact in contacts for phase in contact.phases]
    return np.array(rows, dtype=bool).reshape(len(rows), len(times))


def sampled_sets(supports: tuple[Support, ...], activity: NDArray[np.bool_]) -> tuple[ContactSet, ...]:
    """The contact set of each sample (a column of ``activity``, :func:`phase_activity`) from the phases'
    ``supports`` (:func:`phase_supports`): one object per distinct set of active phases."""
    known: dict[bytes, ContactSet] = {}
    out = []
    for active in np.ascontiguousarray(activity.T):
        key = active.tobytes()
        if key not in known:
            known[key] = ContactSet.from_supports(
                tuple(support for support, on in zip(supports, active.tolist(), strict=True) if on)
            )
        out.append(known[key])
    return tuple(out)
