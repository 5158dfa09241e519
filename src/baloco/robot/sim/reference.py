"""What the whole-body controller tracks, at any time: the plan's CoM and the whole-body motion ``q(t)``, each a C2
quintic Hermite spline through its samples (the whole-body file's own interpolation,
:mod:`baloco.robot.interpolation`), held at its last sample after the plan; and the contact schedule the plan made
(where and when, :func:`baloco.balance.placement`).

The CoM spline's velocity and acceleration at each sample are those the plan pairs with that sample's position:
a ``jerk`` plan's rows as they are (its exact piecewise cubic), a ``finite-difference`` plan's (aqp) acceleration
row ``a_i`` with the centred velocity ``(v_i + v_{i+1}) / 2`` (the file's ``v_i`` is the backward difference,
half a period late: a spline through it would swing the CoM's acceleration, and so the centre of pressure it
asks for, by several times the plan's within every period), as the whole-body interpolation does.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ...balance.placement import placement
from ...exceptions import FileFormatError
from ...model import Phase, Scenario
from ...trajectory import Discretization, Trajectory
from ..execute import FORMAT as WHOLE_BODY_FORMAT
from ..interpolation import derivatives, quintic
from ..models import RobotModel
from ..motion import ContactMotion
from .result import ExecuteVerdict

SWING_STEP = 1e-3  # [s] of the central differences of a swing contact's path


@dataclass(frozen=True)
class FrameReference:
    """Where a swing contact's frame (a rectangle's) or point should be: position [m], rotation (``None`` for a
    point), velocity and acceleration (linear, then angular for a rectangle; world frame)."""

    position: NDArray[np.float64]
    rotation: NDArray[np.float64] | None
    velocity: NDArray[np.float64]
    acceleration: NDArray[np.float64]


@dataclass(frozen=True)
class Sampled:
    """A sampled motion with its velocities and accelerations at the samples (``(K+1, n)`` each)."""

    t: NDArray[np.float64]
    position: NDArray[np.float64]
    velocity: NDArray[np.float64]
    acceleration: NDArray[np.float64]

    def interval(self, t: float) -> tuple[int, float]:
        """The interval holding ``t`` and the progress in it (the last sample's index and 0 past the end)."""
        if t >= self.t[-1]:
            return len(self.t) - 1, 0.0
        i = max(int(np.searchsorted(self.t, t, side="right")) - 1, 0)
        return i, (t - float(self.t[i])) / float(self.t[i + 1] - self.t[i])

    def at(self, t: float) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Position, velocity and acceleration of the spline through the samples at ``t`` (of a vector motion:
        positions add), held at rest at the last sample after it."""
        i, s = self.interval(t)
        if i == len(self.t) - 1:
            zero = np.zeros_like(self.velocity[i])
            return self.position[i].copy(), zero, zero.copy()
        h = float(self.t[i + 1] - self.t[i])
        v, a = self.velocity, self.acceleration
        step = self.position[i + 1] - self.position[i]
        p, dp, ddp = quintic(step, v[i], v[i + 1], a[i], a[i + 1], h, s)
        return self.position[i] + p, dp, ddp


Motion = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]


def smootherstep(s: float) -> tuple[float, float, float]:
    """The quintic 10 s^3 - 15 s^4 + 6 s^5 from 0 at ``s`` = 0 to 1 at ``s`` = 1 with its first and second
    derivatives in ``s`` (both zero at either end), clamped outside [0, 1]."""
    if s <= 0.0:
        return 0.0, 0.0, 0.0
    if s >= 1.0:
        return 1.0, 0.0, 0.0
    return s**3 * (10 - 15 * s + 6 * s * s), 30 * s * s * (1 - s) ** 2, 60 * s * (1 - s) * (1 - 2 * s)


@dataclass(frozen=True)
class Blend:
    """A reference going from ``old`` to ``new`` over [``start``, ``start + duration``] (:func:`smootherstep`
    weights): position, velocity and acceleration continuous at both ends."""

    old: Sampled | Blend
    new: Sampled
    start: float
    duration: float

    def at(self, t: float) -> Motion:
        """Position, velocity and acceleration at ``t``."""
        p1, v1, a1 = self.new.at(t)
        if t >= self.start + self.duration:
            return p1, v1, a1
        p0, v0, a0 = self.old.at(t)
        s, ds, dds = smootherstep((t - self.start) / self.duration)
        ds, dds = ds / self.duration, dds / self.duration**2
        dp, dv, da = p1 - p0, v1 - v0, a1 - a0
        return p0 + s * dp, v0 + s * dv + ds * dp, a0 + s * da + 2 * ds * dv + dds * dp


class Reference:
    """The plan's CoM and the whole-body motion at any time, and the contact schedule.

    Attributes:
        scenario: The scenario with the contacts where and when the plan made them.
        contacts: Its contacts by name, continued past its end.
        end: The plan's last sample time [s].
    """

    def __init__(self, scenario: Scenario, trajectory: Trajectory, robot: RobotModel, q: NDArray[np.float64]) -> None:
        self.scenario = placement(scenario, trajectory).scenario
        self.contacts = {c.name: c for c in self.scenario.continued_contacts}
        self.model = model = robot.model
        self.motion = ContactMotion(self.scenario, robot)
        self.end = float(trajectory.t[-1])
        self._com: Sampled | Blend = com_samples(trajectory, 0.0)
        self._forces = _forces(trajectory, 0.0)
        dt = float(trajectory.t[1] - trajectory.t[0])
        d = derivatives(model, q, dt, np.zeros(q.shape[1] - 1))
        self._q = q
        self._steps = d.steps
        self._posture = Sampled(trajectory.t, q, d.velocity, d.acceleration)

    def replan(self, start: float, plan: Trajectory, at: float | None = None, blend: float = 0.0) -> None:
        """Track ``plan`` (its times from ``start`` [s]) from ``at`` on (default ``start``), going over to it from
        the CoM tracked so far over ``blend`` seconds (:class:`Blend`; 0: at once)."""
        begin = start if at is None else at
        new = com_samples(plan, start)
        old = self._com
        if isinstance(old, Blend) and begin >= old.start + old.duration:
            old = old.new  # (a finished blend is its new reference: no chain of them)
        self._com = Blend(old, new, begin, blend) if blend > 0 else new
        self._forces = _forces(plan, start)

    def forces(self, t: float) -> dict[str, NDArray[np.float64]]:
        """The plan's force on the robot of each contact at ``t`` [N] (world frame), linear between the
        acceleration rows' forces at their start times (so a contact's goes to zero at the end of its phase, as
        the CoM's acceleration goes to the next row's), the last row's after the plan."""
        times, table = self._forces
        i = min(max(int(np.searchsorted(times, t, side="right")) - 1, 0), len(times) - 1)
        s = 0.0 if i == len(times) - 1 else float(np.clip((t - times[i]) / (times[i + 1] - times[i]), 0.0, 1.0))
        return {name: (1.0 - s) * f[i] + s * f[min(i + 1, len(f) - 1)] for name, f in table.items()}

    def com(self, t: float) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """The plan's CoM position, velocity and acceleration at ``t`` (held at rest at its end after the plan)."""
        return self._com.at(t)

    def posture(self, t: float) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """The whole-body configuration, velocity and acceleration at ``t`` (held at rest after the plan)."""
        m = self._posture
        i, s = m.interval(t)
        if i == len(m.t) - 1:
            zero = np.zeros(m.velocity.shape[1])
            return self._q[i].copy(), zero, zero.copy()
        h = float(m.t[i + 1] - m.t[i])
        p, v, a = quintic(
            self._steps[i], m.velocity[i], m.velocity[i + 1], m.acceleration[i], m.acceleration[i + 1], h, s
        )
        return np.asarray(pin.integrate(self.model, self._q[i], p)), v, a

    def swing(self, contact: str, t: float) -> FrameReference | None:
        """Where a contact not bearing forces should be at ``t`` (its swing path or hand approach, the paths of
        :class:`baloco.robot.motion.ContactMotion`; on its placement during its phase); ``None`` when free."""
        h = SWING_STEP
        com = self.com(t)[0]  # (what a hand's rest position follows: its change over 2 ms is negligible)
        samples = [self.motion.frame_target(contact, s, com) for s in (t - h, t, t + h)]
        if any(s is None for s in samples):
            return None
        before, now, after = samples
        assert before is not None and now is not None and after is not None
        velocity = (after.position - before.position) / (2 * h)
        acceleration = (after.position - 2 * now.position + before.position) / (h * h)
        if now.rotation is None or before.rotation is None or after.rotation is None:
            return FrameReference(now.position, None, velocity, acceleration)
        w_before = np.asarray(pin.log3(now.rotation @ before.rotation.T)) / h
        w_after = np.asarray(pin.log3(after.rotation @ now.rotation.T)) / h
        return FrameReference(
            now.position,
            now.rotation,
            np.concatenate([velocity, (w_before + w_after) / 2]),
            np.concatenate([acceleration, (w_after - w_before) / h]),
        )

    def phase(self, contact: str, t: float) -> Phase | None:
        """The contact's planned phase active at ``t`` (those of the last sample continue after the plan), else
        ``None``."""
        return next((p for p in self.contacts[contact].phases if p.is_active(t)), None)

    def approaching(self, contact: str, t: float, fraction: float) -> Phase | None:
        """The contact's next phase when ``t`` is in the last ``fraction`` of the gap before it, else ``None``
        (:func:`approaching`)."""
        return approaching(self.contacts[contact].phases, t, fraction)


def approaching(phases: Sequence[Phase], t: float, fraction: float) -> Phase | None:
    """The first of ``phases`` (in time order) starting after ``t`` when ``t`` is in the last ``fraction`` of the
    gap before it (from the end of the phase before, or from 0), else ``None``."""
    before = 0.0
    for phase in phases:
        if phase.start > t:
            return phase if t >= phase.start - fraction * (phase.start - before) else None
        before = math.inf if phase.end is None else phase.end
    return None


def com_samples(plan: Trajectory, start: float) -> Sampled:
    """The plan's CoM samples (times from ``start``) with the velocity and acceleration its spline takes at each
    (the module docstring): zero acceleration after the last acceleration row."""
    rows = plan.com_acceleration
    acceleration = np.vstack([rows, np.zeros((len(plan.t) - len(rows), 3))])
    velocity = plan.com_velocity.copy()
    if plan.discretization is Discretization.FINITE_DIFFERENCE:
        velocity[:-1] = (plan.com_velocity[:-1] + plan.com_velocity[1:]) / 2.0
    return Sampled(start + plan.t, plan.com, velocity, acceleration)


def planned_velocity(
    plan: Trajectory, velocity: NDArray[np.float64], acceleration: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The velocity ``plan``'s discretisation pairs with a sample where the CoM moves at ``velocity`` [m/s] with
    ``acceleration`` (the row starting there) [m/s^2]: the inverse of :func:`com_samples`' velocity, so a
    ``finite-difference`` plan's backward difference ``velocity - acceleration dt / 2``, a ``jerk`` plan's
    ``velocity``. A window planned from a measured state takes it as its initial velocity."""
    if plan.discretization is Discretization.FINITE_DIFFERENCE:
        return velocity - acceleration * plan.dt / 2.0
    return velocity.copy()


def _forces(plan: Trajectory, start: float) -> tuple[NDArray[np.float64], dict[str, NDArray[np.float64]]]:
    """A plan's contact forces by acceleration row and the rows' start times (from ``start``), the last row's
    repeated at the plan's end."""
    table = plan.contact_force_table()
    rows = len(plan.com_acceleration)
    times = start + np.asarray(plan.t[: rows + 1], dtype=float)
    return times, {name: np.vstack([f, f[-1:]]) for name, f in table.items()}


def load_motion(path: str | Path, robot: RobotModel, times: NDArray[np.float64]) -> NDArray[np.float64]:
    """The configurations ``(K+1, nq)`` of a whole-body file (``baloco execute``'s ``whole_body.json``, or the
    folder holding it) for ``robot`` on the plan's sample ``times``.

    Raises:
        FileFormatError: naming the file and key when it is not such a file, or is for another robot or grid.
    """
    source, data = _whole_body_file(path)
    if data.get("urdf") != robot.urdf:
        raise FileFormatError(
            source, "urdf", f"expected robot {robot.name}'s URDF {robot.urdf!r}, got {data.get('urdf')!r}"
        )
    try:
        t = np.asarray(data["t"], dtype=float)
        q = np.asarray(data["q"], dtype=float)
    except (KeyError, TypeError, ValueError) as exc:
        raise FileFormatError(source, "q", f"expected t and q, one configuration per sample: {exc}") from None
    if t.shape != times.shape or not np.allclose(t, times, atol=1e-9):
        raise FileFormatError(source, "t", f"expected the plan's {len(times)} sample times")
    if q.shape != (len(times), robot.model.nq) or not np.all(np.isfinite(q)):
        raise FileFormatError(source, "q", f"expected {len(times)} finite configurations of {robot.model.nq} numbers")
    return q


def load_verdict(path: str | Path) -> ExecuteVerdict:
    """The verdict a whole-body file (as :func:`load_motion` takes it) records: ``executable`` and ``reasons``.

    Raises:
        FileFormatError: naming the file and key when it is not such a file or lacks a verdict.
    """
    source, data = _whole_body_file(path)
    executable, reasons = data.get("executable"), data.get("reasons", [])
    if not isinstance(executable, bool) or not isinstance(reasons, list):
        raise FileFormatError(source, "executable", "expected execute's verdict: a boolean, with a list of reasons")
    return ExecuteVerdict(executable, tuple(str(r) for r in reasons))


def _whole_body_file(path: str | Path) -> tuple[str, dict[str, Any]]:
    """The whole-body file at ``path`` (or in the folder ``path``): its name and its mapping."""
    path = Path(path)
    if path.is_dir():
        path = path / "whole_body.json"
    source = str(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise FileFormatError(source, "", "no such file (expected the whole_body.json of baloco execute)") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise FileFormatError(source, "", f"expected a JSON file: {exc}") from None
    if not isinstance(data, dict) or data.get("format") != WHOLE_BODY_FORMAT:
        got = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise FileFormatError(source, "format", f"expected {WHOLE_BODY_FORMAT!r}, got {got!r}")
    return source, data
