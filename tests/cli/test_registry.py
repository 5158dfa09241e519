"""The lazy command registry: ``baloco --help`` from the table alone, each command's module only when it runs."""

from __future__ import annotations

import subprocess
import sys

import pytest

from baloco.cli import COMMANDS, parser

LOADED = "import sys, contextlib\nfrom baloco.cli import main\nwith contextlib.suppress(SystemExit): main({argv})\n"
LOADED += "print(sorted(m for m in sys.modules if m.startswith('baloco.')))"


def loaded_modules(argv: list[str]) -> list[str]:
    """The baloco modules a fresh interpreter has imported after running ``baloco`` with ``argv``."""
    code = LOADED.format(argv=argv)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=True)
    return list(eval(done.stdout.strip().splitlines()[-1]))


def test_lazy_help_is_the_full_parsers_help() -> None:
    """The help listed from the table is the help of the parser built from every command's module."""
    assert parser(lazy=True).format_help() == parser().format_help()


@pytest.mark.parametrize("command", sorted({name for name, _, _ in COMMANDS}))
def test_each_command_builds_its_own_parser(command: str) -> None:
    """Built lazily for a command, its parser is the full parser's (same options, same help)."""
    full = next(a for a in parser()._actions if hasattr(a, "choices") and a.choices)
    lazy = next(a for a in parser(command, lazy=True)._actions if hasattr(a, "choices") and a.choices)
    assert lazy.choices[command].format_help() == full.choices[command].format_help()  # type: ignore[index]


def test_help_imports_no_command_module() -> None:
    """``baloco --help`` imports baloco.cli and none of the commands' modules (nor the library below)."""
    modules = loaded_modules(["--help"])
    assert {"baloco.cli", "baloco.cli.status"} <= set(modules)
    commands = {f"baloco.cli.{module}" for _, module, _ in COMMANDS}
    assert not commands & set(modules), modules
    assert not [m for m in modules if m.split(".")[1] in {"methods", "control", "model", "balance", "studies"}]


def test_a_command_imports_only_its_module() -> None:
    """``baloco export --help`` imports the export command's module and no other command's."""
    modules = set(loaded_modules(["export", "--help"]))
    assert "baloco.cli.export" in modules
    assert not {f"baloco.cli.{m}" for _, m, _ in COMMANDS if m != "export"} & modules
