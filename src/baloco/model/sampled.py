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


SetMemo = dict[tuple[int, ...], tuple[tuple[Support, ...], ContactSet]]
"""Contact sets by the identities of their supports (the supports kept with each, so that they stay alive)."""


def sampled_sets(
    supports: tuple[Support, ...], activity: NDArray[np.bool_], memo: SetMemo | None = None
) -> tuple[ContactSet, ...]:
    """The contact set of each sample (a column of ``activity``, :func:`phase_activity`) from the phases'
    ``supports`` (:func:`phase_supports`): one object per distinct set of active phases, and with ``memo``
    (kept across scenarios whose phases share their support objects) one per distinct set of supports across
    them."""
    known: dict[bytes, ContactSet] = {}
    out = []
    for active in np.ascontiguousarray(activity.T):
        key = active.tobytes()
        if key not in known:
            chosen = tuple(support for support, on in zip(supports, active.tolist(), strict=True) if on)
            known[key] = ContactSet.from_supports(chosen) if memo is None else _kept_set(chosen, memo)
        out.append(known[key])
    return tuple(out)


def _kept_set(supports: tuple[Support, ...], memo: SetMemo) -> ContactSet:
    """The contact set of ``supports``, made once per ``memo``."""
    key = tuple(map(id, supports))
    kept = memo.get(key)
    if kept is None:
        kept = memo[key] = (supports, ContactSet.from_supports(supports))
    return kept[1]
