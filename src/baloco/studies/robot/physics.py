"""The physics section of ``baloco reproduce``: the Romeo-fitted plans run on the full robot in MuJoCo.

Every fitted built-in is planned with both methods within Romeo's kinematic limits, executed by the whole-body IK,
and simulated (:func:`baloco.robot.sim.run.simulate`: MuJoCo, the whole-body QP with the URDF's torque limits, the
standing second after the plan) as planned and under the perturbations of issue 26's "done when" (friction 0.5,
soles at 0.9x, a 5 % mass error). Skipped, with a note, without the ``sim`` extra.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import Any

from ...methods import solve
from ...model import load_scenario
from ..runner.results import Progress, Results

TITLE = "Physics simulation on Romeo (MuJoCo)"
SIM_HINT = "pip install 'baloco[sim]'"
FITTED = ("walk-romeo", "walk-hand-romeo", "stairs-romeo", "jump-romeo")
METHODS = ("aqp", "fppsca")
VARIANTS: tuple[tuple[str, dict[str, Any]], ...] = (  # the Perturbation fields each changes
    ("as planned", {}),
    ("friction 0.5", {"friction": 0.5}),
    ("soles 0.9x", {"sole_scale": 0.9}),
    ("mass +5 %", {"mass_error": 0.05}),
)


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
    torque_ratio_max: float
    qp_failures: int
    real_time_factor: float
    reasons: tuple[str, ...]


def physics_rows(progress: Progress) -> list[PhysicsRow]:
    """Simulate every fitted built-in with both methods under each variant."""
    from ...robot.execute import execute
    from ...robot.limits import planner_limits
    from ...robot.models import load_robot
    from ...robot.sim.engine import Perturbation
    from ...robot.sim.run import SimOptions, simulate

    robot = load_robot("romeo")
    rows = []
    for name in FITTED:
        scenario = load_scenario(name)
        for method in METHODS:
            plan = solve(scenario, method=method, limits=planner_limits(scenario, robot))
            whole = execute(scenario, plan, robot)
            for label, change in VARIANTS:
                progress(f"physics: {name} {method} {label}")
                sim = simulate(
                    scenario, plan, robot, whole.q, SimOptions(perturbation=replace(Perturbation(), **change))
                )
                m = sim.metrics
                rows.append(
                    PhysicsRow(
                        name,
                        method,
                        label,
                        sim.survived,
                        sim.fall_time,
                        m.com_error_max,
                        m.com_error_rms,
                        m.slip_max,
                        m.torque_ratio_max,
                        m.qp_failures,
                        m.real_time_factor,
                        tuple(sim.failures()),
                    )
                )
    return rows


def physics_table(rows: list[PhysicsRow]) -> list[str]:
    """The Markdown table of the simulated runs."""
    lines = [
        "| scenario | method | variant | survived | fall [s] | CoM error max / rms [mm] | slip [mm] "
        "| max torque ratio | QP failures | real-time factor |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        fall = "-" if r.fall_time is None else f"{r.fall_time:.2f}"
        lines.append(
            f"| {r.scenario} | {r.method} | {r.variant} | {'yes' if r.survived else 'no'} | {fall} | "
            f"{r.com_error_max * 1e3:.1f} / {r.com_error_rms * 1e3:.1f} | {r.slip_max * 1e3:.1f} | "
            f"{r.torque_ratio_max:.2f} | {r.qp_failures} | {r.real_time_factor:.2f} |"
        )
    return lines


def physics_section(results: Results, progress: Progress) -> None:
    """Simulate the fitted plans and add the section (or the note that it was skipped) to ``results``."""
    try:
        import mujoco  # noqa: F401

        from ...robot.sim import run  # noqa: F401
    except ImportError as exc:
        results.sections.append((TITLE, [f"Skipped: the sim extra is not installed ({SIM_HINT}): {exc}."]))
        return
    rows = physics_rows(progress)
    survived = sum(r.survived for r in rows)
    results.sections.append(
        (
            TITLE,
            [
                "Each fitted plan (within Romeo's kinematic limits) executed by the whole-body IK, then simulated in "
                "MuJoCo under baloco's whole-body controller with the URDF's torque limits in its QP "
                '(docs/robot.md, "Simulation"): survived means no fall (base below 80 % of its height, trunk over '
                "30°), a standing second after the plan, CoM error within 30 mm max and 10 mm rms, slip within 5 mm, "
                f"touchdowns within 10 mm, no QP failure. {survived} of {len(rows)} runs survived.",
                "",
                *physics_table(rows),
            ],
        )
    )
    results.numbers["physics"] = [asdict(r) for r in rows]
