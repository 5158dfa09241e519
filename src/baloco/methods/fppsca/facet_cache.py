"""The facets of every sample of a scenario, reusing those of coplanar contact sets (:class:`FacetCache`)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from ...exceptions import OptionError
from ...model import Scenario
from ...model.contacts import ContactSet
from ...model.stacked import distinct_sets
from .facets import (
    PLANES,
    SHARED_FACETS,
    Facets,
    PaperFacetsError,
    contact_plane,
    coplanar_facets,
    hull_facets,
    no_facets,
    paper_facets,
)
from .forces import free_points

FLIGHT = no_facets("flight")  # sample 0's (fixed) facets: none


@dataclass
class FacetCache:
    """The facets of every sample of a scenario, reusing those of coplanar contact sets.

    Attributes:
        scenario: The scenario.
        construction: ``hull`` (any contacts) or ``paper`` (one or two rectangular supports).
    """

    scenario: Scenario
    construction: Literal["hull", "paper"] = "hull"
    planes: dict[int, tuple[NDArray[np.float64], NDArray[np.float64]] | None] = field(default_factory=dict)
    coplanar: dict[int, Facets] = field(default_factory=dict)
    stacked_planes: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]] | None = None
    subsets: dict[tuple[int, bool, bytes], Facets] = field(default_factory=dict)
    cones: dict[int, Facets] = field(default_factory=dict)  # the cone facets of ``coplanar``: CoM-free

    def fresh(self) -> FacetCache:
        """A cache for another solve of the same scenario: what depends on the scenario alone (the planes, the
        cone facets of coplanar sets, the used points' cones) shared, the facets built at a CoM its own."""
        self._planes()
        planes = self.stacked_planes
        return FacetCache(
            self.scenario, self.construction, self.planes, dict(self.cones), planes, self.subsets, self.cones
        )

    def facets(
        self,
        com: NDArray[np.float64],
        gravity_rows: NDArray[np.float64] | None = None,
        used: Sequence[NDArray[np.bool_]] | None = None,
        complete: NDArray[np.bool_] | None = None,
    ) -> list[Facets]:
        """Facets of every sample at CoM positions ``com`` ``(K+1, 3)``; row 0 (fixed) gets none.

        With ``gravity_rows`` (``(K+1, 3)``, :class:`~.forces.HeldForces`), a sample with held
        forces gets the facets of its free points under its shifted gravity. ``used``: per sample,
        the mask of the points that generate facets (:mod:`.usable`), and ``complete`` whether a
        sample uses all of them (computed from ``used`` when not given).

        Raises:
            OptionError: when ``construction`` is ``paper`` and a sample's contacts are not covered.
        """
        k = self.scenario.num_intervals
        if gravity_rows is not None or self.construction != "hull":
            return [no_facets("flight")] + [
                self.at(i, com[i], None if gravity_rows is None else gravity_rows[i], None if used is None else used[i])
                for i in range(1, k + 1)
            ]
        # Coplanar contact sets seen from off their plane: one cached facet set per set and side.
        centres, normals, keys = self._planes()
        offset = com - centres
        heights = offset[:, 0] * normals[:, 0] + offset[:, 1] * normals[:, 1] + offset[:, 2] * normals[:, 2]
        side = np.where(np.abs(heights) > 1e-6, keys + (heights > 0), -1)
        if complete is None:
            complete = np.ones(k + 1, dtype=bool) if used is None else np.array([bool(u.all()) for u in used])
        shared = (side >= 0) & complete
        coplanar, sides, keep = self.coplanar, side.tolist(), shared.tolist()
        out = [FLIGHT]
        for i in range(1, k + 1):  # in order: at() fills the caches for the next ones
            found = coplanar.get(sides[i]) if keep[i] else None
            if found is None and used is not None and sides[i] >= 0:  # some points unused: _used_only's cache
                found = self.subsets.get((sides[i] // 2, sides[i] % 2 == 1, used[i].tobytes()))
            out.append(found if found is not None else self.at(i, com[i], None, None if used is None else used[i]))
        return out

    def _used_only(self, contacts: ContactSet, com: NDArray[np.float64], used: NDArray[np.bool_]) -> Facets:
        """Facets of the used points of ``contacts``; for coplanar contacts seen from off their plane, the
        same for every CoM on that side when they span a cone (cached by set, side and mask)."""
        gravity = self.scenario.gravity
        plane = self._plane(contacts)
        height = 0.0 if plane is None else float((com - plane[0]) @ plane[1])
        if plane is None or abs(height) <= 1e-6:
            return hull_facets(contacts.points[used], com, gravity)
        key = (id(contacts), height > 0, used.tobytes())
        found = self.subsets.get(key)
        if found is None:
            found = coplanar_facets(contacts.points[used], plane[1], com, gravity, height > 0)
            if found.kind != "cone":  # a wedge or a ray: its helper directions depend on the CoM
                return found
            self.subsets[key] = found
        return found

    def _plane(self, contacts: ContactSet) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
        """:func:`contact_plane` of ``contacts``, kept by this cache (by set) and across solves (by points)."""
        known = id(contacts)
        if known in self.planes:
            return self.planes[known]
        key = np.ascontiguousarray(contacts.points).tobytes()
        if key in PLANES:
            PLANES.move_to_end(key)
            plane = PLANES[key]
        else:
            plane = PLANES[key] = contact_plane(contacts)
            while len(PLANES) > SHARED_FACETS:
                PLANES.popitem(last=False)
        self.planes[known] = plane
        return plane

    def _planes(self) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]]:
        """Per sample: a point and the normal of its contact set's plane (NaN if none) and twice the set's key
        (its facets' key below the plane)."""
        if self.stacked_planes is None:
            distinct, index = distinct_sets(self.scenario.planner_contact_sets)
            centres = np.full((len(distinct), 3), np.nan)
            normals = np.full((len(distinct), 3), np.nan)
            for i, contacts in enumerate(distinct):
                plane = self._plane(contacts)
                if plane is not None:
                    centres[i], normals[i] = plane
            keys = 2 * np.array([id(c) for c in distinct], dtype=np.int64)
            self.stacked_planes = (centres.take(index, axis=0), normals.take(index, axis=0), keys.take(index))
        return self.stacked_planes

    def at(
        self,
        sample: int,
        com: NDArray[np.float64],
        gravity_row: NDArray[np.float64] | None = None,
        used: NDArray[np.bool_] | None = None,
    ) -> Facets:
        """Facets of sample ``sample`` with the CoM at ``com`` ``(3,)`` (sample 0: those of a free start).

        With ``gravity_row``, a sample with held forces gets the facets of its free points under that gravity.
        With ``used`` (a mask over the sample's points, :mod:`.usable`), only those points generate facets.

        Raises:
            OptionError: when ``construction`` is ``paper`` and the sample's contacts are not covered.
        """
        scenario, gravity = self.scenario, self.scenario.gravity
        contacts = scenario.planner_contact_sets[sample]
        if contacts.is_flight:
            return no_facets("flight")
        if gravity_row is not None and contacts.has_force_bounds:
            return hull_facets(free_points(contacts).points, com, gravity_row)
        if used is not None and not used.all():
            return self._used_only(contacts, com, used)
        if self.construction == "paper":
            try:
                return paper_facets(contacts, com, gravity)
            except PaperFacetsError as exc:
                raise OptionError("facets", f"at t = {scenario.times[sample]:g} s {exc}; use facets='hull'") from None
        key = id(contacts)
        plane = self._plane(contacts)
        height = 0.0 if plane is None else float((com - plane[0]) @ plane[1])
        if plane is not None and abs(height) > 1e-6:
            key = 2 * key + int(height > 0)
            if key not in self.coplanar:
                found = self.cones.get(key)
                if found is None:
                    found = coplanar_facets(contacts.points, plane[1], com, gravity, height > 0)
                    if found.kind == "cone":
                        self.cones[key] = found
                self.coplanar[key] = found
            return self.coplanar[key]
        return hull_facets(contacts.points, com, gravity)
