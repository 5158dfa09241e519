"""``baloco reproduce``'s options: ``--resume`` needs a run's folder, ``--quick`` and ``--full`` exclude each other."""

from __future__ import annotations

from pathlib import Path

import pytest

from baloco.cli import main
from baloco.cli.common import EXIT_BAD_INPUT


def test_resume_of_a_folder_without_a_run_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``--resume DIR`` on a folder no run wrote (no reproduce.json) exits 2 naming the option and the state file,
    and leaves the folder as it was."""
    (tmp_path / "notes.txt").write_text("mine")
    assert main(["reproduce", "--resume", str(tmp_path), "--quiet"]) == EXIT_BAD_INPUT
    message = capsys.readouterr().err
    assert "resume" in message and "reproduce.json" in message
    assert [p.name for p in tmp_path.iterdir()] == ["notes.txt"]


def test_quick_and_full_exclude_each_other(tmp_path: Path) -> None:
    """``--quick --full`` is a usage error (exit 2) before any work: no output folder is made."""
    with pytest.raises(SystemExit) as stop:
        main(["reproduce", "--quick", "--full", "--out", str(tmp_path / "out")])
    assert stop.value.code == 2
    assert not (tmp_path / "out").exists()


def test_resume_with_another_out_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``--resume A --out B`` names two folders for one run: exit 2 naming ``out``."""
    assert main(["reproduce", "--resume", str(tmp_path / "a"), "--out", str(tmp_path / "b")]) == EXIT_BAD_INPUT
    assert "out" in capsys.readouterr().err
