"""The balance margin (``balance.margin``): how far inside its contacts a plan keeps its forces.

A margin (``cop``, ``friction_angle``) is planned by giving the planners other contact points, once, here:

- a rectangle's corners c_j move towards its centre p, to c'_j = p + (1 - cop) (c_j - p), the corners of
  the *margin rectangle* whose half-sizes are (1 - cop) times the real ones;
- every friction coefficient mu becomes tan(atan(mu) - friction_angle).

A planned force is a non-negative combination of the generators c'_j - x, so its centre of pressure (the
weighted mean of the c'_j) lies in the margin rectangle, at least ``cop`` of each half-size inside the real
one, and its angle to the normal is at most atan(mu) - friction_angle. Point contacts get the friction margin
only; grasps and contacts without a friction limit have no cone to keep a force inside (and a grasp no
centre of pressure), so they are planned as they are. The balance check judges the real contacts; each
planned multiplier is a force through a margin corner, which :meth:`BalanceMargin.multipliers` writes back
on the real corners: c'_k - x = sum_l W_kl (c_l - x) with W = (1 - cop) I + cop / 4, so alpha = W alpha'.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from ..exceptions import ScenarioError
from .contacts import ContactSet, Support
from .values import IN_MEMORY, Bound, number

COP = Bound(0.0, 1.0, "", "< 1 (a fraction of the half-sizes)")
ANGLE = Bound(0.0, math.pi / 2, "rad", ">= 0 and below atan(mu) of every contact")


@dataclass(frozen=True)
class BalanceMargin:
    """How far inside its contacts a plan keeps its forces (``balance.margin`` of the scenario format).

    Validated on construction; errors name ``cop`` and ``friction_angle``.

    Attributes:
        cop: The centre of pressure of each rectangle stays this fraction of its half-length and
            half-width inside it, in [0, 1).
        friction_angle: Each force stays this angle [rad] inside its friction cone, in [0, pi/2) (the
            scenario also requires it below atan(mu) of every contact with a friction limit).
    """

    cop: float = 0.0
    friction_angle: float = 0.0

    def __post_init__(self) -> None:
        cop = number(self.cop, "cop", COP)
        if cop >= 1.0:
            raise ScenarioError(IN_MEMORY, "cop", f"expected a fraction below 1 (1 leaves no room at all), got {cop:g}")
        angle = number(self.friction_angle, "friction_angle", ANGLE)
        if angle >= math.pi / 2:
            raise ScenarioError(IN_MEMORY, "friction_angle", f"expected an angle below pi/2 rad, got {angle:g}")
        object.__setattr__(self, "cop", cop)
        object.__setattr__(self, "friction_angle", angle)

    @property
    def is_zero(self) -> bool:
        """Whether the margin asks for nothing (the planners then use the real contacts)."""
        return self.cop == 0.0 and self.friction_angle == 0.0

    def friction(self, mu: float | None) -> float | None:
        """The planned friction coefficient of a real ``mu``: tan(atan(mu) - friction_angle); ``None`` (no
        limit) stays ``None``."""
        if mu is None or self.friction_angle == 0.0:
            return mu
        return math.tan(math.atan(mu) - self.friction_angle)

    def support(self, support: Support) -> Support:
        """``support`` as the planners see it: a rectangle's corners moved to the margin rectangle, the
        friction coefficient reduced; a grasp unchanged."""
        if support.grasp:
            return support
        planned = replace(support, friction=self.friction(support.friction))
        if support.kind != "rectangle" or self.cop == 0.0:
            return planned
        assert support.size is not None
        scale = 1.0 - self.cop
        return replace(
            planned,
            points=support.position + scale * (support.points - support.position),
            size=(support.size[0] * scale, support.size[1] * scale),
        )

    def contact_set(self, contacts: ContactSet) -> ContactSet:
        """The contact set the planners use for the real ``contacts``."""
        if self.is_zero:
            return contacts
        return ContactSet.from_supports(tuple(self.support(s) for s in contacts.supports))

    def multipliers(self, contacts: ContactSet, alpha: NDArray[np.float64]) -> NDArray[np.float64]:
        """The multipliers on the real points of ``contacts`` of the planned multipliers ``alpha`` ``(n,)``
        on its margin points: the same forces, alpha = W alpha' on each rectangle (module docstring)."""
        out = np.array(alpha, dtype=float)
        if self.cop == 0.0:
            return out
        for s, support in enumerate(contacts.supports):
            if support.kind != "rectangle" or support.grasp:
                continue
            mine = contacts.support_index == s
            block = out[mine]
            out[mine] = (1.0 - self.cop) * block + self.cop * block.sum() / len(block)
        return out


NO_MARGIN = BalanceMargin()
DEFAULT_MARGIN = BalanceMargin(cop=0.15, friction_angle=0.05)
"""The margin of a scenario that names a robot and gives no ``balance.margin`` (docs/formats.md)."""


def planning_sets(sets: tuple[ContactSet, ...], margin: BalanceMargin) -> tuple[ContactSet, ...]:
    """``sets`` (one per sample) as the planners see them with ``margin``: the same objects without a margin;
    samples that share a set share its planned set (the methods cache by set)."""
    if margin.is_zero:
        return sets
    planned: dict[int, ContactSet] = {}
    for contacts in sets:
        if id(contacts) not in planned:
            planned[id(contacts)] = margin.contact_set(contacts)
    return tuple(planned[id(contacts)] for contacts in sets)
