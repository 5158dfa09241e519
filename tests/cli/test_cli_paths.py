"""The command line's output paths: checked before any work, inputs never overwritten, exports never
over a user's file or through a link; honest summary lines."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from baloco.cli import EXIT_BAD_INPUT, EXIT_OK, main
from baloco.cli.paths import first_sentence
from baloco.model import builtin_names, builtin_text
from builders import no_space


def test_solve_into_a_missing_folder_creates_it(tmp_path: Path) -> None:
    """--out in a folder that does not exist yet: the folder is created and the file written."""
    out = tmp_path / "new" / "deeper" / "walk.json"
    assert main(["solve", "walk", "--subproblems", "1", "--out", str(out), "--quiet"]) in (0, 3)
    assert out.is_file()


def test_solve_onto_a_directory_fails_before_solving(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """--out naming a directory exits 2 naming it, and prints no solver progress (nothing was solved)."""
    assert main(["solve", "walk", "--out", str(tmp_path)]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "directory" in err and str(tmp_path) in err and "subproblem" not in err


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_solve_into_a_read_only_folder_fails_before_solving(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A folder without write permission exits 2 naming it, before any subproblem."""
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        assert main(["solve", "walk", "--out", str(folder / "x.json")]) == EXIT_BAD_INPUT
    finally:
        folder.chmod(0o700)
    err = capsys.readouterr().err
    assert str(folder) in err and "subproblem" not in err


def test_output_under_a_file_fails_before_solving(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A parent 'folder' that is a file (so it can be neither created nor written) exits 2 naming it."""
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["mpc", "walk", "--out", str(blocker / "x.json")]) == EXIT_BAD_INPUT
    assert str(blocker) in capsys.readouterr().err


def test_solve_never_overwrites_its_scenario(tmp_path: Path) -> None:
    """`solve self.yaml --out self.yaml` exits 2 and leaves the scenario byte for byte."""
    path = tmp_path / "self.yaml"
    path.write_text(builtin_text("walk"))
    assert main(["solve", str(path), "--out", str(path), "--quiet"]) == EXIT_BAD_INPUT
    assert path.read_text() == builtin_text("walk")


def test_plot_never_overwrites_its_trajectory(tmp_path: Path) -> None:
    """`plot t.json --out t.json` exits 2 and leaves the trajectory untouched."""
    out = tmp_path / "t.json"
    main(["solve", "walk", "--subproblems", "1", "--out", str(out), "--quiet"])
    before = out.read_bytes()
    assert main(["plot", str(out), "--out", str(out)]) == EXIT_BAD_INPUT
    assert out.read_bytes() == before


def test_export_refuses_to_overwrite_without_force(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """An edited exported file survives a second export (exit 2 naming it) and is replaced with --force."""
    assert main(["scenarios", "--export", str(tmp_path)]) == EXIT_OK
    edited = tmp_path / "walk.yaml"
    edited.write_text("# my edits\n")
    assert main(["scenarios", "--export", str(tmp_path)]) == EXIT_BAD_INPUT
    assert "walk.yaml" in capsys.readouterr().err and edited.read_text() == "# my edits\n"
    assert main(["scenarios", "--export", str(tmp_path), "--force"]) == EXIT_OK
    assert edited.read_text() == builtin_text("walk")


def test_export_never_writes_through_a_symlink(tmp_path: Path) -> None:
    """A symlink at an export target is refused, and --force replaces the link, not its target."""
    target = tmp_path / "precious.txt"
    target.write_text("keep me")
    folder = tmp_path / "out"
    folder.mkdir()
    (folder / "walk.yaml").symlink_to(target)
    assert main(["scenarios", "--export", str(folder)]) == EXIT_BAD_INPUT
    assert target.read_text() == "keep me"
    assert main(["scenarios", "--export", str(folder), "--force"]) == EXIT_OK
    assert target.read_text() == "keep me"
    assert not (folder / "walk.yaml").is_symlink() and (folder / "walk.yaml").read_text() == builtin_text("walk")
    assert sorted(p.name for p in folder.iterdir()) == sorted(f"{n}.yaml" for n in builtin_names())


def test_solve_refuses_a_symlinked_output_before_solving(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`ln -s precious.txt p.json; solve --out p.json` exits 2 naming the link, before any subproblem; the link
    and its target are as they were."""
    precious = tmp_path / "precious.txt"
    precious.write_text("keep me")
    link = tmp_path / "p.json"
    link.symlink_to(precious)
    assert main(["solve", "walk", "--out", str(link)]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "symbolic link" in err and str(link) in err and "subproblem" not in err
    assert link.is_symlink() and precious.read_text() == "keep me"


def test_a_link_to_a_missing_folder_is_refused_before_solving(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """An --out that is a dangling link (into a folder that does not exist) exits 2 before any subproblem."""
    link = tmp_path / "q.json"
    link.symlink_to(tmp_path / "missing" / "x.json")
    assert main(["mpc", "walk", "--out", str(link)]) == EXIT_BAD_INPUT
    assert "symbolic link" in capsys.readouterr().err and not (tmp_path / "missing").exists()


@pytest.mark.parametrize("command", [["solve", "walk"], ["view", "walk"], ["mpc", "walk"]])
def test_a_device_output_is_refused_before_any_work(command: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    """--out /dev/full (a device, where every write fails) exits 2 saying it is not a regular file."""
    assert main([*command, "--out", "/dev/full"]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "not a regular file" in err and "subproblem" not in err


def test_view_never_overwrites_its_inputs(tmp_path: Path) -> None:
    """`view walk t.json --out t.json` and `view s.yaml --out s.yaml` exit 2, leaving both files byte for byte."""
    trajectory = tmp_path / "t.json"
    assert main(["solve", "walk", "--subproblems", "1", "--out", str(trajectory), "--quiet"]) in (0, 3)
    scenario = tmp_path / "s.yaml"
    scenario.write_text(builtin_text("walk"))
    before = trajectory.read_bytes()
    assert main(["view", "walk", str(trajectory), "--out", str(trajectory)]) == EXIT_BAD_INPUT
    assert main(["view", str(scenario), "--out", str(scenario)]) == EXIT_BAD_INPUT
    assert trajectory.read_bytes() == before and scenario.read_text() == builtin_text("walk")


def test_solve_on_a_full_disk_keeps_the_previous_result(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """`solve --out t.json` over a previous t.json on a full disk exits 2 with "No space left on device" and no
    traceback; the previous t.json is unchanged and no temporary file is left."""
    out = tmp_path / "t.json"
    assert main(["solve", "walk", "--subproblems", "1", "--out", str(out), "--quiet"]) in (0, 3)
    before = out.read_bytes()
    capsys.readouterr()
    no_space(monkeypatch)
    assert main(["solve", "walk", "--subproblems", "2", "--out", str(out), "--quiet"]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "No space left on device" in err and str(out) in err and "Traceback" not in err
    assert out.read_bytes() == before and [p.name for p in tmp_path.iterdir()] == ["t.json"]


def test_check_counts_samples_and_rows(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`check` on walk (K = 45) says 46 samples and 45 acceleration rows."""
    out = tmp_path / "w.json"
    main(["solve", "walk", "--out", str(out), "--quiet"])
    capsys.readouterr()
    main(["check", "walk", str(out)])
    assert "46 samples, 45 acceleration rows" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("text", "first"),
    [
        (
            "Paper Section 4.3, scenario 1 (Fig. 6): the walk. Values follow.",
            "Paper Section 4.3, scenario 1 (Fig. 6): the walk.",
        ),
        ("A step as in Fig. 5 of the paper. More.", "A step as in Fig. 5 of the paper."),
        ("See e.g. Stairs below. Then.", "See e.g. Stairs below."),
        ("One sentence only", "One sentence only"),
    ],
)
def test_first_sentence_skips_abbreviations_and_parentheses(text: str, first: str) -> None:
    """The listed description stops at the first real full stop, not at "Fig." or "e.g."."""
    assert first_sentence(text) == first


def test_scenarios_listing_is_not_cut_at_fig(capsys: pytest.CaptureFixture[str]) -> None:
    """No built-in's listed description ends in an abbreviation or an open parenthesis."""
    assert main(["scenarios"]) == EXIT_OK
    for line in capsys.readouterr().out.splitlines():
        assert not line.rstrip().endswith(("(Fig", "Fig.", "(")), line
        assert line.count("(") == line.count(")"), line


@pytest.mark.slow
def test_mpc_with_a_push_reports_the_fall_first_and_names_the_push_rows(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """`mpc walk-hand --push 2.25:0,-20,0`: the first line says whether it fell, the next that the push
    period's row (its acceleration holds the impulse) is the one not balanced, not counted against the task:
    the robot survives, the task is done and the command exits 0."""
    assert main(["mpc", "walk-hand", "--push", "2.25:0,-20,0", "--out", str(tmp_path / "m.json")]) == EXIT_OK
    lines = capsys.readouterr().out.splitlines()
    assert "survived" in lines[0] or "FELL" in lines[0]
    assert "rows" not in lines[0]
    assert "include the impulse" in lines[1] and "1 push row(s), 1 of them not balanced" in lines[1]
    assert "every other row balanced" in lines[1] and "  task: done" in lines
