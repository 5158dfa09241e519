"""The content of a trajectory: its plan, the verdict on it, how the solve went, and optional details.

:class:`Record` holds the data of :class:`~baloco.trajectory.Trajectory` (which adds
the behaviour), so that the file format (:mod:`baloco.trajectory.io`) reads and
writes it without depending on the class that uses it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

import numpy as np
from numpy.typing import NDArray

from ..model.positions import ContactPositions
from ..model.timing import PhaseTimes
from .details import Details
from .history import SolverHistory
from .verdict import Verdict


class Discretization(str, Enum):
    """How the position, velocity and acceleration rows relate."""

    FINITE_DIFFERENCE = "finite-difference"
    JERK = "jerk"


@dataclass(frozen=True)
class Record:
    """A planned CoM trajectory: the samples and contacts of the plan, with its verdict, history and details.

    Attributes:
        scenario: Name of the scenario it was planned for.
        method: Method that produced it (``aqp``, ``fppsca``, ...).
        discretization: How ``com``, ``com_velocity`` and ``com_acceleration`` relate.
        mass: Robot mass [kg].
        gravity: Gravity vector [m/s^2].
        dt: Sampling period [s].
        t: Sample times [s], ``(K+1,)``.
        com: CoM positions [m], ``(K+1, 3)``.
        com_velocity: CoM velocities [m/s], ``(K+1, 3)``.
        com_acceleration: CoM accelerations [m/s^2], ``(K, 3)`` for ``finite-difference``
            (aqp: a_i = (v_{i+1} - v_i) / dt needs x_{i+1}, so there is none at t_K) or
            ``(K+1, 3)`` for ``jerk`` (fppsca: the acceleration is a state of the triple
            integrator, known at every sample). Every per-row quantity (contact points,
            multipliers, forces) has one row per acceleration row.
        contact_points: Active contact points of each acceleration row [m].
        contact_names: Contact of each of those points.
        alpha: Force multiplier of each point (force = alpha (x - c)) [N/m].
        contacts: The scenario's contact names, in order (the keys of the contact force table).
        contact_positions: Where a scenario with regions had its region phases made (the file's
            ``contact_positions``), ``None`` for a scenario of fixed contacts.
        contact_times: When the contacts whose timing was adapted (a closed loop's ``step_timing``) made
            and broke each phase (the file's ``contact_times``), ``None`` when every contact kept the
            scenario's times.
        verdict: The independent check's judgement (status, residuals, task, terminal).
        solver: How the method's solve went (subproblems, termination, message, wall time).
        details: What a method, a controller or a loaded file adds (jerk plan, closed loop, ...).
    """

    scenario: str
    method: str
    discretization: Discretization
    mass: float
    gravity: NDArray[np.float64]
    dt: float
    t: NDArray[np.float64]
    com: NDArray[np.float64]
    com_velocity: NDArray[np.float64]
    com_acceleration: NDArray[np.float64]
    contact_points: list[NDArray[np.float64]]
    contact_names: list[list[str]]
    alpha: list[NDArray[np.float64]]
    contacts: tuple[str, ...] = ()
    contact_positions: ContactPositions | None = None
    contact_times: PhaseTimes | None = None
    verdict: Verdict = field(default_factory=Verdict)
    solver: SolverHistory = field(default_factory=SolverHistory)
    details: Details = field(default_factory=Details)
