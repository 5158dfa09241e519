"""Torque limits in FPP-SCA (:class:`~baloco.model.TorqueLimits`): a convex restriction where one contact carries
the whole force, and forces within the limits in the result.

Where a single contact is active, its force is the whole contact force M (a - g) on the line through the CoM,
so its moment about a joint's point p is (x - p) x M (a - g) and the joint's torque along its axis e is

    e . tau = M (g - a) . ((x - p) x e) = M (g - a) . (E + D x x),   E = e x p, D = -e:

a triple product of the facets' form (eq. 12) in (x, a). ``|e . tau| <= L`` is two such rows shifted by L / M,
(E + D x x) . (g - a) + L / M >= 0 and its opposite, and FPP-SCA restricts them as it restricts the facets
(eq. 15: the concave part replaced by its tangent at the iterate, an upper bound, so the convex set is inside
the limits; a slack per row, penalised). Where several contacts share the force the split between them is the
multipliers' and no longer a function of (x, a): there, as for force limits (:mod:`.forces`), the forces of all
but the most loaded contact are held at the iterate (those of the limited QP, within the limits there), and the
most loaded one keeps its facets and its torque rows under the shifted gravity g' = g + H / M. At a fixed point
of the iteration the held forces are exact; the verdict judges the result's own multipliers.

The result's multipliers are, at every sample with torque rows, those of the limited QP
(:func:`~baloco.methods.torques.limited_multipliers`) at the planned (x, a), so that the verdict judges
forces within the limits wherever some balance the sample.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ...balance import usable_mask
from ...model import Scenario, TorqueLimits
from ..torques import LimitedSample, limited_multipliers
from .facet_cache import FacetCache
from .facets import Facets, hull_facets
from .forces import HeldForces
from .memo import derived
from .problem import NAME, FacetConstruction, FppscaProblem


def torque_facets(scenario: Scenario, torques: TorqueLimits, margin: float) -> dict[tuple[int, str], Facets]:
    """The shifted facet rows of every contact with torque rows at every sample t_1..t_K without force limits,
    the limits tightened by the relative ``margin``."""
    out: dict[tuple[int, str], Facets] = {}
    for i, (constraint, contacts) in enumerate(zip(torques.samples, scenario.planner_contact_sets, strict=False)):
        if i == 0 or not constraint.num_rows or contacts.has_force_bounds:
            continue
        for name in dict.fromkeys(constraint.contacts):
            own = np.array([c == name for c in constraint.contacts])
            e = constraint.axes[own]
            offsets = np.cross(e, constraint.points[own])
            shift = constraint.limits[own] * (1.0 - margin) / scenario.mass
            out[(i, name)] = Facets(
                np.vstack([offsets, -offsets]), np.vstack([-e, e]), "cone", shifts=np.concatenate([shift, shift])
            )
    return out


def joined(base: Facets, extra: Facets) -> Facets:
    """``base`` (its kind and vertices) with the rows of ``extra`` appended."""
    shifts = np.concatenate([np.zeros(base.size) if base.shifts is None else base.shifts, extra.shifts])
    offsets, directions = np.vstack([base.offsets, extra.offsets]), np.vstack([base.directions, extra.directions])
    return Facets(offsets, directions, base.kind, base.vertices, shifts)


def limited_forces(
    scenario: Scenario,
    torques: TorqueLimits,
    com: NDArray[np.float64],
    acc: NDArray[np.float64],
    margin: float,
    samples: list[int],
) -> dict[int, NDArray[np.float64]]:
    """The limited QP's multipliers (:func:`~baloco.methods.torques.limited_multipliers`) of ``samples`` at
    (``com``, ``acc``), on each sample's usable points, the limits tightened by ``margin``."""
    chosen, problems = [], []
    for i in samples:
        constraint, contacts = torques.samples[i], scenario.planner_contact_sets[i]
        mask = usable_mask(contacts.points, contacts.normals, contacts.friction * (1 - margin), com[i], contacts.grasp)
        columns = np.flatnonzero(mask)
        if not columns.size:
            continue
        torque = constraint.coefficients(contacts.points, constraint.members(contacts), com[i])[:, columns]
        problems.append(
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
    out: dict[int, NDArray[np.float64]] = {}
    if problems:
        for (i, columns), alpha in zip(chosen, limited_multipliers(problems, NAME), strict=True):
            out[i] = np.zeros(scenario.planner_contact_sets[i].size)
            out[i][columns] = alpha
    return out


@dataclass(frozen=True)
class TorqueHeldForces(HeldForces):
    """:class:`~.forces.HeldForces`, and at each sample of ``shared`` (several contacts with torque rows, no force
    limit) the forces of all but the most loaded contact, ``free[i]``, held at the limited QP's."""

    torques: TorqueLimits | None = None
    shared: tuple[int, ...] = ()
    margin: float = 0.0
    free: dict[int, str] = field(default_factory=dict, compare=False)

    def gravity(self, com: NDArray[np.float64], acc: NDArray[np.float64]) -> NDArray[np.float64]:
        """The shifted gravity of every sample ``(K+1, 3)``, the free contact of each shared sample updated."""
        out = super().gravity(com, acc)
        assert self.torques is not None
        s = self.scenario
        for i, alpha in limited_forces(s, self.torques, com, acc, self.margin, list(self.shared)).items():
            contacts = s.planner_contact_sets[i]
            forces = alpha[:, None] * (com[i][None, :] - contacts.points)
            names = np.array(contacts.names, dtype=object)
            loads = {n: float(np.linalg.norm(forces[names == n].sum(axis=0))) for n in dict.fromkeys(contacts.names)}
            free = max(loads, key=lambda n: loads[n])
            self.free[i] = free
            out[i] += forces[names != free].sum(axis=0) / s.mass
        return out


def held_forces(problem: FppscaProblem, margin: float) -> HeldForces | None:
    """The held forces of ``problem``: :meth:`HeldForces.of`, with the shared torque samples when it has torque
    limits."""
    base = HeldForces.of(problem.scenario)
    torques = None if problem.limits is None else problem.limits.torques
    if torques is None or not torques.any:
        return base
    sets = problem.scenario.planner_contact_sets
    shared = tuple(
        i
        for i, c in enumerate(torques.samples)
        if i > 0 and c.num_rows and len(set(sets[i].names)) > 1 and not sets[i].has_force_bounds
    )
    if not shared:
        return base
    samples = base.samples if base is not None else np.zeros(0, dtype=np.intp)
    return TorqueHeldForces(problem.scenario, samples, torques, shared, margin)


@dataclass
class TorqueFacetCache(FacetCache):
    """The facets of :class:`FacetCache` with the torque rows of :func:`torque_facets`: where one contact is
    active its rows join its facets; at a shared sample (``held``) the free contact's facets and rows alone."""

    torques: dict[tuple[int, str], Facets] = field(default_factory=dict)
    held: HeldForces | None = None
    joins: dict[int, tuple[Facets, Facets]] = field(default_factory=dict)  # per sample: (base, joined)

    def facets(
        self,
        com: NDArray[np.float64],
        gravity_rows: NDArray[np.float64] | None = None,
        used: Sequence[NDArray[np.bool_]] | None = None,
        complete: NDArray[np.bool_] | None = None,
    ) -> list[Facets]:
        """:meth:`FacetCache.facets` with the torque rows (each joined set kept while its facets are)."""
        out = super().facets(com, gravity_rows, used, complete)
        sets = self.scenario.planner_contact_sets
        free = self.held.free if isinstance(self.held, TorqueHeldForces) and gravity_rows is not None else {}
        for (i, name), extra in self.torques.items():
            names = set(sets[i].names)
            if len(names) == 1:
                base, known = self.joins.get(i, (None, None))
                if base is not out[i] or known is None:
                    base, known = out[i], joined(out[i], extra)
                    self.joins[i] = (base, known)
                out[i] = known
            elif free.get(i) == name:
                own = np.array([n == name for n in sets[i].names])
                mine = own & (used[i] if used is not None else True)
                points = sets[i].points[mine if mine.any() else own]
                assert gravity_rows is not None  # free is only filled with them
                out[i] = joined(hull_facets(points, com[i], gravity_rows[i]), extra)
        return out


def facet_cache(
    problem: FppscaProblem, construction: FacetConstruction, margin: float, held: HeldForces | None
) -> FacetCache:
    """The facet cache of ``problem``: with its torque limits' rows when it has some; without, sharing what its
    scenario alone fixes with the other solves of it (:meth:`FacetCache.fresh`)."""
    torques = None if problem.limits is None else problem.limits.torques
    if torques is None or not torques.any:
        scenario = problem.scenario
        return derived(scenario, ("facets", construction), lambda: FacetCache(scenario, construction)).fresh()
    rows = torque_facets(problem.scenario, torques, margin)
    return TorqueFacetCache(problem.scenario, construction, torques=rows, held=held)


def result_multipliers(
    problem: FppscaProblem, com: NDArray[np.float64], acc: NDArray[np.float64], margin: float
) -> list[NDArray[np.float64]]:
    """The multipliers the result carries: zero (the verdict then finds the check's), but at the samples with
    torque rows those of the limited QP at (``com``, ``acc``), limits tightened by ``margin``."""
    scenario = problem.scenario
    out = [np.zeros(s.size) for s in scenario.planner_contact_sets]
    torques = None if problem.limits is None else problem.limits.torques
    if torques is None or not torques.any:
        return out
    sets = scenario.planner_contact_sets
    samples = [i for i, c in enumerate(torques.samples) if c.num_rows and not sets[i].has_force_bounds]
    for i, alpha in limited_forces(scenario, torques, com, acc, margin, samples).items():
        out[i] = alpha
    return out
