"""Linear CoM limits judged on a plan: where its CoM leaves them (e.g. a robot's kinematic limits).

The limits are data (:class:`~baloco.model.ComLimits`, one constraint per sample, each row anchored to
the contact phase it moves with), so they are judged here without knowing where they come from: on a
scenario with regions, the rows anchored to a region phase follow the position the file gives it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..model import ComLimits, Scenario
from ..trajectory import Trajectory

LIMIT_TOLERANCE = 1e-6  # [m] excess over a CoM limit row still within it


@dataclass(frozen=True)
class LimitReport:
    """How far a plan's CoM goes past its limits: per sample the largest excess [m] (0 inside).

    Attributes:
        t: The sample times [s].
        excess: The largest excess of each sample [m].
    """

    t: NDArray[np.float64]
    excess: NDArray[np.float64]

    @property
    def violating_times(self) -> list[float]:
        """Times [s] of the samples outside the limits."""
        return [float(t) for t in self.t[self.excess > LIMIT_TOLERANCE]]

    @property
    def feasible(self) -> bool:
        """Whether every sample is inside."""
        return not self.violating_times


def placed_limits(scenario: Scenario, trajectory: Trajectory, limits: ComLimits) -> ComLimits:
    """``limits`` (built with every region phase of ``scenario`` at its default position) with the rows
    anchored to a region phase moved to where ``trajectory`` made it (its ``contact_positions``)."""
    positions = trajectory.contact_positions
    if positions is None:
        return limits
    defaults = scenario.positions
    displacements = {}
    for free in scenario.free_phases:
        given = positions.table.get(free.contact)
        default = defaults.table.get(free.contact)
        if given is None or default is None or given.shape != default.shape:
            continue
        displacements[(free.contact, free.listed)] = given[free.listed] - default[free.listed]
    return limits.moved(displacements)


def check_limits(scenario: Scenario, trajectory: Trajectory, limits: ComLimits) -> LimitReport:
    """Check a plan's CoM against ``limits`` at every sample (rows anchored to region phases where the file
    made them).

    Raises:
        OptionError: when ``limits`` has not one constraint per sample of the plan.
    """
    limits.check_samples(len(trajectory.com))
    excess = placed_limits(scenario, trajectory, limits).excess(trajectory.com)
    return LimitReport(np.asarray(trajectory.t, dtype=float), excess)
