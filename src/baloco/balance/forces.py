"""The independent check of a trajectory's stored contact forces (``contact_forces``, newtons, world frame).

A stored force distribution is valid when, at every acceleration row i,

- each contact's force F_c is one its usable points can exert along the lines through the CoM,
  F_c = sum_j alpha_j (x_i - c_j) with alpha in the bounds of
  :func:`~baloco.balance.criterion.multiplier_bounds` (alpha >= 0 unless it grasps), within the tolerance,
- ||F_c|| is at most the contact's ``max_force``, and a contact that is not active exerts nothing,
- on every row the check finds balanced, the forces sum to M (a_i - g): the total force on the robot
  that produces its acceleration (equivalently, M (g - a_i) = -sum_c F_c, the paper's eq. 5).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import NDArray

from ..model import Scenario
from ..trajectory import Trajectory
from .criterion import cone_residual


def force_error(
    scenario: Scenario,
    trajectory: Trajectory,
    stored: Mapping[str, NDArray[np.float64]],
    balanced_rows: NDArray[np.bool_],
) -> float:
    """Largest violation [N] of the rules above by the forces ``stored`` (name -> ``(rows, 3)``).

    A name that is not one of the scenario's contacts, or an array of the
    wrong shape, makes it ``inf``; a contact missing from ``stored`` exerts nothing.
    """
    rows = len(trajectory.com_acceleration)
    names = {contact.name: contact for contact in scenario.contacts}
    if any(name not in names or np.shape(f) != (rows, 3) for name, f in stored.items()):
        return float("inf")
    zero = np.zeros((rows, 3))
    forces = {name: np.asarray(stored.get(name, zero), dtype=float) for name in names}
    worst = 0.0
    needed = scenario.mass * (trajectory.com_acceleration - scenario.gravity[None, :])
    total = sum(forces.values(), start=np.zeros((rows, 3)))
    gap = np.linalg.norm(total - needed, axis=1)
    if balanced_rows.any():
        worst = float(gap[balanced_rows].max())
    com = trajectory.com[:rows]
    for i, contacts in enumerate(scenario.contact_sets[:rows]):
        for name, contact in names.items():
            force = forces[name][i]
            magnitude = float(np.linalg.norm(force))
            mine = np.array([n == name for n in contacts.names], dtype=bool)
            if not mine.any():
                worst = max(worst, magnitude)
                continue
            if contact.max_force is not None:
                worst = max(worst, magnitude - contact.max_force)
            distance, _, _ = cone_residual(
                contacts.points[mine],
                contacts.normals[mine],
                contacts.friction[mine],
                com[i],
                -force,
                contacts.force_limits[mine],
                contacts.grasp[mine],
            )
            worst = max(worst, distance)
    return worst
