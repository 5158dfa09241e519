"""``baloco solve FILE`` plans with the method a leading ``# method: NAME`` line names, and its error for a
scenario the method cannot plan names the registered method that can."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from baloco.cli import main
from baloco.model import builtin_text

# walk with its final position taken out: aqp needs one (problem 8), fppsca plans towards the reference
NO_FINAL = "\n".join(line for line in builtin_text("fpp-walk").splitlines() if "final_position" not in line) + "\n"


def test_the_named_method_is_the_default(tmp_path: Path) -> None:
    """A file whose first line is '# method: fppsca' is planned by fppsca without --method; --method overrides."""
    scenario = tmp_path / "s.yaml"
    scenario.write_text("# method: fppsca\n" + NO_FINAL, encoding="utf-8")
    assert main(["solve", str(scenario), "--quiet", "--out", str(tmp_path / "a.json")]) == 0
    assert json.loads((tmp_path / "a.json").read_text(encoding="utf-8"))["method"] == "fppsca"
    assert main(["solve", str(scenario), "--quiet", "--method", "aqp", "--out", str(tmp_path / "b.json")]) == 2


def test_the_error_names_the_method_that_applies(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Without a final position and without the comment, aqp refuses with exit 2, and the message names the key,
    the method that refused and the one that plans it (fppsca, which transcribes the same scenario)."""
    scenario = tmp_path / "s.yaml"
    scenario.write_text(NO_FINAL, encoding="utf-8")
    assert main(["solve", str(scenario), "--quiet", "--out", str(tmp_path / "a.json")]) == 2
    message = capsys.readouterr().err
    assert f"{scenario}: com.final_position: required by the aqp method" in message
    assert "fppsca plans without it: --method fppsca" in message
    assert "Traceback" not in message


def test_an_unknown_named_method_is_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A '# method:' line naming no registered method exits 2 naming the file and the valid methods."""
    scenario = tmp_path / "s.yaml"
    scenario.write_text("# method: simplex\n" + NO_FINAL, encoding="utf-8")
    assert main(["solve", str(scenario), "--quiet", "--out", str(tmp_path / "a.json")]) == 2
    message = capsys.readouterr().err
    assert str(scenario) in message and "aqp, fppsca" in message and "'simplex'" in message
