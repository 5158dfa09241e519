"""Torque limits in FPP-SCA (:class:`~baloco.model.TorqueLimits`): a convex restriction where one contact carries
the whole force, and forces within the limits in the result.

Where a single contact is active, its force is the whole contact force M (a - g) on the line through the CoM,
so its moment about a joint's point p is (x - p) x M (a - g) and the joint's torque along its axis e is

    e . tau = M (g - a) . ((x - p) x e) = M (g - a) . (E + D x x),   E = e x p, D = -e:

a triple product of the facets' form (eq. 12) in (x, a). ``|e . tau| <= L`` is two such rows shifted by L / M,
(E + D x x) . (g - a) + L / M >= 0 and its opposite, and FPP-SCA restricts them as it restricts the facets
(eq. 15: the concave part replaced by its tangent at the iterate, an upper bound, so the convex set is inside
the limits; a slack per row, penalised). Where several contacts share the force the split between them is the
multipliers' and no longer a function of (x, a): those samples are left to the result's multipliers.

The result's multipliers are, at every sample with torque rows, those of the limited QP
(:func:`~baloco.methods.torques.limited_multipliers`) at the planned (x, a), so that the verdict judges
forces within the limits wherever some balance the sample.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...balance import usable_mask
from ...model import Scenario, TorqueLimits
from ..torques import LimitedSample, limited_multipliers
from .facets import FacetCache, Facets
from .problem import NAME, FppscaProblem


def torque_facets(scenario: Scenario, torques: TorqueLimits, margin: float) -> dict[int, Facets]:
    """The shifted facet rows of every sample t_1..t_K where one contact with torque rows is all that is active
    (and it has no force limit), the limits tightened by the relative ``margin``."""
    out: dict[int, Facets] = {}
    for i, (constraint, contacts) in enumerate(zip(torques.samples, scenario.contact_sets, strict=False)):
        if i == 0 or not constraint.num_rows or len(set(contacts.names)) != 1 or contacts.has_force_bounds:
            continue
        e = constraint.axes
        offsets = np.cross(e, constraint.points)
        shift = constraint.limits * (1.0 - margin) / scenario.mass
        out[i] = Facets(
            np.vstack([offsets, -offsets]), np.vstack([-e, e]), "cone", shifts=np.concatenate([shift, shift])
        )
    return out


@dataclass
class TorqueFacetCache(FacetCache):
    """The facets of :class:`FacetCache` with the torque rows of :func:`torque_facets` appended."""

    torques: dict[int, Facets] = field(default_factory=dict)
    joined: dict[tuple[int, int], Facets] = field(default_factory=dict)

    def facets(
        self, com: NDArray[np.float64], gravity_rows: Any = None, used: Any = None, complete: Any = None
    ) -> list[Facets]:
        """:meth:`FacetCache.facets` and the torque rows (each joined set kept while its facets are)."""
        out = super().facets(com, gravity_rows, used, complete)
        for i, extra in self.torques.items():
            base = out[i]
            key = (i, id(base))
            joined = self.joined.get(key)
            if joined is None:
                shifts = np.concatenate([np.zeros(base.size) if base.shifts is None else base.shifts, extra.shifts])
                joined = Facets(
                    np.vstack([base.offsets, extra.offsets]),
                    np.vstack([base.directions, extra.directions]),
                    base.kind,
                    base.vertices,
                    shifts,
                )
                self.joined[key] = joined
            out[i] = joined
        return out


def facet_cache(problem: FppscaProblem, construction: Any, margin: float) -> FacetCache:
    """The facet cache of ``problem``: with its torque limits' rows when it has some."""
    torques = None if problem.limits is None else problem.limits.torques
    if torques is None or not torques.any:
        return FacetCache(problem.scenario, construction)
    return TorqueFacetCache(problem.scenario, construction, torques=torque_facets(problem.scenario, torques, margin))


def result_multipliers(
    problem: FppscaProblem, com: NDArray[np.float64], acc: NDArray[np.float64], margin: float
) -> list[NDArray[np.float64]]:
    """The multipliers the result carries: zero (the verdict then finds the check's), but at the samples with
    torque rows those of the limited QP at (``com``, ``acc``), limits tightened by ``margin``."""
    scenario = problem.scenario
    out = [np.zeros(s.size) for s in scenario.contact_sets]
    torques = None if problem.limits is None else problem.limits.torques
    if torques is None or not torques.any:
        return out
    chosen, samples = [], []
    for i, (constraint, contacts) in enumerate(zip(torques.samples, scenario.contact_sets, strict=False)):
        if not constraint.num_rows or contacts.has_force_bounds:
            continue
        mask = usable_mask(contacts.points, contacts.normals, contacts.friction * (1 - margin), com[i], contacts.grasp)
        columns = np.flatnonzero(mask)
        if not columns.size:
            continue
        torque = constraint.coefficients(contacts.points, constraint.members(contacts), com[i])[:, columns]
        samples.append(
            LimitedSample(
                (contacts.points[columns] - com[i]).T,
                scenario.mass * (scenario.gravity - acc[i]),
                torque,
                constraint.limits * (1.0 - margin),
                np.zeros(len(columns)),
                np.full(len(columns), np.inf),
            )
        )
        chosen.append((i, columns))
    if samples:
        for (i, columns), alpha in zip(chosen, limited_multipliers(samples, NAME), strict=True):
            out[i][columns] = alpha
    return out
