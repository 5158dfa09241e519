"""``--margin`` and ``--no-margin`` of ``solve`` and ``mpc``, and the margin ``solve`` and ``check`` print."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from baloco.cli import EXIT_BAD_INPUT, EXIT_OK, main


def test_solve_with_a_margin_keeps_it_and_check_prints_it(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`solve walk --margin 0.2,0.05` writes a plan whose every row keeps the centre of pressure 0.2 of the
    half-sizes inside its foot and the forces 0.05 rad inside their cones, and `check` prints that margin."""
    out = tmp_path / "walk.json"
    assert main(["solve", "walk", "--margin", "0.2,0.05", "--out", str(out), "--quiet"]) == EXIT_OK
    assert "planned with balance margin cop 0.2, friction_angle 0.05 rad" in capsys.readouterr().out
    margins = json.loads(out.read_text())["balance_margin"]
    assert min(v for v in margins["cop"] if v is not None) >= 0.2 - 1e-6
    assert min(v for v in margins["friction_angle"] if v is not None) >= 0.05 - 1e-6
    assert main(["check", "walk", str(out)]) == EXIT_OK
    assert "centre of pressure 0.200 of the half-size inside its rectangle" in capsys.readouterr().out


def test_no_margin_plans_a_robot_scenario_to_the_edge(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`--no-margin` overrides a robot scenario's default margin: walk-romeo's ZMP then reaches a foot's edge
    (smallest CoP margin 0), where by default it stays 0.15 inside."""
    plain, kept = tmp_path / "plain.json", tmp_path / "kept.json"
    assert main(["solve", "walk-romeo", "--no-margin", "--out", str(plain), "--quiet"]) == EXIT_OK
    assert main(["solve", "walk-romeo", "--out", str(kept), "--quiet"]) == EXIT_OK
    smallest = [
        np.nanmin(np.array(json.loads(p.read_text())["balance_margin"]["cop"], dtype=float)) for p in (plain, kept)
    ]
    assert abs(smallest[0]) <= 1e-6 and abs(smallest[1] - 0.15) <= 1e-6
    assert "centre of pressure 0.000 of the half-size" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("command", "value", "words"),
    [
        ("solve", "wide", "expected COP or COP,ANGLE"),
        ("solve", "0.1,0.2,0.3", "expected COP or COP,ANGLE"),
        ("solve", "1", "cop: expected a fraction below 1"),
        ("solve", "0.1,0.7", "below atan(mu) = 0.6747 rad"),
        ("mpc", "-0.1", "cop: expected"),
    ],
)
def test_bad_margins_exit_2_naming_the_option(
    command: str, value: str, words: str, capsys: pytest.CaptureFixture[str]
) -> None:
    """A --margin that is not COP[,ANGLE] with COP in [0, 1) and ANGLE below every contact's atan(mu) is bad
    input: exit 2, naming the option and what was expected."""
    assert main([command, "walk", f"--margin={value}", "--quiet"]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "--margin" in err and words in err
