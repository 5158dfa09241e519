"""The ``baloco`` command line.

Exit status: 0 done, 2 bad input, 3 solved (or checked) but not balanced (``execute``: not executable).
Output paths are checked before any work (a missing folder is created; a
folder, a symbolic link, a device, an unwritable place or one of the command's
input files is bad input, exit 2), so a long solve is never lost and an input is
never overwritten. Every file is written atomically (:mod:`baloco.files`): a
failed write (a full disk) keeps the previous file and exits 2 with the reason.
The commands live in :mod:`.plan`, :mod:`.control`, :mod:`.studies`, :mod:`.scene`, :mod:`.export` and
:mod:`.warm`, each listed in :data:`COMMANDS`: a command's module is imported only when that command runs (or
its help is asked for), and ``baloco --help`` lists every command from the table alone.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Callable, Sequence
from typing import Any, cast

from .. import __version__
from ..exceptions import BalocoError
from .status import EXIT_BAD_INPUT, EXIT_BROKEN_PIPE, EXIT_NOT_BALANCED, EXIT_OK

COMMANDS: tuple[tuple[str, str, str], ...] = (  # (command, its module in baloco.cli, its help in ``baloco --help``)
    ("solve", "plan", "plan a CoM trajectory for a scenario"),
    ("check", "plan", "judge a trajectory file with the independent balance check"),
    ("plot", "plan", "draw a trajectory file"),
    ("scenarios", "plan", "list the built-in scenarios"),
    ("reproduce", "studies", "regenerate the paper's figures and results.md"),
    ("mpc", "control", "run a scenario in closed loop with a simulated, pushed robot"),
    ("push-sweep", "studies", "map the largest survivable push by bisection"),
    ("feasibility", "studies", "map where a scenario can be balanced over a grid of its parameters"),
    ("bench", "studies", "time both methods against the paper and IPOPT head-on"),
    ("optimality", "studies", "aqp and fppsca against the best of many IPOPT starts (needs CasADi)"),
    ("view", "scene", "write a self-contained 3D viewer (HTML) of a scenario and trajectories"),
    ("execute", "scene", "execute a CoM plan with a robot's whole body (needs the robot extra)"),
    (
        "warm-up",
        "warm",
        "compile and cache the numba kernels now (once after an install), so that no later solve waits for it",
    ),
    ("export", "export", "write a trajectory as a table (CSV or npz): t, CoM, velocity, acceleration, contact forces"),
    ("diagnose", "diagnose", "say why a plan is not done and find the smallest repairs, each planned done"),
    ("simulate", "simulate", "run a plan on the full robot in MuJoCo under a whole-body controller (the sim extra)"),
)
"""Every command, in the order ``baloco --help`` lists them. A module names its commands' parser builders in
``PARSERS`` (several commands) or defines ``add_parser(sub)`` (one); a new command is one line here."""

__all__ = ["COMMANDS", "EXIT_BAD_INPUT", "EXIT_NOT_BALANCED", "EXIT_OK", "main", "parser"]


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


def _adders(module: str) -> list[Callable[[argparse._SubParsersAction[argparse.ArgumentParser]], None]]:
    """The parser builders of one of the CLI's modules (imported now)."""
    loaded = importlib.import_module(f"{__name__}.{module}")
    return list(getattr(loaded, "PARSERS", None) or [loaded.add_parser])


def _command_of(argv: Sequence[str]) -> str | None:
    """The command ``argv`` runs: its first word that is not an option (the root's options take no value)."""
    return next((word for word in argv if not word.startswith("-")), None)


def parser(command: str | None = None, lazy: bool = False) -> argparse.ArgumentParser:
    """The argument parser of the ``baloco`` command.

    With ``lazy``, only the parsers of ``command``'s module are built (importing it), and every other
    command is a stub carrying its help from :data:`COMMANDS`: enough to run ``command`` or list the commands.
    """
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
    modules = {module for name, module, _ in COMMANDS if not lazy or name == command}
    built: set[str] = set()
    for module in dict.fromkeys(module for _, module, _ in COMMANDS if module in modules):
        for add in _adders(module):
            add(sub)
        built |= {name for name, owner, _ in COMMANDS if owner == module}
    for name, _, text in COMMANDS:
        if name not in built:
            sub.add_parser(name, help=text)
    order = {name: at for at, (name, _, _) in enumerate(COMMANDS)}
    sub._choices_actions.sort(key=lambda action: order.get(action.dest, len(order)))  # the table's order
    return root


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``baloco`` command; returns the exit status."""
    words = sys.argv[1:] if argv is None else list(argv)
    args = parser(_command_of(words), lazy=True).parse_args(words)
    func: Callable[[argparse.Namespace], int] = args.func
    try:
        status = func(args)
        sys.stdout.flush()  # inside the try: a pipe whose reader has gone fails here, not at the exit's flush
        return status
    except BalocoError as exc:
        print(f"baloco: error: {exc}", file=sys.stderr, flush=True)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("baloco: interrupted", file=sys.stderr, flush=True)
        return 130
    except BrokenPipeError:  # the reader of stdout left (``baloco ... | head``): the shell's SIGPIPE status
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # so that the exit's flush is silent
        return EXIT_BROKEN_PIPE


if __name__ == "__main__":
    sys.exit(main())
