"""YAML reading of scenario files: the YAML 1.2 core schema, with bounded size and strict keys.

PyYAML follows YAML 1.1, where ``1e4`` is a string, ``yes`` is true and ``013``
is octal 11. :class:`ScenarioLoader` resolves plain scalars by the YAML 1.2 core
schema instead (``1e4``, ``.5`` and ``-2E3`` are floats, ``013`` is 13, only
``true``/``false`` are booleans). Before any Python value is built, the node
graph is checked: at most :data:`MAX_DEPTH` levels and :data:`MAX_NODES` values
once aliases are expanded, no alias inside the value it names, string keys only,
each key once per mapping, no explicit tags beyond the core schema's.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Sequence
from typing import Any, ClassVar

import yaml
from yaml.composer import Composer
from yaml.constructor import SafeConstructor
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode
from yaml.parser import Parser
from yaml.reader import Reader
from yaml.resolver import Resolver
from yaml.scanner import Scanner

from ..exceptions import ScenarioError

MAX_DEPTH = 32  # nesting levels of a document (a scenario needs 7)
MAX_NODES = 100_000  # values of a document once its aliases are expanded
MAX_INTEGER_DIGITS = 4000  # below Python's limit on int <-> str conversion

_TAG = "tag:yaml.org,2002:"
STR, SEQ, MAP = _TAG + "str", _TAG + "seq", _TAG + "map"
NULL, BOOL, INT, FLOAT = _TAG + "null", _TAG + "bool", _TAG + "int", _TAG + "float"
_SCALAR_TAGS = {STR, NULL, BOOL, INT, FLOAT}

Path = Sequence[str | int]


def key_path(path: Path) -> str:
    """Format a key path as in ``contacts[1].phases[0].end``."""
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out


def _construct_null(loader: ScenarioLoader, node: ScalarNode) -> None:
    return None


def _construct_bool(loader: ScenarioLoader, node: ScalarNode) -> bool:
    return str(node.value).lower() == "true"


def _construct_int(loader: ScenarioLoader, node: ScalarNode) -> int:
    value = str(node.value)
    sign = -1 if value.startswith("-") else 1
    digits = value.lstrip("+-")
    if digits.startswith("0o"):
        return sign * int(digits[2:], 8)
    if digits.startswith("0x"):
        return sign * int(digits[2:], 16)
    return sign * int(digits, 10)


def _construct_float(loader: ScenarioLoader, node: ScalarNode) -> float:
    value = str(node.value)
    lowered = value.lower()
    if lowered.endswith(".inf"):
        return -math.inf if lowered.startswith("-") else math.inf
    if lowered == ".nan":
        return math.nan
    return float(value)


class ScenarioLoader(Composer, SafeConstructor, Resolver):
    """A PyYAML composer with YAML 1.2 core-schema scalars that stops a document deeper than :data:`MAX_DEPTH` or
    larger than :data:`MAX_NODES` while composing it, on the scanner and parser a subclass adds
    (:class:`PythonLoader`, or libyaml's)."""

    yaml_implicit_resolvers: dict[Any, Any] = {}  # noqa: RUF012 (PyYAML's class-level registries)
    yaml_constructors: ClassVar[dict[Any, Any]] = {}
    yaml_multi_constructors: ClassVar[dict[Any, Any]] = {}

    def __init__(self, source: str) -> None:
        Composer.__init__(self)
        SafeConstructor.__init__(self)
        Resolver.__init__(self)
        self.source = source
        self._path: list[str | int] = []
        self._composed = 0

    def compose_node(self, parent: Node | None, index: Any) -> Node:
        """Compose one node, tracking its key path, depth and the number of nodes so far."""
        if isinstance(index, int):
            self._path.append(index)
        elif isinstance(index, ScalarNode):
            self._path.append(str(index.value))
        elif parent is not None:
            self._path.append("<key>")
        try:
            if len(self._path) >= MAX_DEPTH:
                raise ScenarioError(
                    self.source, key_path(tuple(self._path)), f"expected at most {MAX_DEPTH} nested levels"
                )
            self._composed += 1
            if self._composed > MAX_NODES:
                raise ScenarioError(self.source, key_path(tuple(self._path)), f"expected at most {MAX_NODES:,} values")
            node: Node | None = super().compose_node(parent, index)
            assert node is not None  # the parser yields a node where compose_node is called
            return node
        finally:
            if parent is not None:
                self._path.pop()

    def dispose(self) -> None:
        """Drop the parser's state."""
        raise NotImplementedError


class PythonLoader(ScenarioLoader, Reader, Scanner, Parser):
    """:class:`ScenarioLoader` on PyYAML's Python scanner and parser."""

    def __init__(self, stream: str, source: str) -> None:
        Reader.__init__(self, stream)
        Scanner.__init__(self)
        Parser.__init__(self)
        ScenarioLoader.__init__(self, source)

    def dispose(self) -> None:
        """Drop the parser's state."""
        Parser.dispose(self)


_RESOLVERS = [
    (NULL, r"^(?:~|null|Null|NULL|)$", ["~", "n", "N", ""]),
    (BOOL, r"^(?:true|True|TRUE|false|False|FALSE)$", list("tTfF")),
    (INT, r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$", list("-+0123456789")),
    (
        FLOAT,
        r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$",
        list("-+.0123456789"),
    ),
]
for _tag, _pattern, _first in _RESOLVERS:
    ScenarioLoader.add_implicit_resolver(_tag, re.compile(_pattern), _first)
ScenarioLoader.add_constructor(NULL, _construct_null)  # type: ignore[type-var]
ScenarioLoader.add_constructor(BOOL, _construct_bool)  # type: ignore[type-var]
ScenarioLoader.add_constructor(INT, _construct_int)  # type: ignore[type-var]
ScenarioLoader.add_constructor(FLOAT, _construct_float)  # type: ignore[type-var]
ScenarioLoader.add_constructor(STR, ScenarioLoader.construct_yaml_str)  # type: ignore[type-var]
ScenarioLoader.add_constructor(SEQ, ScenarioLoader.construct_yaml_seq)  # type: ignore[type-var]
ScenarioLoader.add_constructor(MAP, ScenarioLoader.construct_yaml_map)  # type: ignore[type-var]


_LOADER: Callable[[str, str], ScenarioLoader] = PythonLoader
"""The loader :func:`read_yaml` reads with first: on libyaml's scanner and parser when PyYAML has them (its
wheels do), about three times as fast. Where both parsers read a document they read the same value; libyaml
also reads a few that the Python scanner refuses (a tab as a separator, as YAML 1.2 allows)."""
if yaml.__with_libyaml__:
    from yaml._yaml import CParser

    class _LibyamlLoader(ScenarioLoader, CParser):
        """:class:`ScenarioLoader` on libyaml's scanner and parser."""

        def __init__(self, stream: str, source: str) -> None:
            CParser.__init__(self, stream)
            ScenarioLoader.__init__(self, source)

        def dispose(self) -> None:
            """Drop libyaml's parser state."""
            CParser.dispose(self)

    _LOADER = _LibyamlLoader


def _scalar_kind(node: ScalarNode) -> str:
    return {NULL: "null", BOOL: "a boolean", INT: "an integer", FLOAT: "a number"}.get(node.tag, f"a {node.tag} value")


def _children(node: Node) -> list[tuple[Node, str | int]]:
    if isinstance(node, SequenceNode):
        return [(child, i) for i, child in enumerate(node.value)]
    if isinstance(node, MappingNode):
        return [(value, str(key.value)) for key, value in node.value]
    return []


def _check_node(node: Node, path: Path, source: str) -> None:
    """Tags, keys and integer sizes of one node."""
    where = key_path(path)
    expected_tag = MAP if isinstance(node, MappingNode) else SEQ if isinstance(node, SequenceNode) else None
    if (expected_tag is not None and node.tag != expected_tag) or (
        expected_tag is None and node.tag not in _SCALAR_TAGS
    ):
        raise ScenarioError(source, where, f"expected a plain YAML value, got one tagged {node.tag}")
    if isinstance(node, ScalarNode) and node.tag == INT and len(str(node.value)) > MAX_INTEGER_DIGITS:
        raise ScenarioError(source, where, f"expected a number, got an integer of {len(str(node.value))} digits")
    if not isinstance(node, MappingNode):
        return
    lines: dict[str, int] = {}
    for key, _ in node.value:
        if not isinstance(key, ScalarNode) or key.tag != STR:
            got = _scalar_kind(key) if isinstance(key, ScalarNode) else "a list or mapping"
            shown = f" {key.value!r}"[:42] if isinstance(key, ScalarNode) and key.tag != NULL else ""
            raise ScenarioError(source, where, f"expected string keys, got {got}{shown} as a key")
        name, line = str(key.value), key.start_mark.line + 1
        if name in lines:
            raise ScenarioError(
                source,
                key_path((*path, name)),
                f"expected each key once, it is given twice (lines {lines[name]} and {line})",
            )
        lines[name] = line


def check_graph(root: Node, source: str) -> None:
    """Check the composed document ``root`` before any value is built (see the module docstring).

    Raises:
        ScenarioError: naming the key path where the document breaks a limit.
    """
    size: dict[int, int] = {}
    height: dict[int, int] = {}
    entered: set[int] = set()
    stack: list[tuple[Node, Path, bool]] = [(root, (), False)]
    while stack:
        node, path, finished = stack.pop()
        ident = id(node)
        if finished:
            kids = _children(node)
            size[ident] = 1 + len(kids) + sum(size[id(child)] for child, _ in kids)
            height[ident] = 1 + max((height[id(child)] for child, _ in kids), default=0)
            entered.discard(ident)
            if size[ident] > MAX_NODES:
                raise ScenarioError(
                    source, key_path(path), f"expected at most {MAX_NODES:,} values once aliases are expanded"
                )
        elif ident in entered:
            raise ScenarioError(
                source, key_path(path), "expected no alias inside the value it names (a self-reference)"
            )
        elif ident in size:
            if len(path) + height[ident] > MAX_DEPTH:
                raise ScenarioError(
                    source, key_path(path), f"expected at most {MAX_DEPTH} nested levels once aliases are expanded"
                )
        else:
            _check_node(node, path, source)
            entered.add(ident)
            stack.append((node, path, True))
            stack.extend((child, (*path, part), False) for child, part in reversed(_children(node)))
        if len(path) > MAX_DEPTH:
            raise ScenarioError(
                source, key_path(path), f"expected at most {MAX_DEPTH} nested levels once aliases are expanded"
            )


def _value(reader: ScenarioLoader) -> Any:
    """The value of the document ``reader`` reads, checked by :func:`check_graph`; the reader disposed."""
    try:
        root = reader.get_single_node()
        if root is None:
            return None
        check_graph(root, reader.source)
        return reader.construct_document(root)
    finally:
        reader.dispose()


def read_yaml(text: str, source: str) -> Any:
    """The value of the YAML (or JSON) document ``text``; ``None`` for an empty document.

    A document libyaml refuses is read again by PyYAML's Python parser, so that what is refused, and the message,
    do not depend on the parser (libyaml, for one, has its own nesting limit).

    Raises:
        ScenarioError: naming ``source`` (and the line, or the key path) when ``text`` is not YAML
            or breaks a limit of :func:`check_graph`.
    """
    try:
        try:
            return _value(_LOADER(text, source))
        except (yaml.YAMLError, UnicodeError):  # libyaml encodes the text first: a lone surrogate is refused there
            if _LOADER is PythonLoader:
                raise
            return _value(PythonLoader(text, source))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = " ".join(str(getattr(exc, "problem", None) or exc).split())
        raise ScenarioError(source, "", f"expected valid YAML{where}: {problem}") from None
