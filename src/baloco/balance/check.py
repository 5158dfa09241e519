"""The independent balance check: any trajectory judged sample by sample against its scenario."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from ..model import Scenario
from ..trajectory import BalanceMargins, Discretization, Trajectory
from .certified import certify, discretization_errors
from .criterion import TOLERANCE_RATIO, cone_residuals, multiplier_bounds, vector_norm
from .forces import force_error
from .keys import filed_rows, jerk_problems, match_scenario, row_problems
from .margins import achieved_margins
from .placement import placement

KINEMATIC_TOLERANCE = 1e-6  # [m], [m/s], [m/s^2]: rows must follow their discretization this closely, each in its unit
TIME_TOLERANCE = 1e-9  # [s]: sample times must be the scenario's i dt this closely


@dataclass(frozen=True)
class BalanceReport:
    """Sample-by-sample verdict of the balance check.

    Attributes:
        times: Time of each acceleration row [s].
        residuals: Balance residual of each row [N].
        alpha: Multipliers of each row's active points (zero where unusable).
        usable_rows: Usable mask of each row's points in the scenario's padded layout ``(R, n)``
            (False on padding; :attr:`usable` gives each row's active points).
        tolerance: Largest residual still counted as balanced [N].
        kinematic_error: Largest departure of the rows from their
            discretization and from the scenario's initial state, each
            quantity in its own unit ([m], [m/s], [m/s^2]).
        time_error: Largest departure of the sample times from i dt [s].
        force_error: Largest error of the file's stored ``contact_forces`` [N]
            (:func:`~baloco.balance.forces.force_error`), 0 when it stores none.
        placement_problems: What is wrong with the file's ``contact_positions``
            (:func:`~baloco.balance.placement.placement`): a position outside its region, missing positions.
        key_problems: What is wrong with the file's contact rows and stored forces
            (:func:`~baloco.balance.keys.row_problems`): moved points, multipliers outside their bounds, ...
        margins: The balance margin achieved at each row on the real contacts
            (:func:`~baloco.balance.margins.achieved_margins`), from the file's stored forces when it has them,
            else from the check's multipliers.
    """

    times: NDArray[np.float64]
    residuals: NDArray[np.float64]
    alpha: list[NDArray[np.float64]]
    usable_rows: NDArray[np.bool_]
    tolerance: float
    kinematic_error: float
    time_error: float = 0.0
    force_error: float = 0.0
    placement_problems: tuple[str, ...] = ()
    key_problems: tuple[str, ...] = ()
    margins: BalanceMargins | None = None

    @cached_property
    def usable(self) -> list[NDArray[np.bool_]]:
        """Usable mask of each row's active points."""
        return [row[: len(alpha)] for row, alpha in zip(self.usable_rows, self.alpha, strict=True)]

    @cached_property
    def failing(self) -> NDArray[np.bool_]:
        """Rows whose residual exceeds the tolerance."""
        return np.asarray(~(self.residuals <= self.tolerance), dtype=bool)

    @property
    def unbalanced_times(self) -> list[float]:
        """Times of the failing rows [s]."""
        times: list[float] = self.times[self.failing].tolist()
        return times

    @property
    def max_residual(self) -> float:
        """Largest residual [N]."""
        return float(np.max(self.residuals)) if len(self.residuals) else 0.0

    @property
    def consistent(self) -> bool:
        """Whether the rows follow their discretization, the initial state and the time grid."""
        return self.kinematic_error <= KINEMATIC_TOLERANCE and self.time_error <= TIME_TOLERANCE

    @property
    def forces_valid(self) -> bool:
        """Whether the stored contact forces (if any) pass :func:`~baloco.balance.forces.force_error`."""
        return self.force_error <= self.tolerance

    @property
    def balanced(self) -> bool:
        """Whether every row is balanced, the rows are consistent, the stored forces are valid, the contact
        positions lie in their regions and the contact rows are the scenario's."""
        return (
            self.consistent
            and self.forces_valid
            and not self.failing.any()
            and not self.placement_problems
            and not self.key_problems
        )


def kinematic_error(scenario: Scenario, trajectory: Trajectory) -> float:
    """How far the rows depart from their discretization and the initial state, each quantity in its unit.

    Positions are compared in [m], velocities in [m/s], accelerations in
    [m/s^2], so that a tolerance means the same at any dt.
    """
    x, v, a = trajectory.com, trajectory.com_velocity, trajectory.com_acceleration
    jerk = trajectory.discretization is Discretization.JERK
    errors = [
        np.abs(x[0] - scenario.initial_position).max(),
        np.abs(v[0] - scenario.initial_velocity).max(),
        *discretization_errors(x, v, a, trajectory.dt, jerk),
    ]
    if jerk and scenario.initial_acceleration is not None:  # None: a_0 was the planner's to choose
        errors.append(np.abs(a[0] - scenario.initial_acceleration).max())
    return float(max(errors))


def check_balance(
    scenario: Scenario,
    trajectory: Trajectory,
    tolerance: float | None = None,
    use_multipliers: bool = True,
    *,
    require_forces: bool = False,
) -> BalanceReport:
    """Judge every acceleration row of ``trajectory`` against ``scenario``'s contacts.

    A row passes when M (g - a) is within ``tolerance`` of the cone of its
    usable points. The file's own multipliers are tried first as a
    certificate: clipped to alpha >= 0 and restricted to the points this check
    finds usable, their residual bounds the distance to the cone from above,
    so a row they bring within tolerance is balanced whoever computed them.
    Every other row gets its exact distance by NNLS (all in one call,
    :func:`~baloco.balance.criterion.cone_residuals`). ``residuals`` therefore
    holds, per row, the certificate's residual when it passes and the NNLS
    distance otherwise; ``use_multipliers=False`` gives NNLS distances on all rows.

    On a scenario with regions the contact points are those of the file's ``contact_positions``, which
    must lie in their regions (:func:`~baloco.balance.placement.placement`; its problems make the
    trajectory not balanced).

    Every other key is judged against the scenario too (:mod:`~baloco.balance.keys`): the contact names,
    points and multipliers of each row, the stored ``contact_forces`` (valid, and those of the multipliers);
    their problems (``key_problems``) make the trajectory not balanced.

    Args:
        scenario: The scenario the trajectory claims to solve.
        trajectory: Any trajectory on the scenario's time grid.
        tolerance: Largest residual counted as balanced [N]; default 1e-3 M |g|.
        use_multipliers: Try the file's multipliers before NNLS.
        require_forces: A trajectory that stores no ``contact_forces`` is a problem (a file read back: the
            key is the contract's; a plan in memory derives its forces from its multipliers).

    Raises:
        TrajectoryMismatchError: when the trajectory is not a plan of the scenario: another time grid,
            ``mass`` or ``gravity``, a row naming other contacts than those active there, forces of a
            contact the scenario does not have (:func:`~baloco.balance.keys.match_scenario`).
    """
    match_scenario(scenario, trajectory)
    if tolerance is None:
        tolerance = TOLERANCE_RATIO * scenario.mass * vector_norm(scenario.gravity)
    placed = placement(scenario, trajectory)
    scenario = placed.scenario
    rows = len(trajectory.com_acceleration)
    contacts = scenario.stacked_contacts.head(rows)
    com = trajectory.com[:rows]
    filed = filed_rows(trajectory, contacts, scenario.contact_sets[:rows])
    problems = row_problems(
        scenario,
        trajectory,
        contacts,
        filed,
        tolerance,
        require_forces=require_forces,
        strict_names=not placed.problems,
    ) + jerk_problems(scenario, trajectory, KINEMATIC_TOLERANCE)
    demand = scenario.mass * (scenario.gravity[None, :] - trajectory.com_acceleration)
    if use_multipliers:
        certified = (filed.offset <= 1e-9) & np.isfinite(filed.alpha).all(axis=1)
    else:
        certified = np.zeros(rows, dtype=bool)
    bounds = None
    if contacts.has_force_bounds and certified.any():
        bounds = multiplier_bounds(contacts.points, com, contacts.force_limits, contacts.grasp)
    # The usable points, and the file's multipliers clipped to their bounds and kept on them where their
    # residual certifies the row (inf elsewhere), in one compiled pass.
    usable, alpha, residuals = certify(
        contacts.points,
        contacts.normals,
        contacts.friction,
        contacts.grasp,
        contacts.valid,
        com,
        demand,
        filed.alpha,
        bounds,
        certified,
        tolerance,
    )
    rest = np.flatnonzero(~(residuals <= tolerance))
    if 0 < len(rest) == rows:
        residuals, alpha, _ = cone_residuals(
            contacts.points,
            contacts.normals,
            contacts.friction,
            com,
            demand,
            contacts.force_limits,
            contacts.grasp,
            usable,
        )
    elif len(rest):
        residuals[rest], alpha[rest], _ = cone_residuals(
            contacts.points.take(rest, axis=0),
            contacts.normals.take(rest, axis=0),
            contacts.friction.take(rest, axis=0),
            com.take(rest, axis=0),
            demand.take(rest, axis=0),
            contacts.force_limits.take(rest, axis=0),
            contacts.grasp.take(rest, axis=0),
            usable.take(rest, axis=0),
        )
    residuals = np.where(np.isfinite(residuals), residuals, np.inf)
    stored = trajectory.details.stored_forces
    times = scenario.times
    return BalanceReport(
        times=times[:rows],
        residuals=residuals,
        alpha=[row[:m] for row, m in zip(alpha, contacts.sizes.tolist(), strict=True)],
        usable_rows=usable,
        tolerance=tolerance,
        kinematic_error=kinematic_error(scenario, trajectory),
        time_error=float(np.abs(trajectory.t - times).max()),
        force_error=0.0 if stored is None else force_error(scenario, trajectory, stored, residuals <= tolerance),
        placement_problems=placed.problems,
        key_problems=problems,
        margins=achieved_margins(scenario, com, alpha, stored, tolerance),
    )
