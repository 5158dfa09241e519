"""A plan made with a balance margin, its multipliers written on the real contacts.

The methods plan on :attr:`~baloco.model.Scenario.planner_contact_sets` (the margin rectangles, the reduced
friction cones: :mod:`baloco.model.margin`), and their multipliers are those of the margin points. The
trajectory, the check and the file speak of the scenario's real points: :func:`on_real_contacts` writes
every planned force there, so that the check's certificate (the file's multipliers tried first) keeps the
planned forces, with their margin, rather than a distribution of its own.
"""

from __future__ import annotations

import numpy as np

from ..balance import cone_residuals, multiplier_bounds, usable_mask
from ..balance.placement import placement
from ..model import Scenario
from ..trajectory import Trajectory


def on_real_contacts(scenario: Scenario, trajectory: Trajectory) -> Trajectory:
    """``trajectory``, planned on ``scenario``'s margin contacts, with multipliers on its real points.

    Rows where the method gave multipliers keep them (its forces, e.g. within torque limits); rows where it
    gave none (a method that leaves them to the check, as fppsca does) get the NNLS ones on the margin points.
    Each is then the same force on the real corners (:meth:`~baloco.model.margin.BalanceMargin.multipliers`),
    kept within the real points' force bounds; where it does not balance the row within the tolerance, the
    check finds its own, as without a margin. Without a margin the trajectory is returned as it is.
    """
    margin = scenario.margin
    if margin.is_zero:
        return trajectory
    placed = placement(scenario, trajectory).scenario
    rows = len(trajectory.com_acceleration)
    planned = placed.planner_stacked_contacts.head(rows)
    com = trajectory.com[:rows]
    alpha = np.zeros(planned.valid.shape)
    for i, row in enumerate(trajectory.alpha):
        alpha[i, : len(row)] = row
    rest = np.flatnonzero(~(alpha != 0).any(axis=1) & planned.valid.any(axis=1))
    if len(rest):
        demand = placed.mass * (placed.gravity[None, :] - trajectory.com_acceleration[rest])
        usable = usable_mask(planned.points, planned.normals, planned.friction, com, planned.grasp) & planned.valid
        _, alpha[rest], _ = cone_residuals(
            planned.points[rest],
            planned.normals[rest],
            planned.friction[rest],
            com[rest],
            demand,
            planned.force_limits[rest],
            planned.grasp[rest],
            usable[rest],
        )
    written = []
    for i, contacts in enumerate(placed.contact_sets[:rows]):
        weights = margin.multipliers(contacts, alpha[i, : contacts.size])
        if contacts.has_force_bounds:
            low, high = multiplier_bounds(contacts.points, com[i], contacts.force_limits, contacts.grasp)
            weights = np.clip(weights, low, high)
        written.append(weights)
    return trajectory.with_(alpha=written)
