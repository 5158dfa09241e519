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
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..model import Scenario
from ..model.kept import per_scenario
from ..model.stacked import distinct_sets
from ..trajectory import BalanceMargins
from .certified import margins_of_pairs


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
    pairs = _pairs(scenario, rows)
    if pairs is None:
        return BalanceMargins(np.full(rows, np.nan), np.full(rows, np.nan))
    force = None
    if stored is not None:
        force = np.full((len(pairs.row), 3), np.nan)
        for e, name in enumerate(pairs.table.names):
            if name in stored:
                mine = pairs.entry == e
                force[mine] = np.asarray(stored[name], dtype=float)[pairs.row[mine]]
    return BalanceMargins(*margins_of_pairs(com, alpha, force, pairs.arrays, load, rows))


@dataclass(frozen=True)
class _Supports:
    """The non-grasp supports of a scenario's distinct contact sets, one entry each (NaN where a quantity does
    not apply: the axes and half-sizes of a point, the cone of a contact without friction)."""

    index: NDArray[np.intp]  # the distinct set of each sample
    owner: NDArray[np.intp]  # the distinct set of each entry
    columns: NDArray[np.float64]  # 1 on the entry's points in the padded layout, (E, n)
    names: tuple[str, ...]
    normals: NDArray[np.float64]
    positions: NDArray[np.float64]
    axes: NDArray[np.float64]  # (E, 2, 3)
    halves: NDArray[np.float64]  # (E, 2) [m]
    cones: NDArray[np.float64]  # atan(mu) [rad]


@dataclass(frozen=True)
class _Pairs:
    """The (row, support) pairs of a plan's first rows: each row's supports (``entry`` in ``table``) with what
    the margins read of them, gathered once."""

    table: _Supports
    row: NDArray[np.intp]
    entry: NDArray[np.intp]
    arrays: tuple[NDArray[Any], ...]
    """What :func:`~baloco.balance.certified.pair_margins` reads of each pair: its row, its columns ``(P, n)``,
    the row's padded points ``(P, n, 3)``, the support's normal, position, the rectangle's two axes ``(P, 3)``
    each, its half-sizes and cone ``(P,)`` each."""


def _pairs(scenario: Scenario, rows: int) -> _Pairs | None:
    """The pairs of ``scenario``'s first ``rows`` samples, built once per scenario (a scenario does not change)."""
    return per_scenario(scenario, ("margin pairs", rows), lambda: _built_pairs(scenario, rows))


def _built_pairs(scenario: Scenario, rows: int) -> _Pairs | None:
    """The pairs of :func:`_pairs`, built."""
    table = _supports(scenario, rows)
    built = None
    if table is not None:
        row, entry = np.nonzero(table.index[:rows, None] == table.owner[None, :])
        arrays = (
            row.astype(np.int64),
            table.columns[entry],
            scenario.stacked_contacts.points[row],
            table.normals[entry],
            table.positions[entry],
            table.axes[entry, 0],
            table.axes[entry, 1],
            table.halves[entry, 0],
            table.halves[entry, 1],
            table.cones[entry],
        )
        built = _Pairs(table, row, entry, tuple(np.ascontiguousarray(a) for a in arrays))
    return built


def _supports(scenario: Scenario, rows: int) -> _Supports | None:
    distinct, index = distinct_sets(scenario.contact_sets[:rows])
    entries = [
        (d, s, support)
        for d, contacts in enumerate(distinct)
        for s, support in enumerate(contacts.supports)
        if not support.grasp
    ]
    if not entries:
        return None
    padded = np.full((len(distinct), scenario.stacked_contacts.points.shape[1]), -1, dtype=np.int64)
    for d, contacts in enumerate(distinct):
        padded[d, : contacts.size] = contacts.support_index
    owner = np.array([d for d, _, _ in entries], dtype=np.intp)
    mine = np.array([s for _, s, _ in entries], dtype=np.int64)
    axes, halves, cones = [], [], []
    for _, _, support in entries:
        rectangle = support.kind == "rectangle" and support.axes is not None and support.size is not None
        size = support.size if rectangle else None
        axes.append(support.axes if rectangle else np.full((2, 3), np.nan))
        halves.append((np.nan, np.nan) if size is None else (size[0] / 2, size[1] / 2))
        cones.append(np.nan if support.friction is None else np.arctan(support.friction))
    return _Supports(
        index,
        owner,
        (padded[owner] == mine[:, None]).astype(np.float64),
        tuple(support.name for _, _, support in entries),
        np.array([support.normal for _, _, support in entries]),
        np.array([support.position for _, _, support in entries]),
        np.array(axes),
        np.array(halves),
        np.array(cones),
    )
