"""The result table of a study: a CSV file that grows one row per finished cell.

Each row is appended, flushed and synced to disk as its cell arrives, so a
study stopped at any moment (a dead worker, Ctrl-C, a killed process) leaves
a readable table of every cell finished before. A row torn by a kill during
its write (no final newline) is dropped when the table is reopened; a row that
cannot be written whole (a full disk) is cut off at once and the study stops
with the error (:func:`baloco.files.append_line`). The header is written
atomically; a table left without a whole header line (empty) holds no row and
is started again on resume. The
first column, ``cell``, identifies the cell; when a cell appears more than
once (re-run after being lost), its last row counts.

Floats are written with ``repr`` so that they read back exactly.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

from ...exceptions import OptionError
from ...files import append_line, write_file

CELL = "cell"


def _text(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return "nan" if math.isnan(value) else repr(value)
    return str(value)


class CellTable:
    """An append-only CSV table with a fixed header.

    Args:
        path: The CSV file.
        columns: Column names; the first must be ``cell``.
        resume: Keep the rows already in ``path`` (its header must be ``columns``); otherwise start afresh.

    Raises:
        OptionError: when resuming a table whose header differs.
    """

    def __init__(self, path: Path, columns: Sequence[str], resume: bool = False) -> None:
        if not columns or columns[0] != CELL:
            raise ValueError(f"the first column must be {CELL!r}")
        self.path = path
        self.columns = tuple(columns)
        path.parent.mkdir(parents=True, exist_ok=True)
        if resume and path.exists() and self._drop_torn_row():
            header = table_header(path)
            if header != self.columns:
                raise OptionError(
                    "resume",
                    f"{path} has the columns {', '.join(header) or '(none)'}; this study writes "
                    f"{', '.join(self.columns)}: run it without --resume to start afresh, or into another folder",
                )
        else:
            write_file(path, _line(self.columns))

    def _drop_torn_row(self) -> bool:
        """Cut a torn last row off; ``False`` when the file has no whole header line (nothing to keep)."""
        try:
            data = self.path.read_bytes()
        except OSError as exc:
            raise OptionError("resume", f"cannot read {self.path}: {exc.strerror}") from None
        if b"\n" not in data:
            return False
        if not data.endswith(b"\n"):
            with self.path.open("r+b") as handle:
                handle.truncate(data.rfind(b"\n") + 1)
        return True

    def append(self, row: Mapping[str, object]) -> None:
        """Append one row (missing columns are empty) and sync it to disk."""
        unknown = set(row) - set(self.columns)
        if unknown:
            raise ValueError(f"unknown columns {sorted(unknown)}")
        append_line(self.path, _line([row.get(name) for name in self.columns]))

    def rows(self) -> dict[str, dict[str, str]]:
        """The last row of each cell, by cell id, in the order the cells first appear."""
        return read_rows(self.path)


def _line(values: Sequence[object]) -> str:
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerow([_text(v) for v in values])
    return buffer.getvalue()


def write_table(path: Path, columns: Sequence[str], rows: Sequence[Mapping[str, object]]) -> None:
    """Write a whole table at once, atomically (missing columns are empty).

    Raises:
        OutputError: when it cannot be written; the previous file is kept.
    """
    write_file(path, "".join(_line(values) for values in [columns, *([r.get(c) for c in columns] for r in rows)]))


def table_header(path: Path) -> tuple[str, ...]:
    """The column names of the table at ``path`` (empty for an empty file)."""
    with path.open(newline="", encoding="utf-8") as handle:
        return tuple(next(csv.reader(handle), []))


def read_rows(path: Path) -> dict[str, dict[str, str]]:
    """The last row of each cell of the table at ``path``, skipping a torn last row."""
    out: dict[str, dict[str, str]] = {}
    with path.open(newline="", encoding="utf-8") as handle:
        reader = csv.reader(handle)
        header = next(reader, None)
        if header is None:
            return out
        for values in reader:
            if len(values) != len(header):
                continue
            row = dict(zip(header, values, strict=True))
            out[row[CELL]] = row
    return out


def check_study(path: Path, definition: Mapping[str, object], resume: bool) -> None:
    """Write the study's definition to ``path``; when resuming, first require the one there to be the same.

    Raises:
        OptionError: when resuming a folder whose study differs (naming the first differing key).
    """
    wanted = json.loads(json.dumps(definition))
    if resume and path.exists():
        try:
            found = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise OptionError("resume", f"cannot read {path}: {exc}") from None
        if found != wanted:
            keys = sorted(set(found) | set(wanted)) if isinstance(found, dict) else ["(all)"]
            differing = next((k for k in keys if not isinstance(found, dict) or found.get(k) != wanted.get(k)), "?")
            raise OptionError(
                "resume", f"{path.parent} holds a different study ({differing!r} differs); use another folder"
            )
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    write_file(path, json.dumps(wanted, indent=1, sort_keys=True) + "\n")
