"""A quick yes-or-no JSON Schema test for the project's own schemas, ahead of jsonschema's full validation.

jsonschema walks a document with a generic validator per keyword and value; on a plan of a few thousand samples
that is over a second, most of it spent on the numbers. :func:`compile_schema` turns a schema that uses only the
draft 2020-12 keywords of :data:`KEYWORDS` into one Python function per schema node, which says whether a
document is valid and nothing more. The schema stays the one encoding of the rules: a document the function
refuses is validated again by jsonschema, whose errors name the key.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

Check = Callable[[Any], bool]

ANNOTATIONS = frozenset({"$schema", "$id", "$comment", "$defs", "title", "description"})
"""Keywords that do not validate."""

KEYWORDS = frozenset(
    {
        "type",
        "enum",
        "const",
        "not",
        "$ref",
        "required",
        "properties",
        "additionalProperties",
        "minProperties",
        "maxProperties",
        "items",
        "minItems",
        "maxItems",
        "exclusiveMinimum",
    }
)
"""The validating keywords :func:`compile_schema` knows."""


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


_TYPES: dict[str, Check] = {
    "null": lambda value: value is None,
    "boolean": lambda value: isinstance(value, bool),
    "number": _is_number,
    "integer": lambda value: (
        (isinstance(value, int) and not isinstance(value, bool)) or (isinstance(value, float) and value.is_integer())
    ),
    "string": lambda value: isinstance(value, str),
    "array": lambda value: isinstance(value, list),
    "object": lambda value: isinstance(value, dict),
}


def json_equal(a: Any, b: Any) -> bool:
    """JSON Schema's equality (``enum``, ``const``): booleans are not numbers, lists and mappings compare by
    their items."""
    if isinstance(a, bool) or isinstance(b, bool):
        return type(a) is type(b) and a == b
    if _is_number(a) and _is_number(b):
        return bool(a == b)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(json_equal(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(json_equal(a[key], b[key]) for key in a)
    return type(a) is type(b) and bool(a == b)


class _Compiler:
    """Compiles the nodes of one root schema, ``$ref`` to its ``$defs`` resolved once each (and late, so that a
    definition may refer to itself)."""

    def __init__(self, root: Mapping[str, Any]) -> None:
        self.root = root
        self.refs: dict[str, Check] = {}

    def ref(self, pointer: str) -> Check:
        if not pointer.startswith("#/$defs/"):
            raise ValueError(f"expected a $ref into the schema's own $defs, got {pointer!r}")
        if pointer not in self.refs:
            name = pointer.removeprefix("#/$defs/")
            compiled: list[Check] = []
            self.refs[pointer] = lambda value: compiled[0](value)
            compiled.append(self.node(self.root["$defs"][name]))
        return self.refs[pointer]

    def node(self, schema: Any) -> Check:
        if schema is True:
            return lambda value: True
        if schema is False:
            return lambda value: False
        unknown = set(schema) - KEYWORDS - ANNOTATIONS
        if unknown:
            raise ValueError(f"expected only the keywords of baloco.model.schema.KEYWORDS, got {sorted(unknown)}")
        checks = [self.keyword(name, schema[name], schema) for name in sorted(set(schema) & KEYWORDS)]
        return lambda value: all(check(value) for check in checks)

    def keyword(self, name: str, argument: Any, schema: Mapping[str, Any]) -> Check:
        if name == "type":
            kinds = [_TYPES[kind] for kind in ([argument] if isinstance(argument, str) else argument)]
            return lambda value: any(kind(value) for kind in kinds)
        if name == "enum":
            return lambda value: any(json_equal(value, option) for option in argument)
        if name == "const":
            return lambda value: json_equal(value, argument)
        if name == "not":
            inner = self.node(argument)
            return lambda value: not inner(value)
        if name == "$ref":
            return self.ref(argument)
        if name == "required":
            return lambda value: not isinstance(value, dict) or all(key in value for key in argument)
        if name == "properties":
            fields = {key: self.node(sub) for key, sub in argument.items()}
            return lambda value: (
                not isinstance(value, dict) or all(check(value[key]) for key, check in fields.items() if key in value)
            )
        if name == "additionalProperties":
            known = set(schema.get("properties", {}))
            extra = self.node(argument)
            return lambda value: (
                not isinstance(value, dict) or all(extra(item) for key, item in value.items() if key not in known)
            )
        if name in ("minProperties", "maxProperties"):
            return _size(_TYPES["object"], argument, at_least=name == "minProperties")
        if name in ("minItems", "maxItems"):
            return _size(_TYPES["array"], argument, at_least=name == "minItems")
        if name == "items":
            return self.items(argument)
        if name == "exclusiveMinimum":
            return lambda value: not _is_number(value) or value > argument
        raise ValueError(f"expected a keyword of baloco.model.schema.KEYWORDS, got {name!r}")

    def items(self, schema: Any) -> Check:
        """``items``; a list of numbers (most of a plan file) tests its items' exact types first, about three
        times as fast as the general test."""
        if schema == {"type": "number"}:
            return lambda value: (
                not isinstance(value, list) or all(type(item) in (float, int) or _is_number(item) for item in value)
            )
        each = self.node(schema)
        return lambda value: not isinstance(value, list) or all(each(item) for item in value)


def _size(kind: Check, bound: int, *, at_least: bool) -> Check:
    if at_least:
        return lambda value: not kind(value) or len(value) >= bound
    return lambda value: not kind(value) or len(value) <= bound


def compile_schema(schema: Mapping[str, Any]) -> Check:
    """A function that says whether a JSON document (as :func:`json.load` or YAML reading gives it) is valid under
    ``schema``, as jsonschema's draft 2020-12 validator says.

    Raises:
        ValueError: when ``schema`` uses a keyword outside :data:`KEYWORDS` and :data:`ANNOTATIONS`, or a
            ``$ref`` outside its own ``$defs``.
    """
    return _Compiler(schema).node(schema)
