"""Capturability certificates: a stopping continuation from a plan's final state to rest.

The final state (x_K, v_K) of a plan is *capturable* when some balanced motion
on the contacts active at its last sample brings the CoM to rest. A
continuation is searched as a plan of its own: the contacts of the last
sample held, the plan's final position and velocity as initial state, a
statically balanced rest position x* as final position and zero final
velocity, sampled on a fine grid for a few durations, shortest first. The closed-form
continuation (:func:`polynomial_rows`, a quartic per axis) is tried first at
every duration; where the check refuses it, the continuation is planned as a
problem of its own by ``aqp``. The first continuation that the independent
check (:func:`baloco.balance.verdict.check_stop`) accepts, sample by sample, is
the certificate; when none is accepted the state is reported not capturable,
with the reason.
"""

from __future__ import annotations

import math
from dataclasses import replace
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from ..balance import TOLERANCE_RATIO
from ..balance.criterion import contact_set_residual, vector_norm
from ..balance.verdict import check_stop
from ..exceptions import BalocoError
from ..model import ContactSet, Scenario
from ..model.geometry import convex_hull_ccw, hull_projection, tangent_bases
from ..model.margin import NO_MARGIN
from ..trajectory import REST_SPEED, StopRows, Terminal, Trajectory
from . import aqp, quartic

STOP_DURATIONS = (0.6, 1.0, 1.6, 2.4)  # [s] continuation lengths tried, shortest first
STOP_DT = 0.02  # [s] sampling period of a continuation (at most; smaller for a large max_acceleration)
TRAPEZOID_BUDGET = 1e-3  # [m] a_max dt^2 / 2 of a continuation's rows, half the contract's 2 mm
REST_MARGINS = (0.0, 0.2, 0.4, 0.7, 1.0)  # fractions of the way from the hull's edge to its centre
REST_RESIDUAL = 0.1  # a rest position's static residual, as a fraction of the balance tolerance
MIN_HEIGHT = 0.05  # [m] pendulum height floor of the capture-point aim


def stop_dt(scenario: Scenario) -> float:
    """Sampling period of a continuation: at most ``STOP_DT``, and fine enough for the trapezoidal rule."""
    return min(STOP_DT, math.sqrt(2 * TRAPEZOID_BUDGET / scenario.max_acceleration))


def stop_steps(scenario: Scenario, duration: float) -> int:
    """Intervals of a continuation of about ``duration`` seconds, at least two."""
    return max(2, math.ceil(duration / stop_dt(scenario) - 1e-9))


def rest_position(
    scenario: Scenario, contacts: ContactSet, start: NDArray[np.float64], velocity: NDArray[np.float64]
) -> NDArray[np.float64] | None:
    """A statically balanced CoM position near where ``start`` moving at ``velocity`` can stop, or ``None``.

    Statically balanced: M g is in the cone of the usable points (a = 0). The
    aim is the capture point of the linear inverted pendulum, start + v / omega
    with omega = sqrt(|g| / h) (h: the height above the contacts along
    gravity, v: the velocity across gravity), at the start's height.
    Candidates move the aim across gravity onto the hull of the points seen
    along gravity, then towards the hull's centre, nearest first.
    """
    if contacts.is_flight:
        return None
    weight = vector_norm(scenario.gravity)  # |g|, as np.linalg.norm computes it
    tolerance = REST_RESIDUAL * TOLERANCE_RATIO * scenario.mass * weight
    down, basis = _across_gravity(tuple(scenario.gravity.tolist()))
    planar = contacts.points @ basis.T
    count = len(contacts.points)
    height = float((contacts.points.sum(axis=0) / count - start) @ down)  # the mean, as np.mean computes it
    across = velocity - (velocity @ down) * down
    omega = math.sqrt(weight / max(height, MIN_HEIGHT))
    aim = start + across / omega
    here = basis @ aim
    edge = here if _inside(planar, here) else hull_projection(planar, here)
    centre = planar.sum(axis=0) / count
    for margin in REST_MARGINS:
        target = edge + margin * (centre - edge)
        candidate = aim + (target - here) @ basis
        residual, _, _ = contact_set_residual(contacts, candidate, scenario.mass * scenario.gravity)
        if residual <= tolerance:
            return np.asarray(candidate)
    return None


def _inside(planar: NDArray[np.float64], point: NDArray[np.float64]) -> bool:
    """Whether ``point`` is inside the convex hull of the rows of ``planar`` ``(n, 2)``, clear of its edges (then
    it is its own projection on the hull)."""
    normals, offsets = _hull_planes(planar.tobytes(), len(planar))
    return bool(np.all(normals @ point < offsets))


@lru_cache(maxsize=64)
def _hull_planes(planar: bytes, count: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The half-planes n . p < o ``(m, 2)``, ``(m,)`` of the convex hull of ``count`` points (``planar``: their
    bytes, rows ``(count, 2)``), each pulled 1e-9 of the points' extent inside; none when the hull is flat."""
    points = np.frombuffer(planar).reshape(count, 2)
    hull = points[convex_hull_ccw(points)]
    if len(hull) < 3:
        return np.zeros((1, 2)), -np.ones(1)  # no interior: nothing is inside
    edges = np.roll(hull, -1, axis=0) - hull
    normals = np.stack([edges[:, 1], -edges[:, 0]], axis=1)  # outward for a counter-clockwise hull
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    extent = float(np.ptp(points, axis=0).max())
    offsets = np.einsum("md,md->m", normals, hull) - 1e-9 * extent
    normals.setflags(write=False)
    offsets.setflags(write=False)
    return normals, offsets


@lru_cache(maxsize=16)
def _across_gravity(gravity: tuple[float, ...]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The unit vector along ``gravity`` and a basis ``(2, 3)`` of the plane across it (read-only, shared)."""
    vector = np.array(gravity)
    down = vector / np.linalg.norm(vector)
    basis = tangent_bases(-down)
    down.setflags(write=False)
    basis.setflags(write=False)
    return down, basis


def stop_scenario(scenario: Scenario, plan: Trajectory, rest: NDArray[np.float64], duration: float) -> Scenario:
    """The continuation problem: the last sample's contacts held, from the plan's final state to ``rest``."""
    last = float(scenario.times[-1])
    contacts = []
    for contact in scenario.contacts:
        phases = tuple(replace(p, start=0.0, end=None) for p in contact.phases if p.is_active(last))
        if phases:
            contacts.append(replace(contact, phases=phases))
    dt, steps = stop_dt(scenario), stop_steps(scenario, duration)
    return replace(
        scenario,
        name=f"{scenario.name}:stop",
        dt=dt,
        duration=steps * dt,
        initial_position=plan.com[-1].copy(),
        initial_velocity=plan.com_velocity[-1].copy(),
        initial_acceleration=np.zeros(3),
        final_position=np.asarray(rest, dtype=float).copy(),
        final_velocity=np.zeros(3),
        reference=None,
        contacts=tuple(contacts),
        balance_margin=NO_MARGIN,  # a certificate on the real contacts, which the check judges it on
    )


# Quartic p(s) = b s^2 + c s^3 + d s^4 (s = t / T) added to x0 + v0 t: p(1), p'(1) and p''(1) set.
_QUARTIC = np.linalg.inv(np.array([[1.0, 1.0, 1.0], [2.0, 3.0, 4.0], [2.0, 6.0, 12.0]]))


def polynomial_rows(
    start: NDArray[np.float64],
    velocity: NDArray[np.float64],
    rest: NDArray[np.float64],
    t0: float,
    steps: int,
    dt: float,
) -> StopRows:
    """The closed-form continuation: from (``start``, ``velocity``) at ``t0`` to ``rest`` with zero velocity and
    acceleration after ``steps`` samples of ``dt``, a quartic in time per axis, sampled exactly."""
    duration = steps * dt
    gap = rest - start - velocity * duration
    b, c, d = _QUARTIC @ np.vstack([gap, -velocity * duration, np.zeros(3)])  # (3,) each
    com, speed, acceleration = np.empty((steps + 1, 3)), np.empty((steps + 1, 3)), np.empty((steps + 1, 3))
    s, s2, s3, s4 = _powers(steps)
    quartic.quartic(start, velocity, b, c, d, s, s2, s3, s4, duration, duration**2, com, speed, acceleration)
    com[-1], speed[-1], acceleration[-1] = rest, 0.0, 0.0
    return StopRows(t0 + dt * np.arange(steps + 1), com, speed, acceleration)


@lru_cache(maxsize=64)
def _powers(steps: int) -> tuple[NDArray[np.float64], ...]:
    """s = i / steps (i = 0..steps) as a column and its powers 2 to 4 (read-only, shared)."""
    s = (np.arange(steps + 1) / steps)[:, None]
    out = (s, s**2, s**3, s**4)
    for power in out:
        power.setflags(write=False)
    return out


def _rows(stop: Trajectory, t0: float) -> StopRows:
    """A continuation plan's rows with the rest state appended as the last acceleration row (a = 0)."""
    acceleration = np.vstack([stop.com_acceleration[: len(stop.com) - 1], np.zeros((1, 3))])
    return StopRows(t0 + stop.t, stop.com.copy(), stop.com_velocity.copy(), acceleration)


def terminal(scenario: Scenario, plan: Trajectory) -> Terminal:
    """The capturability certificate of ``plan``'s final state, or why none was found."""
    contacts = scenario.contact_sets[-1]
    start = plan.com[-1]
    t0 = float(plan.t[-1])
    rest = rest_position(scenario, contacts, start, plan.com_velocity[-1])
    if rest is None:
        return Terminal(False, None, "no statically balanced position on the last sample's contacts")
    here = StopRows(plan.t[-1:], plan.com[-1:], plan.com_velocity[-1:], np.zeros((1, 3)))
    if vector_norm(plan.com_velocity[-1]) <= REST_SPEED and check_stop(scenario, plan, here).valid:
        return Terminal(True, here)
    for duration in STOP_DURATIONS:
        steps = stop_steps(scenario, duration)
        rows = polynomial_rows(start, plan.com_velocity[-1], rest, t0, steps, stop_dt(scenario))
        if check_stop(scenario, plan, rows).valid:
            return Terminal(True, rows)
    last_problem = ""
    for duration in STOP_DURATIONS:
        problem = stop_scenario(scenario, plan, rest, duration)
        try:
            continuation = aqp.METHOD.plan(problem)
        except BalocoError as exc:
            last_problem = str(exc)
            continue
        rows = _rows(continuation, t0)
        problems = check_stop(scenario, plan, rows).problems()
        if not problems:
            return Terminal(True, rows)
        last_problem = "; ".join(problems)
    tried = ", ".join(f"{d:g}" for d in STOP_DURATIONS)
    return Terminal(False, None, f"no stopping continuation found within {tried} s ({last_problem})")
