"""baloco: dynamically balanced CoM trajectories with multiple non-coplanar contacts.

Implements Perrin, Lau and Padois, "Effective Generation of Dynamically Balanced
Locomotion with Multiple Non-coplanar Contacts" (ISRR 2015).
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any, Literal

from .exceptions import BalocoError, OptionError, OutputError, ScenarioError, SolverError, TrajectoryFormatError

if TYPE_CHECKING:
    from .balance import BalanceReport, check_balance
    from .methods import DEFAULT_METHOD, WarmStart
    from .methods.diagnose import Diagnosis, RepairBounds
    from .model import ComLimits, Scenario, builtin_names, foot, hand, load_scenario, save_scenario
    from .robot.models import RobotModel
    from .trajectory import Discretization, Iteration, Status, Termination, Trajectory

# Where each re-exported name lives: loaded on first use (PEP 562), so that ``import baloco`` (and ``baloco
# --help``) does not pay for numpy, scipy, Clarabel and the schemas before a name is asked for.
_EXPORTS = {
    "BalanceReport": "balance",
    "check_balance": "balance",
    "DEFAULT_METHOD": "methods",
    "WarmStart": "methods",
    **dict.fromkeys(
        ("ComLimits", "Scenario", "builtin_names", "foot", "hand", "load_scenario", "save_scenario"), "model"
    ),
    **dict.fromkeys(("Discretization", "Iteration", "Status", "Termination", "Trajectory"), "trajectory"),
}


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        value = getattr(import_module(f".{_EXPORTS[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *_EXPORTS})


__version__ = "0.1.0"


def robot_limits(
    scenario: Scenario,
    robot: str | RobotModel | Literal[False] | None = None,
    *,
    mass_from_plan: bool = False,
    torques: bool = True,
) -> ComLimits | None:
    """The kinematic limits on ``scenario``'s samples of ``robot``: a built-in's name (``romeo``, ``talos``),
    a loaded model, or ``None`` for the scenario's own (``robot.model`` / ``robot.urdf``); ``None`` when no
    robot applies (``robot=False``, or neither names one). With ``torques`` (the default) they carry the torque
    limits of the joints nearest the contacts (ankles, wrists: :class:`~baloco.model.TorqueLimits`). The
    scenario's mass must be the robot's (its URDF's total mass, within 1 %) unless ``mass_from_plan`` accepts
    the scenario's.

    Raises:
        OptionError: when the robot extra (Pinocchio) is not installed.
        RobotError: when the robot cannot be loaded or lacks a frame for a contact; ``MassMismatchError`` (a
            RobotError, with both masses) when the scenario's mass is not the robot's.
    """
    from .model.robot_spec import EXTRA_HINT

    if robot is False or (robot is None and scenario.robot is None):
        return None
    named = robot if isinstance(robot, str) else scenario.robot.name if robot is None and scenario.robot else ""
    try:
        from .robot.limits import planner_limits
        from .robot.models import check_mass, scenario_robot
    except ImportError as exc:
        raise OptionError(
            "robot",
            f"the kinematic limits of {named or 'the robot'} need the robot extra ({EXTRA_HINT}): {exc}; "
            "robot=False (baloco solve --no-robot-limits) plans without them",
        ) from None
    model = robot if robot is not None and not isinstance(robot, str) else scenario_robot(scenario, robot)
    if not mass_from_plan:
        check_mass(scenario.mass, model, scenario.source, what="scenario")
    return planner_limits(scenario, model, torques=torques)


def solve(
    scenario: Scenario,
    method: str | None = None,
    *,
    robot: str | RobotModel | Literal[False] | None = None,
    limits: ComLimits | None = None,
    warm_start: WarmStart | None = None,
    terminal: bool = True,
    mass_from_plan: bool = False,
    torque_limits: bool = True,
    **options: Any,
) -> Trajectory:
    """Plan a CoM trajectory for ``scenario`` with ``method`` (``None``: :data:`baloco.DEFAULT_METHOD`, aqp)
    and judge it: the full verdict.

    The trajectory's status and task verdict are decided by the independent check
    (:func:`check_balance`): balance of every sample, the bounds, the boundary conditions, the
    capturability certificate and, when the plan is made for a robot, its kinematic limits. A
    scenario that names its robot is planned within that robot's limits (``robot=None``, the default),
    ``robot`` a built-in's name or a loaded model plans within that robot's, and ``robot=False`` plans
    the point mass alone (the CLI's ``--no-robot-limits``). A robot's plan also keeps the torques of the joints
    nearest the contacts (ankles, wrists) within their effort limits, to first order (docs/robot.md), unless
    ``torque_limits=False`` (the CLI's ``--no-torque-limits``). ``limits`` gives linear CoM limits directly
    instead (then no robot is read). A robot's plan must be for its mass: a scenario whose mass differs from
    the robot's (its URDF's total mass) by more than 1 % is refused, unless ``mass_from_plan`` accepts the
    scenario's (the CLI's ``--mass-from-plan``). The other arguments are :func:`baloco.methods.solve`'s;
    ``options`` are the method's (:data:`baloco.methods.METHODS`).

    Raises:
        OptionError: for an unknown method or option, a bad option value, a robot given with ``limits``,
            or a robot's limits without the robot extra (naming the install command).
        ScenarioError: when the scenario lacks what the method needs.
        RobotError: when the robot cannot be loaded or lacks a frame for a contact, or (``MassMismatchError``)
            when the scenario's mass is not the robot's.
    """
    from .methods import DEFAULT_METHOD
    from .methods import solve as plan_solve

    if limits is not None:
        if robot is not None and robot is not False:
            raise OptionError("robot", "expected either a robot or limits, not both")
    else:
        limits = robot_limits(scenario, robot, mass_from_plan=mass_from_plan, torques=torque_limits)
    chosen = DEFAULT_METHOD if method is None else method
    return plan_solve(scenario, chosen, limits=limits, warm_start=warm_start, terminal=terminal, **options)


def diagnose(
    scenario: Scenario,
    method: str | None = None,
    *,
    robot: str | RobotModel | Literal[False] | None = None,
    bounds: RepairBounds | None = None,
    mass_from_plan: bool = False,
    **options: Any,
) -> Diagnosis:
    """Why ``scenario``'s plan with ``method`` is not done and the smallest repairs that make it done, each
    verified by planning the amended scenario with the independent check
    (:func:`baloco.methods.diagnose.diagnose`); ``robot`` as :func:`solve` takes it (the amended scenarios
    planned within that robot's limits, and the CoM heights lowered as a repair), ``bounds`` how far the
    repairs may go.

    Raises:
        OptionError: for an unknown method or option, or a robot's limits without the robot extra.
        RobotError: when the robot cannot be loaded or its mass is not the scenario's.
    """
    from .methods import DEFAULT_METHOD
    from .methods.diagnose import diagnose as run_diagnosis

    robot_limits(scenario, robot, mass_from_plan=mass_from_plan)  # a bad robot is refused before any plan
    named = robot is not False and (robot is not None or scenario.robot is not None)
    return run_diagnosis(
        scenario,
        DEFAULT_METHOD if method is None else method,
        limits_for=lambda s: robot_limits(s, robot, mass_from_plan=mass_from_plan),
        robot=named,
        bounds=bounds,
        **options,
    )


__all__ = [
    "DEFAULT_METHOD",
    "BalanceReport",
    "BalocoError",
    "ComLimits",
    "Discretization",
    "Iteration",
    "OptionError",
    "OutputError",
    "Scenario",
    "ScenarioError",
    "SolverError",
    "Status",
    "Termination",
    "Trajectory",
    "TrajectoryFormatError",
    "WarmStart",
    "__version__",
    "builtin_names",
    "check_balance",
    "diagnose",
    "foot",
    "hand",
    "load_scenario",
    "robot_limits",
    "save_scenario",
    "solve",
]
