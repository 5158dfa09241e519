"""What the paper's claims are measured with: thresholds and measures of trajectories, shared by claims and figures."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ...balance import TOLERANCE_RATIO
from ...model import Scenario
from ...trajectory import Trajectory

STEP2 = (1.9, 2.5)  # [s] step 2 of the walks (right foot swings), paper Section 3.3

SAME_CURVE = 5e-3  # [m] two CoM paths closer than this look the same at the figures' scale

SWAY_RATIO = 0.1  # the hand "removes" the sway when it leaves less than this fraction of it

MIN_SWAY = 0.01  # [m] ... of a sway of at least this much without the hand

# fppsca slacks are in units of |g| (a facet violated by s |g|): a largest slack within the check's
# tolerance counts as vanished. A quadratic penalty leaves s = dJ2/ds / (2 lambda) > 0 on active facets,
# so an absolute 1e-6 is never reached.
SLACK_ZERO = TOLERANCE_RATIO

J2_SETTLED = 1e-3  # relative change of J2 below which it has settled

HEIGHT_BAND = 0.01  # [m] "reached the reference height": within 1 cm and staying there

STAIRS_RMS = 0.03  # [m] "stairs tracked": RMS height error below a fifth of the 15 cm step

METHODS_SIMILAR = 0.02  # [m] both methods' walks "very similar": top-view paths within 2 cm (Hausdorff)

PAPER_MACHINE = "a 2.40 GHz Intel Core i7-4700MQ with RobOptim/IPOPT"


def j1_ratio(trajectory: Trajectory, after: int = 4) -> float:
    """J1 after the first subproblem divided by J1 after ``after`` subproblems.

    The first subproblem is the alpha step on the straight-line guess, so its J1
    is the smallest J1 the initial guess admits: the conservative "initial value".
    """
    return trajectory.solver.iterations[0].objective / trajectory.solver.iterations[after - 1].objective


def path_distance(first: NDArray[np.float64], second: NDArray[np.float64], subdivisions: int = 20) -> float:
    """Hausdorff distance [m] between two polylines (rows are vertices).

    Points finely spaced along each polyline are measured exactly against the
    other polyline's segments.
    """

    def dense(path: NDArray[np.float64]) -> NDArray[np.float64]:
        s = np.linspace(0.0, 1.0, subdivisions, endpoint=False)[None, :, None]
        pieces = path[:-1, None, :] + s * np.diff(path, axis=0)[:, None, :]
        return np.vstack([pieces.reshape(-1, path.shape[1]), path[-1:]])

    def to_polyline(points: NDArray[np.float64], path: NDArray[np.float64]) -> NDArray[np.float64]:
        start, step = path[:-1], np.diff(path, axis=0)
        length2 = np.maximum(np.einsum("sd,sd->s", step, step), 1e-300)
        rel = points[:, None, :] - start[None, :, :]
        u = np.clip(np.einsum("psd,sd->ps", rel, step) / length2, 0.0, 1.0)
        nearest = start[None, :, :] + u[..., None] * step[None, :, :]
        return np.asarray(np.linalg.norm(points[:, None, :] - nearest, axis=2).min(axis=1))

    return float(max(to_polyline(dense(first), second).max(), to_polyline(dense(second), first).max()))


def max_y_between(trajectory: Trajectory, window: tuple[float, float]) -> float:
    """Largest CoM y [m] over the samples in the time ``window`` [s]."""
    inside = (trajectory.t >= window[0] - 1e-9) & (trajectory.t <= window[1] + 1e-9)
    return float(np.max(trajectory.com[inside, 1]))


def reference_rows(trajectory: Trajectory, scenario: Scenario) -> NDArray[np.float64] | None:
    """The reference position of every sample, from the trajectory or else the scenario, ``(K+1, 3)``."""
    if trajectory.details.jerk_plan is not None:
        return trajectory.details.jerk_plan.reference
    if scenario.reference is not None:
        return scenario.reference.at(trajectory.t)
    return None


def settling_time(t: NDArray[np.float64], error: NDArray[np.float64], band: float) -> float | None:
    """First time [s] after which ``|error|`` stays within ``band``; ``None`` if it ends outside."""
    outside = np.flatnonzero(np.abs(error) > band)
    if outside.size == 0:
        return float(t[0])
    last = int(outside[-1])
    return None if last + 1 >= len(t) else float(t[last + 1])


def converged_at(trajectory: Trajectory) -> int | None:
    """First subproblem (1-based) from which the largest slack has vanished and J2 no longer changes."""
    history = trajectory.solver.iterations
    if not history:
        return None
    final = history[-1].objective
    for k in range(len(history)):
        later = history[k:]
        if all(h.max_violation_ratio <= SLACK_ZERO for h in later) and all(
            abs(h.objective - final) <= J2_SETTLED * abs(final) + 1e-12 for h in later
        ):
            return k + 1
    return None


def left_foot_inner_edge(scenario: Scenario, t: float) -> float | None:
    """Smallest y [m] of the left foot's points at time ``t``, ``None`` when it is not in contact."""
    for support in scenario.contact_points_at(t).supports:
        if support.name == "left_foot":
            return float(np.min(support.points[:, 1]))
    return None
