"""Romeo's kinematic limits inside both planners and in the task verdict (the ``robot`` extra; skipped without it)."""

from __future__ import annotations

import copy
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

pin = pytest.importorskip("pinocchio")
pytest.importorskip("pink")

from baloco.cli import EXIT_NOT_BALANCED, EXIT_OK, main  # noqa: E402
from baloco.methods import solve  # noqa: E402
from baloco.model import Scenario, parse_scenario  # noqa: E402
from baloco.model.parse import builtin_text  # noqa: E402
from baloco.model.robot_spec import example_robot_data_dir  # noqa: E402
from builders import builtin  # noqa: E402

if example_robot_data_dir() is None:
    pytest.skip("example-robot-data is not installed", allow_module_level=True)

from baloco.robot.ik import rotation_z  # noqa: E402
from baloco.robot.limits import LimitOptions, com_constraints, planner_limits, region  # noqa: E402
from baloco.robot.models import load_robot  # noqa: E402
from baloco.robot.motion import heading, phase_rotation  # noqa: E402

FEW = LimitOptions(samples=400)


@pytest.fixture(scope="module")
def romeo() -> Any:
    return load_robot("romeo")


@pytest.fixture(scope="module", autouse=True)
def limits_cache(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """One region cache for the module's tests, outside the user's home."""
    folder = tmp_path_factory.mktemp("baloco-cache")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("BALOCO_CACHE", str(folder))
        yield folder


def outside_times(scenario: Scenario, com: np.ndarray, robot: Any, options: LimitOptions | None) -> list[float]:
    """Times at which the CoM, turned into the frame of an active contact, is outside that contact's region (and
    its height band in single support): the regions read one by one, not the planners' world-frame rows."""
    times = []
    for i, t in enumerate(scenario.times):
        active = [(c, p) for c in scenario.contacts for p in c.phases if p.is_active(float(t))]
        for contact, phase in active:
            surface = contact.shape.kind == "rectangle"
            frame = phase_rotation(contact, phase) if surface else rotation_z(heading(scenario, float(t)))
            found = region(robot, contact.name, surface, options)
            if not found.contains(frame.T @ (com[i] - phase.position), band=len(active) == 1):
                times.append(float(t))
                break
    return times


@pytest.mark.slow
@pytest.mark.parametrize("method", ["aqp", "fppsca"])
def test_the_paper_s_walk_planned_within_romeo_s_limits_stays_inside_them(romeo: Any, method: str) -> None:
    """The paper's walk planned without limits leaves Romeo's foot regions (the rear leg at t = 1.6-1.8 s); planned
    with them, every CoM sample lies in the region of every active contact, and the plan is still balanced."""
    scenario = builtin("walk")
    free = solve(scenario, method=method)
    assert outside_times(scenario, free.com, romeo, FEW)
    limited = solve(scenario, method=method, limits=planner_limits(scenario, romeo, FEW))
    assert outside_times(scenario, limited.com, romeo, FEW) == []
    assert limited.is_balanced


FITTED_BALANCED = [
    (name, method)
    for name in ("walk-romeo", "walk-hand-romeo", "stairs-romeo", "jump-romeo")
    for method in ("aqp", "fppsca")
]


@pytest.mark.slow
@pytest.mark.parametrize(("name", "method"), FITTED_BALANCED)
def test_fitted_plans_lie_inside_romeo_s_regions(romeo: Any, name: str, method: str) -> None:
    """Each robot-fitted built-in, planned with Romeo's limits, has every CoM sample inside the region of every
    contact active there (checked contact by contact in its own frame), and is balanced."""
    scenario = builtin(name)
    plan = solve(scenario, method=method, limits=planner_limits(scenario, romeo))
    assert outside_times(scenario, plan.com, romeo, None) == []
    assert plan.is_balanced


def too_high(final_height: float) -> dict[str, Any]:
    """Romeo standing on both feet, asked to raise its CoM to ``final_height`` over 1 s."""
    foot = {"rectangle": [0.283, 0.1045]}
    return {
        "name": "too-high",
        "robot": {"model": "romeo", "mass": 40.53},
        "timing": {"dt": 0.1, "duration": 1.0},
        "com": {
            "initial_position": [0.0, 0.0, 0.645],
            "final_position": [0.0, 0.0, final_height],
            "max_acceleration": 10.0,
        },
        "contacts": [
            {"name": "left_foot", "shape": foot, "friction": 0.8, "phases": [{"start": 0.0, "position": [0, 0.1, 0]}]},
            {
                "name": "right_foot",
                "shape": foot,
                "friction": 0.8,
                "phases": [{"start": 0.0, "position": [0, -0.1, 0]}],
            },
        ],
    }


@pytest.mark.slow
def test_a_com_beyond_romeo_s_legs_is_not_done_at_its_time(romeo: Any, tmp_path: Path) -> None:
    """Ending 0.80 m above flat feet is 0.10 m above Romeo's CoM with straight legs (forward kinematics of the
    neutral configuration): the plan is reported not done (exit 3) at the last sample only, the one the
    planner cannot move, and every other sample is inside the limits."""
    model, data = romeo.model, romeo.model.createData()
    neutral = pin.neutral(model)
    com = pin.centerOfMass(model, data, neutral)
    pin.framesForwardKinematics(model, data, neutral)
    straight = float(com[2] - data.oMf[model.getFrameId("l_sole")].translation[2])
    assert 0.80 - straight > 0.09
    path = tmp_path / "too-high.json"
    path.write_text(json.dumps(too_high(0.80)))
    out = tmp_path / "plan.json"
    assert main(["solve", str(path), "--quiet", "--out", str(out)]) == EXIT_NOT_BALANCED
    written = json.loads(out.read_text())
    assert written["task"]["done"] is False
    reason = [r for r in written["task"]["reasons"] if "kinematic limits of romeo" in r]
    assert len(reason) == 1 and "t = 1 s" in reason[0]
    scenario = parse_scenario(too_high(0.80))
    assert outside_times(scenario, np.array(written["com"]), romeo, None) == [1.0]


@pytest.mark.slow
def test_a_reachable_stand_meets_the_limits_and_no_robot_limits_skips_them(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Rising from 0.645 m to 0.66 m (inside Romeo's upright range) plans within the limits: exit 0 with the
    limits stated as met and a task done; --no-robot-limits does not judge them at all."""
    path = tmp_path / "stand.json"
    path.write_text(json.dumps(too_high(0.66)))
    for extra, stated in (([], True), (["--no-robot-limits"], False)):
        out = tmp_path / f"plan{len(extra)}.json"
        assert main(["solve", str(path), "--quiet", "--out", str(out), *extra]) == EXIT_OK
        assert json.loads(out.read_text())["task"] == {"done": True, "reasons": []}
        assert ("kinematic limits of romeo: met at every sample" in capsys.readouterr().out) is stated


def test_romeo_s_rows_are_anchored_to_the_phase_they_move_with(romeo: Any) -> None:
    """Translating the left foot's second phase of walk-romeo by d shifts the bound of exactly the rows anchored
    to that phase by a . d (the rows' normals unchanged), and leaves every other row as it was: the anchors name
    the phase each row moves with."""
    data = yaml.safe_load(builtin_text("walk-romeo"))
    d = np.array([0.03, -0.02, 0.0])
    shifted = copy.deepcopy(data)
    phase = shifted["contacts"][0]["phases"][1]
    phase["position"] = (np.array(phase["position"]) + d).tolist()
    before = com_constraints(parse_scenario(data), romeo, FEW)
    after = com_constraints(parse_scenario(shifted), romeo, FEW)
    moved = 0
    for a, b in zip(before, after, strict=True):
        assert len(a.anchors) == len(a.b) and a.anchors == b.anchors
        np.testing.assert_allclose(b.A, a.A, atol=1e-12)
        follows = np.array([anchor == ("left_foot", 1) for anchor in a.anchors], dtype=bool)
        np.testing.assert_allclose(b.b, a.b + np.where(follows, a.A @ d, 0.0), atol=1e-12)
        moved += int(follows.sum())
    assert moved > 0


def test_a_chosen_foothold_keeps_the_com_inside_romeo_s_regions(romeo: Any) -> None:
    """walk-romeo with the left foot's second step in a 40 x 20 cm region: aqp with Romeo's limits plans it done,
    and the CoM is inside each contact's region read at the recorded positions (one by one, contact frame)."""
    data = yaml.safe_load(builtin_text("walk-romeo"))
    phase = data["contacts"][0]["phases"][1]
    x, y, _ = phase.pop("position")
    phase["region"] = [
        [x + 0.2, y + 0.1, 0.0],
        [x - 0.2, y + 0.1, 0.0],
        [x - 0.2, y - 0.1, 0.0],
        [x + 0.2, y - 0.1, 0.0],
    ]
    scenario = parse_scenario(data)
    plan = solve(scenario, method="aqp", limits=planner_limits(scenario, romeo, FEW))
    assert plan.task is not None and plan.task.done, plan.task
    assert plan.contact_positions is not None
    chosen = scenario.with_positions(plan.contact_positions)
    assert outside_times(chosen, plan.com, romeo, FEW) == []


@pytest.mark.slow
@pytest.mark.parametrize("method", ["aqp", "fppsca"])
def test_baloco_solve_gives_the_cli_s_robot_limit_verdict(romeo: Any, tmp_path: Path, method: str) -> None:
    """baloco.solve on the scenario that names Romeo (robot left to the scenario), with robot="romeo" and with the
    loaded model gives the task `baloco solve --robot romeo` writes (for aqp, which must end there: not done, with
    the limits' reason at t = 1 s); robot=False plans the point mass, whose task has no such reason and is the
    one --no-robot-limits writes."""
    import baloco

    path = tmp_path / "too-high.json"
    path.write_text(json.dumps(too_high(0.80)))
    out = tmp_path / "plan.json"
    assert main(["solve", str(path), "--method", method, "--robot", "romeo", "--quiet", "--out", str(out)]) == 3
    written = json.loads(out.read_text())["task"]
    scenario = parse_scenario(too_high(0.80))
    for robot in (None, "romeo", romeo):
        task = baloco.solve(scenario, method, robot=robot).task
        assert task is not None and task.to_dict() == written
    assert any("kinematic limits of romeo at t = 1 s" in r for r in written["reasons"]) == (method == "aqp")
    alone = baloco.solve(scenario, method, robot=False).task
    assert alone is not None and not any("kinematic limits" in r for r in alone.reasons)
    unlimited = tmp_path / "alone.json"
    main(["solve", str(path), "--method", method, "--no-robot-limits", "--quiet", "--out", str(unlimited)])
    assert json.loads(unlimited.read_text())["task"] == alone.to_dict()
