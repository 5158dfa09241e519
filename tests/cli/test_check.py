"""`baloco check` exits 0 only for a done task with valid stored forces: tampered files exit 2 or 3 with why."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from baloco.cli import EXIT_BAD_INPUT, EXIT_NOT_BALANCED, EXIT_OK, main
from builders import BAD_INPUT_TAMPERINGS, tamperings

PLANS = [
    pytest.param("walk", "aqp", id="walk-aqp"),
    pytest.param("fpp-walk", "fppsca", id="fpp-walk-fppsca", marks=pytest.mark.slow),
]


def solved(tmp_path: Path, name: str, method: str = "aqp") -> Path:
    """The file `baloco solve NAME --method METHOD` writes."""
    out = tmp_path / f"{name}-{method}.json"
    assert main(["solve", name, "--method", method, "--out", str(out), "--quiet"]) == EXIT_OK
    return out


@pytest.mark.parametrize(("name", "method"), PLANS)
def test_tampered_files_exit_non_zero_with_the_reason(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str, method: str
) -> None:
    """The solved file checks done (exit 0); each tampered copy exits 2 with the file and key named (no plan of
    the scenario could be it) or 3 with the reason and 'task: NOT done', never 'task: done'."""
    out = solved(tmp_path, name, method)
    capsys.readouterr()
    assert main(["check", name, str(out)]) == EXIT_OK
    assert "task: done" in capsys.readouterr().out
    for what, (data, expected) in tamperings(json.loads(out.read_text())).items():
        tampered = tmp_path / "tampered.json"
        tampered.write_text(json.dumps(data))
        status = main(["check", name, str(tampered)])
        printed = capsys.readouterr()
        if what in BAD_INPUT_TAMPERINGS:
            assert status == EXIT_BAD_INPUT, what
            assert f"{tampered}: {expected}" in printed.err, (what, printed.err)
        else:
            assert status == EXIT_NOT_BALANCED, what
            assert "task: NOT done" in printed.out and expected in printed.out, (what, printed.out)


def test_another_scenarios_plan_is_a_clear_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`check walk stairs.json` exits 2 saying the row whose contacts differ and which scenario the file is a
    plan of, with no infinite residual."""
    out = solved(tmp_path, "stairs")
    capsys.readouterr()
    assert main(["check", "walk", str(out)]) == EXIT_BAD_INPUT
    printed = capsys.readouterr()
    assert f"{out}: contact_names[" in printed.err
    assert "the file is a plan of scenario 'stairs', checked against 'walk'" in printed.err
    assert "inf" not in printed.out + printed.err


def test_another_duration_is_a_clear_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The walk's plan (46 samples) checked against the stepping stones (59) exits 2 naming both counts."""
    out = solved(tmp_path, "walk")
    capsys.readouterr()
    assert main(["check", "stepping-stones", str(out)]) == EXIT_BAD_INPUT
    assert f"{out}: t: expected the scenario's 59 samples (duration 5.8 s at dt = 0.1 s), got 46" in (
        capsys.readouterr().err
    )


def test_a_failed_stop_is_not_printed_as_capturable(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A stopping continuation that fails the check is printed as not established, with the reason, exit 3."""
    out = solved(tmp_path, "walk")
    data = json.loads(out.read_text())
    data["terminal"]["stop"]["com"][5][0] += 0.05
    out.write_text(json.dumps(data))
    capsys.readouterr()
    assert main(["check", "walk", str(out)]) == EXIT_NOT_BALANCED
    printed = capsys.readouterr().out
    assert "capturable: not established" in printed and "brought to rest" not in printed
    assert "the stopping continuation fails the check" in printed
