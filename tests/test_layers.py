"""The package's layering, read from the source by an AST scan (docs/design.md, "Layers")."""

from __future__ import annotations

import ast
from collections.abc import Mapping, Set
from functools import cache
from pathlib import Path

import pytest

SOURCE = Path(__file__).resolve().parent.parent / "src" / "baloco"

# Bottom to top; a package may import only packages of a lower rank (same-rank packages not each other).
RANKS = {
    "exceptions": 0,
    "files": 0.5,
    "model": 1,
    "trajectory": 2,
    "balance": 3,
    "conic": 3.5,
    "methods": 4,
    "control": 5,
    "robot": 6,
    "plot": 7,
    "view": 7,
    "studies": 8,
    "cli": 9,
}
# The package root re-exports the public API; it sits above the library and below the studies and the CLI.
ROOT_RANK = 7.5
# The rooms of baloco.studies (docs/design.md): each may import the library, the runner room and the rooms listed.
STUDY_ROOMS: dict[str, frozenset[str]] = {
    "runner": frozenset(),
    "paper": frozenset({"runner"}),
    "mpc": frozenset({"runner"}),
    "feasibility": frozenset({"runner"}),
    "robot": frozenset({"runner"}),
    "bench": frozenset({"runner", "mpc"}),  # the Dask scaling report times the push sweep's cells
    "reproduce": frozenset({"runner", "paper", "mpc", "feasibility", "robot", "bench"}),  # every room's section
}


def module_name(path: Path) -> str:
    """``baloco.x.y`` of a source file (a package's ``__init__.py`` is the package)."""
    parts = list(path.relative_to(SOURCE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imports(path: Path) -> set[str]:
    """Every ``baloco`` module ``path`` imports, anywhere in the file (lazy imports included)."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.split(".")[0] == "baloco")
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != "baloco":
                continue
            found.add(target)
            # ``from . import x`` / ``from .pkg import mod`` may name submodules
            for alias in node.names:
                candidate = f"{target}.{alias.name}"
                if (SOURCE.parent / Path(*candidate.split("."))).with_suffix(".py").exists() or (
                    SOURCE.parent / Path(*candidate.split(".")) / "__init__.py"
                ).exists():
                    found.add(candidate)
    found.discard(name)
    return found


@cache
def graph() -> dict[str, frozenset[str]]:
    """Module -> the modules it imports, over all of src/baloco.

    A package's ``__init__`` importing its own submodules (its face) and a
    submodule naming its own package (``from . import sibling``) are not edges:
    neither can make an import order impossible.
    """
    modules = {module_name(p): p for p in SOURCE.rglob("*.py")}
    edges: dict[str, set[str]] = {}
    for name, path in modules.items():
        edges[name] = {
            t for t in imports(path) if t in modules and not t.startswith(name + ".") and not name.startswith(t + ".")
        }
    return edges


def layer(module: str) -> str:
    """The subpackage (or top-level module) of ``baloco.x.y``: ``x``; the root package is ``""``."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def rank(module: str) -> float:
    """The layer rank of ``module``; a top-level module not in :data:`RANKS` fails the test."""
    name = layer(module)
    if name == "" or name == "__main__":
        return ROOT_RANK if name == "" else RANKS["cli"]
    assert name in RANKS, f"{module}: the layer {name!r} is not in docs/design.md's picture"
    return RANKS[name]


def room(module: str) -> str | None:
    """The room of a ``baloco.studies`` module: ``runner`` for ``baloco.studies.runner.cells``; ``None`` outside."""
    parts = module.split(".")
    return parts[2] if len(parts) > 2 and parts[1] == "studies" else None


def cycle(edges: Mapping[str, Set[str]]) -> list[str] | None:
    """One import cycle of ``edges`` (a module back to itself), or ``None`` (depth-first search)."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for target in sorted(edges.get(node, ())):
            if state.get(target) == 1:
                return [*stack[stack.index(target) :], target]
            if target not in state:
                found = visit(target)
                if found:
                    return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(edges):
        if node not in state:
            found = visit(node)
            if found:
                return found
    return None


@pytest.mark.slow
def test_the_scan_sees_the_packages() -> None:
    """The scan finds the core layers and the known edges (control imports methods, cli imports studies)."""
    edges = graph()
    assert {"baloco.model.scenario", "baloco.methods", "baloco.control.mpc", "baloco.studies.reproduce"} <= set(edges)
    assert any(t.startswith("baloco.methods") for t in edges["baloco.control.mpc"])
    assert any(layer(t) == "studies" for m in edges if m.startswith("baloco.cli") for t in edges[m])


def test_cycle_finder_finds_a_planted_cycle() -> None:
    """The cycle search reports a three-module cycle and none in a chain (a hand-made graph)."""
    assert cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


def test_no_import_cycle() -> None:
    """No module of src/baloco reaches itself through imports, lazy imports included."""
    assert cycle(graph()) is None


def test_only_the_cli_imports_the_studies() -> None:
    """Nothing outside baloco.studies and baloco.cli imports baloco.studies."""
    offenders = sorted(
        f"{source} -> {target}"
        for source, targets in graph().items()
        for target in targets
        if layer(target) == "studies" and layer(source) not in ("studies", "cli")
    )
    assert offenders == []


@pytest.mark.parametrize("package", sorted(RANKS))
def test_each_layer_imports_only_layers_below_it(package: str) -> None:
    """Each subpackage imports only lower layers: exceptions < files < model < trajectory < balance < conic < methods
    < control < robot < plot, view < studies < cli (absent packages pass)."""
    offenders = sorted(
        f"{source} -> {target}"
        for source, targets in graph().items()
        if layer(source) == package
        for target in targets
        if layer(target) != package and not rank(target) < rank(source)
    )
    assert offenders == []


def test_the_conic_solver_imports_only_the_exceptions() -> None:
    """baloco.conic is a solver of its own: of baloco it imports only baloco.exceptions."""
    offenders = sorted(
        f"{source} -> {target}"
        for source, targets in graph().items()
        if layer(source) == "conic"
        for target in targets
        if layer(target) not in ("conic", "exceptions")
    )
    assert offenders == []


def test_every_study_module_is_in_a_room() -> None:
    """baloco.studies holds only its rooms (subpackages of STUDY_ROOMS) and the module ``reproduce``."""
    modules = {m for m in graph() if layer(m) == "studies" and m != "baloco.studies"}
    assert {room(m) for m in modules} == set(STUDY_ROOMS)


def test_each_study_room_imports_only_the_rooms_it_lists() -> None:
    """A room of baloco.studies imports the library, the runner room and the rooms STUDY_ROOMS lists, no other."""
    offenders = sorted(
        f"{source} -> {target}"
        for source, targets in graph().items()
        for target in targets
        if (a := room(source)) is not None
        and (b := room(target)) is not None
        and a != b
        and b not in STUDY_ROOMS.get(a, frozenset())
    )
    assert offenders == []


def test_every_study_module_is_imported() -> None:
    """Every module of baloco.studies is imported by another module (``reproduce`` by the CLI): no dead study."""
    edges = graph()
    imported = {t for targets in edges.values() for t in targets}
    study_modules = {m for m in edges if layer(m) == "studies" and m.count(".") == 3}
    assert sorted(study_modules - imported) == []
    assert "baloco.studies.reproduce" in imported


TESTS = Path(__file__).resolve().parent
# Folders of tests/ that test what lies outside the package, as a user runs it: the gallery and the site.
BEYOND_THE_PACKAGE = {"examples"}


def test_the_tests_mirror_the_package() -> None:
    """Every folder of tests/ is named after a subpackage of baloco (or is the gallery's), and every test module
    lives in one."""
    folders = {p.name for p in TESTS.iterdir() if p.is_dir() and not p.name.startswith((".", "_"))}
    assert sorted(folders - set(RANKS) - BEYOND_THE_PACKAGE) == []
    loose = sorted(p.name for p in TESTS.glob("test_*.py") if p.name != Path(__file__).name)
    assert loose == []


def test_a_library_test_imports_no_study() -> None:
    """Tests outside tests/studies and tests/cli import no ``baloco.studies`` module (lazy imports included)."""
    offenders = []
    for path in sorted(TESTS.rglob("test_*.py")):
        text = path.read_text(encoding="utf-8")
        if path.parent.name in ("studies", "cli") or path.parent == TESTS or "studies" not in text:
            continue  # an import of baloco.studies names it, so a file without the word imports none
        for node in ast.walk(ast.parse(text)):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else []
            if isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module, *(f"{node.module}.{a.name}" for a in node.names)]
            offenders += [f"{path.relative_to(TESTS)}: {n}" for n in names if n.startswith("baloco.studies")]
    assert offenders == []
