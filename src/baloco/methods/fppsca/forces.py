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
points have no friction cone and no normal-distance row (the hand grips), and
every sample with contacts needs at least one free point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ...balance import contact_set_residual
from ...exceptions import ScenarioError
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
        """The held forces of ``scenario``, ``None`` when no contact has a force limit.

        Raises:
            ScenarioError: when a sample with contacts has only held points.
        """
        sets = scenario.contact_sets
        samples = [i for i in range(1, len(sets)) if sets[i].has_force_bounds]
        if not samples:
            return None
        for i in samples:
            if free_points(sets[i]).is_flight:
                raise ScenarioError(
                    scenario.source,
                    "contacts",
                    f"method fppsca needs, at every sample with contacts, one contact without max_force; at t = "
                    f"{scenario.times[i]:g} s all have one (use method aqp)",
                )
        return cls(scenario, np.array(samples, dtype=np.intp))

    def gravity(self, com: NDArray[np.float64], acc: NDArray[np.float64]) -> NDArray[np.float64]:
        """The shifted gravity g'_i = g + H_i / M of every sample ``(K+1, 3)`` [m/s^2], with the held
        forces H_i of the iterate (``com``, ``acc``)."""
        s = self.scenario
        out = np.tile(s.gravity, (len(com), 1))
        for i in self.samples:
            contacts = s.contact_sets[i]
            _, alpha, _ = contact_set_residual(contacts, com[i], s.mass * (s.gravity - acc[i]))
            held = np.isfinite(contacts.force_limits) | contacts.grasp
            out[i] += alpha[held] @ (com[i][None, :] - contacts.points[held]) / s.mass
        return out
