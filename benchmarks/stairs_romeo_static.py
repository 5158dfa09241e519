"""The least worst torque ratio Romeo can hold, statically, at the rear foot's lift-off on a stair.

    PYTHONPATH=src python benchmarks/stairs_romeo_static.py [--tilt DEG ...] [--rise M ...]

At the row a rear foot leaves the lower stair, the front foot (left, on the upper stair) carries the whole weight
while the rear one is still where it was: the rear leg's reach bounds the hips' height, and the front knee's
torque is the weight times the knee's horizontal distance from the line of force. For each stair (rise, the
horizontal spacing of the ankles, their lateral half-spacing), an optimisation over the whole configuration
(SLSQP) finds the least worst |tau_j| / effort_j of the static posture with both soles placed flat, the CoM over
a centre of pressure inside the front sole (0.85 of a 0.08 x 0.05 m rectangle under the ankle, or `--offset`
ahead of it), the joints within their limits and the trunk's tilt within `--tilt`. No dynamics: a plan executed
can only need more (docs/robot.md, "stairs-romeo"). A bound over postures, not a plan.
"""

from __future__ import annotations

import argparse
import itertools
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray
from scipy.optimize import minimize

from baloco.robot.models import load_robot


def lift_off(
    robot: Any,
    front: NDArray[np.float64],
    rear: NDArray[np.float64],
    tilt: float,
    offset: float = 0.0,
    half: tuple[float, float] = (0.04, 0.025),
) -> tuple[float, str, float]:
    """The least worst torque ratio, its joint and the CoM height, front/rear the ankles' sole-frame origins."""
    m = robot.model
    d = m.createData()
    nv = m.nv
    limit = m.effortLimit[6:]
    left, right = m.getFrameId("l_sole"), m.getFrameId("r_sole")
    base = m.getFrameId(robot.base_frame)
    weight = robot.mass * 9.81

    def config(x: NDArray[np.float64]) -> NDArray[np.float64]:
        q = pin.integrate(m, robot.reference, x[:nv])
        pin.framesForwardKinematics(m, d, q)
        return np.asarray(q)

    def cop(x: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.asarray(front + np.array([offset + x[nv], x[nv + 1], 0.0]))

    def placed(x: NDArray[np.float64]) -> NDArray[np.float64]:
        q = config(x)
        errors = [d.oMf[f].translation - p for f, p in ((left, front), (right, rear))]
        errors += [pin.log3(d.oMf[f].rotation) for f in (left, right)]
        errors.append(pin.centerOfMass(m, d, q)[:2] - cop(x)[:2])
        return np.concatenate(errors)

    def ratios(x: NDArray[np.float64]) -> NDArray[np.float64]:
        q = config(x)
        tau = pin.rnea(m, d, q, np.zeros(nv), np.zeros(nv)).copy()
        pin.computeJointJacobians(m, d, q)
        jacobian = pin.getFrameJacobian(m, d, left, pin.LOCAL_WORLD_ALIGNED)
        point = jacobian[:3] - pin.skew(cop(x) - d.oMf[left].translation) @ jacobian[3:]
        return np.asarray((tau - point.T @ np.array([0.0, 0.0, weight]))[6:] / limit)

    def inside(x: NDArray[np.float64]) -> NDArray[np.float64]:
        r = ratios(x)
        q = config(x)
        upright = d.oMf[base].rotation[2, 2] - np.cos(tilt)
        joints = q[7:]
        lower, upper = m.lowerPositionLimit[7:], m.upperPositionLimit[7:]
        return np.concatenate([x[-1] - r, x[-1] + r, [upright], joints - lower, upper - joints])

    x0 = np.zeros(nv + 3)
    x0[-1] = 3.0
    bounds = [(None, None)] * nv + [(-0.85 * half[0], 0.85 * half[0]), (-0.85 * half[1], 0.85 * half[1]), (0, 10)]
    res = minimize(
        lambda x: x[-1],
        x0,
        method="SLSQP",
        bounds=bounds,
        constraints=[{"type": "eq", "fun": placed}, {"type": "ineq", "fun": inside}],
        options={"maxiter": 400, "ftol": 1e-6},
    )
    r = np.abs(ratios(res.x))
    joint = m.names[int(r.argmax()) + 2]
    com = pin.centerOfMass(m, d, config(res.x))
    return float(r.max()), str(joint), float(com[2])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tilt", type=float, nargs="+", default=[3.0, 8.0, 14.0], help="trunk tilt bounds [deg]")
    parser.add_argument("--rise", type=float, nargs="+", default=[0.04, 0.06, 0.08, 0.1])
    parser.add_argument("--spacing", type=float, nargs="+", default=[0.1, 0.2, 0.3], help="ankles, along x [m]")
    parser.add_argument("--half-width", type=float, nargs="+", default=[0.06, 0.1], help="ankles' y [m]")
    parser.add_argument("--offset", type=float, default=0.0, help="sole centre ahead of the ankle [m]")
    args = parser.parse_args()
    robot = load_robot("romeo")
    print("| trunk tilt within | rise | ankle spacing x | ankles' y | least worst ratio | joint | CoM z [m] |")
    print("|---|---|---|---|---|---|---|")
    for tilt, rise, s, w in itertools.product(args.tilt, args.rise, args.spacing, args.half_width):
        front, rear = np.array([s, w, rise]), np.array([0.0, -w, 0.0])
        ratio, joint, z = lift_off(robot, front, rear, np.radians(tilt), args.offset)
        print(f"| {tilt:g} deg | {rise:g} | {s:g} | ±{w:g} | {ratio:.2f} | {joint} | {z:.3f} |", flush=True)


if __name__ == "__main__":
    main()
