"""A plan made with a balance margin, its multipliers written on the real contacts.

The methods plan on :attr:`~baloco.model.Scenario.planner_contact_sets` (the margin rectangles, the reduced
friction cones: :mod:`baloco.model.margin`), and their multipliers are those of the margin points. The
trajectory, the check and the file speak of the scenario's real points: :func:`on_real_contacts` writes
every planned force there, so that the check's certificate (the file's multipliers tried first) keeps the
planned forces, with their margin, rather than a distribution of its own.
"""

from __future__ import annotations

import numpy as np

from ..balance import TOLERANCE_RATIO, cone_residuals, multiplier_bounds, usable_mask
from ..balance.placement import placement
from ..model import Scenario
from ..trajectory import Trajectory


def on_real_contacts(scenario: Scenario, trajectory: Trajectory) -> Trajectory:
    """``trajectory``, planned on ``scenario``'s margin contacts, with multipliers on its real points.

    Rows whose multipliers balance the margin points within the tolerance keep them; the others (a method
    that leaves its multipliers at zero, as fppsca does) get the NNLS ones on the margin points. Each is
    then the same force on the real corners (:meth:`~baloco.model.margin.BalanceMargin.multipliers`), kept
    within the real points' force bounds. Without a margin the trajectory is returned as it is.
    """
    margin = scenario.margin
    if margin.is_zero:
        return trajectory
    placed = placement(scenario, trajectory).scenario
    rows = len(trajectory.com_acceleration)
    planned = placed.planner_stacked_contacts.head(rows)
    com = trajectory.com[:rows]
    demand = placed.mass * (placed.gravity[None, :] - trajectory.com_acceleration)
    alpha = np.zeros(planned.valid.shape)
    for i, row in enumerate(trajectory.alpha):
        alpha[i, : len(row)] = row
    usable = usable_mask(planned.points, planned.normals, planned.friction, com, planned.grasp) & planned.valid
    low, high = multiplier_bounds(planned.points, com, planned.force_limits, planned.grasp)
    alpha = np.where(usable, np.clip(alpha, low, high), 0.0)
    gap = np.linalg.norm(demand - np.einsum("rn,rnd->rd", alpha, planned.points - com[:, None, :]), axis=1)
    tolerance = TOLERANCE_RATIO * placed.mass * float(np.linalg.norm(placed.gravity))
    rest = np.flatnonzero(~(gap <= tolerance))
    if len(rest):
        _, alpha[rest], _ = cone_residuals(
            planned.points[rest],
            planned.normals[rest],
            planned.friction[rest],
            com[rest],
            demand[rest],
            planned.force_limits[rest],
            planned.grasp[rest],
            usable[rest],
        )
    real = placed.contact_sets[:rows]
    written = []
    for i, contacts in enumerate(real):
        weights = margin.multipliers(contacts, alpha[i, : contacts.size])
        if contacts.has_force_bounds:
            low_i, high_i = multiplier_bounds(contacts.points, com[i], contacts.force_limits, contacts.grasp)
            weights = np.clip(weights, low_i, high_i)
        written.append(weights)
    return trajectory.with_(alpha=written)
