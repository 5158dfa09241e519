"""Output paths of the command line, checked before any work so that a long solve is never lost."""

from __future__ import annotations

import os
import re
import tempfile
from collections.abc import Iterable
from pathlib import Path

from ..exceptions import OptionError
from ..files import target_problem, write_file


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.exists() and b.exists() and os.path.samefile(a, b)
    except OSError:
        return False


def output_file(text: str | Path, option: str, inputs: Iterable[str | Path] = (), replace_link: bool = False) -> Path:
    """``text`` as a file that can be written: its folder created; not a symbolic link (unless
    ``replace_link``: the caller replaces the link itself), a folder or a special file (a device such as
    ``/dev/full``); not one of ``inputs``; not read-only.

    A link is refused rather than written through or replaced: the user says which file is meant.

    Raises:
        OptionError: naming ``option`` and the path when the file could not be written.
    """
    path = Path(text)
    if path.is_symlink() and not replace_link:
        raise OptionError(
            option,
            f"expected a file to write, {str(path)!r} is a symbolic link (to {os.readlink(path)!r}); "
            "give the path of the file itself, or remove the link",
        )
    problem = target_problem(path)
    if problem:
        raise OptionError(option, f"expected a regular file to write, {str(path)!r}: {problem}")
    for source in inputs:
        if _same_file(path, Path(source)):
            raise OptionError(option, f"expected an output file that is not an input, {str(path)!r} is {str(source)!r}")
    folder = path.parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OptionError(
            option, f"cannot create the folder {str(folder)!r} for {str(path)!r}: {exc.strerror}"
        ) from None
    writable_folder(folder, option)
    if path.exists() and not path.is_symlink() and not os.access(path, os.W_OK):
        raise OptionError(option, f"cannot write {str(path)!r}: the file is read-only")
    return path


def output_folder(text: str | Path, option: str, files: Iterable[str] = (), inputs: Iterable[str | Path] = ()) -> Path:
    """``text`` as a folder to write into: not a file, and either a writable folder or one that can be made
    (left to the command to create, so that a refused command writes nothing); each of its ``files`` to be
    written checked as :func:`output_file` checks a file (not a link, a special file or one of ``inputs``).

    Raises:
        OptionError: naming ``option`` and the folder or file.
    """
    folder = Path(text)
    existing = folder.absolute()
    while not existing.exists() and not existing.is_symlink() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise OptionError(option, f"expected a folder, {str(existing)!r} is not one")
    writable_folder(existing, option)
    if existing == folder.absolute():
        sources = list(inputs)
        for name in files:
            output_file(folder / name, option, sources)
    return folder


def replaced_folder_path(text: str | Path, option: str) -> Path:
    """``text`` as a folder to be replaced as a whole (``baloco reproduce``): not a symbolic link (the link,
    not its target, would be replaced), its parent folder created and writable.

    Raises:
        OptionError: naming ``option`` and the folder.
    """
    folder = Path(text)
    if folder.is_symlink():
        raise OptionError(option, f"expected a folder, {str(folder)!r} is a symbolic link; give the folder's own path")
    output_folder(folder.absolute().parent, option)
    return folder


def writable_folder(folder: Path, option: str) -> None:
    """Check that a file can be created in ``folder`` by creating (and removing) one.

    Raises:
        OptionError: naming ``option`` and the folder.
    """
    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".baloco-probe-"):
            pass
    except OSError as exc:
        raise OptionError(option, f"cannot write into the folder {str(folder)!r}: {exc.strerror}") from None


def write_new_file(path: Path, text: str, force: bool) -> None:
    """Write ``text`` to ``path`` atomically, refused when ``path`` exists (or is a symlink) unless ``force``,
    which replaces the file or the link itself, never a link's target.

    Raises:
        OptionError: when ``path`` exists and not ``force``.
        OutputError: when the file cannot be written.
    """
    if not force and (path.exists() or path.is_symlink()):
        raise OptionError("--export", f"expected no file at {str(path)!r} (--force replaces it)")
    write_file(path, text)


_ABBREVIATIONS = ("fig", "figs", "sec", "eq", "eqs", "e.g", "i.e", "cf", "vs", "ref", "no", "approx")


def first_sentence(text: str) -> str:
    """The first sentence of ``text``: up to a full stop outside parentheses that is followed by a
    capital letter and does not end an abbreviation such as "Fig."."""
    words = " ".join(text.split())
    depth = 0
    for k, char in enumerate(words):
        depth += {"(": 1, ")": -1}.get(char, 0)
        if char != "." or depth > 0 or not re.match(r"\s+[A-Z]", words[k + 1 :]):
            continue
        last = re.search(r"([\w.]+)$", words[:k])
        if last is None or last.group(1).lower() not in _ABBREVIATIONS:
            return words[: k + 1]
    return words
