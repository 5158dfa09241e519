"""``baloco diagnose``: exit codes, diagnosis.json and the amended scenarios it writes beside it."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

import baloco
from baloco.cli import EXIT_BAD_INPUT, EXIT_NOT_BALANCED, EXIT_OK, main
from builders import foot, phase_data, point_contact, scenario_data


def lean_file(tmp_path: Path) -> Path:
    """The lean on a wall held by the hand for one sample only: not done (tests/methods/test_diagnose.py)."""
    hand = point_contact("right_hand", normal=(-1, 0, 0), friction=0.8, phases=[phase_data(0.0, (0.6, 0, 0.6), 0.1)])
    data = scenario_data(
        [foot("left_foot", (0, 0.1, 0)), foot("right_foot", (0, -0.1, 0)), hand],
        name="lean",
        duration=3.0,
        initial_position=(0.3, 0, 0.6),
        final_position=(0, 0, 0.6),
    )
    path = tmp_path / "lean.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.slow
def test_a_repair_is_written_as_a_scenario_that_solves_done(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Exit 0; every repair in diagnosis.json names a scenario file beside it that loads and that an
    independent solve and check_balance find done; the words are printed with "done (checked)"."""
    out = tmp_path / "out"
    code = main(["diagnose", str(lean_file(tmp_path)), "--out", str(out), "--max-shift", "0.3", "--radius", "0.2"])
    printed = capsys.readouterr().out
    assert code == EXIT_OK
    data = json.loads((out / "diagnosis.json").read_text())
    assert data["format"] == "baloco-diagnosis/1" and data["status"] == "repaired"
    assert data["unbalanced_times"] and data["repairs"]
    for repair in data["repairs"]:
        assert f"{repair['words']}: done (checked)" in printed
        amended = baloco.load_scenario(out / repair["scenario"])
        plan = baloco.solve(amended)
        assert baloco.check_balance(amended, plan).balanced and plan.task is not None and plan.task.done


def test_no_contact_to_repair_exits_3_with_the_binding_reason(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A fall with no contact at all cannot be repaired by a longer duration: exit 3, the reason printed."""
    data = scenario_data([], name="fall", mass=30.0, final_position=(0, 0, 0.6), max_acceleration=20.0)
    path = tmp_path / "fall.yaml"
    path.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    assert main(["diagnose", str(path), "--out", str(out), "--max-extension", "0.2"]) == EXIT_NOT_BALANCED
    printed = capsys.readouterr().out
    assert "no repair within the bounds" in printed and "binding" in printed
    assert json.loads((out / "diagnosis.json").read_text())["status"] == "unrepaired"


def test_a_done_plan_says_so_and_exits_0(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """walk is done: exit 0, "already done", a diagnosis.json with status done and no repair."""
    assert main(["diagnose", "walk", "--out", str(tmp_path)]) == EXIT_OK
    assert "already done" in capsys.readouterr().out
    data = json.loads((tmp_path / "diagnosis.json").read_text())
    assert data["status"] == "done" and data["repairs"] == []


def test_a_bad_scenario_exits_2_naming_the_key(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A typo in a phase key: exit 2, the file and key path on stderr, nothing written."""
    data = yaml.safe_load(baloco.model.builtin_text("walk"))
    data["contacts"][0]["phases"][0]["ennd"] = data["contacts"][0]["phases"][0].pop("end")
    bad = tmp_path / "typo.yaml"
    bad.write_text(yaml.safe_dump(data))
    assert main(["diagnose", str(bad), "--out", str(tmp_path / "out")]) == EXIT_BAD_INPUT
    assert "contacts[0].phases[0].ennd" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
