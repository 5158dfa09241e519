"""The project's whole-body controller: one quadratic program per control period over the joint accelerations and
the contact forces, solved with DAQP; the torques follow from the floating-base equations.

Variables ``x = (dv, beta)``: the generalised acceleration ``dv`` ``(nv,)`` and, for every point of every active
contact (a rectangle's four corners, a point contact's point), four coefficients ``beta >= 0`` of the edges of its
friction pyramid (inscribed in the cone), so that friction holds and a rectangle's centre of pressure stays inside
it by construction. With ``f = G beta`` the forces and ``J`` the points' Jacobians:

- equalities: the floating base, ``M_u dv + h_u = (J^T G)_u beta``; every active contact frame still (its
  acceleration ``-K_d`` times its velocity plus ``K_p`` times its drift from where it touched down: six rows for
  a rectangle, three for a point);
- inequalities: the torques ``tau = M_a dv + h_a - (J^T G)_a beta`` within the URDF's effort limits; bounds on the
  joint accelerations keeping the joints within their position limits over :data:`LOOKAHEAD` and within their
  velocity limits over one period; each point of a contact with a ``max_force`` within its share of it;
- cost (weighted least squares, :class:`Gains`): the CoM's acceleration toward the plan's plus PD feedback; the
  centroidal angular momentum's rate toward ``-k L``; the trunk's orientation toward the whole-body motion's; the
  swing contacts' frames toward the whole-body motion's (which puts them on their placements); the posture toward
  ``q(t)``; each bearing point contact's frame rotation toward the one it touched down with (its sphere does not
  roll along the surface); each bearing contact's resultant force toward the plan's (so the load moves between
  contacts as planned: a contact is unloaded as its planned force goes to zero at its lift-off, and a hand pushes
  where the plan pushes rather than leaning on friction); a small regularisation of ``dv`` and ``beta``.

``h = C(q, v) v + g(q) + DAMPING v`` (the engine's joint friction), and ``M`` includes the engine's armature. When
the QP is infeasible (the torque limits and the contacts cannot all hold), it is solved again with the torque
limits as soft constraints, and the run counts a QP failure; the engine clips the torques to the limits.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import daqp
import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..models import RobotModel
from .engine import DAMPING
from .reference import FrameReference

LOOKAHEAD = 0.05  # [s] horizon of the joint position limits' acceleration bounds
INFINITY = 1e30  # DAQP's "no bound"
EXIT_OPTIMAL = (1, 2)  # DAQP's exit flags of a solution (2: soft constraints violated)
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class Task:
    """A PD task: stiffness [1/s^2], damping [1/s] and weight (of its squared residual)."""

    kp: float
    kd: float
    weight: float


@dataclass(frozen=True)
class Gains:
    """The controller's gains (written to ``simulation.json``)."""

    com: Task = field(default_factory=lambda: Task(50.0, 20.0, 1000.0))  # overdamped: no overshoot into a torque limit
    momentum: Task = field(default_factory=lambda: Task(0.0, 10.0, 0.1))  # kd: rate -kd L
    trunk: Task = field(default_factory=lambda: Task(100.0, 20.0, 1.0))
    swing: Task = field(default_factory=lambda: Task(400.0, 40.0, 100.0))
    posture: Task = field(default_factory=lambda: Task(50.0, 14.0, 0.1))
    grip: Task = field(default_factory=lambda: Task(100.0, 20.0, 1.0))  # a bearing point's frame: no rolling
    contact_kd: float = 20.0  # [1/s] a contact frame's acceleration is -contact_kd times its velocity ...
    contact_kp: float = 100.0  # [1/s^2] ... plus contact_kp times its drift from where it touched down
    regularization: float = 1e-4  # on dv
    force_regularization: float = 1e-6  # on beta [1/N^2]
    force: float = 40.0  # on each bearing contact's force's deviation from the plan's, over what it can bear, squared
    height_ki: float = 100.0  # [1/s^3] on the integral of the CoM's height error (a model's missing weight)
    height_integral_limit: float = 1.0  # [m/s^2] largest vertical acceleration that integral adds
    friction_factor: float = 0.7  # the pyramids use this fraction of each contact's friction (a margin against slip)

    def to_dict(self) -> dict[str, Any]:
        """The gains as a JSON mapping."""
        return asdict(self)


@dataclass(frozen=True)
class ContactState:
    """A contact as the controller sees it in one period.

    Attributes:
        name: The scenario contact.
        frame_id: Its Pinocchio frame.
        points: Its points in the frame, ``(n, 3)`` (a rectangle's corners, a point's point).
        rectangle: Whether it holds the frame's orientation too.
        active: Whether it bears forces (else it is a swing contact tracking ``target``).
        normal: The surface normal (world) of its friction pyramids.
        friction: Its friction coefficient.
        descent: How far below its placement a swing contact is sent, along ``-normal`` [m] (a late touchdown).
        max_force: Largest force on each of its points [N] (the scenario's ``max_force`` shared by its points),
            ``None`` for no limit.
        anchor: Where a bearing contact touched down (its centre's world position and its frame's rotation),
            which it is held at; ``None``: held still from where it is.
    """

    name: str
    frame_id: int
    points: NDArray[np.float64]
    rectangle: bool
    active: bool
    normal: NDArray[np.float64]
    friction: float
    descent: float = 0.0
    max_force: float | None = None
    anchor: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None


@dataclass(frozen=True)
class Targets:
    """The references of one period: the CoM's ``(p, v, a)``, the whole-body motion's ``(q, v, a)``, where each
    swing contact should be (a contact without one is left free) and the plan's force on each contact [N]."""

    com: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]
    posture: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]
    frames: Mapping[str, FrameReference]
    forces: Mapping[str, NDArray[np.float64]] = field(default_factory=dict)


@dataclass(frozen=True)
class Command:
    """The controller's output: joint torques, accelerations, each active contact's forces and the QP's status."""

    tau: NDArray[np.float64]
    dv: NDArray[np.float64]
    forces: Mapping[str, NDArray[np.float64]]
    solved: bool


def pyramid(normal: NDArray[np.float64], friction: float) -> NDArray[np.float64]:
    """The four unit edges ``(3, 4)`` of the friction pyramid inscribed in the cone of ``normal`` and ``friction``."""
    return _pyramid(tuple(float(x) for x in normal), friction)


@functools.lru_cache(maxsize=64)
def _pyramid(normal_tuple: tuple[float, ...], friction: float) -> NDArray[np.float64]:
    normal = np.array(normal_tuple)
    helper = np.array([1.0, 0.0, 0.0]) if abs(normal[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = np.cross(normal, helper)
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(normal, t1)
    edges = np.column_stack([normal + friction * t for t in (t1, -t1, t2, -t2)])
    return np.asarray(edges / np.linalg.norm(edges, axis=0))


def _skew(r: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def _cross(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """``a x b`` of two 3-vectors (numpy's ``cross`` costs tens of microseconds)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


class _Kinematics:
    """One model's frames at a state: placement, Jacobian (local world aligned), velocity and drift acceleration."""

    def __init__(self, model: Any, data: Any, q: NDArray[np.float64], v: NDArray[np.float64], a: Any) -> None:
        self.model, self.data = model, data
        pin.forwardKinematics(model, data, q, v, a)
        pin.computeJointJacobians(model, data)
        pin.updateFramePlacements(model, data)

    def frame(self, fid: int) -> tuple[Any, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Placement, Jacobian ``(6, nv)``, spatial velocity and classical acceleration (each linear then angular)."""
        m, d = self.model, self.data
        jac = np.asarray(pin.getFrameJacobian(m, d, fid, _LWA))
        vel = np.asarray(pin.getFrameVelocity(m, d, fid, _LWA).vector)
        acc = np.asarray(pin.getFrameClassicalAcceleration(m, d, fid, _LWA).vector)
        return d.oMf[fid], jac, vel, acc

    def point(
        self, fid: int, offset: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """A point fixed in a frame: world position, Jacobian ``(3, nv)``, velocity and acceleration."""
        placement, jac, vel, acc = self.frame(fid)
        r = placement.rotation @ offset
        w = vel[3:]
        return (
            placement.translation + r,
            jac[:3] - _skew(r) @ jac[3:],
            vel[:3] + _cross(w, r),
            acc[:3] + _cross(acc[3:], r) + _cross(w, _cross(w, r)),
        )


class WholeBodyController:
    """The QP of the module docstring for one robot (its Pinocchio model with the engine's armature)."""

    def __init__(self, robot: RobotModel, gains: Gains | None = None, period: float = 0.002) -> None:
        self.robot = robot
        self.gains = gains or Gains()
        self.period = period
        self.model = robot.model
        self.data = self.model.createData()
        self.kinematics_data = self.model.createData()
        self.effort = np.asarray(self.model.effortLimit[6:], dtype=float)
        self.base_frame = int(self.model.getFrameId(robot.base_frame))
        self.weight = float(pin.computeTotalMass(self.model)) * float(np.linalg.norm(self.model.gravity.linear))
        self.height_integral = 0.0  # [m s] of the CoM's height error, while a contact bears (not in flight)

    def _bounds(self, q: NDArray[np.float64], v: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
        """Bounds on the joint accelerations from the position limits (over LOOKAHEAD) and the velocity limits (a
        joint within them stays within them over one period; one past them, after an impact, returns over
        LOOKAHEAD rather than in one period, which the contacts and the torque limits might not allow)."""
        r = self.robot
        joints, speed, T = q[7:], v[6:], LOOKAHEAD
        room_up, room_down = r.velocity_limit - speed, -r.velocity_limit - speed
        speed_up = room_up / np.where(room_up < 0, T, self.period)
        speed_down = room_down / np.where(room_down > 0, T, self.period)
        upper = np.minimum(2 * (r.upper - joints - speed * T) / T**2, speed_up)
        lower = np.maximum(2 * (r.lower - joints - speed * T) / T**2, speed_down)
        crossed = lower > upper  # past a limit faster than it can stop: the least violation
        middle = (upper + lower) / 2
        return np.where(crossed, middle, lower), np.where(crossed, middle, upper)

    @staticmethod
    def _force_caps(active: Sequence[ContactState], n: int, nv: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Rows bounding the sum of each capped point's pyramid coefficients (which bounds its force's norm, the
        edges being unit vectors) by its ``max_force``: ``(rows (m, n), upper (m,))``."""
        rows, caps = [], []
        k = nv
        for contact in active:
            for _ in contact.points:
                if contact.max_force is not None:
                    row = np.zeros(n)
                    row[k : k + 4] = 1.0
                    rows.append(row)
                    caps.append(contact.max_force)
                k += 4
        return (np.array(rows) if rows else np.zeros((0, n))), np.array(caps)

    def step(
        self, q: NDArray[np.float64], v: NDArray[np.float64], targets: Targets, contacts: Sequence[ContactState]
    ) -> Command:
        """The torques of one period at state ``(q, v)``."""
        m, g = self.model, self.gains
        nv = m.nv
        kin = _Kinematics(m, self.kinematics_data, q, v, np.zeros(nv))
        M = np.asarray(pin.crba(m, self.data, q))
        M = np.triu(M) + np.triu(M, 1).T
        h = np.asarray(pin.nonLinearEffects(m, self.data, q, v)).copy()
        h[6:] += DAMPING * v[6:]
        com = np.asarray(pin.centerOfMass(m, self.data, q, v, np.zeros(nv)))
        com_velocity = np.asarray(self.data.vcom[0])
        com_drift = np.asarray(self.data.acom[0])
        Jcom = np.asarray(pin.jacobianCenterOfMass(m, self.data, q, False))
        pin.computeCentroidalMapTimeVariation(m, self.data, q, v)
        Ag, dAg = np.asarray(self.data.Ag)[3:], np.asarray(self.data.dAg)[3:]
        q_ref, v_ref, a_ref = targets.posture

        rows: list[tuple[NDArray[np.float64], NDArray[np.float64], float]] = []  # (A on dv, b, weight)
        c_ref, cv_ref, ca_ref = targets.com
        t = g.com
        if g.height_ki > 0 and any(c.active for c in contacts):
            bound = g.height_integral_limit / g.height_ki
            self.height_integral = float(
                np.clip(self.height_integral + (c_ref[2] - com[2]) * self.period, -bound, bound)
            )
        feedback = t.kp * (c_ref - com) + t.kd * (cv_ref - com_velocity)
        feedback[2] += g.height_ki * self.height_integral
        rows.append((Jcom, ca_ref + feedback - com_drift, t.weight))
        rows.append((Ag, -g.momentum.kd * (Ag @ v) - dAg @ v, g.momentum.weight))
        rotation = self.data.oMi[1].rotation
        rotation_ref = pin.Quaternion(q_ref[6], q_ref[3], q_ref[4], q_ref[5]).normalized().toRotationMatrix()
        omega = rotation @ v[3:6]
        # tasks on coordinates (A^T A the identity on them): the trunk's world angular acceleration R dv[3:6]
        # (rotation R) and the joints' accelerations, as (coordinates, A^T b, weight)
        t = g.trunk
        trunk = t.kp * np.asarray(pin.log3(rotation_ref @ rotation.T)) - t.kd * omega
        t_posture = g.posture
        error = np.asarray(pin.difference(m, q, q_ref))[6:]
        posture = a_ref[6:] + t_posture.kp * error + t_posture.kd * (v_ref[6:] - v[6:])
        coordinates = [(slice(3, 6), rotation.T @ trunk, t.weight), (slice(6, nv), posture, t_posture.weight)]

        equalities: list[tuple[NDArray[np.float64], NDArray[np.float64]]] = []  # (A on dv, b) with A dv = b
        force_maps: list[NDArray[np.float64]] = []  # per active contact: J^T G (nv, 4 n)
        edges: list[NDArray[np.float64]] = []
        t = g.swing
        for contact in contacts:
            centre = contact.points.mean(axis=0)
            position, jac, vel, acc = kin.point(contact.frame_id, centre)
            if contact.rectangle:  # the centre's motion and the frame's rotation
                placement, frame_jac, frame_vel, frame_acc = kin.frame(contact.frame_id)
                jac = np.vstack([jac, frame_jac[3:]])
                vel = np.concatenate([vel, frame_vel[3:]])
                acc = np.concatenate([acc, frame_acc[3:]])
            if contact.active:
                drift = np.zeros(len(vel))
                if contact.anchor is not None:
                    drift[:3] = contact.anchor[0] - position
                    if contact.rectangle:
                        drift[3:] = pin.log3(contact.anchor[1] @ placement.rotation.T)
                equalities.append((jac, g.contact_kp * drift - g.contact_kd * vel - acc))
                if contact.anchor is not None and not contact.rectangle:
                    placement, frame_jac, frame_vel, frame_acc = kin.frame(contact.frame_id)
                    turn = np.asarray(pin.log3(contact.anchor[1] @ placement.rotation.T))
                    grip = g.grip
                    rows.append((frame_jac[3:], grip.kp * turn - grip.kd * frame_vel[3:] - frame_acc[3:], grip.weight))
                generators = pyramid(contact.normal, g.friction_factor * contact.friction)
                blocks = [kin.point(contact.frame_id, p)[1].T @ generators for p in contact.points]
                force_maps.append(np.hstack(blocks))
                edges.append(generators)
                continue
            target = targets.frames.get(contact.name)
            if target is None:
                continue
            error = target.position - position
            if contact.rectangle:
                assert target.rotation is not None
                error = np.concatenate([error, pin.log3(target.rotation @ placement.rotation.T)])
            error[:3] -= contact.descent * contact.normal
            ref_vel, ref_acc = target.velocity, target.acceleration
            rows.append((jac, ref_acc + t.kp * error + t.kd * (ref_vel - vel) - acc, t.weight))

        nf = sum(f.shape[1] for f in force_maps)
        JtG = np.hstack(force_maps) if force_maps else np.zeros((nv, 0))
        n = nv + nf
        H = np.zeros((n, n))
        f = np.zeros(n)
        for A, b, w in rows:
            H[:nv, :nv] += w * A.T @ A
            f[:nv] -= w * A.T @ b
        for block, target, w in coordinates:
            indices = np.arange(nv)[block]
            H[indices, indices] += w
            f[block] -= w * target
        H[np.diag_indices(nv)] += g.regularization
        H[np.arange(nv, n), np.arange(nv, n)] += g.force_regularization
        k = nv
        for contact, generators in zip([c for c in contacts if c.active], edges, strict=True):
            count = len(contact.points)
            planned = targets.forces.get(contact.name)
            if planned is not None:
                resultant = np.tile(generators, count)  # (3, 4 n): the contact's force from its coefficients
                bearable = self.weight if contact.max_force is None else contact.max_force * count
                w = g.force / bearable**2
                H[k : k + 4 * count, k : k + 4 * count] += w * resultant.T @ resultant
                f[k : k + 4 * count] -= w * resultant.T @ planned
            k += 4 * count

        lower_dv, upper_dv = self._bounds(q, v)
        joints = np.zeros((nv - 6, n))
        joints[:, 6:nv] = np.eye(nv - 6)
        capped = self._force_caps([c for c in contacts if c.active], n, nv)
        A = np.vstack(
            [np.hstack([M[:6], -JtG[:6]])]
            + [np.hstack([a, np.zeros((len(b), nf))]) for a, b in equalities]
            + [np.hstack([M[6:], -JtG[6:]]), joints, capped[0]]
        )
        n_equal = 6 + sum(len(b) for _, b in equalities)
        blower = np.concatenate(
            [
                np.full(nv, -INFINITY),
                np.zeros(nf),
                -h[:6],
                *(b for _, b in equalities),
                -self.effort - h[6:],
                lower_dv,
                np.zeros(len(capped[1])),
            ]
        )
        bupper = np.concatenate(
            [np.full(n, INFINITY), -h[:6], *(b for _, b in equalities), self.effort - h[6:], upper_dv, capped[1]]
        )
        sense = np.zeros(len(blower), dtype=np.int32)
        sense[n : n + n_equal] = 5
        x, _, exitflag, _ = daqp.solve(H, f, A, bupper, blower, sense)
        solved = exitflag in EXIT_OPTIMAL
        if not solved:  # the limits as soft constraints, else without them
            sense[n + n_equal :] = 8
            x, _, exitflag, _ = daqp.solve(H, f, A, bupper, blower, sense)
            if exitflag not in EXIT_OPTIMAL:
                rows = n + n_equal
                x, _, _, _ = daqp.solve(H, f, A[: rows - n], bupper[:rows], blower[:rows], sense[:rows])
        x = np.asarray(x)
        dv, beta = x[:nv], x[nv:]
        tau = M[6:] @ dv + h[6:] - JtG[6:] @ beta
        forces: dict[str, NDArray[np.float64]] = {}
        k = 0
        for contact, generators in zip([c for c in contacts if c.active], edges, strict=True):
            count = len(contact.points)
            forces[contact.name] = (generators @ beta[k : k + 4 * count].reshape(count, 4).T).T
            k += 4 * count
        return Command(tau, dv, forces, solved)
