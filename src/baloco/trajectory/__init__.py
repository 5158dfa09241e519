"""Planned CoM trajectories, their file format (``baloco-trajectory/1``) and the exact triple integrator."""

from .details import ClosedLoopDetails, JerkPlanDetails, Push
from .trajectory import FORMAT, Discretization, Iteration, Status, Termination, Trajectory

__all__ = [
    "FORMAT",
    "ClosedLoopDetails",
    "Discretization",
    "Iteration",
    "JerkPlanDetails",
    "Push",
    "Status",
    "Termination",
    "Trajectory",
]
