"""The ``baloco`` command line.

Exit status: 0 done, 2 bad input, 3 solved (or checked) but not balanced (``execute``: not executable).
Output paths are checked before any work (a missing folder is created; a
folder, a symbolic link, a device, an unwritable place or one of the command's
input files is bad input, exit 2), so a long solve is never lost and an input is
never overwritten. Every file is written atomically (:mod:`baloco.files`): a
failed write (a full disk) keeps the previous file and exits 2 with the reason.
The commands live in :mod:`.plan`, :mod:`.control`, :mod:`.studies`, :mod:`.scene`, :mod:`.export` and
:mod:`.warm`.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from typing import Any, cast

from .. import __version__
from ..exceptions import BalocoError
from . import control, plan, scene, studies
from .common import EXIT_BAD_INPUT, EXIT_BROKEN_PIPE, EXIT_NOT_BALANCED, EXIT_OK, Command, err
from .export import add_parser as add_export
from .simulate import add_parser as add_simulate
from .warm import add_parser as add_warm_up

PARSERS = [*plan.PARSERS, studies.PARSERS[0], control.PARSERS[0], *studies.PARSERS[1:], *scene.PARSERS, add_warm_up]
PARSERS.append(add_simulate)

__all__ = ["EXIT_BAD_INPUT", "EXIT_NOT_BALANCED", "EXIT_OK", "main", "parser"]


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Adds ``(default: ...)`` to every option whose help does not state its default (flags and
    required arguments excepted; an unset default reads ``not set``)."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        flag = isinstance(action, argparse._StoreTrueAction | argparse._StoreFalseAction | argparse._VersionAction)
        if "default" in text.lower() or flag or action.required or not action.option_strings:
            return text
        if action.default is argparse.SUPPRESS:  # -h/--help: no default to state
            return text
        if action.default is None:
            return f"{text} (default: not set)"
        return f"{text} (default: %(default)s)"


class _CommandParser(argparse.ArgumentParser):
    """A command's parser: :class:`HelpFormatter` unless told otherwise."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)


def parser() -> argparse.ArgumentParser:
    """The argument parser of the ``baloco`` command."""
    root = argparse.ArgumentParser(
        prog="baloco",
        description="Dynamically balanced CoM trajectories with multiple non-coplanar contacts.",
        formatter_class=HelpFormatter,
    )
    root.add_argument("--version", action="version", version=f"baloco {__version__}")
    sub = root.add_subparsers(
        dest="command",
        required=True,
        metavar="COMMAND",
        parser_class=cast(type[argparse.ArgumentParser], _CommandParser),
    )
    for add in PARSERS:
        add(sub)
    add_export(sub, HelpFormatter)
    return root


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``baloco`` command; returns the exit status."""
    args = parser().parse_args(argv)
    func: Command = args.func
    try:
        status = func(args)
        sys.stdout.flush()  # inside the try: a pipe whose reader has gone fails here, not at the exit's flush
        return status
    except BalocoError as exc:
        err(f"baloco: error: {exc}")
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        err("baloco: interrupted")
        return 130
    except BrokenPipeError:  # the reader of stdout left (``baloco ... | head``): the shell's SIGPIPE status
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # so that the exit's flush is silent
        return EXIT_BROKEN_PIPE


if __name__ == "__main__":
    sys.exit(main())
