"""The balance margin a plan achieves on the real contacts (the file's ``balance_margin``).

Every point force alpha_j (x - c_j) passes through the CoM x, so a contact's force F passes through x too,
and its centre of pressure is where that line meets the contact's plane: x - F (n . (x - p)) / (n . F), for a
contact at p with unit normal n. For a rectangle of half-sizes (l, w) along its axes (u, v), with
d = CoP - p, the centre-of-pressure margin is 1 - max(|d . u| / l, |d . v| / w): 1 at the centre, 0 on an
edge, negative outside. The friction margin of a contact with coefficient mu is atan(mu) minus the angle
of F to n. A row reports the smallest of each over its loaded contacts: those whose force has a normal
component above the balance tolerance (an unloaded contact has no centre of pressure); grasps have
neither (they pull, with no cone), point contacts only the friction margin, contacts without a friction
limit only the centre of pressure.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import NDArray

from ..model import Scenario, Support
from ..model.stacked import distinct_sets
from ..trajectory import BalanceMargins


def achieved_margins(
    scenario: Scenario,
    com: NDArray[np.float64],
    alpha: NDArray[np.float64],
    stored: Mapping[str, NDArray[np.float64]] | None,
    load: float,
) -> BalanceMargins:
    """The margins of each acceleration row of a plan on ``scenario`` (its contacts placed and timed as the
    plan made them), with its CoM ``com`` ``(rows, 3)`` [m] and contact forces: ``stored`` (name ->
    ``(rows, 3)`` [N]) when the plan stores them, else those of the multipliers ``alpha`` ``(rows, n)`` in
    the layout of ``scenario.stacked_contacts``. A contact counts when its normal force exceeds ``load`` [N].
    """
    rows = len(alpha)
    cop = np.full(rows, np.nan)
    angle = np.full(rows, np.nan)
    distinct, index = distinct_sets(scenario.contact_sets[:rows])
    for d, contacts in enumerate(distinct):
        where = np.flatnonzero(index == d)
        x = com[where]
        for s, support in enumerate(contacts.supports):
            if support.grasp:
                continue
            if stored is None:
                mine = np.flatnonzero(contacts.support_index == s)
                arms = x[:, None, :] - contacts.points[mine][None, :, :]
                force = np.einsum("rk,rkd->rd", alpha[where][:, mine], arms)
            elif support.name in stored:
                force = np.asarray(stored[support.name], dtype=float)[where]
            else:
                continue
            normal = force @ support.normal
            loaded = normal > load
            if not loaded.any():
                continue
            cop[where] = np.fmin(cop[where], np.where(loaded, _cop_margin(support, x, force, normal), np.nan))
            if support.friction is not None:
                tangential = np.linalg.norm(force - normal[:, None] * support.normal, axis=1)
                inside = np.arctan(support.friction) - np.arctan2(tangential, normal)
                angle[where] = np.fmin(angle[where], np.where(loaded, inside, np.nan))
    return BalanceMargins(cop, angle)


def _cop_margin(
    support: Support, com: NDArray[np.float64], force: NDArray[np.float64], normal: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The centre-of-pressure margin of a rectangle ``support`` at each row (NaN for another shape or where
    the force has no normal component)."""
    if support.kind != "rectangle":
        return np.full(len(com), np.nan)
    assert support.axes is not None and support.size is not None
    height = (com - support.position) @ support.normal
    with np.errstate(divide="ignore", invalid="ignore"):
        pressure = com - force * (height / normal)[:, None]
    offset = pressure - support.position
    along = np.abs(offset @ support.axes[0]) / (support.size[0] / 2)
    across = np.abs(offset @ support.axes[1]) / (support.size[1] / 2)
    return np.asarray(1.0 - np.maximum(along, across))
