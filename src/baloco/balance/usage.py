"""Warnings for contacts a plan can never use: the usual sign of a wrong normal or a misplaced contact."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..model import Scenario
from ..model.contacts import make_support
from .criterion import usable_mask


@dataclass(frozen=True)
class ContactWarning:
    """A contact phase that no CoM position of the plan can use.

    Attributes:
        contact: The contact's name.
        phase: Index of the phase in the contact's (time-sorted) phases.
        start: The phase's start [s].
        end: The phase's end [s], ``None`` for the horizon's end.
        reason: What is wrong, in words.
    """

    contact: str
    phase: int
    start: float
    end: float | None
    reason: str

    def __str__(self) -> str:
        end = "the end" if self.end is None else f"{self.end:g} s"
        return f"contact {self.contact!r}, phase {self.phase} ({self.start:g} s to {end}): {self.reason}"


def contact_warnings(scenario: Scenario, plans: Sequence[NDArray[np.float64]]) -> list[ContactWarning]:
    """The contact phases of ``scenario`` that none of ``plans`` can use.

    Each plan is CoM positions at the samples t_0..t_K, ``(K+1, 3)`` [m] (for
    instance the straight-line guess and a result). A phase is reported when
    none of its points is usable (the CoM inside its friction cone) at any
    sample where it is active, in any plan; or when its normal points away
    from every CoM position of every plan (n . (x - c) <= 0: the robot is
    behind the surface, usually a sign error).
    """
    out: list[ContactWarning] = []
    times = scenario.times
    for contact in scenario.contacts:
        for index, phase in enumerate(contact.phases):
            support = make_support(contact, phase)
            active = phase.active_at(times)
            behind = True
            used = False
            n = len(support.points)
            normals = np.tile(support.normal, (n, 1))
            friction = np.full(n, np.inf if support.friction is None else support.friction)
            for com in plans:
                heights = (com - support.position) @ support.normal
                behind &= bool(np.all(heights <= 0))
                rows = com[: len(times)][active]
                if len(rows):
                    used |= bool(usable_mask(support.points, normals, friction, rows).any())
            if behind:
                reason = "its normal points away from every CoM position of the plan (is its sign wrong?)"
            elif active.any() and not used:
                reason = "its friction cone never contains the CoM, so it never carries force"
            else:
                continue
            out.append(ContactWarning(contact.name, index, phase.start, phase.end, reason))
    return out
