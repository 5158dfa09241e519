"""Force limits and grasps in FPP-SCA: the forces of limited contacts held at the iterate.

The facets of problem (13) describe the cone of the generators c_j - x_i,
which has no room for a bound on a force or for a pull. FPP-SCA therefore
splits the points of each sample in two:

- *free* points (contacts with no ``max_force``): they keep the facets, the
  friction cones and the normal distance, exactly as in the paper;
- *held* points (contacts with ``max_force``, grasps among them): before each
  subproblem their force H_i = sum_j alpha_j (x_i - c_j) is fixed at the
  iterate, from the bounded least squares of the balance check
  (:func:`~baloco.balance.contact_set_residual`, so |alpha_j| ||x_i - c_j|| <= F_j
  and alpha_j >= 0 unless the contact grasps); the subproblem then asks the free
  points to produce the rest, M (g - a_i) + H_i, i.e. the facets of the free
  points test g'_i - a_i with the shifted gravity g'_i = g + H_i / M.

At a fixed point of the iteration x_i equals the iterate and the held forces
are exact; the balance check judges the result with the true geometry. Grasp
points have no friction cone and no normal-distance row (the hand grips).

Every sample with contacts needs at least one free point, and fppsca refuses
(:class:`~baloco.exceptions.UnsupportedError`, :func:`only_held`) a scenario
with a sample whose every contact is limited, such as a limited foot in single
support: there the held forces leave no facet, so the subproblem would pin
a_i = g'_i and nothing would tie x_i to balance (the restriction's guarantee,
a balanced iterate stays feasible, is lost); bounding the force instead needs
the facets of a zonotope whose generators c_j - x_i move with x_i, not the
bilinear form (w_k x w_l).(g - a) that FPP-SCA restricts. Plan such a scenario
with aqp, which bounds every force.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ...balance import contact_set_residual
from ...exceptions import UnsupportedError
from ...model import ContactSet, Scenario


def free_points(contacts: ContactSet) -> ContactSet:
    """The points of ``contacts`` whose contact has no force limit (all of them when none has one)."""
    if not contacts.has_force_bounds:
        return contacts
    return ContactSet.from_supports(tuple(s for s in contacts.supports if s.max_force is None and not s.grasp))


def without_grasps(contacts: ContactSet) -> ContactSet:
    """The points of ``contacts`` that need a friction cone and a normal distance: all but the grasps."""
    if not contacts.grasp.any():
        return contacts
    return ContactSet.from_supports(tuple(s for s in contacts.supports if not s.grasp))


def only_held(scenario: Scenario) -> UnsupportedError | None:
    """The refusal of a scenario with a sample among t_1..t_K whose every active contact has ``max_force``
    (see the module docstring), ``None`` when every sample with contacts has a free point."""
    if not scenario.stacked_contacts.has_force_bounds:  # every point is free: no sample to refuse
        return None
    sets = scenario.contact_sets
    samples = [i for i in range(1, len(sets)) if free_points(sets[i]).is_flight and not sets[i].is_flight]
    if not samples:
        return None
    names = sorted({s.name for i in samples for s in sets[i].supports})
    more = f" and {len(samples) - 1} more sample(s)" if len(samples) > 1 else ""
    return UnsupportedError(
        "fppsca",
        "force limits on every contact of a sample",
        f"at t = {scenario.times[samples[0]]:g} s{more} every active contact ({', '.join(names)}) has max_force, "
        "and fppsca holds the forces of limited contacts at the iterate, leaving balance to the contacts without "
        'one (docs/fppsca.md, "Force limits"); plan with aqp, which bounds every force, or give one active '
        "contact no max_force",
    )


@dataclass(frozen=True)
class HeldForces:
    """The held forces of a scenario with force limits or grasps (see the module docstring).

    Attributes:
        scenario: The scenario.
        samples: Samples 1..K whose contacts include a held point.
    """

    scenario: Scenario
    samples: NDArray[np.intp]

    @classmethod
    def of(cls, scenario: Scenario) -> HeldForces | None:
        """The held forces of ``scenario``, ``None`` when no contact has a force limit (``build`` has refused
        a sample with only held points, :func:`only_held`)."""
        if not scenario.planner_stacked_contacts.has_force_bounds:
            return None
        sets = scenario.planner_contact_sets
        samples = [i for i in range(1, len(sets)) if sets[i].has_force_bounds]
        if not samples:
            return None
        return cls(scenario, np.array(samples, dtype=np.intp))

    def gravity(self, com: NDArray[np.float64], acc: NDArray[np.float64]) -> NDArray[np.float64]:
        """The shifted gravity g'_i = g + H_i / M of every sample ``(K+1, 3)`` [m/s^2], with the held
        forces H_i of the iterate (``com``, ``acc``)."""
        s = self.scenario
        out = np.tile(s.gravity, (len(com), 1))
        for i in self.samples:
            contacts = s.planner_contact_sets[i]
            _, alpha, _ = contact_set_residual(contacts, com[i], s.mass * (s.gravity - acc[i]))
            held = np.isfinite(contacts.force_limits) | contacts.grasp
            out[i] += alpha[held] @ (com[i][None, :] - contacts.points[held]) / s.mass
        return out
