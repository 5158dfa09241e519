"""Figures of scenarios and trajectories (matplotlib)."""

from .figures import plot_trajectory

__all__ = ["plot_trajectory"]
