"""Planned CoM trajectories, their file format (``baloco-trajectory/1``) and the exact triple integrator."""

from .trajectory import FORMAT, Discretization, Iteration, Status, Termination, Trajectory

__all__ = ["FORMAT", "Discretization", "Iteration", "Status", "Termination", "Trajectory"]
