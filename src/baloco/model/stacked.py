"""Contact sets of many samples as padded arrays, for vectorised code, and the reach limits they imply."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from .contacts import ContactSet


@dataclass(frozen=True)
class StackedContacts:
    """Contact sets of many samples padded to ``n`` points each, for vectorised code.

    Attributes:
        points: Contact points ``(R, n, 3)`` [m], zero where padded.
        normals: Unit normals ``(R, n, 3)``, +z where padded.
        friction: Friction coefficients ``(R, n)``, ``inf`` for none.
        valid: Which entries are real points ``(R, n)``.
        force_limits: Largest force norm of each point [N] ``(R, n)``, ``inf`` for none or padding.
        grasp: Which points may pull ``(R, n)``.
        sizes: Number of real points of each sample ``(R,)``.
        has_force_bounds: Whether some point has a force limit or may pull.
    """

    points: NDArray[np.float64]
    normals: NDArray[np.float64]
    friction: NDArray[np.float64]
    valid: NDArray[np.bool_]
    force_limits: NDArray[np.float64]
    grasp: NDArray[np.bool_]
    sizes: NDArray[np.int64]
    has_force_bounds: bool
    _heads: dict[int, StackedContacts] = field(default_factory=dict, init=False, compare=False, repr=False)

    @property
    def num_rows(self) -> int:
        """Number R of samples."""
        return int(self.points.shape[0])

    def head(self, rows: int) -> StackedContacts:
        """The first ``rows`` samples (built once per ``rows``: the arrays are views of these)."""
        if rows >= self.num_rows:
            return self
        cached = self._heads.get(rows)
        if cached is None:
            cached = self._heads[rows] = StackedContacts(
                self.points[:rows],
                self.normals[:rows],
                self.friction[:rows],
                self.valid[:rows],
                self.force_limits[:rows],
                self.grasp[:rows],
                self.sizes[:rows],
                _force_bounds(self.force_limits[:rows], self.grasp[:rows]),
            )
        return cached


def _force_bounds(force_limits: NDArray[np.float64], grasp: NDArray[np.bool_]) -> bool:
    return bool(np.isfinite(force_limits).any() or grasp.any())


def distinct_sets(sets: tuple[ContactSet, ...]) -> tuple[list[ContactSet], NDArray[np.intp]]:
    """The distinct :class:`ContactSet` objects of ``sets`` (samples share one while the same phases are
    active, :func:`~baloco.model.contacts.contact_sets`), and the index of each sample's among them."""
    index: dict[int, int] = {}
    distinct: list[ContactSet] = []
    rows = []
    for contacts in sets:
        row = index.get(id(contacts))
        if row is None:
            row = index[id(contacts)] = len(distinct)
            distinct.append(contacts)
        rows.append(row)
    return distinct, np.array(rows, dtype=np.intp)


def stack(sets: tuple[ContactSet, ...]) -> StackedContacts:
    """Pad the contact sets of consecutive samples into :class:`StackedContacts`.

    Each distinct set (:func:`distinct_sets`) is padded once and the rows are taken from those.
    """
    distinct, taken = distinct_sets(sets)
    n = max([1, *(s.size for s in distinct)])
    count = len(distinct)
    points = np.zeros((count, n, 3))
    normals = np.zeros((count, n, 3))
    normals[..., 2] = 1.0
    friction = np.full((count, n), np.inf)
    valid = np.zeros((count, n), dtype=bool)
    force_limits = np.full((count, n), np.inf)
    grasp = np.zeros((count, n), dtype=bool)
    for i, contacts in enumerate(distinct):
        m = contacts.size
        points[i, :m] = contacts.points
        normals[i, :m] = contacts.normals
        friction[i, :m] = contacts.friction
        valid[i, :m] = True
        force_limits[i, :m] = contacts.force_limits
        grasp[i, :m] = contacts.grasp
    sizes = np.array([s.size for s in distinct], dtype=np.int64).take(taken)
    limits, pulls = force_limits.take(taken, axis=0), grasp.take(taken, axis=0)
    return StackedContacts(
        points.take(taken, axis=0),
        normals.take(taken, axis=0),
        friction.take(taken, axis=0),
        valid.take(taken, axis=0),
        limits,
        pulls,
        sizes,
        _force_bounds(limits, pulls),
    )


def reach_limits(
    sets: tuple[ContactSet, ...], first: int = 0
) -> tuple[NDArray[np.intp], NDArray[np.float64], NDArray[np.float64]]:
    """The limits ||x_i - p|| <= reach of the supports of samples ``first``..: samples, centres p [m], radii [m]."""
    limits = [
        (i, support.position, support.reach)
        for i in range(first, len(sets))
        for support in sets[i].supports
        if support.reach is not None
    ]
    return (
        np.array([row for row, _, _ in limits], dtype=np.intp),
        np.array([center for _, center, _ in limits], dtype=float).reshape(-1, 3),
        np.array([radius for _, _, radius in limits], dtype=float),
    )
