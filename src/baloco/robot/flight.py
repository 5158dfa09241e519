"""Flight in a whole-body motion: the ballistic CoM of its samples and the momentum its rows must keep.

With no contact at a sample, nothing but gravity acts on the robot at that acceleration row: the dynamic verdict
(:mod:`baloco.robot.dynamics`) finds there the whole base wrench of the row (its finite differences) as residual,
the CoM's acceleration off g and any change of the angular momentum about the CoM alike. So in flight the
whole-body motion's CoM must be ballistic at the samples, and the next sample must keep the row's momentum.
"""

from __future__ import annotations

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


def near_flight(scenario: Scenario, window: float = NEAR_FLIGHT) -> NDArray[np.bool_]:
    """Which samples ``(K+1,)`` are within ``window`` [s] of a flight sample (the push-off and the landing)."""
    flight = scenario.times[flight_samples(scenario)]
    if not len(flight):
        return np.zeros(len(scenario.times), dtype=bool)
    gap = np.min(np.abs(scenario.times[:, None] - flight[None, :]), axis=1)
    return np.asarray(gap <= window + 1e-9, dtype=bool)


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


def carried(targets: SampleTargets, robot: RobotModel, previous: NDArray[np.float64]) -> SampleTargets:
    """The targets of a flight sample: every tracked frame where ``previous`` (the sample before) has it, moved
    with the CoM to ``targets.com``, and tracked as in contact, so that the robot flies as one rigid body
    (its legs neither extend nor fold in the air, which would change its angular momentum)."""
    data = robot.model.createData()
    com = np.asarray(pin.centerOfMass(robot.model, data, previous), dtype=float)
    pin.updateFramePlacements(robot.model, data)
    shift = targets.com - com
    frames = {}
    for name, target in targets.frames.items():
        centre, rotation = robot.frame(name).placement(data)
        frames[name] = FrameTarget(centre + shift, None if target.rotation is None else rotation, True)
    return SampleTargets(com=targets.com, frames=frames, heading=targets.heading, posture=previous, lean=targets.lean)
