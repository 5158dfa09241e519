"""Every file baloco writes is written whole or not at all (baloco.files): a failed write keeps the
previous file byte for byte, leaves no temporary file, and never writes through a link or into a device."""

from __future__ import annotations

import os
import stat
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest

from baloco.exceptions import OutputError
from baloco.files import append_line, replaced_folder, write_file
from builders import no_space


def test_a_full_disk_keeps_the_previous_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A write that fails for lack of space raises OutputError naming the file and the system's reason; the old
    file is unchanged and the folder holds nothing else."""
    target = tmp_path / "t.json"
    target.write_text("old result\n")
    no_space(monkeypatch)
    with pytest.raises(OutputError, match="No space left on device") as caught:
        write_file(target, "new result " * 1000)
    assert caught.value.path == str(target)
    assert target.read_text() == "old result\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.json"]


@pytest.fixture
def small_disk(tmp_path: Path) -> Iterator[Path]:
    """A 64 KiB tmpfs (root only; skipped where it cannot be mounted)."""
    folder = tmp_path / "disk"
    folder.mkdir()
    if os.geteuid() != 0 or subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(folder)]).returncode:
        pytest.skip("a small tmpfs needs root and mount")
    try:
        yield folder
    finally:
        subprocess.run(["umount", str(folder)], check=True)


def test_a_really_full_file_system_keeps_the_previous_file(small_disk: Path) -> None:
    """On a 64 KiB tmpfs, writing 1 MB over a small file fails with OutputError, and the small file and the
    free space are as before (the temporary file is removed)."""
    target = small_disk / "t.json"
    write_file(target, "old\n")
    free = os.statvfs(small_disk).f_bfree
    with pytest.raises(OutputError, match="No space left on device"):
        write_file(target, "x" * 1_000_000)
    assert target.read_text() == "old\n"
    assert os.statvfs(small_disk).f_bfree == free and [p.name for p in small_disk.iterdir()] == ["t.json"]


def test_an_appended_line_is_whole_or_absent(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A line that cannot be synced is cut off again: the table holds exactly the lines written before."""
    table = tmp_path / "t.csv"
    write_file(table, "cell,value\n")
    append_line(table, "a,1\n")
    no_space(monkeypatch)
    with pytest.raises(OutputError, match="rows written before are kept"):
        append_line(table, "b,2\n")
    assert table.read_text() == "cell,value\na,1\n"


def test_a_link_is_replaced_not_written_through(tmp_path: Path) -> None:
    """Writing to a symbolic link replaces the link by the new file; the link's target is untouched."""
    precious = tmp_path / "precious.txt"
    precious.write_text("keep me\n")
    link = tmp_path / "p.json"
    link.symlink_to(precious)
    write_file(link, "{}\n")
    assert precious.read_text() == "keep me\n"
    assert not link.is_symlink() and link.read_text() == "{}\n"


def test_a_device_is_refused() -> None:
    """/dev/full is not a regular file: refused before anything is written, and it stays a device."""
    with pytest.raises(OutputError, match="not a regular file"):
        write_file("/dev/full", "x")
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)


def test_a_folder_is_refused(tmp_path: Path) -> None:
    """A folder at the target is refused and left as it was."""
    (tmp_path / "d").mkdir()
    with pytest.raises(OutputError, match="folder"):
        write_file(tmp_path / "d", "x")
    assert (tmp_path / "d").is_dir()


def test_a_replaced_file_keeps_its_permissions(tmp_path: Path) -> None:
    """The new file has the permissions of the one it replaces (here 0o640), not the temporary's 0o600."""
    target = tmp_path / "t.json"
    target.write_text("old")
    target.chmod(0o640)
    write_file(target, b"new")
    assert stat.S_IMODE(target.stat().st_mode) == 0o640 and target.read_bytes() == b"new"


def test_a_failed_folder_leaves_the_previous_one(tmp_path: Path) -> None:
    """A folder filled in a replaced_folder block whose write fails is removed; the previous folder is unchanged,
    no partial folder is left beside it, and the error names the folder and the file within it."""
    final = tmp_path / "results"
    final.mkdir()
    (final / "results.md").write_text("old\n")
    with pytest.raises(OutputError) as caught, replaced_folder(final) as fresh:
        (fresh / "figure.png").write_bytes(b"png")
        raise OutputError(str(fresh / "results.md"), "No space left on device")
    assert caught.value.path == str(final) and caught.value.reason == "results.md: No space left on device"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]
    assert [p.name for p in final.iterdir()] == ["results.md"] and (final / "results.md").read_text() == "old\n"


def test_a_finished_folder_replaces_the_previous_one(tmp_path: Path) -> None:
    """A replaced_folder block that ends normally puts its folder in place of the previous one, whose files go."""
    final = tmp_path / "results"
    final.mkdir()
    (final / "stale.png").write_bytes(b"old")
    with replaced_folder(final) as fresh:
        write_file(fresh / "results.md", "new\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]
    assert [p.name for p in final.iterdir()] == ["results.md"]


@pytest.mark.parametrize("umask", [0o022, 0o077, 0o002])
def test_a_replaced_folder_gets_the_users_umask(tmp_path: Path, umask: int) -> None:
    """The folder ``replaced_folder`` leaves has the mode of a folder made by ``os.mkdir`` under the same umask
    (0o777 less the umask), not the 0o700 of a temporary folder."""
    previous = os.umask(umask)
    try:
        os.mkdir(tmp_path / "reference")
        with replaced_folder(tmp_path / "out") as fresh:
            (fresh / "a.txt").write_text("a")
    finally:
        os.umask(previous)
    expected = stat.S_IMODE((tmp_path / "reference").stat().st_mode)
    assert stat.S_IMODE((tmp_path / "out").stat().st_mode) == expected == 0o777 & ~umask
