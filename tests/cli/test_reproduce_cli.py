"""``baloco reproduce``'s options: ``--resume`` needs a run's folder, ``--quick`` and ``--full`` exclude each other,
the default run is the main job and ``--full`` adds the rest, and an interrupted run says how to continue."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from baloco.cli import main
from baloco.cli.common import EXIT_BAD_INPUT
from baloco.studies.feasibility.timing import TimingStudyOptions
from baloco.studies.mpc.push_claims import FULL_MAP
from baloco.studies.runner.sections import STATE_FILE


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


class Recorded:
    """A stand-in for ``reproduce`` that records its options, writes the state file, and can stop as Ctrl-C."""

    def __init__(self, interrupt: bool = False) -> None:
        self.calls: list[dict[str, Any]] = []
        self.interrupt = interrupt

    def __call__(self, out: Path, **options: Any) -> Path:
        self.calls.append(options)
        out.mkdir(parents=True, exist_ok=True)
        (out / STATE_FILE).write_text("{}")
        if self.interrupt:
            raise KeyboardInterrupt
        return out / "results.md"


def test_the_default_run_is_the_main_job_and_full_adds_the_rest(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Without options ``baloco reproduce`` runs the main job's free-timing study and the default (coarse) push
    map; ``--full`` the whole free-timing study and the full-resolution push map."""
    recorded = Recorded()
    monkeypatch.setattr("baloco.studies.reproduce.reproduce", recorded)
    assert main(["reproduce", "--out", str(tmp_path / "a"), "--quiet"]) == 0
    assert main(["reproduce", "--full", "--out", str(tmp_path / "b"), "--quiet"]) == 0
    default, full = recorded.calls
    assert default["free_timing"] == TimingStudyOptions.main_job() and "push_map" not in default
    assert full["free_timing"] == TimingStudyOptions() and full["push_map"] == FULL_MAP


def test_an_interrupted_run_says_how_to_resume(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """Ctrl-C in a run that has written its state file exits 130 with the command that continues it."""
    monkeypatch.setattr("baloco.studies.reproduce.reproduce", Recorded(interrupt=True))
    out = tmp_path / "run"
    assert main(["reproduce", "--out", str(out), "--quiet"]) == 130
    assert f"baloco reproduce --resume {out}" in capsys.readouterr().err
