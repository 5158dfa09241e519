"""Contact sets of many samples as padded arrays, for vectorised code, and the reach limits they imply."""

from __future__ import annotations

from dataclasses import dataclass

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
    """

    points: NDArray[np.float64]
    normals: NDArray[np.float64]
    friction: NDArray[np.float64]
    valid: NDArray[np.bool_]
    force_limits: NDArray[np.float64]
    grasp: NDArray[np.bool_]

    @property
    def num_rows(self) -> int:
        """Number R of samples."""
        return int(self.points.shape[0])

    def head(self, rows: int) -> StackedContacts:
        """The first ``rows`` samples."""
        return StackedContacts(
            self.points[:rows],
            self.normals[:rows],
            self.friction[:rows],
            self.valid[:rows],
            self.force_limits[:rows],
            self.grasp[:rows],
        )

    @property
    def has_force_bounds(self) -> bool:
        """Whether some point has a force limit or may pull."""
        return bool(np.isfinite(self.force_limits).any() or self.grasp.any())


def stack(sets: tuple[ContactSet, ...]) -> StackedContacts:
    """Pad the contact sets of consecutive samples into :class:`StackedContacts`."""
    rows = len(sets)
    n = max([1, *(s.size for s in sets)])
    points = np.zeros((rows, n, 3))
    normals = np.zeros((rows, n, 3))
    normals[..., 2] = 1.0
    friction = np.full((rows, n), np.inf)
    valid = np.zeros((rows, n), dtype=bool)
    force_limits = np.full((rows, n), np.inf)
    grasp = np.zeros((rows, n), dtype=bool)
    for i, contacts in enumerate(sets):
        m = contacts.size
        points[i, :m] = contacts.points
        normals[i, :m] = contacts.normals
        friction[i, :m] = contacts.friction
        valid[i, :m] = True
        force_limits[i, :m] = contacts.force_limits
        grasp[i, :m] = contacts.grasp
    return StackedContacts(points, normals, friction, valid, force_limits, grasp)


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
