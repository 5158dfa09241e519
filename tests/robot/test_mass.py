"""A robot's plan is for the robot's mass: solve and execute refuse another mass (the ``robot`` extra)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("pinocchio")
pytest.importorskip("pink")

import baloco
from baloco.cli import EXIT_BAD_INPUT, main
from baloco.model.robot_spec import example_robot_data_dir, urdf_total_mass
from builders import builtin

if example_robot_data_dir() is None:
    pytest.skip("example-robot-data is not installed", allow_module_level=True)

from baloco.robot.execute import execute
from baloco.robot.models import MASS_TOLERANCE, MassMismatchError, check_mass, load_robot


@pytest.fixture(scope="module")
def talos() -> Any:
    return load_robot("talos")


@pytest.fixture(scope="module")
def romeo() -> Any:
    return load_robot("romeo")


def test_solving_the_paper_walk_for_talos_is_refused_with_both_masses(talos: Any) -> None:
    """walk (36.66 kg) planned for Talos (the sum of its URDF's <mass> elements, 90.27 kg) is refused before any
    planning: MassMismatchError (a ScenarioError at robot.mass) carries both masses and names both in its
    message."""
    urdf_mass = urdf_total_mass(talos.urdf_path)
    assert urdf_mass == pytest.approx(90.27, abs=0.01)
    scenario = builtin("walk")
    for robot in ("talos", talos):
        with pytest.raises(MassMismatchError) as error:
            baloco.solve(scenario, robot=robot)
        assert isinstance(error.value, baloco.ScenarioError) and error.value.key == "robot.mass"
        assert error.value.mass == 36.66 and error.value.robot_mass == pytest.approx(urdf_mass, rel=1e-12)
        assert "36.66 kg" in str(error.value) and "90.2722 kg" in str(error.value)


@pytest.mark.parametrize(
    ("factor", "refused"), [(1.0, False), (1.0095, False), (0.9905, False), (1.0105, True), (0.9895, True)]
)
def test_the_mass_check_accepts_exactly_within_one_percent(romeo: Any, factor: float, refused: bool) -> None:
    """A scenario's mass within 1 % of the robot's total mass passes robot_limits' check, beyond it is refused,
    on either side (Romeo, 40.53 kg)."""
    scenario = builtin("walk-romeo").with_mass(romeo.mass * factor)
    assert MASS_TOLERANCE == 0.01
    if refused:
        with pytest.raises(MassMismatchError):
            check_mass(scenario.mass, romeo, scenario.source)
    else:
        check_mass(scenario.mass, romeo, scenario.source)


def test_cli_solve_for_another_robot_s_mass_exits_2_before_planning(tmp_path: Path, capsys: Any) -> None:
    """`baloco solve walk --robot talos` exits 2 with both masses on stderr and writes no file."""
    out = tmp_path / "walk.json"
    assert main(["solve", "walk", "--robot", "talos", "--quiet", "--out", str(out)]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "36.66 kg" in err and "90.2722 kg" in err and "--mass-from-plan" in err
    assert not out.exists()


def test_executing_a_romeo_plan_with_talos_is_refused_before_any_ik(romeo: Any, talos: Any, tmp_path: Path) -> None:
    """A walk-romeo plan (40.53 kg) executed by Talos (90.27 kg): execute raises MassMismatchError at the plan's
    mass; `baloco execute ... --robot talos` exits 2 and writes no whole_body.json."""
    scenario = builtin("walk-romeo")
    plan = baloco.solve(scenario, robot=False)
    with pytest.raises(MassMismatchError) as error:
        execute(scenario, plan, talos)
    assert error.value.key == "mass" and error.value.mass == pytest.approx(romeo.mass)
    path = tmp_path / "plan.json"
    plan.save(path)
    out = tmp_path / "wb"
    assert main(["execute", "walk-romeo", str(path), "--robot", "talos", "--out", str(out)]) == EXIT_BAD_INPUT
    assert not (out / "whole_body.json").exists()


def test_a_plan_whose_file_mass_is_not_the_scenario_robot_s_is_refused(romeo: Any) -> None:
    """A walk-romeo plan whose file says 36.66 kg (the paper's robot) is not Romeo's: execute refuses it at the
    plan's mass even though the scenario's mass is Romeo's."""
    scenario = builtin("walk-romeo")
    plan = baloco.solve(scenario, robot=False)
    light = plan.with_(mass=36.66)
    with pytest.raises(MassMismatchError) as error:
        execute(scenario, light, romeo)
    assert error.value.mass == 36.66


@pytest.mark.slow
def test_mass_from_plan_accepts_another_mass(tmp_path: Path) -> None:
    """With --mass-from-plan, walk is planned within Talos's limits (exit 0 or 3, not 2) and its file written."""
    out = tmp_path / "walk.json"
    status = main(["solve", "walk", "--robot", "talos", "--mass-from-plan", "--quiet", "--out", str(out)])
    assert status != EXIT_BAD_INPUT and json.loads(out.read_text())["mass"] == 36.66
