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

from dataclasses import dataclass, field, replace
from itertools import pairwise

import numpy as np
from numpy.typing import NDArray

from ...balance import inside_cones
from ...conic import compile_kernels, kernel
from ...conic.compiled import Ints
from ...model import Scenario
from .memo import derived
from .problem import PointConstraints

KEPT_SETS = 4  # the point sets PointUsage.at remembers: an iterate often returns to an earlier one


@dataclass(frozen=True)
class UsedPoints:
    """Which points each sample uses at an iterate.

    Attributes:
        per_sample: For samples 0..K, a mask over the sample's contact points.
        cones: Mask over the friction-cone rows of :class:`PointConstraints`.
        distances: Mask over its normal-distance rows.
        offsets: Each normal-distance row's offset over the used points only, max n . c [m].
        flat: The per-sample masks end to end.
        complete: Per sample, whether it uses all its points ``(K+1,)``.
    """

    per_sample: tuple[NDArray[np.bool_], ...]
    cones: NDArray[np.bool_]
    distances: NDArray[np.bool_]
    offsets: NDArray[np.float64]
    flat: NDArray[np.bool_]
    complete: NDArray[np.bool_]

    def same(self, other: UsedPoints | None) -> bool:
        """Whether ``other`` keeps the same rows."""
        return other is self or (
            other is not None
            and np.array_equal(self.cones, other.cones)
            and np.array_equal(self.distances, other.distances)
            and np.array_equal(self.offsets, other.offsets)
            and np.array_equal(self.flat, other.flat)
        )


@dataclass(frozen=True)
class PointUsage:
    """Everything :func:`used_points` needs that does not change with the iterate, stacked over all samples.

    Attributes:
        scenario: The scenario.
        sample: Sample of every stacked contact point ``(P,)``.
        points, normals, friction, grasp: The stacked points (friction tightened).
        limits, unbounded: The tightened friction where finite (0 elsewhere), and where it is infinite
            (:func:`~baloco.balance.criterion.inside_cones`).
        starts: First stacked point of each sample ``(K+2,)``.
        cone_pairs: (cone row, stacked point) pairs of the points at the row's contact point.
        cone_unmatched: Friction-cone rows that match no point of their sample (always kept).
        distance_pairs: (distance row, stacked point) pairs of the points with the row's normal,
            and n . c of each pair.
    """

    scenario: Scenario
    sample: NDArray[np.int64]
    points: NDArray[np.float64]
    normals: NDArray[np.float64]
    friction: NDArray[np.float64]
    grasp: NDArray[np.bool_]
    limits: NDArray[np.float64]
    unbounded: NDArray[np.bool_]
    starts: NDArray[np.int64]
    cone_pairs: tuple[NDArray[np.int64], NDArray[np.int64]]
    cone_unmatched: NDArray[np.bool_]
    distance_pairs: tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64]]
    num_cones: int
    distance_offsets: NDArray[np.float64]
    last: list[UsedPoints] = field(default_factory=list, compare=False)  # the last sets at() found, newest first
    grasps: bool = field(init=False, compare=False)  # whether any point is a grasp

    def __post_init__(self) -> None:
        object.__setattr__(self, "grasps", bool(self.grasp.any()))

    @classmethod
    def of(cls, scenario: Scenario, points: PointConstraints, friction_margin: float) -> PointUsage:
        """The index of ``scenario``'s points and of the rows of ``points``."""
        stacked = scenario.planner_stacked_contacts  # without a margin shared with the check, which pads the same sets
        compile_kernels()
        starts, sample = point_starts(np.ascontiguousarray(stacked.sizes, dtype=np.int64))
        valid = np.flatnonzero(stacked.valid)  # a gather of the real points, as a boolean index, faster
        all_points = stacked.points.reshape(-1, 3).take(valid, axis=0)
        all_normals = stacked.normals.reshape(-1, 3).take(valid, axis=0)
        friction = stacked.friction.reshape(-1).take(valid) * (1 - friction_margin)
        grasp = stacked.grasp.reshape(-1).take(valid)
        bounded = np.isfinite(friction)
        cone_rows, cone_points = point_pairs(starts, np.ascontiguousarray(points.cone_samples, dtype=np.int64))
        close = np.abs(all_points.take(cone_points, axis=0) - points.cone_points.take(cone_rows, axis=0)) <= 1e-12
        match = close[:, 0] & close[:, 1] & close[:, 2]
        cone_rows, cone_points = cone_rows[match], cone_points[match]
        unmatched = np.bincount(cone_rows, minlength=len(points.cone_samples)) == 0
        distance_rows, distance_points = point_pairs(
            starts, np.ascontiguousarray(points.distance_samples, dtype=np.int64)
        )
        normals = points.distance_normals.take(distance_rows, axis=0)
        mine = np.abs(_dot(all_normals.take(distance_points, axis=0), normals) - 1.0) <= 1e-9
        distance_rows, distance_points = distance_rows[mine], distance_points[mine]
        heights = _dot(all_points.take(distance_points, axis=0), normals[mine])
        return cls(
            scenario,
            sample,
            all_points,
            all_normals,
            friction,
            grasp,
            np.where(bounded, friction, 0.0),
            ~bounded,
            starts,
            (cone_rows, cone_points),
            unmatched,
            (distance_rows, distance_points, heights),
            len(points.cone_samples),
            points.distance_offsets,
        )

    @classmethod
    def shared(cls, scenario: Scenario, points: PointConstraints, friction_margin: float) -> PointUsage:
        """:meth:`of`, made once per scenario object and rows ``points`` (:mod:`.memo`)."""
        key = ("usage", id(points), friction_margin)  # the entry holds ``points``: its id is not reused
        return derived(scenario, key, lambda: (points, cls.of(scenario, points, friction_margin)))[1]

    def kept(self, points: PointConstraints, used: UsedPoints) -> PointConstraints:
        """:func:`kept`, made once per scenario object, rows ``points`` and set ``used``."""
        key = ("kept", id(points), id(used))
        return derived(self.scenario, key, lambda: (points, used, kept(points, used)))[2]

    def at(self, com: NDArray[np.float64]) -> UsedPoints:
        """The points used at CoM positions ``com`` ``(K+1, 3)`` (all of a sample's when none is usable)."""
        mask = inside_cones(com.take(self.sample, axis=0) - self.points, self.normals, self.limits, self.unbounded)
        if self.grasps:
            mask |= self.grasp
        num_samples = len(self.starts) - 1
        any_usable = np.bincount(self.sample[mask], minlength=num_samples) > 0
        mask |= ~any_usable[self.sample]  # a sample with no usable point keeps them all (the paper's reading)
        known = mask.tobytes()
        for found in self.last:
            if found.flat.tobytes() == known:
                return found  # everything below is a function of the mask
        per_sample = tuple(mask[a:b] for a, b in pairwise(self.starts.tolist()))
        cone_rows, cone_points = self.cone_pairs
        cones = np.bincount(cone_rows[mask[cone_points]], minlength=self.num_cones) > 0
        cones |= self.cone_unmatched
        rows, pairs, heights = self.distance_pairs
        count = len(self.distance_offsets)
        chosen = mask[pairs]
        distances = np.bincount(rows[chosen], minlength=count) > 0
        offsets = self.distance_offsets.copy()
        best = np.full(count, -np.inf)
        np.maximum.at(best, rows[chosen], heights[chosen])
        offsets[distances] = best[
            distances
        ]  # a table top above the CoM shares the feet's normal: it must not lift their row
        complete = np.bincount(self.sample[~mask], minlength=num_samples) == 0
        self.last[:] = [UsedPoints(per_sample, cones, distances, offsets, mask, complete), *self.last[: KEPT_SETS - 1]]
        return self.last[0]


def _dot(first: NDArray[np.float64], second: NDArray[np.float64]) -> NDArray[np.float64]:
    """Row-wise dot products of ``(n, 3)`` arrays, summed left to right as ``np.sum`` does, faster."""
    return np.asarray(first[:, 0] * second[:, 0] + first[:, 1] * second[:, 1] + first[:, 2] * second[:, 2])


@kernel
def point_starts(sizes: Ints) -> tuple[Ints, Ints]:  # pragma: no cover - compiled
    """The first stacked point of each sample ``(K+2,)`` and the sample of every point, for ``sizes`` points per
    sample stacked sample by sample."""
    starts = np.zeros(len(sizes) + 1, dtype=np.int64)
    for i in range(len(sizes)):
        starts[i + 1] = starts[i] + sizes[i]
    sample = np.empty(starts[-1], dtype=np.int64)
    for i in range(len(sizes)):
        sample[starts[i] : starts[i + 1]] = i
    return starts, sample


@kernel
def point_pairs(starts: Ints, samples: Ints) -> tuple[Ints, Ints]:  # pragma: no cover - compiled
    """(row, stacked point) for every row of ``samples`` and every point of its sample, in row order, the points
    of sample i being ``starts[i]`` to ``starts[i + 1] - 1``."""
    count = 0
    for s in samples:
        count += starts[s + 1] - starts[s]
    rows = np.empty(count, dtype=np.int64)
    points = np.empty(count, dtype=np.int64)
    at = 0
    for r in range(len(samples)):
        for j in range(starts[samples[r]], starts[samples[r] + 1]):
            rows[at] = r
            points[at] = j
            at += 1
    return rows, points


def used_points(
    scenario: Scenario, points: PointConstraints, com: NDArray[np.float64], friction_margin: float
) -> UsedPoints:
    """The points used at CoM positions ``com`` ``(K+1, 3)`` (all of a sample's when none is usable)."""
    return PointUsage.of(scenario, points, friction_margin).at(com)


def kept(points: PointConstraints, used: UsedPoints) -> PointConstraints:
    """``points`` with the friction cones and normal-distance rows of unused points left out."""
    distances, cones = np.flatnonzero(used.distances), np.flatnonzero(used.cones)  # gathers: faster than masks
    return replace(
        points,
        distance_samples=points.distance_samples.take(distances),
        distance_normals=points.distance_normals.take(distances, axis=0),
        distance_offsets=used.offsets.take(distances),
        cone_samples=points.cone_samples.take(cones),
        cone_points=points.cone_points.take(cones, axis=0),
        cone_normals=points.cone_normals.take(cones, axis=0),
        cone_friction=points.cone_friction.take(cones),
    )
