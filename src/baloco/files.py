"""Writing files so that a failure never loses data: every file baloco writes goes through here.

A file is written whole to a temporary file in its own folder, synced, and renamed over the target
(``os.replace``), so a full disk, a kill or an error while writing leaves the previous file as it
was and no temporary behind. A target that is a symbolic link is replaced by the new file: the
link goes, its target is never written through. A target that is not a regular file (a folder, a
device such as ``/dev/full``, a pipe) is refused. A table that grows line by line
(:func:`append_line`) gets whole lines only: a line that cannot be written whole is cut off again.
"""

from __future__ import annotations

import os
import shutil
import stat
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO

from .exceptions import OutputError

Content = str | bytes | Callable[[BinaryIO], None]
KEPT_FOLDER = "the previous folder, if any, is unchanged"


def _reason(exc: OSError) -> str:
    return exc.strerror or str(exc)


def target_problem(path: Path) -> str:
    """Why ``path`` cannot be replaced by a file (``""`` when it can): a folder, or not a regular file."""
    try:
        mode = path.lstat().st_mode
    except FileNotFoundError:
        return ""
    except OSError as exc:
        return _reason(exc)
    if stat.S_ISLNK(mode) or stat.S_ISREG(mode):
        return ""
    if stat.S_ISDIR(mode):
        return "it is a folder"
    kind = "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode) else "a pipe or socket"
    return f"it is not a regular file ({kind})"


def _mode(path: Path) -> int:
    """The permissions of the new file: those of the regular file it replaces, else 0o666 less the umask."""
    try:
        st = path.lstat()
        if stat.S_ISREG(st.st_mode):
            return stat.S_IMODE(st.st_mode)
    except OSError:
        pass
    return 0o666 & ~_umask()


def _umask() -> int:
    """The process's umask (read by setting it, then restoring it)."""
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _sync_folder(folder: Path) -> None:
    try:
        handle = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(handle)
    except OSError:
        pass  # some file systems cannot sync a folder; the rename is done either way
    finally:
        os.close(handle)


def write_file(path: str | Path, content: Content) -> Path:
    """Write ``content`` (text as UTF-8, bytes, or a function writing to a binary handle) to ``path``
    atomically: the previous file stays whole until the new one is complete on disk; returns the path.

    Raises:
        OutputError: naming the path and the reason (no space, no permission, a folder or device there);
            the previous file is then unchanged and no temporary file is left.
    """
    target = Path(path)
    problem = target_problem(target)
    if problem:
        raise OutputError(str(target), problem)
    mode = _mode(target)
    try:
        handle, temporary = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    except OSError as exc:
        raise OutputError(str(target), _reason(exc)) from None
    try:
        with os.fdopen(handle, "wb") as stream:
            if isinstance(content, str):
                stream.write(content.encode("utf-8"))
            elif isinstance(content, bytes):
                stream.write(content)
            else:
                content(stream)
            stream.flush()
            os.fsync(stream.fileno())
        os.chmod(temporary, mode)
        os.replace(temporary, target)
    except OSError as exc:
        Path(temporary).unlink(missing_ok=True)
        raise OutputError(str(target), _reason(exc), "the previous file, if any, is unchanged") from None
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    _sync_folder(target.parent)
    return target


def append_line(path: str | Path, line: str) -> None:
    """Append ``line`` (ending in a newline) to ``path`` and sync it, or leave the file as it was.

    Raises:
        OutputError: naming the path; a line written in part is cut off again.
    """
    target = Path(path)
    try:
        with target.open("ab") as stream:
            size = stream.seek(0, os.SEEK_END)
            try:
                stream.write(line.encode("utf-8"))
                stream.flush()
                os.fsync(stream.fileno())
            except OSError:
                stream.truncate(size)
                raise
    except OSError as exc:
        raise OutputError(str(target), _reason(exc), "the rows written before are kept") from None


@contextmanager
def replaced_folder(path: str | Path) -> Iterator[Path]:
    """A fresh folder beside ``path`` to fill; when the block ends normally it replaces ``path`` as a whole
    (files of a previous run removed), and when it raises it is removed and ``path`` is kept as it was. The
    folder gets the permissions of a new folder (0o777 less the umask).

    Raises:
        OutputError: when the fresh folder cannot be made, filled (no space) or moved into place.
    """
    final = Path(path)
    try:
        final.parent.mkdir(parents=True, exist_ok=True)
        fresh = Path(tempfile.mkdtemp(prefix=f".{final.name}.partial-", dir=final.parent))
        os.chmod(fresh, 0o777 & ~_umask())  # mkdtemp makes it 0o700: the folder a user asked for gets their umask
    except OSError as exc:
        raise OutputError(str(final), _reason(exc)) from None
    try:
        yield fresh
        if final.exists():
            old = final.with_name(f".{final.name}.old-{fresh.name.rsplit('-', 1)[-1]}")
            final.rename(old)
            try:
                fresh.rename(final)
            except OSError:
                old.rename(final)
                raise
            shutil.rmtree(old, ignore_errors=True)
        else:
            fresh.rename(final)
    except OutputError as exc:
        shutil.rmtree(fresh, ignore_errors=True)
        inner = Path(exc.path)
        name = inner.relative_to(fresh) if inner.is_relative_to(fresh) else inner
        raise OutputError(str(final), f"{name}: {exc.reason}", KEPT_FOLDER) from None
    except OSError as exc:
        shutil.rmtree(fresh, ignore_errors=True)
        raise OutputError(str(final), _reason(exc), KEPT_FOLDER) from None
    except BaseException:
        shutil.rmtree(fresh, ignore_errors=True)
        raise
