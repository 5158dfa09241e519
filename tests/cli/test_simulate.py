"""``baloco simulate``: bad input exits 2 with a message naming what is wrong; a plan the robot cannot execute does
not pass."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest
import yaml

from baloco.cli import EXIT_BAD_INPUT, EXIT_NOT_BALANCED, main
from builders import romeo_unseen_walk


@pytest.fixture(scope="module")
def walk_plan(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("plan") / "walk-romeo.json"
    assert main(["solve", "walk-romeo", "--method", "aqp", "--out", str(path), "--quiet"]) == 0
    return path


def test_a_bad_push_is_refused_by_the_parser(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """``--push`` not of the form T:IX,IY,IZ exits 2 and says the form expected."""
    with pytest.raises(SystemExit) as exit_info:
        main(["simulate", "walk-romeo", "plan.json", "--out", str(tmp_path), "--push", "2.0:10,0"])
    assert exit_info.value.code == EXIT_BAD_INPUT
    assert "T:IX,IY,IZ" in capsys.readouterr().err


def test_without_mujoco_the_message_names_the_sim_extra(
    walk_plan: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """With MuJoCo not importable, simulate exits 2 and names the ``sim`` extra (no traceback)."""
    for name in [m for m in sys.modules if m.startswith("baloco.robot.sim")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "mujoco", None)
    status = main(["simulate", "walk-romeo", str(walk_plan), "--out", str(tmp_path / "out")])
    assert status == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "baloco[sim]" in err and "Traceback" not in err


def test_a_whole_body_file_for_another_grid_is_bad_input(
    walk_plan: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A ``--whole-body`` file whose samples are not the plan's exits 2 naming the file and the key."""
    pytest.importorskip("mujoco")
    pytest.importorskip("pinocchio")
    bad = tmp_path / "whole_body.json"
    urdf = "romeo_description/urdf/romeo_small.urdf"
    bad.write_text(json.dumps({"format": "baloco-whole-body/1", "urdf": urdf, "t": [0.0], "q": [[0.0] * 38]}))
    status = main(["simulate", "walk-romeo", str(walk_plan), "--whole-body", str(bad), "--out", str(tmp_path / "o")])
    assert status == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert str(bad) in err and ": t:" in err


@pytest.mark.slow
def test_a_plan_not_executable_does_not_pass(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A Romeo-sized walk whose bent knees need more torque than Romeo has (``execute``'s dynamic verdict calls
    it not executable, tests/robot/test_whole_body.py) does not pass in simulation either: exit 3, a line saying
    execute's verdict, and the file's ``execute`` block recording it beside the run's own reasons, with no applied
    torque over its limit."""
    pytest.importorskip("mujoco")
    pytest.importorskip("pinocchio")
    scenario = tmp_path / "unseen.yaml"
    scenario.write_text(yaml.safe_dump(romeo_unseen_walk()), encoding="utf-8")
    plan = tmp_path / "plan.json"
    assert main(["solve", str(scenario), "--method", "aqp", "--out", str(plan), "--quiet"]) == 0
    out = tmp_path / "sim"
    status = main(["simulate", str(scenario), str(plan), "--robot", "romeo", "--out", str(out), "--stand", "0"])
    assert status == EXIT_NOT_BALANCED
    assert "execute's verdict calls the plan not executable" in capsys.readouterr().out
    data = json.loads((out / "simulation.json").read_text())
    assert data["execute"]["executable"] is False and data["execute"]["reasons"]
    assert data["metrics"]["torque_ratio_max"] <= 1.0


@pytest.mark.slow
def test_an_executable_plan_that_falls_does_not_pass(walk_plan: Path, tmp_path: Path) -> None:
    """An executable walk-romeo plan pushed sideways by 100 N s at 1 s falls, and simulate exits 3: the push gives
    the robot (40.5 kg) about 2.5 m/s, whose capture point, v sqrt(z/g) with z about 0.6 m, lies some 0.6 m
    beyond the CoM, outside any support the plan's feet offer; the file says it fell after the push, and that
    execute's verdict called the plan executable (the fall alone fails it)."""
    pytest.importorskip("mujoco")
    pytest.importorskip("pinocchio")
    out = tmp_path / "sim"
    arguments = ["simulate", "walk-romeo", str(walk_plan), "--robot", "romeo", "--out", str(out), "--stand", "0"]
    status = main([*arguments, "--push", "1.0:0,100,0"])
    assert status == EXIT_NOT_BALANCED
    data = json.loads((out / "simulation.json").read_text())
    assert data["execute"]["executable"] is True
    assert data["fell"] is True and not data["survived"]
    assert data["fall_time"] > 1.0  # after the push, not before it
