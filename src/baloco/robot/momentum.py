"""IK tasks on the whole body's momentum: a flight row's base wrench, and an interval's angular momentum."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray
from pink.tasks import Task

from .models import RobotModel


@dataclass(frozen=True)
class FlightRow:
    """A flight acceleration row, kept by the sample after it: its two earlier samples and its tolerances.

    Attributes:
        before: The configuration of the sample before the row's.
        row: The configuration of the row's sample.
        dt: Sample period [s].
        tolerance: The verdict's tolerance on each base residual component (3 forces [N], 3 torques [N m]).
    """

    before: NDArray[np.float64]
    row: NDArray[np.float64]
    dt: float
    tolerance: NDArray[np.float64]


class FlightRowTask(Task):  # type: ignore[misc]  # pink is untyped
    """The base wrench of a flight row (world frame, about the CoM, in tolerance units) as a function of the next
    sample's configuration, which the finite differences of the row's velocity and acceleration depend on: zero
    when the robot's momentum changes only by gravity across the row."""

    def __init__(self, robot: RobotModel, cost: float) -> None:
        super().__init__(cost=cost, gain=1.0, lm_damping=0.0)
        self.model = robot.model
        self.data = robot.model.createData()
        self.flight: FlightRow | None = None
        self.before: NDArray[np.float64] = np.zeros(robot.model.nv)
        self.transform: NDArray[np.float64] = np.eye(6)
        self.upper = np.triu(np.ones((6, robot.model.nv), dtype=bool))

    def set_row(self, flight: FlightRow) -> None:
        """Keep ``flight``'s row from now on."""
        self.flight = flight
        self.before = np.asarray(pin.difference(self.model, flight.before, flight.row)) / flight.dt
        pin.forwardKinematics(self.model, self.data, flight.row)
        com = np.asarray(pin.centerOfMass(self.model, self.data, flight.row), dtype=float)
        shift = np.eye(6)
        shift[3:, :3] = -pin.skew(com)
        T = shift @ np.asarray(self.data.oMi[1].toDualActionMatrix())
        self.transform = T / flight.tolerance[:, None]

    def _terms(self, q: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """The row's velocity and acceleration with ``q`` after it, and its base wrench transform."""
        f = self.flight
        assert f is not None
        before = self.before
        after = np.asarray(pin.difference(self.model, f.row, q)) / f.dt
        return (before + after) / 2.0, (after - before) / f.dt, self.transform

    def compute_error(self, configuration: Any) -> NDArray[np.float64]:
        f = self.flight
        assert f is not None
        v, a, T = self._terms(np.asarray(configuration.q))
        return np.asarray(T @ np.asarray(pin.rnea(self.model, self.data, f.row, v, a))[:6])

    def compute_jacobian(self, configuration: Any) -> NDArray[np.float64]:
        f = self.flight
        assert f is not None
        q = np.asarray(configuration.q)
        v, a, T = self._terms(q)
        pin.computeRNEADerivatives(self.model, self.data, f.row, v, a)
        dv = np.asarray(self.data.dtau_dv)[:6]
        M = np.asarray(self.data.M)  # its upper triangle; + 0.0 turns -0 to 0 as adding the zeros of the other did
        base_rows = np.where(self.upper, M[:6], M[:, :6].T) + 0.0
        d_after = np.asarray(pin.dDifference(self.model, f.row, q, pin.ArgumentPosition.ARG1)) / f.dt
        return np.asarray(T @ (0.5 * dv + base_rows / f.dt) @ d_after)

    def __repr__(self) -> str:
        return f"FlightRowTask(cost={self.cost})"


class AngularMomentumTask(Task):  # type: ignore[misc]  # pink is untyped
    """The centroidal angular momentum [N m s] of the interval from the previous sample's configuration to the
    next one (its finite-difference velocity, in the tangent space at the previous): zero when the whole body
    moves without turning about its CoM."""

    def __init__(self, robot: RobotModel, cost: float) -> None:
        super().__init__(cost=cost, gain=1.0, lm_damping=0.0)
        self.model = robot.model
        self.data = robot.model.createData()
        self.previous: NDArray[np.float64] = robot.reference.copy()
        self.dt = 1.0
        self.map: NDArray[np.float64] = np.zeros((3, robot.model.nv))

    def set_interval(self, previous: NDArray[np.float64], dt: float) -> None:
        """Measure the interval from ``previous`` over ``dt`` [s]."""
        self.previous = previous.copy()
        self.dt = dt
        self.map = np.asarray(pin.computeCentroidalMap(self.model, self.data, previous))[3:].copy()

    def compute_error(self, configuration: Any) -> NDArray[np.float64]:
        step = np.asarray(pin.difference(self.model, self.previous, np.asarray(configuration.q)))
        return np.asarray(self.map @ step / self.dt)

    def compute_jacobian(self, configuration: Any) -> NDArray[np.float64]:
        q = np.asarray(configuration.q)
        d_step = np.asarray(pin.dDifference(self.model, self.previous, q, pin.ArgumentPosition.ARG1))
        return np.asarray(self.map @ d_step / self.dt)

    def __repr__(self) -> str:
        return f"AngularMomentumTask(cost={self.cost})"
