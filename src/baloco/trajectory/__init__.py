"""Planned CoM trajectories, their file format (``baloco-trajectory/1``) and the exact triple integrator."""

from .details import ClosedLoopDetails, Details, JerkPlanDetails, Push, RowMultipliers
from .history import Iteration, SolverHistory, Termination
from .io import FORMAT
from .record import Discretization
from .trajectory import Trajectory
from .verdict import REST_SPEED, BalanceMargins, Status, StopRows, Task, Terminal, Verdict

__all__ = [
    "FORMAT",
    "REST_SPEED",
    "BalanceMargins",
    "ClosedLoopDetails",
    "Details",
    "Discretization",
    "Iteration",
    "JerkPlanDetails",
    "Push",
    "RowMultipliers",
    "SolverHistory",
    "Status",
    "StopRows",
    "Task",
    "Terminal",
    "Termination",
    "Trajectory",
    "Verdict",
]
