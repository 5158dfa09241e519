"""The command line: exit statuses, clear errors without tracebacks, nothing lost."""

from __future__ import annotations

import itertools
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
import yaml

import baloco
from baloco.cli import EXIT_BAD_INPUT, EXIT_NOT_BALANCED, EXIT_OK, main
from builders import builtin, scenario_data


def run(*args: str) -> subprocess.CompletedProcess[str]:
    """Run ``python -m baloco`` in a subprocess."""
    return subprocess.run([sys.executable, "-m", "baloco", *args], capture_output=True, text=True, timeout=300)


def test_solve_writes_a_balanced_trajectory_and_exits_zero(tmp_path: Path) -> None:
    """`baloco solve walk` exits 0 and writes a file that the independent check finds balanced."""
    out = tmp_path / "walk.json"
    assert main(["solve", "walk", "--out", str(out), "--quiet"]) == EXIT_OK
    trajectory = baloco.Trajectory.load(out)
    assert baloco.check_balance(baloco.load_scenario("walk"), trajectory).balanced
    assert trajectory.status is baloco.Status.BALANCED


def test_subproblems_flag_reaches_the_solver(tmp_path: Path) -> None:
    """--subproblems 2 gives exactly two recorded subproblems in the file."""
    out = tmp_path / "walk2.json"
    main(["solve", "walk", "--subproblems", "2", "--out", str(out), "--quiet"])
    assert len(json.loads(out.read_text())["iterations"]) == 2


@pytest.mark.slow
def test_bad_scenario_exits_2_naming_file_and_key_without_traceback(tmp_path: Path) -> None:
    """A typo in a scenario key gives exit status 2, the file and key path on stderr and no traceback."""
    data = yaml.safe_load(baloco.model.builtin_text("walk"))
    data["contacts"][1]["phases"][0]["ennd"] = data["contacts"][1]["phases"][0].pop("end")
    bad = tmp_path / "typo.yaml"
    bad.write_text(yaml.safe_dump(data))
    result = run("solve", str(bad), "--out", str(tmp_path / "x.json"))
    assert result.returncode == EXIT_BAD_INPUT
    assert str(bad) in result.stderr
    assert "contacts[1].phases[0].ennd" in result.stderr
    assert "Traceback" not in result.stderr


def test_unbalanceable_scenario_exits_3_and_still_writes_the_file(tmp_path: Path) -> None:
    """A scenario that cannot be balanced exits 3 and its file lists the failing times."""
    scenario = scenario_data([], name="fall", mass=30.0, final_position=(0, 0, 0.6), max_acceleration=20.0)
    path = tmp_path / "fall.yaml"
    path.write_text(yaml.safe_dump(scenario))
    out = tmp_path / "fall.json"
    assert main(["solve", str(path), "--out", str(out), "--quiet"]) == EXIT_NOT_BALANCED
    data = json.loads(out.read_text())
    assert data["status"] == "not_balanced"
    assert len(data["balance"]["unbalanced_times"]) > 0


@pytest.mark.parametrize("method", ["aqp", "fppsca"])
def test_flight_below_g_exits_3_with_the_reason_and_writes_the_file(
    method: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A jump whose max_acceleration (5 m/s^2) is below g in flight is a task that cannot be done, not bad
    input: `baloco solve` exits 3, says why on its output, and writes the file with task.done false and that
    reason."""
    data = yaml.safe_load(baloco.model.builtin_text("jump"))
    data["com"]["max_acceleration"] = 5.0
    path = tmp_path / "low.yaml"
    path.write_text(yaml.safe_dump(data))
    out = tmp_path / "low.json"
    assert main(["solve", str(path), "--method", method, "--out", str(out)]) == EXIT_NOT_BALANCED
    printed = capsys.readouterr()
    assert "the task cannot be done" in printed.out + printed.err
    written = json.loads(out.read_text())
    assert written["task"]["done"] is False
    assert any("the task cannot be done" in reason for reason in written["task"]["reasons"])


@pytest.mark.parametrize(
    ("edit", "key"),
    [
        (lambda d: d["contacts"][0].__setitem__("friction", None), "contacts[0].friction"),
        (lambda d: d["contacts"][1].__setitem__("name", "right\u202efoot"), "contacts[1].name"),
        (lambda d: d["contacts"][1].__setitem__("name", "right\x00foot"), "contacts[1].name"),
    ],
)
def test_null_friction_and_control_characters_in_names_exit_2_with_the_key(
    edit: Any, key: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """`friction: null` and a contact name with NUL or a right-to-left override (written as JSON escapes)
    make `baloco solve` exit 2 with the file and the key path, no traceback, and no file written."""
    data = yaml.safe_load(baloco.model.builtin_text("walk"))
    edit(data)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    out = tmp_path / "bad-out.json"
    assert main(["solve", str(path), "--out", str(out), "--quiet"]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert f"{path}: {key}" in err and "Traceback" not in err
    assert not out.exists()


def test_check_flags_a_tampered_trajectory(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`baloco check` exits 3 when one acceleration row of a balanced file is changed, and names that time."""
    out = tmp_path / "walk.json"
    main(["solve", "walk", "--out", str(out), "--quiet"])
    data = json.loads(out.read_text())
    # Move one CoM sample sideways: the finite differences around it change and balance breaks there.
    data["com"][20][1] += 0.05
    data["com_velocity"] = [data["com_velocity"][0]] + [
        [(b - a) / data["dt"] for a, b in zip(p, q, strict=True)]
        for p, q in zip(data["com"][:-1], data["com"][1:], strict=True)
    ]
    v = data["com_velocity"]
    data["com_acceleration"] = [
        [(b - a) / data["dt"] for a, b in zip(p, q, strict=True)] for p, q in itertools.pairwise(v)
    ]
    tampered = tmp_path / "tampered.json"
    tampered.write_text(json.dumps(data))
    capsys.readouterr()
    assert main(["check", "walk", str(tampered)]) == EXIT_NOT_BALANCED
    assert "t =   2.000 s" in capsys.readouterr().out


def test_check_of_the_untouched_file_exits_zero(tmp_path: Path) -> None:
    """`baloco check` agrees with a balanced solve."""
    out = tmp_path / "walk.json"
    main(["solve", "walk-hand", "--out", str(out), "--quiet"])
    assert main(["check", "walk-hand", str(out)]) == EXIT_OK


def test_check_of_a_malformed_file_exits_2(tmp_path: Path) -> None:
    """A trajectory file that is not JSON gives exit status 2."""
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    assert main(["check", "walk", str(bad)]) == EXIT_BAD_INPUT


def test_scenarios_export_round_trips(tmp_path: Path) -> None:
    """Exported built-ins load from files into the same scenarios as by name."""
    assert main(["scenarios", "--export", str(tmp_path)]) == EXIT_OK
    for name in baloco.builtin_names():
        from_file = baloco.load_scenario(tmp_path / f"{name}.yaml")
        by_name = builtin(name)
        assert from_file.name == by_name.name
        assert from_file.num_intervals == by_name.num_intervals
        assert len(from_file.contacts) == len(by_name.contacts)


@pytest.mark.slow
def test_unknown_method_is_rejected(tmp_path: Path) -> None:
    """An unknown --method is a usage error (exit 2) from argparse."""
    result = run("solve", "walk", "--method", "ipopt")
    assert result.returncode == 2
    assert "Traceback" not in result.stderr


def test_push_sweep_rejects_a_malformed_time(capsys: pytest.CaptureFixture[str]) -> None:
    """`push-sweep --time` without NAME=T is bad input: exit 2 with the expected form in the message."""
    assert main(["push-sweep", "walk", "--time", "single"]) == EXIT_BAD_INPUT
    assert "NAME=T" in capsys.readouterr().err


def test_mpc_rejects_a_malformed_push(capsys: pytest.CaptureFixture[str]) -> None:
    """`mpc --push` with a non-number is bad input: exit 2 naming the expected form."""
    assert main(["mpc", "walk", "--push", "2.0:0,x,0"]) == EXIT_BAD_INPUT
    assert "T:IX,IY,IZ" in capsys.readouterr().err


@pytest.mark.slow  # a fresh interpreter importing baloco, as the module's other subprocess tests
def test_a_reader_that_leaves_early_gets_no_traceback() -> None:
    """``baloco scenarios | head -1``: when the reader of stdout has gone (here: before the first write), the
    command stops with the shell's SIGPIPE status (141) and writes no traceback."""
    read_end, write_end = os.pipe()
    os.close(read_end)
    try:
        done = subprocess.run(
            [sys.executable, "-m", "baloco", "scenarios"], stdout=write_end, stderr=subprocess.PIPE, timeout=60
        )
    finally:
        os.close(write_end)
    assert done.returncode == 141
    assert b"Traceback" not in done.stderr
