"""Output paths of the command line, checked before any work so that a long solve is never lost."""

from __future__ import annotations

import os
import re
import tempfile
from collections.abc import Iterable
from pathlib import Path

from ..exceptions import OptionError


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.exists() and b.exists() and os.path.samefile(a, b)
    except OSError:
        return False


def output_file(text: str | Path, option: str, inputs: Iterable[str | Path] = ()) -> Path:
    """``text`` as a file that can be written: its folder created, not a folder itself, not one of ``inputs``.

    Raises:
        OptionError: naming ``option`` and the path when the file could not be written.
    """
    path = Path(text)
    if path.is_dir():
        raise OptionError(option, f"expected a file to write, {str(path)!r} is a directory")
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
    if path.exists() and not os.access(path, os.W_OK):
        raise OptionError(option, f"cannot write {str(path)!r}: the file is read-only")
    return path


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
    """Write ``text`` to ``path`` without following a symlink there: refused when ``path`` exists
    (or is a symlink) unless ``force``, which replaces the file or the link itself."""
    if not force:
        with path.open("x", encoding="utf-8") as handle:  # O_EXCL: never through a link
            handle.write(text)
        return
    handle_fd, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(handle_fd, "w", encoding="utf-8") as handle:
            handle.write(text)
        os.replace(temporary, path)  # replaces a link, never its target
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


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
