"""The physics section of ``baloco reproduce``: the robot-fitted plans run on the full robot in MuJoCo.

Every fitted built-in of Romeo and Talos is planned with both methods within its robot's limits, executed by the
whole-body IK, and simulated (:func:`baloco.robot.sim.run.simulate`: MuJoCo, the whole-body QP with the URDF's
torque limits, the standing second after the plan) as planned and under the perturbations of issue 26's "done
when" (friction 0.5, soles at 0.9x, a 5 % mass error). The walks are also pushed on the trunk at mid-plan, sideways
(+y): the largest push they do not fall with, tracking the plan as given (a bisection, :data:`PUSH_RESOLUTION`),
and a :data:`MPC_PUSH` push with ``--mpc`` (the CoM replanned every plan period from the measured state, the
windows within the robot's limits). Skipped, with a note, without the ``sim`` extra.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace
from typing import TYPE_CHECKING, Any

from ...methods import solve
from ...model import load_scenario
from ..runner.results import Progress, Results

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

    from ...model import Scenario
    from ...robot.models import RobotModel
    from ...robot.sim.result import Simulation
    from ...trajectory import Trajectory

TITLE = "Physics simulation on Romeo and Talos (MuJoCo)"
SIM_HINT = "pip install 'baloco[sim]'"
FITTED = (
    "walk-romeo",
    "walk-hand-romeo",
    "stairs-romeo",
    "jump-romeo",
    "walk-talos",
    "walk-hand-talos",
    "stairs-talos",
    "step-up-talos",
)
WALKS = ("walk-romeo", "walk-hand-romeo", "walk-talos", "walk-hand-talos")
METHODS = ("aqp", "fppsca")
VARIANTS: tuple[tuple[str, dict[str, Any]], ...] = (  # the Perturbation fields each changes
    ("as planned", {}),
    ("friction 0.5", {"friction": 0.5}),
    ("soles 0.9x", {"sole_scale": 0.9}),
    ("mass +5 %", {"mass_error": 0.05}),
)
MPC_PUSH = 5.0  # [N s] the side push the walks are simulated with under --mpc
MPC_VARIANT = f"push {MPC_PUSH:g} N s, --mpc"
PUSH_UPPER = 32.0  # [N s] the bisection's upper end (the largest push looked for)
PUSH_RESOLUTION = 1.0  # [N s] ... and its resolution


@dataclass(frozen=True)
class PhysicsRow:
    """One simulated run: the plan, the perturbation, and the run's verdict and metrics."""

    scenario: str
    method: str
    variant: str
    survived: bool
    fall_time: float | None
    com_error_max: float
    com_error_rms: float
    slip_max: float
    touchdown_error_max: float
    torque_ratio_max: float
    qp_failures: int
    real_time_factor: float
    reasons: tuple[str, ...]

    @classmethod
    def of(cls, scenario: str, method: str, variant: str, sim: Simulation) -> PhysicsRow:
        """The row of a simulated run."""
        m = sim.metrics
        return cls(
            scenario,
            method,
            variant,
            sim.survived,
            sim.fall_time,
            m.com_error_max,
            m.com_error_rms,
            m.slip_max,
            m.touchdown_error_max,
            m.torque_ratio_max,
            m.qp_failures,
            m.real_time_factor,
            tuple(sim.failures()),
        )


@dataclass(frozen=True)
class PushRow:
    """The largest side push at mid-plan [N s] a walk's plan does not fall with, tracked as given (``None``: it
    falls without one; :data:`PUSH_UPPER` when it stands that too), and the pushes tried."""

    scenario: str
    method: str
    at: float
    largest: float | None
    probes: tuple[tuple[float, bool], ...]  # (impulse [N s], fell)
    falls_at: float | None = None  # [N s] the smallest push tried that it fell with (None: none did)

    @classmethod
    def of(
        cls, scenario: str, method: str, at: float, found: tuple[float | None, tuple[tuple[float, bool], ...]]
    ) -> PushRow:
        """The row of a bisection's result ``(largest, probes)``."""
        largest, probes = found
        fell = [impulse for impulse, down in probes if down]
        return cls(scenario, method, at, largest, probes, min(fell) if fell else None)


def largest_push(
    stands: Callable[[float], bool], upper: float = PUSH_UPPER, resolution: float = PUSH_RESOLUTION
) -> tuple[float | None, tuple[tuple[float, bool], ...]]:
    """The largest impulse [N s] in [0, ``upper``] that ``stands`` accepts, to ``resolution``, by bisection
    (``stands`` taken as monotone), and the probes ``(impulse, fell)`` in order; ``None`` when it does not accept 0."""
    probes: list[tuple[float, bool]] = []

    def tried(impulse: float) -> bool:
        ok = stands(impulse)
        probes.append((impulse, not ok))
        return ok

    if not tried(0.0):
        return None, tuple(probes)
    if tried(upper):
        return upper, tuple(probes)
    low, high = 0.0, upper
    while high - low > resolution + 1e-9:
        middle = (low + high) / 2
        if tried(middle):
            low = middle
        else:
            high = middle
    return low, tuple(probes)


def physics_rows(progress: Progress) -> tuple[list[PhysicsRow], list[PushRow]]:
    """Simulate every fitted built-in with both methods under each variant, and push the walks."""
    from ...robot.execute import execute
    from ...robot.limits import planner_limits
    from ...robot.models import scenario_robot
    from ...robot.sim.engine import Perturbation
    from ...robot.sim.run import SimOptions, simulate

    robots: dict[str, RobotModel] = {}
    rows: list[PhysicsRow] = []
    pushes: list[PushRow] = []
    for name in FITTED:
        scenario = load_scenario(name)
        robot = scenario_robot(scenario)
        robot = robots.setdefault(robot.name, robot)
        for method in METHODS:
            plan = solve(scenario, method=method, limits=planner_limits(scenario, robot))
            motion = execute(scenario, plan, robot).q
            for label, change in VARIANTS:
                progress(f"physics: {name} {method} {label}")
                options = SimOptions(perturbation=replace(Perturbation(), **change))
                rows.append(PhysicsRow.of(name, method, label, simulate(scenario, plan, robot, motion, options)))
            if name not in WALKS:
                continue
            at = float(plan.t[-1]) / 2
            run = functools.partial(_pushed, progress, f"{name} {method}", scenario, plan, robot, motion, at)
            pushes.append(PushRow.of(name, method, at, largest_push(functools.partial(_stands, run))))
            rows.append(PhysicsRow.of(name, method, MPC_VARIANT, run(MPC_PUSH, mpc=True)))
    return rows, pushes


def _pushed(
    progress: Progress,
    label: str,
    scenario: Scenario,
    plan: Trajectory,
    robot: RobotModel,
    motion: NDArray[np.float64],
    at: float,
    impulse: float,
    mpc: bool = False,
) -> Simulation:
    """The plan simulated with a side push of ``impulse`` [N s] at ``at`` [s] (none for 0), with ``--mpc``'s
    replanning or tracked as given."""
    from ...robot.sim.result import Push
    from ...robot.sim.run import SimOptions, robot_mpc, simulate

    progress(f"physics: {label} push {impulse:g} N s{' --mpc' if mpc else ''}")
    kicks = (Push(at, (0.0, impulse, 0.0)),) if impulse > 0 else ()
    options = SimOptions(pushes=kicks, mpc=robot_mpc(plan.method) if mpc else None)
    return simulate(scenario, plan, robot, motion, options)


def _stands(run: Callable[[float], Simulation], impulse: float) -> bool:
    """Whether ``run(impulse)`` did not fall."""
    return not run(impulse).fell


def physics_table(rows: list[PhysicsRow]) -> list[str]:
    """The Markdown table of the simulated runs."""
    lines = [
        "| scenario | method | variant | survived | fall [s] | CoM error max / rms [mm] | slip / touchdown [mm] "
        "| max torque ratio | QP failures | real-time factor |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        fall = "-" if r.fall_time is None else f"{r.fall_time:.2f}"
        lines.append(
            f"| {r.scenario} | {r.method} | {r.variant} | {'yes' if r.survived else 'no'} | {fall} | "
            f"{r.com_error_max * 1e3:.1f} / {r.com_error_rms * 1e3:.1f} | {r.slip_max * 1e3:.1f} / "
            f"{r.touchdown_error_max * 1e3:.1f} | "
            f"{r.torque_ratio_max:.2f} | {r.qp_failures} | {r.real_time_factor:.2f} |"
        )
    return lines


def push_table(rows: list[PushRow]) -> list[str]:
    """The Markdown table of the largest pushes without replanning."""
    lines = ["| scenario | method | push at [s] | largest side push not fallen with [N s] | pushes tried [N s] |"]
    lines.append("|---|---|---|---|---|")
    for r in rows:
        largest = "falls without one" if r.largest is None else f">= {r.largest:g}"
        if r.largest is not None and r.largest < PUSH_UPPER:
            largest = f"{r.largest:g} (falls at {r.falls_at:g})"
        tried = ", ".join(f"{i:g}{' (fell)' if fell else ''}" for i, fell in r.probes)
        lines.append(f"| {r.scenario} | {r.method} | {r.at:.2f} | {largest} | {tried} |")
    return lines


def physics_section(results: Results, progress: Progress) -> None:
    """Simulate the fitted plans and add the section (or the note that it was skipped) to ``results``."""
    try:
        import mujoco  # noqa: F401

        from ...robot.sim import run  # noqa: F401
    except ImportError as exc:
        results.sections.append((TITLE, [f"Skipped: the sim extra is not installed ({SIM_HINT}): {exc}."]))
        return
    rows, pushes = physics_rows(progress)
    survived = sum(r.survived for r in rows)
    results.sections.append(
        (
            TITLE,
            [
                "Each fitted plan (within its robot's kinematic and torque limits) executed by the whole-body IK, "
                "then simulated in MuJoCo under baloco's whole-body controller with the URDF's torque limits in its "
                'QP (docs/robot.md, "Simulation"): survived means no fall (base below 80 % of its height, trunk over '
                "30°), a standing second after the plan, CoM error within 30 mm max and 10 mm rms, slip within 5 mm, "
                f"touchdowns within 10 mm, no QP failure. {survived} of {len(rows)} runs survived. The walks' rows "
                f'"{MPC_VARIANT}" are pushed sideways (+y) on the trunk at mid-plan with the CoM replanned every '
                "plan period from the measured state (`baloco simulate --mpc`, the windows within the robot's "
                "limits, each heading back to the plan; the CoM error is then against the reference tracked: the "
                "newest balanced window, or the plan when a window is not balanced).",
                "",
                *physics_table(rows),
                "",
                "The largest side push (+y, on the trunk, over 50 ms at mid-plan) each walk's plan does not fall "
                f"with when tracked as planned (no replanning), by bisection to {PUSH_RESOLUTION:g} N s up to "
                f"{PUSH_UPPER:g} N s (not falling, not tracking within the tolerances):",
                "",
                *push_table(pushes),
            ],
        )
    )
    results.numbers["physics"] = [asdict(r) for r in rows]
    results.numbers["physics_pushes"] = [asdict(r) for r in pushes]
