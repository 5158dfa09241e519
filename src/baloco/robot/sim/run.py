"""A plan run on the simulated robot: the engine at :data:`~.engine.TIMESTEP`, the whole-body controller at its
rate, the contacts switched on the plan's schedule and confirmed by touch, until the plan's end plus a standing
period, or a fall.

Contacts: a contact bears forces from the start of its planned phase once its box touches the environment, while
the plan loads it (more than :data:`UNLOADED`; a contact the plan leaves unloaded, such as a hand on a rail it does
not push, is held at its placement like a swing, for a contact that bears nothing holds nothing). A touch in the
last :data:`EARLY_FRACTION` of the gap before the phase, near its placement, is an early touchdown and bears
forces from then on, rather than bouncing off (a hop's landing); an earlier touch waits for the phase. A contact
the plan loads but that has not touched keeps tracking its placement, lowered along the surface normal at
:data:`SEARCH_SPEED`, so that a late touchdown is searched for. A bearing contact is held where it touched down;
a bearing point contact's friction pyramid is about the normal of the surface it touches (a rail's cylinder).
It stops bearing at the phase's end, where the plan's force on it has gone to zero (lift-off).
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field, replace

import mujoco
import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ...control.controller import Controller, MpcOptions
from ...control.plant import State
from ...model import Phase, Scenario
from ...model import Reference as ComReference
from ...trajectory import Trajectory
from ..execute import trunk_tilt
from ..limits import planner_limits
from ..models import RobotModel
from ..motion import phase_normal
from .controller import ContactState, Gains, Targets, WholeBodyController
from .engine import ARMATURE, CONTACT_TIMECONST, DAMPING, IMPRATIO, TIMESTEP, Perturbation, build_engine
from .reference import Reference, planned_velocity
from .result import FALL_HEIGHT, FALL_TILT, PUSH_DURATION, Metrics, Push, SimTolerances, Simulation

SEARCH_SPEED = 0.1  # [m/s] a late touchdown's placement is lowered along the normal at this speed
SEARCH_DEPTH = 0.03  # [m] ... by at most this
DEFAULT_FRICTION = 1.0  # a contact without a friction coefficient
UNLOADED = 1.0  # [N] a contact the plan loads less than this bears no forces (it is held at its placement)
EARLY_FRACTION = 0.5  # a touch in this last fraction of the gap before a phase is its (early) touchdown
EARLY_DISTANCE = 0.02  # [m] ... when this close to its placement
REJOIN = 0.5  # [s] with --mpc, the reference goes over to the plan given in this time (a fallback, the plan's end)


@dataclass(frozen=True)
class SimOptions:
    """How a plan is simulated.

    Attributes:
        stand: Standing period after the plan [s].
        rate: Controller rate [Hz] (a multiple of the engine's step).
        pushes: Impulses on the trunk.
        perturbation: What the simulated robot has that the plan did not assume.
        gains: The controller's gains.
        tolerances: What ``survived`` allows.
        mpc: Replan the CoM every plan period (through the standing period too) from the simulated robot's
            measured CoM state with the project's receding-horizon controller
            (:class:`baloco.control.controller.Controller`, these options), each window heading back to the plan
            given (:func:`rejoining`, guided by it), and track the newest balanced window, else go back to the plan
            given; ``None``: track the plan as given.
        window_limits: With ``mpc``, plan each window within the robot's kinematic limits and the torque limits
            of its ankles and wrists (:func:`baloco.robot.limits.planner_limits` of the window, as
            ``baloco.solve(..., robot=...)`` plans); else for the point mass alone (as ``baloco mpc`` plans).
    """

    stand: float = 1.0
    rate: float = 500.0
    pushes: tuple[Push, ...] = ()
    perturbation: Perturbation = field(default_factory=Perturbation)
    gains: Gains = field(default_factory=Gains)
    tolerances: SimTolerances = field(default_factory=SimTolerances)
    mpc: MpcOptions | None = None
    window_limits: bool = True


def robot_mpc(method: str) -> MpcOptions:
    """The receding-horizon controller's options in a simulation of a robot: ``method``'s windows planned from the
    measured state (no state filter) within the robot's balance margin alone (no further shrink of the feet: the
    margin keeps the forces inside the soles, and the plan was made within it)."""
    return MpcOptions(method=method, sensor_noise=0.0, support_margin=0.0, warm_start=False)


def rejoining(scenario: Scenario, plan: Trajectory) -> Scenario:
    """``scenario`` with ``plan``'s CoM samples as its reference and its last as the final position: the
    scenario the windows are cut from, so that each window, from the measured state, heads back to the plan being
    tracked (its target at the window's end is the plan's CoM there), not to the scenario's own reference."""
    return replace(scenario, reference=ComReference(plan.t, plan.com), final_position=plan.com[-1].copy())


class _Replanner:
    """The receding-horizon controller in the loop: a window plan from the measured CoM state every plan period
    (within ``robot``'s limits, or for the point mass when ``robot`` is ``None``)."""

    def __init__(self, reference: Reference, plan: Trajectory, options: MpcOptions, robot: RobotModel | None) -> None:
        self.reference = reference
        self.plan = plan
        self.options = options
        self.robot = robot
        limits = None if robot is None else functools.partial(planner_limits, robot=robot)
        self.controller = Controller(rejoining(reference.scenario, plan), options, limits, guide=plan)
        self.dt = reference.scenario.dt
        self.replans = 0
        self.fallbacks: list[dict[str, object]] = []

    @property
    def unbalanced(self) -> int:
        """The windows whose plan was not balanced (each kept the previous plan)."""
        return len(self.fallbacks)

    def replan(self, t: float, com: NDArray[np.float64], velocity: NDArray[np.float64]) -> None:
        """Plan the window from ``t`` and track it; when its plan is not balanced, track the plan given instead
        (balanced, and what the robot was tracking the windows back to), the time and reason recorded in
        :attr:`fallbacks`."""
        acceleration = self.reference.com(t)[2]
        state = State(t, com, planned_velocity(self.plan, velocity, acceleration), acceleration)
        plan = self.controller.control(state)
        self.controller.start_phases(t + self.dt)
        self.replans += 1
        if plan.trajectory is not None and plan.balanced:
            self.reference.replan(t, plan.trajectory)
            return
        if plan.trajectory is None:
            reason = f"the window's solve failed: {plan.message}"
        else:
            status, residual = plan.trajectory.status.value, plan.trajectory.max_residual
            reason = f"the window's plan is not balanced ({status}, largest residual {residual:.3g} N)"
        self.fallbacks.append({"t": t, "reason": f"{reason}: tracking the plan given"})
        self.rejoin(t)

    def rejoin(self, t: float) -> None:
        """Track the plan given again from ``t`` (after its end: its last sample, at rest), going over to it in
        :data:`REJOIN`."""
        self.reference.replan(0.0, self.plan, at=t, blend=REJOIN)

    def describe(self) -> dict[str, object]:
        """The ``controller.mpc`` block of the simulation file."""
        o = self.options
        return {
            "method": o.method,
            "horizon": o.horizon,
            "limits": None if self.robot is None else self.robot.name,
            "replans": self.replans,
            "unbalanced": self.unbalanced,
            "fallbacks": self.fallbacks,
        }


class _Contacts:
    """Each contact's state through a run: bearing forces or not, where it touched down, its slip."""

    def __init__(self, reference: Reference, states: dict[str, ContactState], robot: RobotModel) -> None:
        self.reference = reference
        self.states = states
        self.robot = robot
        self.landed: dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]] = {}
        self.slip = dict.fromkeys(states, 0.0)
        self.touchdown_error = dict.fromkeys(states, 0.0)
        self.wanted: dict[str, float] = {}  # since when a contact the plan loads has not touched down

    def _early(self, name: str, t: float, touched: bool, centre: NDArray[np.float64]) -> Phase | None:
        """The phase a contact touching down early makes: the next one, when the touch is in the last
        :data:`EARLY_FRACTION` of the gap before it within :data:`EARLY_DISTANCE` of its placement."""
        if not touched:
            return None
        phase = self.reference.approaching(name, t, EARLY_FRACTION)
        if phase is None or np.linalg.norm(centre - phase.position) > EARLY_DISTANCE:
            return None
        return phase

    def update(
        self, t: float, touched: dict[str, bool], data: object, surfaces: dict[str, NDArray[np.float64] | None]
    ) -> list[ContactState]:
        """The contacts of the period at ``t``, after the touches of the last one (frame placements in ``data``;
        ``surfaces``: the normal of the surface each point contact touches, which its friction pyramid follows)."""
        out = []
        planned = self.reference.forces(t)
        for name, state in self.states.items():
            centre, rotation = self.robot.frame(name).placement(data)
            phase = self.reference.phase(name, t) or self._early(name, t, state.active or touched[name], centre)
            bearing = phase is not None and float(np.linalg.norm(planned[name])) > UNLOADED
            active = bearing and (state.active or touched[name])
            if not bearing or active:
                self.wanted.pop(name, None)
            else:
                self.wanted.setdefault(name, t)
            if active and not state.active and phase is not None:
                self.landed[name] = (centre, rotation)
                error = float(np.linalg.norm(centre - phase.position))
                self.touchdown_error[name] = max(self.touchdown_error[name], error)
            if active:
                self.slip[name] = max(self.slip[name], float(np.linalg.norm(centre - self.landed[name][0])))
            since = self.wanted.get(name)
            descent = 0.0 if since is None else min(SEARCH_SPEED * (t - since), SEARCH_DEPTH)
            normal = state.normal if phase is None else phase_normal(self.reference.contacts[name], phase)
            surface = surfaces.get(name)
            if active and surface is not None:
                normal = surface
            anchor = self.landed[name] if active else None
            state = replace(state, active=active, normal=normal, descent=descent, anchor=anchor)
            self.states[name] = state
            out.append(state)
        return out


def _fall(q: NDArray[np.float64], nominal: float) -> str | None:
    """Why ``q`` is a fall, or ``None``."""
    if q[2] < FALL_HEIGHT * nominal:
        return f"base at {q[2]:.3f} m, below {FALL_HEIGHT:.0%} of its nominal {nominal:.3f} m"
    tilt = trunk_tilt(q)
    if tilt > FALL_TILT:
        return f"trunk tilted {math.degrees(tilt):.1f} deg > {math.degrees(FALL_TILT):.0f} deg"
    return None


def simulate(
    scenario: Scenario,
    trajectory: Trajectory,
    robot: RobotModel,
    motion: NDArray[np.float64],
    options: SimOptions | None = None,
) -> Simulation:
    """Run ``trajectory`` (a plan for ``scenario``) on the simulated ``robot``, tracking the CoM plan and the
    whole-body motion ``motion`` (one configuration per plan sample, e.g. ``baloco execute``'s)."""
    o = options or SimOptions()
    engine = build_engine(robot, scenario, o.perturbation, motion)
    model_robot = engine.robot
    reference = Reference(scenario, trajectory, model_robot, motion)
    period = 1.0 / o.rate
    substeps = max(round(period / TIMESTEP), 1)
    controller = WholeBodyController(model_robot, o.gains, period)
    data = controller.data
    friction = o.perturbation.friction
    states = {}
    for contact in reference.scenario.contacts:
        geom = engine.contacts[contact.name]
        phase0 = reference.phase(contact.name, 0.0)
        mu = friction if friction is not None else contact.friction
        states[contact.name] = ContactState(
            contact.name,
            model_robot.frame(contact.name).frame_id,
            geom.corners,
            contact.shape.kind == "rectangle",
            phase0 is not None,
            contact.normal if phase0 is None else phase_normal(contact, phase0),
            DEFAULT_FRICTION if mu is None else float(mu),
            max_force=None if contact.max_force is None else contact.max_force / len(geom.corners),
        )
    contacts = _Contacts(reference, states, model_robot)
    q0 = motion[0].copy()
    engine.set_state(q0, np.zeros(model_robot.model.nv))
    nominal = float(q0[2])
    for name, state in states.items():
        if state.active:
            contacts.landed[name] = model_robot.frame(name).placement(_placed(model_robot, q0))
    ticks = round((reference.end + o.stand) / period)
    replanner = None
    if o.mpc is not None:
        replanner = _Replanner(reference, trajectory, o.mpc, robot if o.window_limits else None)
    every = max(round(reference.scenario.dt / period), 1)
    records: dict[str, list[NDArray[np.float64]]] = {k: [] for k in ("t", "q", "v", "tau", "com", "plan_com")}
    wrenches: dict[str, list[NDArray[np.float64]]] = {name: [] for name in states}
    failures, fall_time, reasons = 0, None, []
    touched = dict.fromkeys(states, False)
    effort = engine.effort_limit
    start = time.process_time()
    for k in range(ticks):
        t = k * period
        q, v = engine.state()
        why = _fall(q, nominal)
        if why is not None:
            fall_time, reasons = t, [f"fell at t = {t:.3f} s: {why}"]
            break
        com = np.asarray(pin.centerOfMass(model_robot.model, data, q, v))
        if replanner is not None and k % every == 0:
            replanner.replan(t, com, np.asarray(data.vcom[0]))
        pin.framesForwardKinematics(model_robot.model, data, q)
        surfaces = {name: engine.surface_normal(name) for name, s in states.items() if not s.rectangle}
        active = contacts.update(t, touched, data, surfaces)
        swings = {s.name: reference.swing(s.name, t) for s in active if not s.active}
        frames = {name: target for name, target in swings.items() if target is not None}
        targets = Targets(reference.com(t), reference.posture(t), frames, reference.forces(t))
        command = controller.step(q, v, targets, active)
        failures += not command.solved
        applied = engine.apply(command.tau)
        force = sum(
            (np.array(p.impulse) / PUSH_DURATION for p in o.pushes if p.t <= t < p.t + PUSH_DURATION), np.zeros(3)
        )
        engine.data.xfrc_applied[engine.trunk_body, :3] = force
        touched = dict.fromkeys(states, False)
        for _ in range(substeps):
            mujoco.mj_step(engine.model, engine.data)
            for name in states:
                touched[name] |= engine.touching(name)
        for name in states:
            wrenches[name].append(engine.contact_wrench(name, model_robot.frame(name).placement(data)[0]))
        for key, value in (("t", np.array([t])), ("q", q), ("v", v), ("tau", applied), ("com", com)):
            records[key].append(value)
        records["plan_com"].append(targets.com[0])
    cpu = time.process_time() - start
    arrays = {key: np.array(rows) for key, rows in records.items()}
    times = arrays["t"].reshape(-1)
    error = np.linalg.norm(arrays["com"] - arrays["plan_com"], axis=1) if len(times) else np.zeros(1)
    limited = effort > 0
    ratio = np.abs(arrays["tau"][:, limited]) / effort[limited] if len(times) else np.zeros(1)
    metrics = Metrics(
        com_error_max=float(np.max(error)),
        com_error_rms=float(np.sqrt(np.mean(error**2))),
        slip_max=max(contacts.slip.values(), default=0.0),
        touchdown_error_max=max(contacts.touchdown_error.values(), default=0.0),
        torque_ratio_max=float(np.max(ratio, initial=0.0)),
        qp_failures=failures,
        real_time_factor=(len(times) * period) / cpu if cpu > 0 else math.inf,
        slip_by_contact=dict(contacts.slip),
        touchdown_error_by_contact=dict(contacts.touchdown_error),
    )
    return Simulation(
        robot=robot.name,
        urdf=robot.urdf,
        engine={
            "name": "mujoco",
            "version": mujoco.__version__,
            "timestep": TIMESTEP,
            "armature": ARMATURE,
            "damping": DAMPING,
            "impratio": IMPRATIO,
            "contact_timeconst": CONTACT_TIMECONST,
        },
        controller={"rate": o.rate, "qp_solver": "daqp", "gains": o.gains.to_dict()}
        | ({} if replanner is None else {"mpc": replanner.describe()}),
        perturbations={
            "pushes": [{"t": p.t, "impulse": list(p.impulse), "body": "trunk"} for p in o.pushes],
            "mass_error": o.perturbation.mass_error,
            "friction": friction,
            "sole_scale": o.perturbation.sole_scale,
            "seed": o.perturbation.seed,
        },
        t=times,
        q=arrays["q"],
        v=arrays["v"],
        tau=arrays["tau"],
        contact_wrenches={name: np.array(rows).reshape(-1, 6) for name, rows in wrenches.items()},
        com=arrays["com"],
        plan_com=arrays["plan_com"],
        fell=fall_time is not None,
        fall_time=fall_time,
        reasons=reasons,
        metrics=metrics,
        tolerances=o.tolerances,
    )


def _placed(robot: RobotModel, q: NDArray[np.float64]) -> object:
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    return data


__all__ = ["SimOptions", "robot_mpc", "simulate"]
