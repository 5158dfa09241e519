"""Equality by value for the scenario's parts, whose fields hold arrays.

A dataclass's generated ``==`` compares its fields as a tuple, which asks an
array comparison for a truth value and raises. :class:`ValueEquality` compares
the compared fields one by one instead: arrays by shape and values, tuples,
lists and mappings item by item, everything else with ``==`` (so the parts
nest). Its hash agrees with it (arrays hashed by shape and values, -0.0 as 0.0).
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping
from dataclasses import fields
from typing import Any

import numpy as np


def same(a: Any, b: Any) -> bool:
    """Whether ``a`` and ``b`` are equal by value (arrays by shape and values, containers item by item)."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        if not (isinstance(a, np.ndarray) and isinstance(b, np.ndarray)):
            return False
        return a.shape == b.shape and bool(np.array_equal(a, b))
    if isinstance(a, tuple | list) or isinstance(b, tuple | list):
        return type(a) is type(b) and len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, Mapping) or isinstance(b, Mapping):
        if not (isinstance(a, Mapping) and isinstance(b, Mapping)) or a.keys() != b.keys():
            return False
        return all(same(a[key], b[key]) for key in a)
    return bool(a == b)


def hashed(value: Any) -> Hashable:
    """A hashable stand-in for ``value`` that is equal for values :func:`same` calls equal."""
    if isinstance(value, np.ndarray):
        return (value.shape, np.ascontiguousarray(value + 0.0 if value.dtype.kind == "f" else value).tobytes())
    if isinstance(value, tuple | list):
        return (type(value).__name__, *(hashed(v) for v in value))
    if isinstance(value, Mapping):
        return tuple(sorted((str(k), hashed(v)) for k, v in value.items()))
    return value  # type: ignore[no-any-return]


class ValueEquality:
    """Mixin of a frozen dataclass declared with ``eq=False``: ``==`` and ``hash`` by the compared fields' values."""

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return all(same(getattr(self, f.name), getattr(other, f.name)) for f in fields(self) if f.compare)  # type: ignore[arg-type]

    def __hash__(self) -> int:
        return hash((type(self).__name__, *(hashed(getattr(self, f.name)) for f in fields(self) if f.compare)))  # type: ignore[arg-type]
