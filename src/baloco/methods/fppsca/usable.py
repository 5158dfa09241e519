"""One reading of a scenario: fppsca uses a contact point only where it can push the CoM, as the check does.

A point is *used* at an iterate when the CoM lies inside its (tightened)
friction cone there (:func:`baloco.balance.usable_mask`), the criterion of the
independent check and of aqp's alpha step. Only used points generate balance
facets, keep a friction cone and keep a normal-distance row; a point outside
its cone (a hand on a table top above the CoM, a wall whose normal points
away) carries no force, so forcing the CoM into its cone would ask more than
the balance criterion does. A sample where no point is used keeps them all
(the paper's assumption), so that the restriction still asks for balance
there. The sets are re-read at every iterate; when they change, the SOCP is
assembled anew.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from ...balance import usable_mask
from ...model import Scenario
from .problem import PointConstraints


@dataclass(frozen=True)
class UsedPoints:
    """Which points each sample uses at an iterate.

    Attributes:
        per_sample: For samples 0..K, a mask over the sample's contact points.
        cones: Mask over the friction-cone rows of :class:`PointConstraints`.
        distances: Mask over its normal-distance rows.
        offsets: Each normal-distance row's offset over the used points only, max n . c [m].
    """

    per_sample: tuple[NDArray[np.bool_], ...]
    cones: NDArray[np.bool_]
    distances: NDArray[np.bool_]
    offsets: NDArray[np.float64]

    def same(self, other: UsedPoints | None) -> bool:
        """Whether ``other`` keeps the same rows."""
        return (
            other is not None
            and np.array_equal(self.cones, other.cones)
            and np.array_equal(self.distances, other.distances)
            and np.array_equal(self.offsets, other.offsets)
            and all(np.array_equal(a, b) for a, b in zip(self.per_sample, other.per_sample, strict=True))
        )


def used_points(
    scenario: Scenario, points: PointConstraints, com: NDArray[np.float64], friction_margin: float
) -> UsedPoints:
    """The points used at CoM positions ``com`` ``(K+1, 3)`` (all of a sample's when none is usable)."""
    per_sample = []
    for i, contacts in enumerate(scenario.contact_sets):
        if contacts.is_flight:
            per_sample.append(np.zeros(0, dtype=bool))
            continue
        mask = usable_mask(contacts.points, contacts.normals, contacts.friction * (1 - friction_margin), com[i])
        mask = mask | contacts.grasp  # a grasp point has no cone: always usable
        per_sample.append(mask if mask.any() else np.ones(contacts.size, dtype=bool))
    cones = np.ones(len(points.cone_samples), dtype=bool)
    for row, (sample, point) in enumerate(zip(points.cone_samples, points.cone_points, strict=True)):
        contacts = scenario.contact_sets[sample]
        match = np.all(np.abs(contacts.points - point) <= 1e-12, axis=1)
        cones[row] = bool(per_sample[sample][match].any()) if match.any() else True
    distances = np.ones(len(points.distance_samples), dtype=bool)
    offsets = points.distance_offsets.copy()
    for row, (sample, normal) in enumerate(zip(points.distance_samples, points.distance_normals, strict=True)):
        contacts = scenario.contact_sets[sample]
        mine = (np.abs(contacts.normals @ normal - 1.0) <= 1e-9) & per_sample[sample]
        distances[row] = bool(mine.any())
        if mine.any():  # a table top above the CoM shares the feet's normal: it must not lift their row
            offsets[row] = float(np.max(contacts.points[mine] @ normal))
    return UsedPoints(tuple(per_sample), cones, distances, offsets)


def kept(points: PointConstraints, used: UsedPoints) -> PointConstraints:
    """``points`` with the friction cones and normal-distance rows of unused points left out."""
    return replace(
        points,
        distance_samples=points.distance_samples[used.distances],
        distance_normals=points.distance_normals[used.distances],
        distance_offsets=used.offsets[used.distances],
        cone_samples=points.cone_samples[used.cones],
        cone_points=points.cone_points[used.cones],
        cone_normals=points.cone_normals[used.cones],
        cone_friction=points.cone_friction[used.cones],
    )
