"""Planned CoM trajectories, their file format (``baloco-trajectory/1``) and the exact triple integrator."""

from .details import ClosedLoopDetails, JerkPlanDetails, Push, RowMultipliers
from .trajectory import FORMAT, Discretization, Iteration, Status, Termination, Trajectory
from .verdict import REST_SPEED, StopRows, Task, Terminal

__all__ = [
    "FORMAT",
    "REST_SPEED",
    "ClosedLoopDetails",
    "Discretization",
    "Iteration",
    "JerkPlanDetails",
    "Push",
    "RowMultipliers",
    "Status",
    "StopRows",
    "Task",
    "Terminal",
    "Termination",
    "Trajectory",
]
