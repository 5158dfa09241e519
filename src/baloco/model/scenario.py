"""Scenarios: the robot, the time grid, the CoM boundary conditions and the contacts.

A :class:`Scenario` is the planning problem as written in a scenario file
(``docs/formats.md``, the project's copy of the scenario contract). It is
immutable; :attr:`Scenario.contact_sets` turns its contact timing into one
:class:`~baloco.contacts.ContactSet` per sample, once.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from .contacts import Contact, ContactSet, StackedContacts, contact_set_at, contact_sets, stack
from .robot_spec import RobotSpec

DEFAULT_GRAVITY = (0.0, 0.0, -9.81)  # [m/s^2]


@dataclass(frozen=True)
class Reference:
    """Piecewise-linear reference CoM trajectory x_r(t), held constant outside.

    Attributes:
        times: Strictly increasing waypoint times [s], ``(m,)``.
        positions: Waypoint positions [m], ``(m, 3)``.
    """

    times: NDArray[np.float64]
    positions: NDArray[np.float64]

    def at(self, t: NDArray[np.float64] | float) -> NDArray[np.float64]:
        """Reference positions at times ``t``, shape ``(len(t), 3)`` or ``(3,)``."""
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.stack([np.interp(tt, self.times, self.positions[:, k]) for k in range(3)], axis=1)
        return out[0] if np.ndim(t) == 0 else out


@dataclass(frozen=True)
class Weights:
    """Weights of the Section 4 objective J2 and of the FPP-SCA slack penalty."""

    tracking: float = 1.0  # Q1
    jerk: float = 1.0e-4  # Q2
    slack: float = 1.0e4  # lambda


@dataclass(frozen=True)
class Scenario:
    """A CoM planning problem: robot, time grid, boundary conditions, contacts.

    Attributes:
        name: Scenario name.
        description: Free text.
        mass: Robot mass M [kg].
        gravity: Gravity vector g [m/s^2].
        dt: Sampling period [s].
        duration: Horizon T = K dt [s].
        initial_position: x(t_0) [m].
        initial_velocity: v(t_0) [m/s].
        initial_acceleration: a(t_0) [m/s^2] (jerk formulation).
        final_position: x(t_K) [m], ``None`` when not given.
        max_acceleration: Bound on each component of the CoM acceleration [m/s^2].
        reference: Tracking target, ``None`` when not given.
        weights: Section 4 weights.
        contacts: The contacts and their phases.
        source: Where the scenario came from (a path or ``builtin:NAME``).
        robot: The robot model it names (``robot.model`` / ``robot.urdf``), ``None`` for a point mass only.
    """

    name: str
    mass: float
    gravity: NDArray[np.float64]
    dt: float
    duration: float
    initial_position: NDArray[np.float64]
    initial_velocity: NDArray[np.float64]
    initial_acceleration: NDArray[np.float64]
    final_position: NDArray[np.float64] | None
    max_acceleration: float
    contacts: tuple[Contact, ...]
    reference: Reference | None = None
    weights: Weights = field(default_factory=Weights)
    description: str = ""
    source: str = "<memory>"
    robot: RobotSpec | None = None

    @property
    def num_intervals(self) -> int:
        """Number K of sampling intervals."""
        return round(self.duration / self.dt)

    @property
    def times(self) -> NDArray[np.float64]:
        """Sample times t_i = i dt, i = 0..K."""
        return np.arange(self.num_intervals + 1, dtype=np.float64) * self.dt

    def straight_line(self, t: NDArray[np.float64] | float) -> NDArray[np.float64] | None:
        """The line from the initial to the final position at constant speed over the duration, held
        after it, at times ``t`` (``(len(t), 3)`` or ``(3,)``); ``None`` without a final position."""
        if self.final_position is None:
            return None
        s = np.clip(np.asarray(t, dtype=float) / self.duration, 0.0, 1.0)[..., None]
        return np.asarray(self.initial_position + s * (self.final_position - self.initial_position))

    def target(self, t: NDArray[np.float64] | float) -> NDArray[np.float64] | None:
        """Where the scenario wants the CoM at times ``t``: the reference when it has one, else the
        straight line to the final position; ``None`` with neither."""
        if self.reference is not None:
            return self.reference.at(t)
        return self.straight_line(t)

    @cached_property
    def contact_sets(self) -> tuple[ContactSet, ...]:
        """Active contact points at each sample t_0..t_K."""
        return contact_sets(self.contacts, self.times)

    @cached_property
    def stacked_contacts(self) -> StackedContacts:
        """The contact sets of all samples t_0..t_K, padded into arrays."""
        return stack(self.contact_sets)

    def contact_points_at(self, t: float) -> ContactSet:
        """Active contact points at any time ``t`` (not only at samples)."""
        return contact_set_at(self.contacts, t)
