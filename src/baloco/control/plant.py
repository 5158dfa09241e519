"""A simulated robot for closed-loop runs: a point mass pushed only by its contacts.

The plant is the paper's model taken as the physics (eqs. 4-5): a point mass
``M_true`` at the CoM whose only forces are gravity, one force
``alpha_j (x - c_j)``, ``alpha_j >= 0``, through the CoM from each *usable*
contact point (x - c_j inside its friction cone, :func:`baloco.balance.cone_residual`)
and external pushes (instantaneous impulses).

A controller commands a CoM acceleration. The controller's model has the mass
``M`` of the scenario, so the command means the total contact force
``F = M (a_cmd - g)``. The plant produces the closest force it can,
``min ||sum_j alpha_j (x - c_j) - F||`` over ``alpha >= 0`` on the usable
points (NNLS; with ``max_force`` or grasps, over the boxed multipliers of
:func:`baloco.balance.multiplier_bounds`), and accelerates by ``g + F_real / M_true``. With no mass error
this is the closest realizable acceleration to the command. The force is
recomputed at every fine step (``substeps`` per control period) because the
usable cones move with the CoM. Measurements add seeded Gaussian noise.

The fall criterion (:class:`FallCriterion`) is physical, not a property of
the controller; see its docstring.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from ..balance import cone_residual
from ..exceptions import OptionError
from ..model import TIME_EPS, Contact, Phase, Scenario
from ..model.contacts import ContactSet, make_support
from ..model.geometry import hull_projection, tangent_bases
from ..model.regions import Foothold
from ..trajectory import Push as Push  # re-exported: pushes are recorded in the trajectory file

Command = Callable[[float], NDArray[np.float64]]
"""Commanded CoM acceleration [m/s^2] as a function of the time since the period began [s]."""


def parse_push(text: str) -> Push:
    """Read a push written ``T:IX,IY,IZ`` (time [s], impulse [N s]).

    Raises:
        OptionError: when the text is not of that form or holds non-finite numbers.
    """
    expected = f"expected T:IX,IY,IZ (time in s, impulse in N s), e.g. 2.0:0,30,0; got {text!r}"
    head, sep, tail = text.partition(":")
    parts = tail.split(",")
    if not sep or len(parts) != 3:
        raise OptionError("push", expected)
    try:
        time = float(head)
        impulse = np.array([float(p) for p in parts])
    except ValueError:
        raise OptionError("push", expected) from None
    if not np.isfinite(time) or not np.all(np.isfinite(impulse)) or time < 0:
        raise OptionError("push", f"expected a time >= 0 and finite numbers; got {text!r}")
    return Push(time, impulse)


@dataclass(frozen=True)
class Disturbances:
    """What makes the plant differ from the controller's model, all reproducible.

    Attributes:
        pushes: Impulses applied during the run.
        mass_error: Relative error of the mass: M_true = M (1 + mass_error).
        noise: Standard deviation of the measured CoM position [m] per axis; the
            measured velocity gets noise / dt [m/s] (what differentiating such
            positions over one control period gives, to a factor sqrt 2).
        seed: Seed of the measurement noise.
    """

    pushes: tuple[Push, ...] = ()
    mass_error: float = 0.0
    noise: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        if not -1.0 < self.mass_error < 10.0:
            raise OptionError("mass_error", f"expected a relative error in (-1, 10), got {self.mass_error!r}")
        if not self.noise >= 0:
            raise OptionError("noise", f"expected a standard deviation >= 0 m, got {self.noise!r}")


@dataclass(frozen=True)
class FallCriterion:
    """When the simulated robot has fallen.

    Two physical conditions, either of which is a fall:

    1. *Uncatchable*: the CoM's projection on the plane orthogonal to gravity
       lies outside the convex hull of every contact point that is active now
       or will be active later in the scenario (for a phase whose position is
       still to be chosen in a region, every point its shape can take there),
       and is not moving back towards it. Every contact force alpha_j (x - c_j) then has a non-negative
       component along the outward direction d (x's distance vector from the
       hull), gravity has none, so d . x can only grow: no remaining support
       of the scenario can ever bring the CoM back. This needs no model of
       the controller.
    2. *Collapse*: the CoM height above the lowest active contact point (in
       flight: the lowest point still to come) drops below ``height_ratio``
       times its initial value; a legged robot is on the floor long before its
       CoM reaches it.

    Attributes:
        height_ratio: Fraction of the initial CoM height below which the robot
            has collapsed.
        margin: Distance outside the hull [m] tolerated before condition 1
            applies, against round-off.
    """

    height_ratio: float = 0.5
    margin: float = 1e-6


@dataclass(frozen=True)
class State:
    """The true CoM state of the plant.

    Attributes:
        time: [s].
        position: [m].
        velocity: [m/s].
        acceleration: Acceleration produced by gravity and contacts at the last fine step [m/s^2].
    """

    time: float
    position: NDArray[np.float64]
    velocity: NDArray[np.float64]
    acceleration: NDArray[np.float64]


@dataclass(frozen=True)
class PeriodRecord:
    """What happened during one control period.

    Attributes:
        start: State at the start of the period.
        end: State at its end.
        commanded: Commanded acceleration at the start of the period [m/s^2].
        realized: Mean acceleration from gravity and contacts over the period [m/s^2].
        shortfall: Largest ||a_cmd - a_real|| over its fine steps [m/s^2]
            (zero when every command was realizable).
        pushes: Pushes applied during the period.
    """

    start: State
    end: State
    commanded: NDArray[np.float64]
    realized: NDArray[np.float64]
    shortfall: float
    pushes: tuple[Push, ...]


@dataclass(frozen=True)
class ContactForce:
    """The contact forces the plant applies at one instant.

    Attributes:
        points: Active contact points [m], ``(n, 3)``.
        usable: Which of them have the CoM in their friction cone, ``(n,)``.
        alpha: Multiplier of each point (zero where unusable), ``(n,)`` [N/m].
        force: Total contact force sum alpha_j (x - c_j) [N].
    """

    points: NDArray[np.float64]
    usable: NDArray[np.bool_]
    alpha: NDArray[np.float64]
    force: NDArray[np.float64]


def closest_force(contacts: ContactSet, position: NDArray[np.float64], demand: NDArray[np.float64]) -> ContactForce:
    """The realizable contact force closest to ``demand`` [N] with the CoM at ``position``."""
    _, alpha, usable = cone_residual(
        contacts.points,
        contacts.normals,
        contacts.friction,
        position,
        -demand,
        contacts.force_limits,  # max_force and grasps: a bounded least squares
        contacts.grasp,
    )
    force = (position[None, :] - contacts.points[usable]).T @ alpha[usable]
    return ContactForce(contacts.points, usable, alpha, force)


class Plant:
    """The simulated robot of a closed-loop run.

    Args:
        scenario: Contact sequence (continued past its end,
            :attr:`~baloco.model.Scenario.continued_contacts`), model mass and gravity.
        disturbances: Pushes, mass error, measurement noise.
        substeps: Fine integration steps per control period.
        criterion: When the robot has fallen.
    """

    def __init__(
        self,
        scenario: Scenario,
        disturbances: Disturbances | None = None,
        substeps: int = 10,
        criterion: FallCriterion | None = None,
    ) -> None:
        if substeps < 1:
            raise OptionError("substeps", f"expected a whole number >= 1, got {substeps!r}")
        self.scenario = scenario
        self.disturbances = disturbances or Disturbances()
        self.substeps = substeps
        self.criterion = criterion or FallCriterion()
        self.true_mass = scenario.mass * (1.0 + self.disturbances.mass_error)
        self.state = State(
            0.0,
            scenario.initial_position.copy(),
            scenario.initial_velocity.copy(),
            np.zeros(3) if scenario.initial_acceleration is None else scenario.initial_acceleration.copy(),
        )
        self.fall_time: float | None = None
        self.fall_reason: str = ""
        self._pending = sorted(self.disturbances.pushes, key=lambda p: p.time)
        self._rng = np.random.default_rng(self.disturbances.seed)
        self._basis = tangent_bases(scenario.gravity / np.linalg.norm(scenario.gravity))
        self._future_cache: dict[tuple[bool, ...], NDArray[np.float64]] = {}
        self._initial_height = self._height(0.0, scenario.initial_position)

    @property
    def fell(self) -> bool:
        """Whether the fall criterion has been met."""
        return self.fall_time is not None

    def place(self, scenario: Scenario) -> None:
        """Continue on ``scenario``: the same contacts with more region phases fixed (the footholds a
        controller chose as their phases start), or with a step made earlier (its timing adaptation)."""
        self.scenario = scenario
        self._future_cache.clear()

    def add_pushes(self, pushes: Sequence[Push]) -> None:
        """Schedule more pushes (those dated before now act at the start of the next step)."""
        self._pending = sorted([*self._pending, *pushes], key=lambda p: p.time)
        self.disturbances = replace(self.disturbances, pushes=(*self.disturbances.pushes, *pushes))

    def contacts_at(self, t: float) -> ContactSet:
        """Active contact points at ``t``; past the scenario's end, those of its last sample."""
        return self.scenario.continued_contact_points_at(t)

    def measure(self) -> State:
        """The state as the controller sees it: position and velocity with seeded noise."""
        sigma = self.disturbances.noise
        s = self.state
        if sigma == 0:
            return State(s.time, s.position.copy(), s.velocity.copy(), s.acceleration.copy())
        dx = self._rng.normal(0.0, sigma, 3)
        dv = self._rng.normal(0.0, sigma / self.scenario.dt, 3)
        return State(s.time, s.position + dx, s.velocity + dv, s.acceleration.copy())

    def force(self, t: float, position: NDArray[np.float64], commanded: NDArray[np.float64]) -> ContactForce:
        """Contact force the plant applies at ``t`` for the commanded acceleration."""
        demand = self.scenario.mass * (commanded - self.scenario.gravity)
        return closest_force(self.contacts_at(t), position, demand)

    def advance(self, command: Command, duration: float) -> PeriodRecord:
        """Run the plant for one control period of ``duration`` [s] under ``command``."""
        start = self.state
        t, x, v = start.time, start.position.copy(), start.velocity.copy()
        end_time = t + duration
        h = duration / self.substeps
        boundaries = [t + k * h for k in range(1, self.substeps)] + [end_time]
        applied: list[Push] = []
        velocity_change = np.zeros(3)
        shortfall = 0.0
        a = start.acceleration
        while boundaries:
            while self._pending and self._pending[0].time <= t + TIME_EPS:
                push = self._pending.pop(0)
                v = v + push.impulse / self.true_mass
                velocity_change += push.impulse / self.true_mass
                applied.append(push)
            upcoming = [p.time for p in self._pending if p.time < boundaries[0] - TIME_EPS]
            stop = upcoming[0] if upcoming else boundaries.pop(0)
            step = stop - t
            commanded = command(t - start.time + step / 2)
            contact = self.force(t, x, commanded)
            a = self.scenario.gravity + contact.force / self.true_mass
            shortfall = max(shortfall, float(np.linalg.norm(commanded - a)))
            x = x + v * step + a * step * step / 2
            v = v + a * step
            t = stop
            if not self.fell:
                reason = self.fall_check(t, x, v)
                if reason:
                    self.fall_time, self.fall_reason = t, reason
        self.state = State(end_time, x, v, a)
        realized = (v - start.velocity - velocity_change) / duration
        return PeriodRecord(start, self.state, command(0.0), realized, shortfall, tuple(applied))

    def _future_points(self, t: float) -> NDArray[np.float64]:
        """Contact points of every phase active at or after ``t`` (the contacts continued past the end)."""
        contacts = self.scenario.continued_contacts
        key = tuple(phase.lasts_past(t) for contact in contacts for phase in contact.phases)
        cached = self._future_cache.get(key)
        if cached is None:
            rows = [
                _reachable_points(contact, phase, hold)
                for contact in contacts
                for phase, hold in zip(contact.phases, contact.footholds, strict=True)
                if phase.lasts_past(t)
            ]
            cached = np.vstack(rows) if rows else np.zeros((0, 3))
            self._future_cache[key] = cached
        return cached

    def _height(self, t: float, position: NDArray[np.float64]) -> float:
        """CoM height above the lowest active contact point (in flight: the lowest one to come)."""
        up = -self.scenario.gravity / np.linalg.norm(self.scenario.gravity)
        points = self.contacts_at(t).points
        if len(points) == 0:
            points = self._future_points(t)
        if len(points) == 0:
            return float(position @ up)
        return float(position @ up - np.min(points @ up))

    def fall_check(self, t: float, position: NDArray[np.float64], velocity: NDArray[np.float64]) -> str:
        """Why the robot at (``position``, ``velocity``) at ``t`` has fallen, or ``""``."""
        points = self._future_points(t)
        if len(points):
            planar = points @ self._basis.T
            here = self._basis @ position
            outward = here - hull_projection(planar, here)
            distance = float(np.linalg.norm(outward))
            away = float(outward @ (self._basis @ velocity)) / distance if distance > 0 else 0.0
            if distance > self.criterion.margin and away >= 0:
                return (
                    f"uncatchable: the CoM's projection across gravity is {distance * 1e3:.3g} mm outside the "
                    f"hull of every contact point active now or later (margin {self.criterion.margin * 1e3:g} mm) "
                    f"and moves away from it at {away:.3g} m/s: no remaining contact can bring it back"
                )
        height = self._height(t, position)
        if height < self.criterion.height_ratio * self._initial_height:
            ratio, initial = self.criterion.height_ratio, self._initial_height
            return (
                f"collapse: the CoM is {height:.3f} m above the lowest contact point, below {ratio:g} x its "
                f"initial {initial:.3f} m = {ratio * initial:.3f} m"
            )
        return ""


def _reachable_points(contact: Contact, phase: Phase, hold: Foothold | None) -> NDArray[np.float64]:
    """The points of ``phase``: where its shape is, or for a region phase (``hold``) the shape's points at
    every corner of its feasible positions (their hull is every point the shape can take there)."""
    support = make_support(contact, phase)
    if hold is None:
        return support.points
    offsets = support.points - phase.position
    corners = np.array([hold.position(w) for w in hold.inset])
    return np.asarray((corners[:, None, :] + offsets[None, :, :]).reshape(-1, 3))


def constant(acceleration: NDArray[np.float64]) -> Command:
    """A command holding ``acceleration`` over the period."""
    held = np.array(acceleration, dtype=float)
    return lambda _tau: held


def linear(acceleration: NDArray[np.float64], jerk: NDArray[np.float64]) -> Command:
    """A command ``a + jerk tau``: a piecewise-constant jerk plan over one period."""
    a0, j = np.array(acceleration, dtype=float), np.array(jerk, dtype=float)
    return lambda tau: a0 + j * tau
