"""Flight in a whole-body motion: the ballistic CoM of its samples and the momentum its rows must keep.

With no contact at a sample, nothing but gravity acts on the robot at that acceleration row: the dynamic verdict
(:mod:`baloco.robot.dynamics`) finds there the whole base wrench of the row (its finite differences) as residual,
the CoM's acceleration off g and any change of the angular momentum about the CoM alike. So in flight the
whole-body motion's CoM must be ballistic at the samples, and the next sample must keep the row's momentum.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..model import Scenario
from .ik import FrameTarget, SampleTargets
from .models import RobotModel

NEAR_FLIGHT = 0.5  # [s] around a flight sample the IK damps the angular momentum: the push-off and the landing


def flight_samples(scenario: Scenario) -> NDArray[np.bool_]:
    """Which samples ``(K+1,)`` have no active contact."""
    return np.array([not s.supports for s in scenario.contact_sets], dtype=bool)


def momentum_weights(scenario: Scenario, window: float = NEAR_FLIGHT) -> NDArray[np.float64]:
    """The weight ``(K+1,)`` of the IK's task on each sample's interval angular momentum: ``1 - gap / window`` at
    ``gap`` [s] from the nearest flight sample (1 at a flight sample), 0 beyond ``window``.

    A flight keeps the momentum of its rigid body, about zero, so the push-off must bring it there and the
    landing start from it: a task weighted by the window alone, on at once at its edges, moves the jump of the
    momentum to the edges; rising to the flight and falling after it, it spreads the change over the window."""
    flight = scenario.times[flight_samples(scenario)]
    if not len(flight):
        return np.zeros(len(scenario.times))
    gap = np.min(np.abs(scenario.times[:, None] - flight[None, :]), axis=1)
    return np.asarray(np.clip(1.0 - gap / window, 0.0, 1.0), dtype=float)


def landing_intervals(scenario: Scenario) -> NDArray[np.bool_]:
    """Which samples ``(K+1,)`` end the first interval after a touchdown sample (the sample after a flight's
    last): the interval in which the legs start to take the landing, from the flight's still joints."""
    flight = flight_samples(scenario)
    out = np.zeros(len(flight), dtype=bool)
    out[2:] = flight[:-2] & ~flight[1:-1] & ~flight[2:]
    return out


def ballistic_com(scenario: Scenario, com: NDArray[np.float64]) -> NDArray[np.float64]:
    """The CoM targets ``(K+1, 3)`` of ``com``'s samples, each run of flight samples between two samples in contact
    replaced by the parabola under gravity through those two: the positions whose finite differences are g.

    A plan in finite differences already has them there (its flight rows are g); a jerk plan's flight samples
    move by the difference between its acceleration and its finite differences."""
    out = np.array(com, dtype=float, copy=True)
    flight = flight_samples(scenario)
    times = scenario.times
    i = 1
    while i < len(flight):
        if not flight[i]:
            i += 1
            continue
        end = i
        while end < len(flight) and flight[end]:
            end += 1
        if end == len(flight):
            break
        a, b = i - 1, end
        span = times[b] - times[a]
        for k in range(i, end):
            s = times[k] - times[a]
            chord = com[a] + (com[b] - com[a]) * s / span
            out[k] = chord + 0.5 * scenario.gravity * s * (s - span)
        i = end
    return out


def carried(targets: SampleTargets, robot: RobotModel, previous: NDArray[np.float64], data: Any) -> SampleTargets:
    """The targets of a flight sample: every tracked frame where ``previous`` (the sample before) has it, moved
    with the CoM to ``targets.com``, and tracked as in contact, so that the robot flies as one rigid body
    (its legs neither extend nor fold in the air, which would change its angular momentum). ``data`` is a
    Pinocchio data of the robot's model, whose kinematics it overwrites."""
    com = np.asarray(pin.centerOfMass(robot.model, data, previous), dtype=float)
    pin.updateFramePlacements(robot.model, data)
    shift = targets.com - com
    frames = {}
    for name, target in targets.frames.items():
        centre, rotation = robot.frame(name).placement(data)
        frames[name] = FrameTarget(centre + shift, None if target.rotation is None else rotation, True)
    return SampleTargets(com=targets.com, frames=frames, heading=targets.heading, posture=previous, lean=targets.lean)
